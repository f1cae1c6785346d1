"""Level 3 of the guided cell: speed reduction (hybrid law), 001_920554ab7f6b80e6.txt §4.6, Eq 40,
Table lines 12-13:

    J q̈_c = −K_3,v ṗ − sign(ṗ) u_3⁺

It brakes the tool wherever the higher levels leave freedom: when the operator lets go (Level 2
inactive) the tool comes to a smooth stop on the surface. Stateless. Hold while the kinematics are
invalid.
"""

from __future__ import annotations

from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.smc import speed_reduction_rhs
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


class SpeedReductionLevel(PriorityLevel):
    """Level 3 (001 Eq 40). Inputs "kinematics"; outputs "task" (A_3 = J (6, n)), "hold".

    Args: n joints; K_3v (1/s, scalar or (6,)); u3_plus; switch (default sign).
    """

    def __init__(self, n: int, K_3v: ArrayLike, u3_plus: float, hold_gain: float = DEFAULT_HOLD_GAIN,
                 switch=None) -> None:
        super().__init__(n, "speed_reduction", hold_gain)
        self._K3v, self._u3, self._switch = K_3v, float(u3_plus), switch
        self.declare_outputs()

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        if not kinematics_usable(kin):
            return self.hold_result(kin)
        args = (kin.pd, self._K3v, self._u3)
        b = speed_reduction_rhs(*args) if self._switch is None else speed_reduction_rhs(*args, self._switch)
        return LevelResult(TaskEquation(kin.J, b, self.task_name))
