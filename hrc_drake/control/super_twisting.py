"""Second-order sliding-mode switching with memory: super-twisting and twisting (001 §7.4, its
ref. [16], Levant 2003), as pure discrete-time steps at the controller period T_s.

001 §7.4 replaces the discontinuous sign(phi) of the SMC laws (001 Eqs 10, 13, 33, 38, 40) by
chattering-free variants; the super-twisting SMC gave the best results there. Both algorithms
here keep an integrator per row, so they are written as pure functions
``step(phi, state, gains, T_s) -> (value, next_state)``: the state is a flat float vector that a
Drake level keeps in its discrete state (hrc_drake/levels/base.py), nothing is mutated.

Normalized form. Every SMC level of 001 sees a relative-degree-one loop (001 Eq 15)

    d(phi)/dt = L_f phi - g * s,        g = W u+   (001 Eq 10: L_g phi u = -W sign(phi) u+)

where ``s`` is the *switching value* put where sign(phi) is (b = -W s u+; g in units of phi/s).
The functions return ``s`` (dimensionless, |s| <= 1 like sign), so b = -W s u+ is unchanged
and |b| never exceeds the paper's W u+ (001 Eq 11 keeps its meaning).

Super-twisting (Levant 2003 [16]; continuous time u = -lambda |phi|^(1/2) sign(phi) + w,
dw/dt = -alpha sign(phi)), in discrete time at T_s (explicit Euler) and normalized by g:

    s_k     = clip(k1 |phi_k|^(1/2) sign(phi_k) + z_k, -1, 1)
    z_{k+1} = clip(z_k + k2 T_s sign(phi_k), -1, 1)            (z = -w / g)

    lambda = g k1   [phi^(1/2)/s],   k1 [phi^(-1/2)]
    alpha  = g k2   [phi/s^2],       k2 [1/s]

With |d(L_f phi)/dt| <= C (units phi/s^2), the choice lambda = 1.5 sqrt(C), alpha = 1.1 C
(``super_twisting_gains``; Levant's recommendation for the super-twisting differentiator, the
same algorithm, [16]) gives finite-time convergence to phi = 0 and, sampled at T_s,
|phi| = O(T_s^2) (2-sliding accuracy, [16]) instead of the O(T_s) band of 001 Eq 24. The integral z converges to the
equivalent control L_f phi / g, which is < 1 in magnitude whenever 001 Eq 11 holds; the clips of
z (anti-windup) and of s are therefore inactive in the sliding mode and only bound the reaching
phase (s = +-1 there, i.e. the paper's sign law).

Twisting (Levant 2003 §2, 2-sliding controller applied to ds/dt, i.e. to the relative-degree-one
loop with the artificially increased relative degree): in discrete time the sign of d(phi)/dt is
the sign of the last increment phi_k - phi_{k-1},

    s_k = clip(s_{k-1} + T_s (r1 sign(phi_k) + r2 sign(phi_k - phi_{k-1})), -1, 1)

r1 > r2 > 0 [1/s]; state [s_{k-1} (m), phi_{k-1} (m)]. With phi'' = h - g ds/dt, |h| <= C, the
conditions of Levant (r1 + r2) g - C > (r1 - r2) g + C and (r1 - r2) g > C read
r2 > C/g, r1 - r2 > C/g (``twisting_gains``).

One-side use (001 Eq 13, inequality rows phi <= 0): the value is 0 while phi <= 0 and in [0, 1]
while phi > 0, so value > 0 <=> phi > 0 (the active rows of v2m(pos(phi))). The integrator is
RESET to 0 at every step where the row is inactive (phi <= 0): a row that has been in the
allowed region starts from s = k1 phi^(1/2) (no windup) when it becomes active again, and the
value never stays positive on an inactive row. (Letting z run down at k2 instead, floored at 0,
was tried on the one-side loop of tests/control/test_chattering_free.py: same peak phi, 0.34 vs
0.37 Delta_phi, but more high-frequency control, 0.29 vs 0.12 W u+ RMS above 1/(4 T_s).)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def phi_vector(phi: ArrayLike) -> np.ndarray:
    """phi as a finite vector (m,); ValueError otherwise (the caller holds instead)."""
    p = np.atleast_1d(np.asarray(phi, dtype=float))
    if p.ndim != 1:
        raise ValueError(f"phi must be a vector (m,), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        # A NaN would poison the integrator state for good; the caller must hold instead.
        raise ValueError(f"non-finite phi {p}")
    return p


def _state_vector(state: ArrayLike, size: int, what: str) -> np.ndarray:
    x = np.asarray(state, dtype=float).reshape(-1)
    if x.shape != (size,):
        raise ValueError(f"{what} state must have {size} values, got shape {np.shape(state)}")
    return x


def _period(T_s: float) -> float:
    t = float(T_s)
    if not (np.isfinite(t) and t > 0.0):
        raise ValueError(f"T_s must be finite and > 0, got {T_s!r}")
    return t


def super_twisting_step(
    phi: ArrayLike,
    z: ArrayLike,
    k1: float,
    k2: float,
    T_s: float,
    one_side: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """One controller period of the normalized discrete super-twisting switching (module doc).

    Args:
        phi: constraint values phi_k (m,) (units of phi), finite.
        z: integral state z_k (m,) (dimensionless, the equivalent-control estimate / g).
        k1: proportional gain [phi^(-1/2)] (lambda = g k1). k2: integral gain [1/s]
            (alpha = g k2). Scalars or (m,).
        T_s: controller period (s).
        one_side: inequality row (001 Eq 13): value 0 and z_{k+1} = 0 where phi_k <= 0,
            z kept in [0, 1] (module doc).

    Returns:
        (s_k (m,), z_{k+1} (m,)): the switching value for b = -W s u+ over [k T_s, (k+1) T_s)
        and the next state.
    """
    p = phi_vector(phi)
    zz = _state_vector(z, p.shape[0], "super-twisting")
    T = _period(T_s)
    sg = np.sign(p)
    s = k1 * np.sqrt(np.abs(p)) * sg + zz
    z_next = zz + k2 * T * sg
    if not one_side:
        return np.clip(s, -1.0, 1.0), np.clip(z_next, -1.0, 1.0)
    active = p > 0.0
    s = np.where(active, np.clip(s, 0.0, 1.0), 0.0)
    z_next = np.where(active, np.clip(z_next, 0.0, 1.0), 0.0)
    return s, z_next


def twisting_step(
    phi: ArrayLike,
    state: ArrayLike,
    r1: float,
    r2: float,
    T_s: float,
    one_side: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """One controller period of the normalized discrete twisting switching (module doc).

    Args:
        phi: constraint values phi_k (m,), finite.
        state: [s_{k-1} (m), phi_{k-1} (m)] (2m,). From ``initial`` state phi_{k-1} = 0, so the
            first increment is phi_k itself ("moving away": rate r1 + r2).
        r1 > r2 > 0: rates of the switching value [1/s], scalars or (m,).
        T_s: controller period (s).
        one_side: inequality row: value 0 and s reset to 0 where phi_k <= 0, s in [0, 1].

    Returns:
        (s_k (m,), [s_k, phi_k] (2m,)).
    """
    p = phi_vector(phi)
    m = p.shape[0]
    x = _state_vector(state, 2 * m, "twisting")
    T = _period(T_s)
    s_prev, p_prev = x[:m], x[m:]
    s = s_prev + T * (r1 * np.sign(p) + r2 * np.sign(p - p_prev))
    if not one_side:
        s = np.clip(s, -1.0, 1.0)
        return s, np.concatenate([s, p])
    s = np.where(p > 0.0, np.clip(s, 0.0, 1.0), 0.0)
    return s, np.concatenate([s, p])


def super_twisting_gains(C: float, g: float) -> tuple[float, float]:
    """(k1, k2) of the choice lambda = 1.5 sqrt(C), alpha = 1.1 C (Levant 2003 [16]).

    Args:
        C: bound of |d(L_f phi)/dt| (units of phi / s^2), > 0.
        g: gain of the switching value on d(phi)/dt, W u+ in 001 Eq 10 (units of phi / s), > 0.

    Returns:
        k1 = 1.5 sqrt(C) / g [phi^(-1/2)], k2 = 1.1 C / g [1/s].
    """
    C, g = float(C), float(g)
    if not (np.isfinite(C) and C > 0 and np.isfinite(g) and g > 0):
        raise ValueError(f"C and g must be finite and > 0, got C={C!r}, g={g!r}")
    return 1.5 * np.sqrt(C) / g, 1.1 * C / g


def twisting_gains(C: float, g: float, margin: float = 2.0) -> tuple[float, float]:
    """(r1, r2) = (2 margin C/g, margin C/g): Levant's twisting conditions r2 > C/g,
    r1 - r2 > C/g hold with the factor ``margin`` (> 1). C, g as in ``super_twisting_gains``;
    r1, r2 in 1/s."""
    C, g, mg = float(C), float(g), float(margin)
    if not (np.isfinite(C) and C > 0 and np.isfinite(g) and g > 0 and np.isfinite(mg) and mg > 1):
        raise ValueError(f"need C > 0, g > 0, margin > 1; got C={C!r}, g={g!r}, margin={mg!r}")
    return 2.0 * mg * C / g, mg * C / g
