"""Compiled tick of the workpiece robot (WR) controller of 003_add137451ab957de.txt (Table 1
lines 5-26; iiwa 7 DoF, 4 levels), the numba twin of ``wr_control_math_tick`` in
hrc_drake/cells/bimanual/benchmarks.py (the reference and test oracle):

  lines 5-6    ṗ_w,ref, p̈_w,ref by backward differences (angle differences wrapped to (−π, π])
  lines 7-8    σ_w1 of the superellipsoid centred at the start pose (Eqs 30-31, 33),
               φ_w1 = σ_w1 + K_w1 ∇σᵀ J_v q̇ (Eq 32)
  line 9       φ_w2 = |wrap(θ − θ_mid)| − θ_max + K_w2 H_w2 ṗ, θ_mid = 0 (Eqs 36-40)
  lines 10-13  one-side rows, pos activation: A_1 = v2m(pos(φ_w1)) K_w1 ∇σᵀ J_v,
               b_1 = −pos(φ_w1) u_w1⁺ (Eq 35); A_2 = v2m(pos(φ_w2)) K_w2 H_w2 J,
               b_2 = −W_w2 pos(φ_w2) u_w2⁺ (Eqs 41-42)
  lines 14-15  teleoperation (Eq 43): A_3 = J, b_3 = p̈_ref + K_w3v ė + K_w3p e
               + sign(ė + K_w3p/K_w3v e) u_w3⁺, e = p_ref − p (angles wrapped)
  lines 16-17  home configuration (Eq 44): A_4 = I, b_4 = −K_w4v q̇ + K_w4p (q_w0 − q)
  lines 18-24  the priority solve (Eqs 5-6), compiled/task_priority.py
  lines 25-26  q̇_wc = q̇_wc,prev + T_w q̈_wc, q_wc = q_wc,prev + T_w q̇_wc

``wr_tick(J, q, qd, p, pd, p_WT, inp, prm, qdd, cmd, aux)``: Kinematics arrays; ``inp``
(``IN_*``: p_w,ref, p_w,ref,prev, ṗ_w,ref,prev, q̇_wc,prev, q_wc,prev); ``prm`` (``PRM_*``, by
``WRTickPacker``); writes q̈ (n,), cmd = [q̇_wc, q_wc] (2n,), aux (``AUX_*``: ṗ_w,ref for the next
tick (line 31), φ_w1, φ_w2, the teleoperation switching argument, the ranks); returns 0 or an
error code.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hrc_drake.control.compiled.laws import (ERR_PHI, ERR_SOLVER, OK, error_message, gradient_row,
                                             home_rows, integrate_twice, raise_on_error, sign,
                                             superellipsoid_constraint, tick_buffers, tracking_rhs,
                                             wrap_deviation, wrap_pi_closed)
from hrc_drake.control.compiled.task_priority import solve_levels_into

IN_P_REF = 0         # 6
IN_P_REF_PREV = 6    # 6
IN_PD_REF_PREV = 12  # 6
IN_QD_C_PREV = 18    # n, then q_wc,prev (n)
PRM_T = 0
PRM_C_W = 1          # 3: superellipsoid centre (world)
PRM_R_BW = 4         # 9: boundary-frame rotation, row-major
PRM_W, PRM_H, PRM_M, PRM_EXP = 13, 14, 15, 16
PRM_K1, PRM_U1 = 17, 18
PRM_K2 = 19          # 3
PRM_W2 = 22          # 3
PRM_U2 = 25
PRM_MAX = 28         # 3: θ_max (rad)
PRM_K3P = 31         # 6
PRM_K3V = 37         # 6
PRM_U3 = 43
PRM_SV = 44
PRM_N = 45           # then K_w4v (n), K_w4p (n), q_w0 (n)
AUX_PD_REF = 0       # 6
AUX_PHI1 = 6
AUX_PHI2 = 7         # 3
AUX_S3 = 10          # 6: ė + K_p/K_v e
AUX_RANKS = 16       # 4
AUX_SIZE = 20


def input_size(n: int) -> int:
    return IN_QD_C_PREV + 2 * n


def param_size(n: int) -> int:
    return PRM_N + 3 * n


@njit(cache=True, fastmath=False)
def wr_tick(J, q, qd, p, pd, p_WT, inp, prm, qdd, cmd, aux):
    """One tick of 003 Table 1 (module docstring); returns OK or an ERR_* code."""
    n = J.shape[1]
    T = prm[PRM_T]
    R = 1 + 3 + 6 + n
    A = np.empty((R, n))
    b = np.empty(R)
    # lines 7-8: σ_w1, ∇σ, φ_w1
    v_W = np.empty(3)
    for i in range(3):
        a = 0.0
        for j in range(n):
            a += J[i, j] * qd[j]
        v_W[i] = a
    R_BW = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            R_BW[i, j] = prm[PRM_R_BW + 3 * i + j]
    c_W = prm[PRM_C_W:PRM_C_W + 3]
    g_W = np.empty(3)
    sigma1 = superellipsoid_constraint(p_WT, c_W, R_BW, prm[PRM_W], prm[PRM_H], prm[PRM_M],
                                       prm[PRM_EXP], g_W)
    K1 = prm[PRM_K1]
    phi1 = sigma1 + K1 * (g_W[0] * v_W[0] + g_W[1] * v_W[1] + g_W[2] * v_W[2])
    # line 9: φ_w2
    phi2 = np.empty(3)
    sg = np.empty(3)
    for i in range(3):
        dev = wrap_deviation(p[3 + i])
        s = sign(dev)
        sg[i] = s
        phi2[i] = (abs(dev) - prm[PRM_MAX + i]) + prm[PRM_K2 + i] * (s * pd[3 + i])
    if not np.isfinite(phi1):
        return ERR_PHI
    for i in range(3):
        if not np.isfinite(phi2[i]):
            return ERR_PHI
    # lines 10-13
    gradient_row(A, b, 0, K1, g_W[0], g_W[1], g_W[2], J, phi1, prm[PRM_U1])
    for i in range(3):
        act = phi2[i] > 0.0
        K = prm[PRM_K2 + i]
        for j in range(n):
            A[1 + i, j] = (K * (sg[i] * J[3 + i, j])) if act else 0.0
        b[1 + i] = -prm[PRM_W2 + i] * (1.0 if act else 0.0) * prm[PRM_U2]
    # lines 5-6, 14-15: teleoperation
    u3 = prm[PRM_U3]
    for i in range(6):
        dx = inp[IN_P_REF + i] - inp[IN_P_REF_PREV + i]
        if i >= 3:
            dx = wrap_pi_closed(dx)
        xd = dx / T
        xdd = (xd - inp[IN_PD_REF_PREV + i]) / T
        e = inp[IN_P_REF + i] - p[i]
        if i >= 3:
            e = wrap_pi_closed(e)
        ed = xd - pd[i]
        b[4 + i], s3 = tracking_rhs(xdd, ed, e, prm[PRM_K3P + i], prm[PRM_K3V + i], u3)
        for j in range(n):
            A[4 + i, j] = J[i, j]
        aux[AUX_PD_REF + i] = xd
        aux[AUX_S3 + i] = s3
    # lines 16-17
    home_rows(A, b, 10, q, qd, prm, PRM_N)
    # lines 18-24
    bad = solve_levels_into(A, b, (1, 3, 6, n), prm[PRM_SV], qdd, aux, AUX_RANKS)
    if bad >= 0:
        return ERR_SOLVER + bad
    # lines 25-26
    integrate_twice(cmd, inp, IN_QD_C_PREV, IN_QD_C_PREV + n, qdd, T)
    aux[AUX_PHI1] = phi1
    for i in range(3):
        aux[AUX_PHI2 + i] = phi2[i]
    return OK


class WRTickPacker:
    """Parameters packed once from a BimanualCellConfig (duck-typed: wr.level1-4, wr.T_w,
    sv_threshold), the WR's start configuration q_w0 and start pose (c_W = its translation,
    R_BW = its rotationᵀ; module docstring of hrc_drake/cells/bimanual/benchmarks.py).
    ``set_inputs(p_ref, p_ref_prev, pd_ref_prev, qd_c_prev, q_c_prev)``; ``tick(kin)`` ->
    (q̈, q̇_wc, q_wc) as the reference; ``call(kin)`` the bare kernel."""

    def __init__(self, cfg, q_w0, c_W, R_WB) -> None:
        from hrc_drake.control.smc import _as_diag

        w = cfg.wr
        l1, l2, l3, l4 = w.level1, w.level2, w.level3, w.level4
        n = len(q_w0)
        prm = np.zeros(param_size(n))
        prm[PRM_T] = w.T_w
        prm[PRM_C_W:PRM_C_W + 3] = np.asarray(c_W, float)
        prm[PRM_R_BW:PRM_R_BW + 9] = np.asarray(R_WB, float).T.reshape(-1)
        prm[PRM_W], prm[PRM_H], prm[PRM_M], prm[PRM_EXP] = l1.W, l1.H, l1.M, l1.m
        prm[PRM_K1], prm[PRM_U1] = l1.K_w1, l1.u_w1_plus
        prm[PRM_K2:PRM_K2 + 3] = np.asarray(l2.K_w2, float)
        prm[PRM_W2:PRM_W2 + 3] = _as_diag(l2.W_w2, 3, "W")
        prm[PRM_U2] = l2.u_w2_plus
        prm[PRM_MAX:PRM_MAX + 3] = np.radians(l2.angle_max_deg)
        prm[PRM_K3P:PRM_K3P + 6] = _as_diag(l3.K_w3p, 6, "Kp")
        prm[PRM_K3V:PRM_K3V + 6] = _as_diag(l3.K_w3v, 6, "Kd")
        prm[PRM_U3] = l3.u_w3_plus
        prm[PRM_SV] = cfg.sv_threshold
        prm[PRM_N:PRM_N + n] = _as_diag(l4.K_w4v, n, "K_v")
        prm[PRM_N + n:PRM_N + 2 * n] = _as_diag(l4.K_w4p, n, "K_p")
        prm[PRM_N + 2 * n:PRM_N + 3 * n] = np.asarray(q_w0, float)
        self.n = n
        self.prm = prm
        self.inp, self.qdd, self.cmd, self.aux = tick_buffers(n, input_size(n), 2 * n, AUX_SIZE)

    def set_inputs(self, p_ref, p_ref_prev, pd_ref_prev, qd_c_prev, q_c_prev) -> None:
        n, x = self.n, self.inp
        x[IN_P_REF:IN_P_REF + 6] = p_ref
        x[IN_P_REF_PREV:IN_P_REF_PREV + 6] = p_ref_prev
        x[IN_PD_REF_PREV:IN_PD_REF_PREV + 6] = pd_ref_prev
        x[IN_QD_C_PREV:IN_QD_C_PREV + n] = qd_c_prev
        x[IN_QD_C_PREV + n:IN_QD_C_PREV + 2 * n] = q_c_prev

    def call(self, kin) -> int:
        return wr_tick(kin.J, kin.q, kin.qd, kin.p, kin.pd, kin.p_WT, self.inp, self.prm,
                       self.qdd, self.cmd, self.aux)

    def tick(self, kin) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise_on_error(self.call(kin), error_message)
        return self.qdd, self.cmd[:self.n], self.cmd[self.n:]


__all__ = ["wr_tick", "WRTickPacker", "input_size", "param_size", "error_message", "OK"]
