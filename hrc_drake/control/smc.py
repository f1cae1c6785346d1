"""Sliding-mode control laws, each as the right-hand side (and matrix) of a task A q̈_c = b.

All laws are evaluated once per controller period T_s with the state held over the period
(discrete implementation, 001 §3.4). Gains may be scalars, vectors (the diagonal) or diagonal
matrices; ``W``-type weights likewise. Every law takes its switching function as a parameter
(default: the paper's ``sign`` / ``pos``) so that the chattering-free variants of
``switching.py`` (001 §7.4) plug in without touching the law.

Implemented:
  equality_smc            001 Eq 10 / Eq 33, 003 Eq 56:   b = -W switch(phi) u+
  one_side_smc            001 Eq 13 / Eq 38, 000 Eq 9 / Eq 17, 003 Eqs 35, 42, 50:
                          A = v2m(pos(phi)) L_g phi,  b = -W pos(phi) u+
  modified_constraint     001 Eqs 22-23, 003 Eqs 21-22:   phi = sigma + K sigma_dot
  chattering_band         001 Eq 24:                      Delta phi = T_s u+ diag(W)
  hybrid_tracking_rhs     000 Eqs 19, 23, 003 Eqs 43, 58:
                          b = ref_dd + Kd e_dot + Kp e + sign(e_dot + (Kp/Kd) e) u+
  admittance_rhs          000 Eq 22:                      b = F - C v - sign(C v - F) u+
  speed_reduction_rhs     001 Eq 40:                      b = -K_v p_dot - sign(p_dot) u+
  home_configuration_rhs  001 Eq 41, 003 Eq 44 (continuous, no switching term):
                          b = -K_v q_dot + K_p (q0 - q)

003 Eqs 43 and 58 have exactly the form of 000 Eq 23 (gains named K_{w3,p}/K_{w3,v} and
K_{s3,p}/K_{s3,v}, i.e. Kp/Kd here); they differ only in what the error is (the 6-D WR pose
error for Eq 43, the 2-D tool position in the boundary frame for Eq 58, with A = J_sb of 003
Eq 59, see ``superellipse.boundary_plane_jacobian``). So both use ``hybrid_tracking_rhs``;
``teleoperation_rhs`` is an alias that names them.

Weight in the one-side law: 000 Eq 9 has no weight (W = 1); 001 Eq 13 has W_in. ``W = 1.0``
reproduces 000.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import ArrayLike

from hrc_drake.control.switching import pos, sign

SwitchingFunction = Callable[[ArrayLike], np.ndarray]


def _as_diag(G: ArrayLike, size: int, name: str) -> np.ndarray:
    """Diagonal of a gain given as scalar, vector (m,) or diagonal matrix (m, m)."""
    g = np.asarray(G, dtype=float)
    if g.ndim == 0:
        return np.full(size, float(g))
    if g.ndim == 1 and g.shape[0] == size:
        return g
    if g.ndim == 2 and g.shape == (size, size):
        if np.count_nonzero(g - np.diag(np.diag(g))):
            raise ValueError(f"{name} must be diagonal")
        return np.diag(g).copy()
    raise ValueError(f"{name} must be a scalar, ({size},) or ({size}, {size}); got {g.shape}")


def equality_smc(
    phi: ArrayLike,
    W: ArrayLike,
    u_plus: float,
    switch: SwitchingFunction = sign,
) -> np.ndarray:
    """Right-hand side of the conventional SMC for equality constraints phi = 0.

    001 Eq 10 (L_g phi u = -W_eq sign(phi_eq) u+_eq), used as 001 Eq 33 / 003 Eq 56 with the
    sensor stiffness folded into W-bar. The matrix of the task is L_g phi, built by the caller.

    Args:
        phi: constraint values (m,) (units of phi).
        W: switching-gain weights, scalar, (m,) or diagonal (m, m) (dimensionless, or the units
            that map u+ into d(phi)/dt when the stiffness is folded in, 001 Eq 34).
        u_plus: switching gain u+ > 0 (001 Eq 11 gives the lower bound).
        switch: switching function (``sign`` in the paper).

    Returns:
        b (m,) = -W switch(phi) u+.
    """
    p = np.atleast_1d(np.asarray(phi, dtype=float))
    return -_as_diag(W, p.shape[0], "W") * switch(p) * float(u_plus)


def one_side_smc(
    phi: ArrayLike,
    Lg: ArrayLike,
    W: ArrayLike,
    u_plus: float,
    activation: SwitchingFunction = pos,
) -> tuple[np.ndarray, np.ndarray]:
    """Task (A, b) of the one-side SMC for inequality constraints phi <= 0.

    001 Eq 13 (v2m(pos(phi)) L_g phi u = -W_in pos(phi) u+), 000 Eq 9 (W = 1) and Eq 17,
    003 Eqs 35, 42, 50. Inactive constraints (phi <= 0) give the trivial row 0 = 0.

    With a chattering-free ``activation`` (e.g. ``positive_saturation(width)``) a row is kept in
    A at full strength wherever activation(phi) > 0, and only b is scaled by activation(phi);
    with ``pos`` this is exactly the paper's law.

    Args:
        phi: constraint values (m,).
        Lg: Lie derivative L_g phi, (m, n) (a 1-D array of length n is one row).
        W: switching-gain weights, scalar, (m,) or diagonal (m, m).
        u_plus: switching gain u+ > 0 (001 Eq 14 gives the lower bound).
        activation: one-side switching function (``pos`` in the paper).

    Returns:
        (A, b) with A (m, n) = v2m(active) Lg and b (m,) = -W activation(phi) u+.

    Raises:
        ValueError: non-finite phi (pos would read it as "inactive").
    """
    p = np.atleast_1d(np.asarray(phi, dtype=float))
    if not np.all(np.isfinite(p)):
        # pos(NaN) = 0 would silently switch the constraint off; refuse instead.
        raise ValueError(f"one_side_smc: non-finite phi {p}")
    L = np.asarray(Lg, dtype=float)
    if L.ndim == 1:
        L = L.reshape(1, -1)
    if L.shape[0] != p.shape[0]:
        raise ValueError(f"Lg must have {p.shape[0]} rows, got {L.shape}")
    a = activation(p)
    A = L * (a > 0.0)[:, None]
    b = -_as_diag(W, p.shape[0], "W") * a * float(u_plus)
    return A, b


def modified_constraint(sigma: ArrayLike, sigma_dot: ArrayLike, K: ArrayLike) -> np.ndarray:
    """Modified constraint phi = sigma + K sigma_dot (001 Eqs 22-23, 003 Eqs 21-22, 000 Eq 12).

    K (s) sets the rate of approach; scalar, (m,) or diagonal (m, m).
    """
    s = np.atleast_1d(np.asarray(sigma, dtype=float))
    sd = np.atleast_1d(np.asarray(sigma_dot, dtype=float))
    if sd.shape != s.shape:
        raise ValueError(f"sigma {s.shape} and sigma_dot {sd.shape} differ in shape")
    return s + _as_diag(K, s.shape[0], "K") * sd


def chattering_band(T_s: float, u_plus: float, W: ArrayLike, size: int | None = None) -> np.ndarray:
    """Upper bound of the chattering band of the discrete SMC, 001 Eq 24: T_s u+ diag(W).

    This is the change of phi produced by the switching action over one period. With a drift
    L_f phi, which 001 Eq 11 / Eq 14 bound by W u+, the discrete-time excursion past phi = 0
    can reach up to twice this value (see the tests).

    Args:
        T_s: controller period (s). u_plus: switching gain. W: weights (scalar, (m,), (m, m)).
        size: length of the result when W is a scalar (default 1).
    """
    w = np.asarray(W, dtype=float)
    m = w.shape[0] if w.ndim else (1 if size is None else int(size))
    return float(T_s) * float(u_plus) * np.abs(_as_diag(W, m, "W"))


def hybrid_tracking_rhs(
    ref_dd: ArrayLike,
    e: ArrayLike,
    e_dot: ArrayLike,
    Kp: ArrayLike,
    Kd: ArrayLike,
    u_plus: float,
    switch: SwitchingFunction = sign,
) -> np.ndarray:
    """Hybrid (PD + SMC) tracking law, 000 Eq 19 (orientation) and Eq 23 (pose), 003 Eqs 43, 58.

        b = ref_dd + Kd e_dot + Kp e + switch(e_dot + (Kp/Kd) e) u+,   with A = M_2 J, J or J_sb

    The switching term replaces -J_dot q_dot of Eq 3, so no Jacobian derivative is needed; its
    sliding manifold is s = e_dot + (Kp/Kd) e = 0.

    Args:
        ref_dd: reference acceleration (m,). e, e_dot: error ref - value and its rate (m,).
        Kp (1/s^2), Kd (1/s): scalar or (m,) gains (Kd > 0). u_plus: switching gain.
        switch: switching function (``sign`` in the papers).
    """
    ev = np.atleast_1d(np.asarray(e, dtype=float))
    m = ev.shape[0]
    ed = np.atleast_1d(np.asarray(e_dot, dtype=float))
    kp = _as_diag(Kp, m, "Kp")
    kd = _as_diag(Kd, m, "Kd")
    rdd = np.atleast_1d(np.asarray(ref_dd, dtype=float))
    return rdd + kd * ed + kp * ev + switch(ed + (kp / kd) * ev) * float(u_plus)


#: 003 Eqs 43 (WR teleoperation, 6-D pose error) and 58 (STR teleoperation, 2-D boundary-frame
#: position error) are the same law as 000 Eq 23.
teleoperation_rhs = hybrid_tracking_rhs


def admittance_rhs(
    F: ArrayLike,
    C: ArrayLike,
    v: ArrayLike,
    u_plus: float,
    switch: SwitchingFunction = sign,
) -> np.ndarray:
    """Hybrid admittance law of the manual mode, 000 Eq 22 (from Eqs 20-21).

        M_3 J_n q̈_c = F - C_3 v_n - switch(C_3 v_n - F) u+,   v_n = J_n q̇

    The switching term replaces -M_3 J̇_n q̇ of Eq 21; the sliding manifold is C_3 v_n = F.
    The caller builds A = M_3 J_n.

    Args:
        F: wrench (6,) in the tool frame [N, N·m]. C: damping C_3, scalar, (6,) or diagonal.
        v: tool twist v_n (6,) in the tool frame [m/s, rad/s]. u_plus: switching gain [N].
        switch: switching function (``sign`` in the paper).
    """
    f = np.atleast_1d(np.asarray(F, dtype=float))
    vv = np.atleast_1d(np.asarray(v, dtype=float))
    Cv = _as_diag(C, f.shape[0], "C") * vv
    return f - Cv - switch(Cv - f) * float(u_plus)


def speed_reduction_rhs(
    p_dot: ArrayLike,
    K_v: ArrayLike,
    u_plus: float,
    switch: SwitchingFunction = sign,
) -> np.ndarray:
    """Hybrid speed-reduction law, 001 Eq 40: J q̈_c = -K_{3,v} p_dot - sign(p_dot) u+.

    Args: p_dot (m,) pose rate; K_v (1/s) scalar or (m,); u_plus switching gain.
    """
    pd = np.atleast_1d(np.asarray(p_dot, dtype=float))
    return -_as_diag(K_v, pd.shape[0], "K_v") * pd - switch(pd) * float(u_plus)


def home_configuration_rhs(
    q: ArrayLike,
    q_dot: ArrayLike,
    q0: ArrayLike,
    K_p: ArrayLike,
    K_v: ArrayLike,
) -> np.ndarray:
    """Home-configuration law, 001 Eq 41 / 003 Eq 44: I q̈_c = -K_v q_dot + K_p (q0 - q).

    Continuous (no switching term). K_p (1/s^2), K_v (1/s): scalar or (n,).
    """
    qq = np.atleast_1d(np.asarray(q, dtype=float))
    n = qq.shape[0]
    return -_as_diag(K_v, n, "K_v") * np.asarray(q_dot, dtype=float) + _as_diag(
        K_p, n, "K_p"
    ) * (np.asarray(q0, dtype=float) - qq)
