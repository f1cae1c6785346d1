"""Compiled tick of the surface-treatment robot (STR) controller of 003_add137451ab957de.txt
(Table 2 lines 5-27; KR6 6 DoF, 3 levels), the numba twin of ``str_control_math_tick`` in
hrc_drake/cells/bimanual/benchmarks.py (the reference and test oracle):

  line 7       p̄_sb = [I_2 0] ^bR_s (p_s − p_sc) (Eq 46)
  lines 8-11   Ḟ, ṗ_sb, ṗ_sb,ref, p̈_sb,ref by backward differences
  lines 12-13  σ_s1 of the modified superellipse (Eq 45) and its gradient (Eq 49, corrected:
               control/superellipse.py), φ_s1 = σ_s1 + K_s1 (σ_s1 − σ_s1,prev)/T_s
  line 14      φ_s2 = [F_z − F_z,ref, F_α, F_β] + K_s2 [Ḟ_z, Ḟ_α, Ḟ_β] (Eqs 51-54)
  lines 15-16  A_1 = v2m(pos(φ_s1)) K_s1 ∇σᵀ J_v, b_1 = −pos(φ_s1) u_s1⁺ (Eq 50)
  lines 17-18  A_2 = K_s2 H_s2 J_n, b_2 = −W̄_s2 sign(φ_s2) u_s2⁺ (Eq 56)
  lines 19-20  A_3 = J_sb = [I_2 0] ^bR_s J_v (Eq 59), b_3 = p̈_ref + K_s3v ė + K_s3p e
               + sign(ė + K_s3p/K_s3v e) u_s3⁺, e = p̄_sb,ref − p̄_sb, ė = ṗ_sb,ref − ṗ_sb (Eq 58)
  lines 21-25  the priority solve, compiled/task_priority.py
  lines 26-27  q̇_sc = q̇_sc,prev + T_s q̈_sc, q_sc = q_sc,prev + T_s q̇_sc

``str_tick(J, J_n, p_WT, inp, prm, qdd, cmd, aux)``: Kinematics arrays; ``inp`` (``IN_*``: F,
F_prev, the board frame X_WB, p̄_sb,prev, σ_s1,prev, p̄_sb,ref, its previous value and
difference, q̇_sc,prev, q_sc,prev); ``prm`` (``PRM_*``, by ``STRTickPacker``); writes q̈ (n,),
cmd = [q̇_sc, q_sc] (2n,), aux (``AUX_*``: p̄_sb, σ_s1, ṗ_sb,ref for the next tick's "prev"
values (lines 29-35), φ_s1, φ_s2, the teleoperation switching argument, the ranks); returns 0
or an error code.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hrc_drake.control.compiled.laws import (ERR_PHI, ERR_SOLVER, OK, error_message,
                                             force_level_rows, gradient_row, integrate_twice,
                                             modified_superellipse_constraint, raise_on_error,
                                             tick_buffers, tracking_rhs)
from hrc_drake.control.compiled.task_priority import solve_levels_into

IN_F = 0             # 6: treatment wrench (tool frame)
IN_F_PREV = 6        # 6
IN_P_WB = 12         # 3: board frame origin
IN_R_WB = 15         # 9: board rotation, row-major
IN_P_SB_PREV = 24    # 2
IN_SIGMA1_PREV = 26
IN_P_REF = 27        # 2
IN_P_REF_PREV = 29   # 2
IN_PD_REF_PREV = 31  # 2
IN_QD_C_PREV = 33    # n, then q_sc,prev (n)
PRM_T, PRM_W, PRM_H, PRM_EXP, PRM_K1, PRM_U1, PRM_F_Z_REF = 0, 1, 2, 3, 4, 5, 6
PRM_K2 = 7           # 3
PRM_W2 = 10          # 3
PRM_U2 = 13
PRM_K3P = 14         # 2
PRM_K3V = 16         # 2
PRM_U3 = 18
PRM_SV = 19
PRM_SIZE = 20
AUX_P_SB = 0         # 2
AUX_SIGMA1 = 2
AUX_PD_REF = 3       # 2
AUX_PHI1 = 5
AUX_PHI2 = 6         # 3
AUX_S3 = 9           # 2
AUX_RANKS = 11       # 3
AUX_SIZE = 14


def input_size(n: int) -> int:
    return IN_QD_C_PREV + 2 * n


@njit(cache=True, fastmath=False)
def str_tick(J, J_n, p_WT, inp, prm, qdd, cmd, aux):
    """One tick of 003 Table 2 (module docstring); returns OK or an ERR_* code."""
    n = J.shape[1]
    T = prm[PRM_T]
    R = 1 + 3 + 2
    A = np.empty((R, n))
    b = np.empty(R)
    R_BW = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            R_BW[i, j] = inp[IN_R_WB + 3 * j + i]
    p_WB = inp[IN_P_WB:IN_P_WB + 3]
    # line 7
    d0 = p_WT[0] - p_WB[0]
    d1 = p_WT[1] - p_WB[1]
    d2 = p_WT[2] - p_WB[2]
    p_sb0 = R_BW[0, 0] * d0 + R_BW[0, 1] * d1 + R_BW[0, 2] * d2
    p_sb1 = R_BW[1, 0] * d0 + R_BW[1, 1] * d1 + R_BW[1, 2] * d2
    # lines 12-13
    g_W = np.empty(3)
    sigma1 = modified_superellipse_constraint(p_WT, p_WB, R_BW, prm[PRM_W], prm[PRM_H],
                                              prm[PRM_EXP], g_W)
    K1 = prm[PRM_K1]
    phi1 = sigma1 + K1 * (sigma1 - inp[IN_SIGMA1_PREV]) / T
    if not np.isfinite(phi1):
        return ERR_PHI
    # lines 15-16
    gradient_row(A, b, 0, K1, g_W[0], g_W[1], g_W[2], J, phi1, prm[PRM_U1])
    # lines 8, 14, 17-18: the rows F_z, F_α, F_β of H_s2 (003 Eq 55)
    force_level_rows(A, b, 1, J_n, inp, IN_F, IN_F_PREV, prm[PRM_F_Z_REF], T, prm, PRM_K2,
                     PRM_W2, prm[PRM_U2], aux, AUX_PHI2)
    # lines 9-11, 19-20
    u3 = prm[PRM_U3]
    for i in range(2):
        p_sb = p_sb0 if i == 0 else p_sb1
        pd_sb = (p_sb - inp[IN_P_SB_PREV + i]) / T
        xd = (inp[IN_P_REF + i] - inp[IN_P_REF_PREV + i]) / T
        xdd = (xd - inp[IN_PD_REF_PREV + i]) / T
        e = inp[IN_P_REF + i] - p_sb
        ed = xd - pd_sb
        b[4 + i], s3 = tracking_rhs(xdd, ed, e, prm[PRM_K3P + i], prm[PRM_K3V + i], u3)
        for j in range(n):
            A[4 + i, j] = R_BW[i, 0] * J[0, j] + R_BW[i, 1] * J[1, j] + R_BW[i, 2] * J[2, j]
        aux[AUX_P_SB + i] = p_sb
        aux[AUX_PD_REF + i] = xd
        aux[AUX_S3 + i] = s3
    # lines 21-25
    bad = solve_levels_into(A, b, (1, 3, 2), prm[PRM_SV], qdd, aux, AUX_RANKS)
    if bad >= 0:
        return ERR_SOLVER + bad
    # lines 26-27
    integrate_twice(cmd, inp, IN_QD_C_PREV, IN_QD_C_PREV + n, qdd, T)
    aux[AUX_SIGMA1] = sigma1
    aux[AUX_PHI1] = phi1
    return OK


class STRTickPacker:
    """Parameters packed once from a BimanualCellConfig (duck-typed: str.level1-3, str.T_s,
    sv_threshold), preallocated inputs and outputs. ``set_inputs(F, F_prev, p_WB, R_WB,
    p_sb_prev, sigma1_prev, p_ref, p_ref_prev, pd_ref_prev, qd_c_prev, q_c_prev)``;
    ``tick(kin)`` -> (q̈, q̇_sc, q_sc) as the reference; ``call(kin)`` the bare kernel."""

    def __init__(self, cfg, n: int = 6) -> None:
        from hrc_drake.control.smc import _as_diag

        s = cfg.str
        l1, l2, l3 = s.level1, s.level2, s.level3
        prm = np.zeros(PRM_SIZE)
        prm[PRM_T] = s.T_s
        prm[PRM_W], prm[PRM_H], prm[PRM_EXP] = l1.W, l1.H, l1.m
        prm[PRM_K1], prm[PRM_U1] = l1.K_s1, l1.u_s1_plus
        prm[PRM_F_Z_REF] = l2.F_z_ref
        prm[PRM_K2:PRM_K2 + 3] = np.asarray(l2.K_s2, float)
        prm[PRM_W2:PRM_W2 + 3] = _as_diag(l2.W_s2_bar, 3, "W")
        prm[PRM_U2] = l2.u_s2_plus
        prm[PRM_K3P:PRM_K3P + 2] = _as_diag(l3.K_s3p, 2, "Kp")
        prm[PRM_K3V:PRM_K3V + 2] = _as_diag(l3.K_s3v, 2, "Kd")
        prm[PRM_U3] = l3.u_s3_plus
        prm[PRM_SV] = cfg.sv_threshold
        self.n = n
        self.prm = prm
        self.inp, self.qdd, self.cmd, self.aux = tick_buffers(n, input_size(n), 2 * n, AUX_SIZE)

    def set_inputs(self, F, F_prev, p_WB, R_WB, p_sb_prev, sigma1_prev, p_ref, p_ref_prev,
                   pd_ref_prev, qd_c_prev, q_c_prev) -> None:
        n, x = self.n, self.inp
        x[IN_F:IN_F + 6] = F
        x[IN_F_PREV:IN_F_PREV + 6] = F_prev
        x[IN_P_WB:IN_P_WB + 3] = p_WB
        x[IN_R_WB:IN_R_WB + 9] = np.asarray(R_WB, float).reshape(-1)
        x[IN_P_SB_PREV:IN_P_SB_PREV + 2] = p_sb_prev
        x[IN_SIGMA1_PREV] = sigma1_prev
        x[IN_P_REF:IN_P_REF + 2] = p_ref
        x[IN_P_REF_PREV:IN_P_REF_PREV + 2] = p_ref_prev
        x[IN_PD_REF_PREV:IN_PD_REF_PREV + 2] = pd_ref_prev
        x[IN_QD_C_PREV:IN_QD_C_PREV + n] = qd_c_prev
        x[IN_QD_C_PREV + n:IN_QD_C_PREV + 2 * n] = q_c_prev

    def call(self, kin) -> int:
        return str_tick(kin.J, kin.J_n, kin.p_WT, self.inp, self.prm, self.qdd, self.cmd, self.aux)

    def tick(self, kin) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise_on_error(self.call(kin), error_message)
        return self.qdd, self.cmd[:self.n], self.cmd[self.n:]


__all__ = ["str_tick", "STRTickPacker", "input_size", "error_message", "OK"]
