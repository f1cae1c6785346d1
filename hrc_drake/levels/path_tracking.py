"""A conventional reference-tracking level on a circular path (001_920554ab7f6b80e6.txt §7.4).

001 §7.4: "Level 2 and Level 3 ... have been replaced by a conventional reference tracking
controller in order to obtain repeatability in the experiments, i.e., the online guiding
behavior is replaced by an a priori known reference trajectory" (a circular one). 001 gives
neither the law nor the circle; here (not in 001) the tool point's world x, y follow

    p_ref(t) = c + r [cos θ(t), sin θ(t)],   θ̇ ramping linearly from 0 to 2π/T over `ramp` s
    J_xy q̈_c = p̈_ref + K_d (ṗ_ref − ṗ_xy) + K_p (p_ref − p_xy)

from t_start on (before: J_xy q̈_c = −K_d ṗ_xy, a stop), i.e. the hybrid tracking law of
000 Eq 23 without its switching term. Inputs "kinematics"; outputs "task" (2 rows), "p_ref" (2),
"hold". Stateless (a function of time). Hold while the kinematics are invalid.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from pydrake.systems.framework import Context

from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


def circle_reference(t: float, center: Sequence[float], radius: float, period: float, t_start: float,
                     ramp: float, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, ṗ, p̈) (2 each) of the circle at time t (module docstring); at rest at angle `phase`
    before t_start."""
    w = 2.0 * math.pi / period
    tau = max(t - t_start, 0.0)
    if tau < ramp:
        th, thd, thdd = 0.5 * w * tau * tau / ramp, w * tau / ramp, (w / ramp if t >= t_start else 0.0)
    else:
        th, thd, thdd = w * (tau - 0.5 * ramp), w, 0.0
    th += phase
    c, s = math.cos(th), math.sin(th)
    p = np.asarray(center, float) + radius * np.array([c, s])
    pd = radius * thd * np.array([-s, c])
    pdd = radius * (thdd * np.array([-s, c]) - thd * thd * np.array([c, s]))
    return p, pd, pdd


class PathTrackingLevel(PriorityLevel):
    """The circle-tracking level (module docstring). Args: n joints; center (2, m, world x y),
    radius (m), period (s), t_start (s), ramp (s), phase (rad: the start point's angle);
    kp (1/s²), kd (1/s)."""

    def __init__(self, n: int, center: Sequence[float], radius: float, period: float, t_start: float,
                 ramp: float, kp: float, kd: float, phase: float = 0.0,
                 hold_gain: float = DEFAULT_HOLD_GAIN) -> None:
        super().__init__(n, "path_tracking", hold_gain)
        if not (radius > 0 and period > 0 and ramp > 0 and kp >= 0 and kd >= 0):
            raise ValueError("need radius, period, ramp > 0 and kp, kd >= 0")
        self._args = (np.asarray(center, float).reshape(2), float(radius), float(period), float(t_start),
                      float(ramp), float(phase))
        self._kp, self._kd = float(kp), float(kd)
        self.declare_outputs(("p_ref", 2))

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        c, r, T, t0, ramp, phase = self._args
        return circle_reference(t, c, r, T, t0, ramp, phase)

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        p, pd, pdd = self.reference(context.get_time())
        if not kinematics_usable(kin):
            return self.hold_result(kin, p_ref=p)
        e, ed = p - kin.p_WT[:2], pd - (kin.J[:2] @ kin.qd)
        if context.get_time() < self._args[3]:
            b = -self._kd * (kin.J[:2] @ kin.qd)
        else:
            b = pdd + self._kd * ed + self._kp * e
        return LevelResult(TaskEquation(np.array(kin.J[:2], dtype=float), b, self.task_name), 0.0, {"p_ref": p})
