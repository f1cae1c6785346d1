"""Level 4 of the guided cell: home configuration of the redundant arm, 001_920554ab7f6b80e6.txt
§4.7, Eq 41, Table lines 14-15:

    q̈_c = −K_4,v q̇ + K_4,p (q_0 − q)

It uses the self-motion the higher levels leave (one degree of freedom on the 7R Sawyer) to pull
the arm towards q_0, so that it does not drift into joint limits or singularities. Stateless,
continuous (no switching). Hold while the kinematics are invalid.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.smc import home_configuration_rhs
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


class HomeConfigurationLevel(PriorityLevel):
    """Level 4 (001 Eq 41). Inputs "kinematics"; outputs "task" (A_4 = I (n, n)), "hold".

    Args: n joints; q0 (n,) rad; K_4p (1/s²), K_4v (1/s): scalars or (n,).
    """

    def __init__(self, n: int, q0: ArrayLike, K_4p: ArrayLike, K_4v: ArrayLike,
                 hold_gain: float = DEFAULT_HOLD_GAIN) -> None:
        super().__init__(n, "home_configuration", hold_gain)
        self._q0 = np.asarray(q0, dtype=float).reshape(-1)
        if self._q0.shape != (self.n,) or not np.all(np.isfinite(self._q0)):
            raise ValueError(f"q0 must be {self.n} finite values, got {q0!r}")
        self._K4p, self._K4v = K_4p, K_4v
        self._I = np.eye(self.n)
        self.declare_outputs()

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        if not kinematics_usable(kin):
            return self.hold_result(kin)
        b = home_configuration_rhs(kin.q, kin.qd, self._q0, self._K4p, self._K4v)
        return LevelResult(TaskEquation(self._I, b, self.task_name))
