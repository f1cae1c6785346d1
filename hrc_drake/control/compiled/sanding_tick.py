"""Compiled tick of the sanding controller of 000_a0458bdf489b65e5.txt (Table 1 lines 2, 5-33;
KR6, 3 levels, manual mode), the numba twin of ``control_math_tick`` in
hrc_drake/cells/sanding/benchmarks.py (the reference and test oracle):

  line 2       o_ref = OrientationOfVector(R_NW n)                              (000 §3.3)
  lines 5-7    φ_d = ε_d − d + K_d1 nᵀ J_v q̇                                   (Eqs 10-11)
               σ_b, C of the superellipsoid, φ_b = σ_b + K_b1 Cᵀ R_wᵀ J_v q̇    (Eqs 12-15)
  lines 8-9    ȯ_ref, ö_ref by backward differences
  lines 12-13  e_o = o_ref − M_2 p, ė_o = ȯ_ref − M_2 ṗ
  lines 16-17  A_1 = v2m(pos(φ)) [K_d1 nᵀ; K_b1 g_Wᵀ] J_v, b_1 = −pos(φ) u_1⁺    (Eqs 17-18)
  lines 18-19  A_2 = M_2 J, b_2 = ö_ref + K_d2 ė_o + K_p2 e_o + sign(ė_o + K_p2/K_d2 e_o) u_2⁺ (Eq 19)
  lines 20-22  A_3 = M_3 J_n, b_3 = F − C_3 J_n q̇ − sign(C_3 J_n q̇ − F) u_3m⁺  (Eq 22)
  lines 27-31  the priority solve (Eqs 5-6), compiled/task_priority.py
  lines 32-33  q̇_c = q̇_c,prev + q̈_c T_s, q_c = q_c,prev + q̇_c T_s

Kinematics (lines 3-4) are inputs. ``sanding_tick(J, J_n, qd, p, p_WT, inp, prm, qdd, cmd, aux)``
takes the Kinematics arrays, the packed inputs ``inp`` (layout ``IN_*``: n_W, d, F, o_ref,prev,
ȯ_ref,prev, the workpiece pose X_WO, q_c,prev, q̇_c,prev) and parameters ``prm`` (``PRM_*``,
packed once by ``SandingTickPacker``), writes q̈_c (n,), cmd = [q̇_c, q_c] (2n,) and aux
(``AUX_*``: o_ref and ȯ_ref for the next tick's "prev" values (lines 35-36), φ_d, φ_b, σ_b, the
arguments of the two switching terms, the ranks) and returns 0, or an error code (``ERR_*``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hrc_drake.control.compiled.laws import (ERR_PHI, ERR_SOLVER, OK, gradient_row,
                                             integrate_twice, orientation_of_vector,
                                             raise_on_error, sign, superellipsoid_constraint,
                                             tick_buffers, tracking_rhs)
from hrc_drake.control.compiled.laws import error_message as _tick_error_message
from hrc_drake.control.compiled.task_priority import solve_levels_into

# --- inputs (per tick) ---------------------------------------------------------------------
IN_N_W = 0          # 3: surface normal n in world (vision)
IN_D = 3            # distance d to the surface (m)
IN_F = 4            # 6: guidance wrench F (tool frame)
IN_O_PREV = 10      # 2: o_ref,prev
IN_OD_PREV = 12     # 2: ȯ_ref,prev
IN_P_WO = 14        # 3: workpiece position
IN_R_WO = 17        # 9: workpiece rotation, row-major
IN_Q_C_PREV = 26    # n: q_c,prev, then q̇_c,prev (n)
# --- parameters (packed once) --------------------------------------------------------------
PRM_T_S, PRM_EPS_D, PRM_K_D1, PRM_K_B1, PRM_U1 = 0, 1, 2, 3, 4
PRM_W, PRM_H, PRM_M, PRM_EXP = 5, 6, 7, 8
PRM_CENTER = 9      # 3: superellipsoid centre in the workpiece frame O
PRM_K_P2 = 12       # 2
PRM_K_D2 = 14       # 2
PRM_U2 = 16
PRM_M3 = 17
PRM_C3 = 18         # 6: diagonal of C_3
PRM_U3M = 24
PRM_SV = 25
PRM_R_NW = 26       # 9: R_NW = R_WNᵀ, row-major
PRM_SIZE = 35
# --- aux outputs ---------------------------------------------------------------------------
AUX_O_REF = 0       # 2
AUX_OD = 2          # 2
AUX_PHI_D, AUX_PHI_B, AUX_SIGMA_B = 4, 5, 6
AUX_S2 = 7          # 2: ė_o + K_p2/K_d2 e_o (argument of sign, Eq 19)
AUX_S3 = 9          # 6: C_3 J_n q̇ − F (argument of sign, Eq 22)
AUX_RANKS = 15      # 3
AUX_SIZE = 18
# --- error codes (besides laws.OK, ERR_PHI, ERR_SOLVER) -------------------------------------
ERR_NORMAL = 1      # n non-finite or of zero length (orientation_of_vector)


def input_size(n: int) -> int:
    """Length of ``inp`` for n joints."""
    return IN_Q_C_PREV + 2 * n


@njit(cache=True, fastmath=False)
def sanding_tick(J, J_n, qd, p, p_WT, inp, prm, qdd, cmd, aux):
    """One tick of 000 Table 1 (module docstring); returns OK or an ERR_* code."""
    n = J.shape[1]
    T_s = prm[PRM_T_S]
    K_d1 = prm[PRM_K_D1]
    K_b1 = prm[PRM_K_B1]
    u1 = prm[PRM_U1]
    # v_W = J_v q̇, ṗ = J q̇, J_n q̇
    v_W = np.empty(3)
    pd = np.empty(6)
    vn = np.empty(6)
    for i in range(6):
        a = 0.0
        c = 0.0
        for j in range(n):
            a += J[i, j] * qd[j]
            c += J_n[i, j] * qd[j]
        pd[i] = a
        vn[i] = c
    for i in range(3):
        a = 0.0
        for j in range(n):
            a += J[i, j] * qd[j]
        v_W[i] = a
    # line 2: o_ref of R_NW n_W
    n0 = inp[IN_N_W]
    n1 = inp[IN_N_W + 1]
    n2 = inp[IN_N_W + 2]
    nN = np.empty(3)
    for i in range(3):
        nN[i] = prm[PRM_R_NW + 3 * i] * n0 + prm[PRM_R_NW + 3 * i + 1] * n1 + prm[PRM_R_NW + 3 * i + 2] * n2
    alpha, beta, ok = orientation_of_vector(nN[0], nN[1], nN[2])
    if not ok:
        return ERR_NORMAL
    # lines 5-7
    phi_d = prm[PRM_EPS_D] - inp[IN_D] + K_d1 * (n0 * v_W[0] + n1 * v_W[1] + n2 * v_W[2])
    R_WO = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            R_WO[i, j] = inp[IN_R_WO + 3 * i + j]
    c_W = np.empty(3)
    for i in range(3):
        c_W[i] = inp[IN_P_WO + i] + (R_WO[i, 0] * prm[PRM_CENTER] + R_WO[i, 1] * prm[PRM_CENTER + 1]
                                     + R_WO[i, 2] * prm[PRM_CENTER + 2])
    R_OW = R_WO.T.copy()
    g_W = np.empty(3)
    sigma_b = superellipsoid_constraint(p_WT, c_W, R_OW, prm[PRM_W], prm[PRM_H], prm[PRM_M],
                                        prm[PRM_EXP], g_W)
    phi_b = sigma_b + K_b1 * (g_W[0] * v_W[0] + g_W[1] * v_W[1] + g_W[2] * v_W[2])
    if not (np.isfinite(phi_d) and np.isfinite(phi_b)):
        return ERR_PHI
    # lines 8-9, 12-13
    o_ref = (alpha, beta)
    R = 2 + 2 + 6
    A = np.empty((R, n))
    b = np.empty(R)
    # Level 1 (lines 16-17), pos activation
    gradient_row(A, b, 0, K_d1, n0, n1, n2, J, phi_d, u1)
    gradient_row(A, b, 1, K_b1, g_W[0], g_W[1], g_W[2], J, phi_b, u1)
    # Level 2 (lines 18-19)
    u2 = prm[PRM_U2]
    for k in range(2):
        od = (o_ref[k] - inp[IN_O_PREV + k]) / T_s
        odd = (od - inp[IN_OD_PREV + k]) / T_s
        e = o_ref[k] - p[3 + k]
        ed = od - pd[3 + k]
        b[2 + k], s2 = tracking_rhs(odd, ed, e, prm[PRM_K_P2 + k], prm[PRM_K_D2 + k], u2)
        for j in range(n):
            A[2 + k, j] = J[3 + k, j]
        aux[AUX_O_REF + k] = o_ref[k]
        aux[AUX_OD + k] = od
        aux[AUX_S2 + k] = s2
    # Level 3 (lines 20-22), manual mode
    M3 = prm[PRM_M3]
    u3 = prm[PRM_U3M]
    for i in range(6):
        for j in range(n):
            A[4 + i, j] = M3 * J_n[i, j]
        f = inp[IN_F + i]
        Cv = prm[PRM_C3 + i] * vn[i]
        b[4 + i] = f - Cv - sign(Cv - f) * u3
        aux[AUX_S3 + i] = Cv - f
    # lines 27-31
    bad = solve_levels_into(A, b, (2, 2, 6), prm[PRM_SV], qdd, aux, AUX_RANKS)
    if bad >= 0:
        return ERR_SOLVER + bad
    # lines 32-33
    integrate_twice(cmd, inp, IN_Q_C_PREV + n, IN_Q_C_PREV, qdd, T_s)
    aux[AUX_PHI_D] = phi_d
    aux[AUX_PHI_B] = phi_b
    aux[AUX_SIGMA_B] = sigma_b
    return OK


class SandingTickPacker:
    """Parameters packed once from a SandingCellConfig (duck-typed: level1-3, T_s,
    solver.sv_threshold) and R_WN (3, 3), plus preallocated inputs and outputs.

    ``set_inputs(...)`` packs one tick's inputs, ``tick(kin)`` runs the kernel on a Kinematics
    (J, J_n, qd, p, p_WT) and returns (q̈_c, q_c) like the reference (views of ``qdd`` and
    ``cmd``; q̇_c is ``cmd[:n]``); ``call(kin)`` is the bare kernel call (the benchmark)."""

    def __init__(self, cfg, R_WN, n: int = 6) -> None:
        from hrc_drake.control.smc import _as_diag

        l1, l2, l3 = cfg.level1, cfg.level2, cfg.level3
        if np.ndim(l3.M3) != 0:
            raise ValueError("SandingTickPacker: level3.M3 must be a scalar (A_3 = M_3 J_n)")
        prm = np.zeros(PRM_SIZE)
        prm[PRM_T_S] = cfg.T_s
        prm[PRM_EPS_D], prm[PRM_K_D1], prm[PRM_K_B1], prm[PRM_U1] = l1.eps_d, l1.K_d1, l1.K_b1, l1.u1_plus
        prm[PRM_W], prm[PRM_H], prm[PRM_M], prm[PRM_EXP] = l1.W, l1.H, l1.M, l1.m
        prm[PRM_CENTER:PRM_CENTER + 3] = np.asarray(l1.center, float)
        prm[PRM_K_P2:PRM_K_P2 + 2] = _as_diag(l2.K_p2, 2, "Kp")
        prm[PRM_K_D2:PRM_K_D2 + 2] = _as_diag(l2.K_d2, 2, "Kd")
        prm[PRM_U2] = l2.u2_plus
        prm[PRM_M3] = float(l3.M3)
        prm[PRM_C3:PRM_C3 + 6] = _as_diag(l3.C3, 6, "C")
        prm[PRM_U3M] = l3.u3m_plus
        prm[PRM_SV] = cfg.solver.sv_threshold
        prm[PRM_R_NW:PRM_R_NW + 9] = np.asarray(R_WN, float).T.reshape(-1)
        self.n = n
        self.prm = prm
        self.inp, self.qdd, self.cmd, self.aux = tick_buffers(n, input_size(n), 2 * n, AUX_SIZE)

    def set_inputs(self, n_W, d, F, o_prev, od_prev, p_WO, R_WO, q_c_prev, qd_c_prev) -> None:
        """Pack one tick's inputs (vision n_W, d; wrench F; the previous samples; X_WO as
        position and rotation matrix; the previous command)."""
        n, x = self.n, self.inp
        x[IN_N_W:IN_N_W + 3] = n_W
        x[IN_D] = d
        x[IN_F:IN_F + 6] = F
        x[IN_O_PREV:IN_O_PREV + 2] = o_prev
        x[IN_OD_PREV:IN_OD_PREV + 2] = od_prev
        x[IN_P_WO:IN_P_WO + 3] = p_WO
        x[IN_R_WO:IN_R_WO + 9] = np.asarray(R_WO, float).reshape(-1)
        x[IN_Q_C_PREV:IN_Q_C_PREV + n] = q_c_prev
        x[IN_Q_C_PREV + n:IN_Q_C_PREV + 2 * n] = qd_c_prev

    def call(self, kin) -> int:
        """The bare kernel call on preallocated arrays; returns the status code."""
        return sanding_tick(kin.J, kin.J_n, kin.qd, kin.p, kin.p_WT, self.inp, self.prm,
                            self.qdd, self.cmd, self.aux)

    def tick(self, kin) -> tuple[np.ndarray, np.ndarray]:
        """(q̈_c, q_c); ValueError where the reference raises."""
        raise_on_error(self.call(kin), error_message)
        return self.qdd, self.cmd[self.n:]


def error_message(status: int) -> str:
    """The reference's ValueError text for a status code."""
    if status == ERR_NORMAL:
        return "n must be a finite 3-vector of nonzero length"
    return _tick_error_message(status)


__all__ = ["sanding_tick", "SandingTickPacker", "input_size", "error_message", "OK"]
