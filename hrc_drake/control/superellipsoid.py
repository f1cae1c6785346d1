"""Superellipsoid boundary constraint and its gradient.

Implements
  sigma = -1 + |dx/W|^m + |dy/H|^m + |dz/M|^m           (000 Eq 13, 003 Eq 30 / Eq 26)
  C = d sigma / d p = m [sign(dx)|dx|^(m-1)/W^m, ...]    (000 Eq 15, the column of 003 Eq 33)
with d = p - center expressed in the superellipsoid (boundary) frame, whose axes are the
superellipsoid's axes. sigma <= 0 inside. W, H, M are the semi-axes (m): the body spans
2W x 2H x 2M (003 §4.3: "{W, H, M} are the superellipsoid axes"; the 000 text calls them "the
length of each side of the prism", but Eq 13 makes them half-lengths, which is what is used).
m > 1 (003 §4.3; m = 4 there); the gradient is continuous for m > 1.

Paper typo: 003 Eq 32 writes |z_wb / W|^m; Eq 30 and Eq 33 have M, which is used.

Frames (000 Eq 14, 003 Eqs 31, 33): for a position p_F and center c_F in a frame F (robot base
/ world), with R_BF the rotation that maps F coordinates into boundary coordinates
(003's ^b R_w; 000's R_w^T), d = R_BF (p_F - c_F) and d sigma / d p_F = R_BF^T C, so the task row
of 000 Eq 18 / 003 Eq 34 is K (R_BF^T C)^T J_v = K C^T R_BF J_v, and 003's H_w1 (1 x 6) is
[C^T R_BF, 0_3]. ``superellipsoid_constraint`` returns sigma and that F-frame gradient.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def _axes(W: float, H: float, M: float, m: float) -> np.ndarray:
    # Scalar checks with math (cheaper than numpy reductions on the 100 Hz path).
    if not all(math.isfinite(x) and x > 0.0 for x in (W, H, M)):
        raise ValueError(f"superellipsoid axes must be finite and > 0, got {(W, H, M)}")
    if not (math.isfinite(m) and m > 1.0):
        raise ValueError(f"superellipsoid exponent m must be > 1, got {m}")
    return np.array([W, H, M], dtype=float)


def superellipsoid_sigma(
    p: ArrayLike, center: ArrayLike, W: float, H: float, M: float, m: float
) -> float:
    """Boundary function sigma_b of 000 Eq 13 (= sigma_w1 of 003 Eq 30); <= 0 inside.

    Args:
        p, center: positions (3,) in the boundary frame (m).
        W, H, M: semi-axes along the boundary x, y, z axes (m). m: exponent (> 1).
    """
    a = _axes(W, H, M, m)
    d = np.asarray(p, dtype=float) - np.asarray(center, dtype=float)
    return float(-1.0 + np.sum(np.abs(d / a) ** m))


def superellipsoid_gradient(
    p: ArrayLike, center: ArrayLike, W: float, H: float, M: float, m: float
) -> np.ndarray:
    """C = d sigma_b / d p of 000 Eq 15 (the 3-vector in 003 Eq 33), in the boundary frame (1/m)."""
    a = _axes(W, H, M, m)
    d = np.asarray(p, dtype=float) - np.asarray(center, dtype=float)
    return m * np.sign(d) * np.abs(d) ** (m - 1.0) / a**m


def superellipsoid_constraint(
    p_F: ArrayLike,
    center_F: ArrayLike,
    R_BF: ArrayLike,
    W: float,
    H: float,
    M: float,
    m: float,
) -> tuple[float, np.ndarray]:
    """sigma and its gradient w.r.t. a position given in another frame F (003 Eqs 30, 31, 33).

    Args:
        p_F, center_F: position and boundary center (3,) in frame F (m).
        R_BF: (3, 3) rotation mapping F coordinates into boundary coordinates (003 ^b R_w,
            000 R_w^T).
        W, H, M, m: as ``superellipsoid_sigma``.

    Returns:
        (sigma, g_F) with g_F = R_BF^T C (3,), so sigma_dot = g_F . v_F and the task row is
        K g_F^T J_v (000 Eq 18, 003 Eq 34).
    """
    a = _axes(W, H, M, m)
    R = np.asarray(R_BF, dtype=float)
    d_B = R @ (np.asarray(p_F, dtype=float) - np.asarray(center_F, dtype=float))
    r = np.abs(d_B) / a
    rm1 = r ** (m - 1.0)
    sigma = float(-1.0 + rm1 @ r)  # sum |d/a|^m, Eq 30
    C = (m * np.sign(d_B)) * rm1 / a  # = m sign(d)|d|^(m-1)/a^m, Eq 33
    return sigma, R.T @ C


def superellipsoid_hessian_diagonal(
    p: ArrayLike, center: ArrayLike, W: float, H: float, M: float, m: float
) -> np.ndarray:
    """Diagonal of ∂²σ/∂p² in the boundary frame (1/m²): m (m−1) |d_i|^(m−2) / a_i^m (the
    Hessian of Eq 13 is diagonal in the superellipsoid's own axes)."""
    a = _axes(W, H, M, m)
    d = np.abs(np.asarray(p, dtype=float) - np.asarray(center, dtype=float))
    return m * (m - 1.0) * d ** (m - 2.0) / a**m


def superellipsoid_next_tick(
    p_F: ArrayLike,
    v_F: ArrayLike,
    a0_F: ArrayLike,
    center_F: ArrayLike,
    R_BF: ArrayLike,
    W: float,
    H: float,
    M: float,
    m: float,
    K: float,
    T_s: float,
) -> tuple[float, np.ndarray]:
    """One-tick prediction of φ_b = σ_b + K σ̇_b (000 Eq 12) for hrc_drake/control/one_side.py.

    The tool point moves as the command integrator makes it move (000 Table 1 lines 32-33,
    velocity first): v' = v + T_s a, p' = p + T_s v', with a = a0 + J_v q̈_c (a0 = J̇_v q̇, the
    acceleration at q̈_c = 0). Then φ' = σ(p') + K ∇σ(p')·v', and

        φ' ≈ φ_free + T_s l·(J_v q̈_c),
        φ_free = σ(p'_0) + K ∇σ(p'_0)·v'_0          (exact at q̈_c = 0: p'_0 = p + T_s v'_0,
                                                      v'_0 = v + T_s a0)
        l = (T_s + K) ∇σ(p'_0) + K T_s H(p'_0) v'_0   (∂φ'/∂a / T_s at q̈_c = 0)

    so that only terms of order T_s³ |H| |J_v q̈_c|² are neglected.

    Args:
        p_F, v_F, a0_F: tool position (m), velocity (m/s), free acceleration (m/s²) in frame F.
        center_F, R_BF, W, H, M, m: as ``superellipsoid_constraint``.
        K: K_b1 of Eq 12 (s). T_s: controller period (s).

    Returns:
        (φ_free, l_F): l_F (3,) in frame F, so the task row is l_Fᵀ J_v.
    """
    R = np.asarray(R_BF, dtype=float)
    c = np.asarray(center_F, dtype=float)
    v1 = np.asarray(v_F, dtype=float) + T_s * np.asarray(a0_F, dtype=float)
    p1 = np.asarray(p_F, dtype=float) + T_s * v1
    sigma, g_F = superellipsoid_constraint(p1, c, R, W, H, M, m)        # σ, ∇σ at p'_0 (Eqs 13, 15)
    Hd = superellipsoid_hessian_diagonal(R @ (p1 - c), np.zeros(3), W, H, M, m)
    phi_free = sigma + K * float(g_F @ v1)
    l_F = (T_s + K) * g_F + K * T_s * (R.T @ (Hd * (R @ v1)))
    return phi_free, l_F


def superellipsoid_ray_distance(
    p: ArrayLike, direction: ArrayLike, center: ArrayLike, W: float, H: float, M: float, m: float,
    iterations: int = 60,
) -> float:
    """Distance (m) from a point p inside the region σ ≤ 0 (boundary frame) along the unit vector
    `direction` to the superellipsoid surface σ = 0 of Eq 13 (bisection; the region is convex, so
    the ray leaves it once). 0 when p is not inside."""
    a = _axes(W, H, M, m)
    c = np.asarray(center, dtype=float)
    p = np.asarray(p, dtype=float)
    e = np.asarray(direction, dtype=float)
    e = e / np.linalg.norm(e)
    if superellipsoid_sigma(p, c, W, H, M, m) >= 0.0:
        return 0.0
    lo, hi = 0.0, 2.0 * float(np.linalg.norm(p - c) + np.linalg.norm(a))   # hi is outside
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if superellipsoid_sigma(p + mid * e, c, W, H, M, m) < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def superellipsoid_distance_outside(
    p: ArrayLike, center: ArrayLike, W: float, H: float, M: float, m: float,
    iterations: int = 60,
) -> np.ndarray:
    """Euclidean distance (m) from each point p (N, 3) (boundary frame) to the superellipsoid
    region σ ≤ 0 of Eq 13; 0 inside.

    The closest surface point y of an outside point satisfies p − y = λ ∇σ(y), λ ≥ 0; in the
    superellipsoid's axes this separates per coordinate, |p_i| = y_i + λ m y_i^(m−1)/a_i^m
    (y_i ≥ 0, increasing in y_i), and Σ (y_i/a_i)^m decreases with λ, so both are found by
    bisection (vectorized; ``iterations`` halvings give ~1e-18 relative width).
    """
    a = _axes(W, H, M, m)
    P = np.atleast_2d(np.asarray(p, dtype=float)) - np.asarray(center, dtype=float)
    q = np.abs(P)
    out = np.zeros(q.shape[0])
    outside = np.sum((q / a) ** m, axis=1) > 1.0
    if not outside.any():
        return out
    q = q[outside]

    def y_of(lam: np.ndarray) -> np.ndarray:
        lo = np.zeros_like(q)
        hi = q.copy()
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            f = mid + lam[:, None] * m * mid ** (m - 1.0) / a**m - q
            lo = np.where(f < 0.0, mid, lo)
            hi = np.where(f < 0.0, hi, mid)
        return 0.5 * (lo + hi)

    lam_lo = np.zeros(q.shape[0])
    lam_hi = np.ones(q.shape[0])
    while True:   # grow the bracket until the surface is inside it
        s = np.sum((y_of(lam_hi) / a) ** m, axis=1)
        if np.all(s <= 1.0):
            break
        lam_hi = np.where(s > 1.0, 4.0 * lam_hi, lam_hi)
    for _ in range(iterations):
        mid = 0.5 * (lam_lo + lam_hi)
        s = np.sum((y_of(mid) / a) ** m, axis=1)
        lam_lo = np.where(s > 1.0, mid, lam_lo)
        lam_hi = np.where(s > 1.0, lam_hi, mid)
    y = y_of(0.5 * (lam_lo + lam_hi))
    out[outside] = np.linalg.norm(q - y, axis=1)
    return out


def superellipsoid_mesh(
    center: ArrayLike, W: float, H: float, M: float, m: float,
    n_lat: int = 48, n_lon: int = 96, closed: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid (X, Y, Z), each (n_lat + 1, n_lon), of points on the surface σ_b = 0 of Eq 13.

    Radial parametrization: the unit direction u of a UV sphere (row i: polar angle π i / n_lat
    from +z, pole rows included; column j: azimuth 2π j / n_lon) is scaled to the point
    c + [W H M] ⊙ u / (|u_x|^m + |u_y|^m + |u_z|^m)^(1/m), so |x/W|^m + |y/H|^m + |z/M|^m = 1.
    `closed`: repeat column 0 as a last column (n_lon + 1 columns; a seamless surface plot).
    The row-major flattening, index i n_lon + j, is the vertex order of a triangle mesh.
    """
    th = np.linspace(0.0, np.pi, n_lat + 1)
    ph = np.linspace(0.0, 2.0 * np.pi, n_lon, endpoint=False)
    T, P = np.meshgrid(th, ph, indexing="ij")
    u = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1).reshape(-1, 3)
    s = (np.abs(u) ** m).sum(axis=1) ** (1.0 / m)
    pts = np.asarray(center, float) + np.array([W, H, M]) * (u / s[:, None])
    grid = pts.reshape(n_lat + 1, n_lon, 3)
    if closed:
        grid = np.concatenate([grid, grid[:, :1]], axis=1)
    return grid[..., 0].copy(), grid[..., 1].copy(), grid[..., 2].copy()
