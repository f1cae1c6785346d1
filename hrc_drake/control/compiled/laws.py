"""Compiled (numba) scalar kernels of the constraint functions and switching the ticks share.

Each mirrors a numpy function of hrc_drake/control (or hrc_drake/levels) operation by operation,
so that the compiled ticks agree with the numpy reference ticks to rounding:

  sign                          switching.sign (001 Eq 10; sign(0) = 0)
  superellipsoid_constraint     superellipsoid.superellipsoid_constraint (000 Eqs 13-15,
                                003 Eqs 30-31, 33): σ and its gradient in frame F
  modified_superellipse_constraint
                                superellipse.modified_superellipse_constraint (003 Eqs 45-49,
                                the corrected gradient of Eq 49)
  orientation_of_vector         orientation.orientation_of_vector (000 Table 1 line 2)
  wrap_pi_closed                levels.base.wrap_angle, wrap to (−π, π]
  wrap_deviation                orientation_limits.wrap_deviation, −wrap_[−π,π)(−d) ∈ (−π, π]
  lateral_force_constraint      lateral_force.lateral_force_constraint (001 Eqs 35-38)

and the rows and steps the ticks have in common (each exactly the arithmetic of the tick it came
from):

  gradient_row                  a one-side row v2m(pos(φ)) K gᵀ J_v, −pos(φ) u⁺ (000 Eq 17,
                                003 Eqs 35, 50)
  force_level_rows              the force rows K H J_n, −W̄ sign(φ) u⁺ of 001 Eq 33 / 003 Eq 56
  tracking_rhs                  p̈_ref + K_v ė + K_p e + sign(ė + K_p/K_v e) u⁺ (000 Eq 19,
                                003 Eqs 43, 58)
  home_rows                     A = I, b = −K_v q̇ + K_p (q_0 − q) (001 Eq 41, 003 Eq 44)
  integrate_twice               q̇_c = q̇_c,prev + T q̈_c, q_c = q_c,prev + T q̇_c
  OK, ERR_PHI, ERR_SOLVER, error_message
                                the ticks' status codes and the reference's ValueError texts
  tick_buffers, raise_on_error  the packers' preallocated arrays and their status check

All write their vector results into caller-provided arrays (no allocation on the hot path).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: lateral_force.MIN_FORCE (N): below it the force direction is undefined
MIN_FORCE = 1e-9
TWO_PI = 2.0 * math.pi
#: tick status codes: OK, a non-finite φ (one_side_smc), ERR_SOLVER + level index (a level
#: with non-finite A_i / b_i, solve_task_priority)
OK = 0
ERR_PHI = 2
ERR_SOLVER = 10
#: the wrench rows F_z, F_α, F_β of the force levels (H_1 of 001 Eq 30, H_s2 of 003 Eq 55)
FORCE_ROWS = (2, 3, 4)


@njit(cache=True, fastmath=False)
def sign(x):
    """−1, 0, +1 (NaN stays NaN, as np.sign)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return x * 0.0 if x != x else 0.0


@njit(cache=True, fastmath=False)
def superellipsoid_constraint(p, c, R, W, H, M, m, g_out):
    """σ = −1 + Σ |d_i/a_i|^m, d = R (p − c) (000 Eq 13, 003 Eq 30); g_out (3,) <- Rᵀ C with
    C = m sign(d) |d/a|^(m−1) / a (000 Eq 15, 003 Eq 33). Returns σ."""
    d0 = p[0] - c[0]
    d1 = p[1] - c[1]
    d2 = p[2] - c[2]
    a0 = W
    a1 = H
    a2 = M
    C0 = 0.0
    C1 = 0.0
    C2 = 0.0
    sigma_acc = 0.0
    for i in range(3):
        di = R[i, 0] * d0 + R[i, 1] * d1 + R[i, 2] * d2
        ai = a0 if i == 0 else (a1 if i == 1 else a2)
        r = abs(di) / ai
        rm1 = r ** (m - 1.0)
        sigma_acc += rm1 * r
        Ci = (m * sign(di)) * rm1 / ai
        if i == 0:
            C0 = Ci
        elif i == 1:
            C1 = Ci
        else:
            C2 = Ci
    for j in range(3):
        g_out[j] = R[0, j] * C0 + R[1, j] * C1 + R[2, j] * C2
    return -1.0 + sigma_acc


