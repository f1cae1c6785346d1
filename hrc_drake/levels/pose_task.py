"""PoseTaskLevel: a minimal PD pose task on chosen rows of the pose, J_S q̈ = K_p (p_ref − p)_S − K_d ṗ_S.

Not one of the papers' levels: the shape of 000_a0458bdf489b65e5.txt Eq 23 without its switching
term, used to exercise the controller chain (hrc_drake/systems/controller/kinematic_loop.py,
the benches, the tests) with stacks of any shape, e.g. the 2+2+6 rows of 000's three levels.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from pydrake.systems.framework import Context

from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


class PoseTaskLevel(PriorityLevel):
    """Rows S of J q̈ = K_p (p_ref − p) − K_d ṗ (angle errors wrapped to (−π, π]).

    Input "kinematics"; outputs "task" and "hold". With invalid kinematics: J_S q̈ = −K_d ṗ_S
    (zero where ṗ is non-finite), flagged on "hold".

    Args:
        n: joints. rows: the pose rows S (0-5 of [x y z α β γ]). p_ref: the pose reference (6).
        kp, kd: gains (1/s², 1/s). name: the TaskEquation's name.
    """

    def __init__(self, n: int, rows: Sequence[int], p_ref: Sequence[float], kp: float, kd: float,
                 name: str = "pose") -> None:
        super().__init__(n, name)
        self._rows = np.asarray(rows, dtype=int)
        self._p_ref = np.asarray(p_ref, dtype=float).reshape(6)
        self._kp, self._kd = float(kp), float(kd)
        self.declare_outputs()

    def calc_result(self, context: Context) -> LevelResult:
        k: Kinematics = self.kinematics_port.Eval(context)
        r = self._rows
        A = k.J[r]
        if not k.valid:
            b = -self._kd * k.pd[r] if np.isfinite(k.pd).all() else np.zeros(len(r))
            return LevelResult(TaskEquation(A, b, self.task_name), hold=1.0)
        e = self._p_ref - k.p
        e[3:] = (e[3:] + math.pi) % (2.0 * math.pi) - math.pi
        return LevelResult(TaskEquation(A, self._kp * e[r] - self._kd * k.pd[r], self.task_name))
