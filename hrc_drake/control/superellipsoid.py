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