@njit(cache=True, fastmath=False)
def modified_superellipse_constraint(p, c, R, W, H, m, g_out):
    """σ_s1 of 003 Eq 45 with p_b = R[:2] (p − c) (Eq 46) and g_out (3,) <- R[:2]ᵀ g, g the
    corrected Eq 49 gradient m sign(p_b) (d/s)^(m−1) / s, d = max(|p_b| − (a − s), 0),
    s = min(W, H). Returns σ."""
    d0 = p[0] - c[0]
    d1 = p[1] - c[1]
    d2 = p[2] - c[2]
    s = min(W, H)
    g0 = 0.0
    g1 = 0.0
    sigma_acc = 0.0
    for i in range(2):
        pb = R[i, 0] * d0 + R[i, 1] * d1 + R[i, 2] * d2
        ai = W if i == 0 else H
        di = max(abs(pb) - (ai - s), 0.0)
        r = di / s
        rm1 = r ** (m - 1.0)
        sigma_acc += rm1 * r
        gi = (m * sign(pb)) * rm1 / s
        if i == 0:
            g0 = gi
        else:
            g1 = gi
    for j in range(3):
        g_out[j] = R[0, j] * g0 + R[1, j] * g1
    return -1.0 + sigma_acc


@njit(cache=True, fastmath=False)
def orientation_of_vector(nx, ny, nz):
    """(α_ref, β_ref, ok) of a vector n in the N frame (000 Table 1 line 2): β = atan2(n_x,
    hypot(n_y, n_z)), α = atan2(−n_y, n_z) (0 when hypot = 0) of n/|n|; ok False for a
    non-finite n or |n| < 1e-12 (the reference raises ValueError)."""
    if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz)):
        return 0.0, 0.0, False
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    if norm < 1e-12:
        return 0.0, 0.0, False
    ux = nx / norm
    uy = ny / norm
    uz = nz / norm
    h = math.hypot(uy, uz)
    beta = math.atan2(ux, h)
    alpha = math.atan2(-uy, uz) if h > 0.0 else 0.0
    return alpha, beta, True


@njit(cache=True, fastmath=False)
def wrap_pi_closed(x):
    """x wrapped to (−π, π]: π − mod(π − x, 2π) (hrc_drake/levels/base.py wrap_angle)."""
    return math.pi - ((math.pi - x) % TWO_PI)


@njit(cache=True, fastmath=False)
def wrap_deviation(d):
    """−wrap_[−π,π)(−d) ∈ (−π, π] (control/orientation_limits.wrap_deviation, with
    control/orientation.wrap_angle(a) = (a + π) mod 2π − π)."""
    return -(((-d) + math.pi) % TWO_PI - math.pi)


@njit(cache=True, fastmath=False)
def lateral_force_constraint(Fx, Fy, Fdx, Fdy, J_n, F_max, K, Lg_out):
    """(σ, φ) of the lateral-force constraint of 001 Eqs 35-38 (control/lateral_force.py);
    Lg_out (n,) <- L_g φ = K (F̄_x J_n[0] + F̄_y J_n[1]) (zero below MIN_FORCE, φ = σ there)."""
    n = Lg_out.shape[0]
    F_l = math.hypot(Fx, Fy)
    sigma = F_l - F_max
    if F_l <= MIN_FORCE:
        for j in range(n):
            Lg_out[j] = 0.0
        return sigma, sigma
    ux = Fx / F_l
    uy = Fy / F_l
    phi = sigma + K * (Fdx * ux + Fdy * uy)
    for j in range(n):
        Lg_out[j] = K * (ux * J_n[0, j] + uy * J_n[1, j])
    return sigma, phi


@njit(cache=True, fastmath=False)
def gradient_row(A, b, row, K, g0, g1, g2, J, phi, u):
    """A[row] <- K (g0 J[0] + g1 J[1] + g2 J[2]) where φ > 0, else 0 (v2m(pos(φ)) K gᵀ J_v);
    b[row] <- −pos(φ) u⁺."""
    act = phi > 0.0
    for j in range(A.shape[1]):
        A[row, j] = (K * (g0 * J[0, j] + g1 * J[1, j] + g2 * J[2, j])) if act else 0.0
    b[row] = -1.0 * (1.0 if act else 0.0) * u


