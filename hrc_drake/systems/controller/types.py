"""Value types carried on abstract ports between the controller systems.

`Kinematics` is what `RobotKinematics` computes once per controller tick and every level reads
(ARCHITECTURE §1: levels never compute kinematics themselves). `TaskEquation` is what each level
outputs: the acceleration equality A q̈_c = b of one priority level (000 Eq. 4, 001 Eq. 5).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hrc_drake.control.one_side import OneSideRows


@dataclass
class Kinematics:
    """Robot kinematics at one instant, in SI units.

    Attributes:
        q: joint positions (n,), rad.
        qd: joint velocities (n,), rad/s.
        p: pose vector [x y z α β γ] of the tool point (000 Eq. 1); α, β, γ follow the controller
            parametrization R_WT = R_WN Rx(α) Ry(β) Rz(γ) (see hrc_drake/control/orientation.py).
        pd: ṗ = J q̇ (000 Eq. 2).
        J: analytic Jacobian (6, n) of p.
        J_n: geometric Jacobian (6, n) expressed in the tool frame, linear rows first.
        R_WT: tool orientation in world (3, 3).
        p_WT: tool point position in world (3,), m (same as p[:3]).
        valid: False when the state or the Jacobian is not usable (non-finite, singular
            parametrization); levels must then output a holding equation.
        a_bias_W: J̇_v q̇ (3,), m/s²: the tool point's acceleration in world at q̈ = 0 (the
            term of 000 Eq 3 that the hybrid laws leave to their switching term; the predictive
            one-side rows, hrc_drake/control/one_side.py, use it).
    """

    q: np.ndarray
    qd: np.ndarray
    p: np.ndarray
    pd: np.ndarray
    J: np.ndarray
    J_n: np.ndarray
    R_WT: np.ndarray
    p_WT: np.ndarray
    valid: bool = True
    a_bias_W: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def J_v(self) -> np.ndarray:
        """Top three rows of J: linear velocity of the tool point in world (000 Eq. 11)."""
        return self.J[:3]

    @staticmethod
    def empty(n: int) -> "Kinematics":
        z = np.zeros(n)
        return Kinematics(q=z.copy(), qd=z.copy(), p=np.zeros(6), pd=np.zeros(6),
                          J=np.zeros((6, n)), J_n=np.zeros((6, n)), R_WT=np.eye(3),
                          p_WT=np.zeros(3), valid=False)


@dataclass
class TaskEquation:
    """One priority level's acceleration equality A q̈_c = b (000 Eq. 4, 001 Eq. 5).

    An inactive inequality level is an equation with zero rows (A of shape (0, n)) or zero rows
    inside A (001 Eq. 13: v2m(pos(φ)) turns inactive rows into 0 = 0).

    one_side: for the predictive activation (hrc_drake/control/one_side.py), the one-tick
    prediction of the level's inequality rows, which are then the first rows of A; the solver
    activates them. None: A and b are final (the paper's activation).
    """

    A: np.ndarray
    b: np.ndarray
    name: str = ""
    diagnostics: dict[str, float] = field(default_factory=dict)
    one_side: OneSideRows | None = None

    @staticmethod
    def empty(n: int, name: str = "") -> "TaskEquation":
        return TaskEquation(A=np.zeros((0, n)), b=np.zeros(0), name=name)
