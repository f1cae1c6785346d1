"""Modified superellipse boundary of the surface-treatment robot (003 §4.3, §4.6.1).

Implements
  sigma_s1 = -1 + |x/W|^m + (max(|y| - (H - W), 0) / W)^m        (003 Eq 28 / Eq 45, H >= W)
  its gradient w.r.t. the 2-D boundary-frame position (x, y)      (003 Eq 49, corrected, below)
  p_sb = [I_2 0] ^b R_s (p_s - p_sc)                              (003 Eq 46)
  J_sb = [I_2 0] ^b R_s J_v                                        (003 Eq 59)
The region sigma <= 0 is a 2W x 2H rectangle with rounded corners: a 2W x 2(H - W) rectangle
between two halves of a 2W x 2W superellipse (003 Fig. 3).

Case H < W: 003 says it "can be readily modified" without giving it. The symmetric form is
used: with s = min(W, H),
  sigma = -1 + (max(|x| - (W - s), 0)/s)^m + (max(|y| - (H - s), 0)/s)^m,
which is exactly Eq 28 when H >= W.

Gradient, 003 Eq 49 as printed: its second entry is (max(|y| - (H - W), 0))^(m-1) / H^m with no
sign(y_sb) and with H^m in the denominator. Differentiating Eq 28 gives
  d sigma / d y = m sign(y) max(|y| - (H - W), 0)^(m-1) / W^m,
so the printed entry has the wrong sign for y < 0 (the constraint would push the tool *out*
through the y < 0 side) and is (W/H)^m times too small. ``modified_superellipse_gradient``
returns the true derivative (tested against finite differences); the printed form is kept, for
comparison only, as ``modified_superellipse_gradient_eq49_as_printed``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def _check(W: float, H: float, m: float) -> None:
    if not (math.isfinite(W) and math.isfinite(H) and W > 0.0 and H > 0.0):
        raise ValueError(f"superellipse half-sides must be finite and > 0, got W={W}, H={H}")
    if not (math.isfinite(m) and m > 1.0):
        raise ValueError(f"superellipse exponent m must be > 1, got {m}")


def _shifted(p_b: ArrayLike, W: float, H: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(d, sign, s): d_i = max(|p_i| - (a_i - s), 0) >= 0, s = min(W, H)."""
    p = np.asarray(p_b, dtype=float)
    if p.shape != (2,):
        raise ValueError(f"boundary-frame position must be (2,), got {p.shape}")
    s = min(W, H)
    d = np.maximum(np.abs(p) - (np.array([W, H]) - s), 0.0)
    return d, np.sign(p), s


def modified_superellipse_sigma(p_b: ArrayLike, W: float, H: float, m: float) -> float:
    """sigma_s1 of 003 Eq 45 (boundary curve of Eq 28); <= 0 inside.

    Args:
        p_b: (x_sb, y_sb), tool position relative to the boundary center in the boundary frame (m).
        W, H: half-sides along x and y (m) (003 assumes H > W; H < W is handled symmetrically).
        m: exponent (> 1; 003 uses 4).
    """
    _check(W, H, m)
    d, _, s = _shifted(p_b, W, H)
    return float(-1.0 + np.sum((d / s) ** m))


def modified_superellipse_gradient(p_b: ArrayLike, W: float, H: float, m: float) -> np.ndarray:
    """d sigma_s1 / d p_b (2,) (1/m): the corrected 2-D part of 003 Eq 49 (see module doc)."""
    _check(W, H, m)
    d, sgn, s = _shifted(p_b, W, H)
    return m * sgn * d ** (m - 1.0) / s**m


def modified_superellipse_gradient_eq49_as_printed(
    p_b: ArrayLike, W: float, H: float, m: float
) -> np.ndarray:
    """003 Eq 49's 2-D entries exactly as printed (NOT the derivative of Eq 28; comparison only).

    [m sign(x)|x|^(m-1)/W^m, m max(|y| - (H - W), 0)^(m-1)/H^m]; meaningful for H >= W only.
    """
    _check(W, H, m)
    x, y = np.asarray(p_b, dtype=float)
    return np.array(
        [
            m * np.sign(x) * abs(x) ** (m - 1.0) / W**m,
            m * max(abs(y) - (H - W), 0.0) ** (m - 1.0) / H**m,
        ]
    )


def boundary_plane_position(p_F: ArrayLike, center_F: ArrayLike, R_BF: ArrayLike) -> np.ndarray:
    """p_sb = [I_2 0] R_BF (p_F - c_F) of 003 Eq 46 (2,) (m).

    R_BF (3, 3) maps frame-F coordinates into boundary coordinates (003's ^b R_s); the boundary
    z axis is the surface normal, dropped here.
    """
    R = np.asarray(R_BF, dtype=float)
    return (R @ (np.asarray(p_F, dtype=float) - np.asarray(center_F, dtype=float)))[:2]


def boundary_plane_jacobian(J_v: ArrayLike, R_BF: ArrayLike) -> np.ndarray:
    """J_sb = [I_2 0] [^b R_s O_3] J_s = (R_BF J_v)[:2] of 003 Eq 59, (2, n).

    J_v: (3, n) translational Jacobian of the tool point in frame F. Rate of p_sb for a static
    boundary; 003 differentiates p_sb numerically when the boundary moves (Eq 61).
    """
    return (np.asarray(R_BF, dtype=float) @ np.asarray(J_v, dtype=float))[:2]


def modified_superellipse_constraint(
    p_F: ArrayLike,
    center_F: ArrayLike,
    R_BF: ArrayLike,
    W: float,
    H: float,
    m: float,
) -> tuple[float, np.ndarray]:
    """sigma_s1 and its gradient w.r.t. the 3-D position in frame F (003 Eqs 45, 46, 48, 49).

    Returns:
        (sigma, g_F) with g_F = R_BF^T [g_x, g_y, 0] (3,) (1/m), so that the 1 x 6 H_s1 of Eq 49
        is [g_F^T, 0_3] and the Level-1 row of Eq 48 is K_s1 g_F^T J_v.
    """
    _check(W, H, m)
    R = np.asarray(R_BF, dtype=float)
    p_b = (R[:2] @ (np.asarray(p_F, dtype=float) - np.asarray(center_F, dtype=float)))
    d, sgn, s = _shifted(p_b, W, H)
    r = d / s
    rm1 = r ** (m - 1.0)
    sigma = float(-1.0 + rm1 @ r)  # Eq 45
    g = (m * sgn) * rm1 / s  # corrected Eq 49, see module doc
    return sigma, R[:2].T @ g


def modified_superellipse_outline(W: float, H: float, m: float, n: int = 400) -> np.ndarray:
    """(n, 2) points on the curve σ = 0 of 003 Eq 28 (its symmetric form for H < W, module
    docstring): the two half superellipses of side 2 min(W, H), pushed apart by the straight part."""
    _check(W, H, m)
    s = min(W, H)
    th = np.linspace(0.0, 2.0 * math.pi, int(n), endpoint=False)
    c, d = np.cos(th), np.sin(th)
    sp = lambda x: np.sign(x) * np.abs(x) ** (2.0 / m)
    return np.stack([sp(c) * s + np.sign(c) * (W - s), sp(d) * s + np.sign(d) * (H - s)], axis=1)
