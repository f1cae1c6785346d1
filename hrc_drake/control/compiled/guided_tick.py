"""Compiled tick of the guided-treatment controller of 001_920554ab7f6b80e6.txt (§6 Table lines
4-23; Sawyer, 4 levels), the numba twin of ``control_math_tick`` in
hrc_drake/cells/guided/benchmarks.py (the reference and test oracle):

  lines 4-5    Ḟ_t, Ḟ_g by backward differences (one previous sample held)
  lines 6, 8-9 Level 1, treatment force and orthogonality (Eqs 29-33):
               φ_1 = [F_t,z − F_z,ref, F_t,α, F_t,β] + K_1 Ḟ_t (Eqs 22-23, 31),
               A_1 = K_1 H_1 J_n, b_1 = −W̄_1 sign(φ_1) u_1⁺ (Eq 33)
  lines 7,10-11 Level 2, guidance (Eqs 35-38): σ_2 = |F_g,xy| − F_l,0,
               φ_2 = σ_2 + K_2 F̄ᵀ Ḟ_g,xy, A_2 = v2m(pos(φ_2)) L_g φ_2, b_2 = −W̄_2 pos(φ_2) u_2⁺
  lines 12-13  Level 3, speed reduction (Eq 40): A_3 = J, b_3 = −K_3v ṗ − sign(ṗ) u_3⁺
  lines 14-15  Level 4, home configuration (Eq 41): A_4 = I, b_4 = −K_4v q̇ + K_4p (q_0 − q)
  lines 16-22  the priority solve (Eqs 5-7), compiled/task_priority.py
  line 23      q̇_c = q̇_c,prev + T_s q̈_c

The paper's switching (sign / pos), as the reference. ``guided_tick(J, J_n, q, qd, pd, inp, prm,
qdd, cmd, aux)``: Kinematics arrays; ``inp`` (``IN_*``: F_t, F_t,prev, F_g, F_g,prev, q̇_c,prev);
``prm`` (``PRM_*``, by ``GuidedTickPacker``); writes q̈_c (n,), cmd = q̇_c (n,), aux (``AUX_*``:
φ_1, σ_2, φ_2, the lateral-force magnitude, the ranks); returns 0 or an error code.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hrc_drake.control.compiled.laws import (ERR_PHI, ERR_SOLVER, OK, error_message,
                                             force_level_rows, home_rows, lateral_force_constraint,
                                             raise_on_error, sign, tick_buffers)
from hrc_drake.control.compiled.task_priority import solve_levels_into

IN_F_T = 0           # 6: treatment wrench F_t (tool frame)
IN_F_T_PREV = 6      # 6
IN_F_G = 12          # 6: guidance wrench F_g
IN_F_G_PREV = 18     # 6
IN_QD_C_PREV = 24    # n
PRM_T_S, PRM_F_Z_REF = 0, 1
PRM_K1 = 2           # 3
PRM_W1 = 5           # 3
PRM_U1, PRM_F_L0, PRM_K2, PRM_W2, PRM_U2 = 8, 9, 10, 11, 12
PRM_K3V = 13         # 6
PRM_U3 = 19
PRM_SV = 20
PRM_N = 21           # then K_4v (n), K_4p (n), q_0 (n)
AUX_PHI1 = 0         # 3
AUX_SIGMA2, AUX_PHI2, AUX_F_L = 3, 4, 5
AUX_RANKS = 6        # 4
AUX_SIZE = 10


def input_size(n: int) -> int:
    return IN_QD_C_PREV + n


def param_size(n: int) -> int:
    return PRM_N + 3 * n


@njit(cache=True, fastmath=False)
def guided_tick(J, J_n, q, qd, pd, inp, prm, qdd, cmd, aux):
    """One tick of the 001 Table (module docstring); returns OK or an ERR_* code."""
    n = J.shape[1]
    T_s = prm[PRM_T_S]
    R = 3 + 1 + 6 + n
    A = np.empty((R, n))
    b = np.empty(R)
    # Level 1 (lines 4, 6, 8-9): the rows v_z, ω_x, ω_y of H_1 (001 Eq 30)
    force_level_rows(A, b, 0, J_n, inp, IN_F_T, IN_F_T_PREV, prm[PRM_F_Z_REF], T_s, prm,
                     PRM_K1, PRM_W1, prm[PRM_U1], aux, AUX_PHI1)
    # Level 2 (lines 5, 7, 10-11)
    Fx = inp[IN_F_G]
    Fy = inp[IN_F_G + 1]
    Fdx = (Fx - inp[IN_F_G_PREV]) / T_s
    Fdy = (Fy - inp[IN_F_G_PREV + 1]) / T_s
    Lg = np.empty(n)
    sigma2, phi2 = lateral_force_constraint(Fx, Fy, Fdx, Fdy, J_n, prm[PRM_F_L0], prm[PRM_K2], Lg)
    if not np.isfinite(phi2):
        return ERR_PHI
    act = phi2 > 0.0
    for j in range(n):
        A[3, j] = Lg[j] if act else 0.0
    b[3] = -prm[PRM_W2] * (1.0 if act else 0.0) * prm[PRM_U2]
    aux[AUX_SIGMA2] = sigma2
    aux[AUX_PHI2] = phi2
    aux[AUX_F_L] = sigma2 + prm[PRM_F_L0]
    # Level 3 (lines 12-13)
    u3 = prm[PRM_U3]
    for i in range(6):
        for j in range(n):
            A[4 + i, j] = J[i, j]
        b[4 + i] = -prm[PRM_K3V + i] * pd[i] - sign(pd[i]) * u3
    # Level 4 (lines 14-15)
    home_rows(A, b, 10, q, qd, prm, PRM_N)
    # lines 16-22
    bad = solve_levels_into(A, b, (3, 1, 6, n), prm[PRM_SV], qdd, aux, AUX_RANKS)
    if bad >= 0:
        return ERR_SOLVER + bad
    # line 23
    for j in range(n):
        cmd[j] = inp[IN_QD_C_PREV + j] + T_s * qdd[j]
    return OK


class GuidedTickPacker:
    """Parameters packed once from a GuidedCellConfig (duck-typed: level1-4, T_s, sv_threshold,
    q0()), preallocated inputs and outputs. ``set_inputs(F_t, F_t_prev, F_g, F_g_prev,
    qd_c_prev)``; ``tick(kin)`` -> (q̈_c, q̇_c) as the reference; ``call(kin)`` the bare kernel."""

    def __init__(self, cfg, n: int = 7) -> None:
        from hrc_drake.control.smc import _as_diag

        l1, l2, l3, l4 = cfg.level1, cfg.level2, cfg.level3, cfg.level4
        prm = np.zeros(param_size(n))
        prm[PRM_T_S] = cfg.T_s
        prm[PRM_F_Z_REF] = l1.F_z_ref
        prm[PRM_K1:PRM_K1 + 3] = np.asarray(l1.K_1, float)
        prm[PRM_W1:PRM_W1 + 3] = _as_diag(l1.W1_bar, 3, "W")
        prm[PRM_U1] = l1.u1_plus
        prm[PRM_F_L0], prm[PRM_K2], prm[PRM_U2] = l2.F_l0, l2.K_2, l2.u2_plus
        prm[PRM_W2] = _as_diag(l2.W2_bar, 1, "W")[0]
        prm[PRM_K3V:PRM_K3V + 6] = _as_diag(l3.K_3v, 6, "K_v")
        prm[PRM_U3] = l3.u3_plus
        prm[PRM_SV] = cfg.sv_threshold
        prm[PRM_N:PRM_N + n] = _as_diag(l4.K_4v, n, "K_v")
        prm[PRM_N + n:PRM_N + 2 * n] = _as_diag(l4.K_4p, n, "K_p")
        prm[PRM_N + 2 * n:PRM_N + 3 * n] = cfg.q0()
        self.n = n
        self.prm = prm
        self.inp, self.qdd, self.cmd, self.aux = tick_buffers(n, input_size(n), n, AUX_SIZE)

    def set_inputs(self, F_t, F_t_prev, F_g, F_g_prev, qd_c_prev) -> None:
        x = self.inp
        x[IN_F_T:IN_F_T + 6] = F_t
        x[IN_F_T_PREV:IN_F_T_PREV + 6] = F_t_prev
        x[IN_F_G:IN_F_G + 6] = F_g
        x[IN_F_G_PREV:IN_F_G_PREV + 6] = F_g_prev
        x[IN_QD_C_PREV:IN_QD_C_PREV + self.n] = qd_c_prev

    def call(self, kin) -> int:
        return guided_tick(kin.J, kin.J_n, kin.q, kin.qd, kin.pd, self.inp, self.prm,
                           self.qdd, self.cmd, self.aux)

    def tick(self, kin) -> tuple[np.ndarray, np.ndarray]:
        raise_on_error(self.call(kin), error_message)
        return self.qdd, self.cmd


__all__ = ["guided_tick", "GuidedTickPacker", "input_size", "param_size", "error_message", "OK"]
