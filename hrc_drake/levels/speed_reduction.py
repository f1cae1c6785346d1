"""Level 3 of the guided cell: speed reduction (hybrid law), 001_920554ab7f6b80e6.txt §4.6, Eq 40,
Table lines 12-13:

    J q̈_c = −K_3,v ṗ − sign(ṗ) u_3⁺

It brakes the tool wherever the higher levels leave freedom: when the operator lets go (Level 2
inactive) the tool comes to a stop on the surface. Hold while the kinematics are invalid.

Switching (001 §7.4): sign by default (the level is then stateless); a
hrc_drake.control.switching.Switching with memory (super-twisting, twisting) keeps it in the
level's discrete state.
"""

from __future__ import annotations

from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.smc import speed_reduction_rhs
from hrc_drake.control.switching import Switching, held, make_switching
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


class SpeedReductionLevel(PriorityLevel):
    """Level 3 (001 Eq 40). Inputs "kinematics"; outputs "task" (A_3 = J (6, n)), "hold".
    Stateless with a memoryless switching; otherwise the discrete state is its memory.

    Args: n joints; T_s (s); K_3v (1/s, scalar or (6,)); u3_plus; switching (default sign).
    """

    def __init__(self, n: int, T_s: float, K_3v: ArrayLike, u3_plus: float,
                 hold_gain: float = DEFAULT_HOLD_GAIN, switching: Switching | None = None) -> None:
        self._sw = switching or make_switching()
        self._sw0 = self._sw.initial_state(6)
        super().__init__(n, "speed_reduction", hold_gain, T_s, x0=self._sw0 if self._sw0.size else None)
        self._K3v, self._u3 = K_3v, float(u3_plus)
        self.declare_outputs()

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        stateful = self._sw0.size > 0
        if not kinematics_usable(kin):
            return self.hold_result(kin, self._sw0 if stateful else None)
        s, sw_next = self._sw.step(kin.pd, self.state(context) if stateful else self._sw0, self.T_s)
        b = speed_reduction_rhs(kin.pd, self._K3v, self._u3, held(s))
        return LevelResult(TaskEquation(kin.J, b, self.task_name), x_next=sw_next if stateful else None)
