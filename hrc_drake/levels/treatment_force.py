"""Level 1 of the guided cell: treatment force and tool orthogonality (conventional SMC).

001_920554ab7f6b80e6.txt §4.4, Eqs 29-34, Table lines 4, 6, 8-9:

    σ_1 = [F_t,z − F_z,ref,  F_t,α,  F_t,β] = 0                         (Eqs 29-31)
    φ_1 = σ_1 + K_1 σ̇_1,   Ḟ_t = (F_t − F_t,prev)/T_s                   (Eq 22, lines 4, 6)
    K_1 H_1 J_n q̈_c = −W̄_1 sign(φ_1) u_1⁺                               (Eq 33, lines 8-9)

H_1 selects the rows v_z, ω_x, ω_y of the tool twist J_n q̇ (tool frame, linear first); F_t,α,
F_t,β are the torques about the tool x and y axes; the treatment sensor's stiffness is folded
into W̄_1 (Eq 34).

Sign convention (the one that makes the paper's values work unchanged, F_z,ref = −10 N a push):
F_t is the wrench the tool exerts on the workpiece, in the tool frame T whose z axis points from
the surface to the tool. Pressing the tool 1 mm further into a surface of stiffness k then makes
F_t,z more negative by k·1 mm and, for every row, Ḟ_t = +K_t,s J_n q̇ with K_t,s > 0 (Eq 32), so
that the law above drives φ_1 to zero. (A sensor that reports the wrench on the tool, or a tool
frame with z towards the surface, flips these signs; the cell converts, hrc_drake/cells/guided.)

Switching (001 §7.4): sign by default; any hrc_drake.control.switching.Switching (tanh,
quasi-continuous, super-twisting, twisting) replaces sign(φ_1) in b_1, its memory (if any) in the
level's discrete state.

Hold (hrc_drake/levels/hold.py) while F_t is non-finite or the kinematics are invalid; the
differences and the switching memory restart afterwards.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.smc import equality_smc, modified_constraint
from hrc_drake.control.switching import Switching, held, make_switching
from hrc_drake.levels import force_derivative
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

#: rows v_z, ω_x, ω_y of the tool twist (H_1 of Eq 32)
H1_ROWS = (2, 3, 4)


class TreatmentForceLevel(PriorityLevel):
    """Level 1 (001 Eq 33): treatment force F_z,ref and zero torques about the tool x, y axes.

    Inputs:  "kinematics", "F_t" (6: the treatment wrench, module docstring convention).
    Outputs: "task" (A_1 (3, n), b_1 (3)), "sigma1" (3), "phi1" (3), "hold" (1).
    Discrete state (period T_s, Table line 25): [F_t,prev (6), count, switching memory].

    Args: n joints; T_s (s); F_z_ref (N); K_1 (s, scalar or (3,)); W1_bar (scalar or (3,));
    u1_plus; switching: the switching of b_1 (001 §7.4; default sign).
    """

    def __init__(self, n: int, T_s: float, F_z_ref: float, K_1: ArrayLike, W1_bar: ArrayLike,
                 u1_plus: float, hold_gain: float = DEFAULT_HOLD_GAIN,
                 switching: Switching | None = None) -> None:
        self._sw = switching or make_switching()
        self._sw0 = self._sw.initial_state(3)
        super().__init__(n, "treatment_force", hold_gain, T_s,
                         x0=np.concatenate([force_derivative.initial_state(), self._sw0]))
        self._F_ref = float(F_z_ref)
        self._K1 = np.broadcast_to(np.asarray(K_1, float), (3,)).copy()
        self._W1 = np.broadcast_to(np.asarray(W1_bar, float), (3,)).copy()
        self._u1 = float(u1_plus)
        self._F = self.declare_input("F_t", 6)
        self.declare_outputs(("sigma1", 3), ("phi1", 3))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        F = np.asarray(self._F.Eval(context), dtype=float)
        nan3 = np.full(3, np.nan)
        restart = np.concatenate([force_derivative.initial_state(), self._sw0])
        if not (all_finite(F) and kinematics_usable(kin)):
            return self.hold_result(kin, restart, sigma1=nan3, phi1=nan3)
        x = self.state(context)
        Fd, x_force = force_derivative.force_rate(F, x[:force_derivative.STATE_SIZE], self.T_s)
        rows = list(H1_ROWS)
        sigma = np.array([F[2] - self._F_ref, F[3], F[4]])
        phi = modified_constraint(sigma, Fd[rows], self._K1)
        A = self._K1[:, None] * kin.J_n[rows]
        s, sw_next = self._sw.step(phi, x[force_derivative.STATE_SIZE:], self.T_s)
        b = equality_smc(phi, self._W1, self._u1, held(s))
        return LevelResult(TaskEquation(A, b, self.task_name), 0.0, {"sigma1": sigma, "phi1": phi},
                           np.concatenate([x_force, sw_next]))