@njit(cache=True, fastmath=False)
def force_level_rows(A, b, r0, J_n, inp, o_F, o_F_prev, F_ref, T, prm, o_K, o_W, u, aux, o_aux):
    """The three force rows r0..r0+2 of the wrench components FORCE_ROWS (F_z, F_α, F_β): φ_k =
    σ_k + K_k Ḟ_k (σ = F − [F_ref, 0, 0], Ḟ by the backward difference over T), A[r0 + k] <-
    K_k J_n[row], b[r0 + k] <- −W_k sign(φ_k) u⁺, aux[o_aux + k] <- φ_k. The wrench at
    inp[o_F:], its previous sample at inp[o_F_prev:], K_k at prm[o_K + k], W_k at prm[o_W + k]."""
    for k in range(3):
        row = FORCE_ROWS[k]
        f = inp[o_F + row]
        Fd = (f - inp[o_F_prev + row]) / T
        sigma = f - F_ref if k == 0 else f
        K = prm[o_K + k]
        phi = sigma + K * Fd
        for j in range(A.shape[1]):
            A[r0 + k, j] = K * J_n[row, j]
        b[r0 + k] = -prm[o_W + k] * sign(phi) * u
        aux[o_aux + k] = phi


@njit(cache=True, fastmath=False)
def tracking_rhs(xdd, ed, e, kp, kd, u):
    """(b, s) of a tracking row: s = ė + (K_p/K_v) e, b = ẍ_ref + K_v ė + K_p e + sign(s) u⁺."""
    s = ed + (kp / kd) * e
    return xdd + kd * ed + kp * e + sign(s) * u, s


@njit(cache=True, fastmath=False)
def home_rows(A, b, r0, q, qd, prm, o_kv):
    """Rows r0..r0+n−1 of the home configuration: A = I, b = −K_v q̇ + K_p (q_0 − q), with K_v,
    K_p, q_0 (n each) at prm[o_kv:], prm[o_kv + n:], prm[o_kv + 2n:]."""
    n = A.shape[1]
    o_kp = o_kv + n
    o_q0 = o_kv + 2 * n
    for i in range(n):
        for j in range(n):
            A[r0 + i, j] = 1.0 if i == j else 0.0
        b[r0 + i] = -prm[o_kv + i] * qd[i] + prm[o_kp + i] * (prm[o_q0 + i] - q[i])


@njit(cache=True, fastmath=False)
def integrate_twice(cmd, inp, o_qd_prev, o_q_prev, qdd, T):
    """cmd (2n,) <- [q̇_c, q_c]: q̇_c = inp[o_qd_prev:] + T q̈_c, q_c = inp[o_q_prev:] + T q̇_c."""
    n = qdd.shape[0]
    for j in range(n):
        v = inp[o_qd_prev + j] + T * qdd[j]
        cmd[j] = v
        cmd[n + j] = inp[o_q_prev + j] + T * v


def error_message(status: int) -> str:
    """The reference's ValueError text of a tick status (ERR_PHI or ERR_SOLVER + level)."""
    if status == ERR_PHI:
        return "one_side_smc: non-finite phi"
    return f"level {status - ERR_SOLVER + 1}: non-finite entries in A or b"



def tick_buffers(n: int, inp_size: int, cmd_size: int, aux_size: int):
    """Zeroed (inp, qdd (n,), cmd, aux) of a tick packer."""
    return np.zeros(inp_size), np.zeros(n), np.zeros(cmd_size), np.zeros(aux_size)


def raise_on_error(status: int, message=error_message) -> None:
    """ValueError(message(status)) unless the tick returned OK (where the reference raises)."""
    if status != OK:
        raise ValueError(message(status))


__all__ = ["sign", "superellipsoid_constraint", "modified_superellipse_constraint",
           "orientation_of_vector", "wrap_pi_closed", "wrap_deviation", "lateral_force_constraint",
           "gradient_row", "force_level_rows", "tracking_rhs", "home_rows", "integrate_twice",
           "error_message", "tick_buffers", "raise_on_error", "MIN_FORCE", "FORCE_ROWS", "OK", "ERR_PHI", "ERR_SOLVER"]
