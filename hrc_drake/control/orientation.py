"""Orientation parametrization of the controllers' pose vector p = [x y z α β γ].

The papers use "roll, pitch, yaw" (000 §2.2) with α, β fixing the tool axis on the surface
normal (000 Level 2, Eq 19) and γ left free (000 Level 3). That split requires the last
rotation to be about the tool's own z axis, so the project uses (decided, binding):

    R_WT = R_WN · Rx(α) · Ry(β) · Rz(γ)

with R_WN a constant orientation reference of the cell (default Rx(π): tool z pointing down).
Everything here works in the N frame: R = R_NT = R_WN^T R_WT = Rx(α) Ry(β) Rz(γ).

  tool z axis        z_N = Rx(α) Ry(β) e_z = [sin β, -sin α cos β, cos α cos β]   (γ-free)
  angular velocity   ω_N = E(α, β) [α̇ β̇ γ̇]^T,  E = [e_x, Rx(α) e_y, Rx(α) Ry(β) e_z]
                     det E = cos β (singular at cos β = 0)
  analytic Jacobian  J = [J_v ; E^-1 R_WN^T J_ω,W]             (000 Eq 2 with this p)
  geometric Jacobian in the tool frame  J_n = [R_WT^T J_v ; R_WT^T J_ω,W]   (000 Eq 20, 001 Eq 32)
  orientation of a vector n (000 Table 1 line 2, "OrientationOfVector"):
                     β_ref = asin(n_x), α_ref = atan2(-n_y, n_z), n in the N frame.

Rotations are (3, 3) numpy arrays; angles in rad.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

#: |cos β| below this is treated as the representation singularity (E not invertible).
COS_BETA_MIN: float = 1e-6


def rot_x(a: float) -> np.ndarray:
    """Elementary rotation about x by a (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Elementary rotation about y by a (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Elementary rotation about z by a (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_from_angles(alpha: float, beta: float, gamma: float) -> np.ndarray:
    """R_NT = Rx(α) Ry(β) Rz(γ) (3, 3). Multiply by R_WN on the left for R_WT."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    cg, sg = math.cos(gamma), math.sin(gamma)
    return np.array(
        [
            [cb * cg, -cb * sg, sb],
            [sa * sb * cg + ca * sg, -sa * sb * sg + ca * cg, -sa * cb],
            [-ca * sb * cg + sa * sg, ca * sb * sg + sa * cg, ca * cb],
        ]
    )


def angles_from_rotation(R: ArrayLike) -> tuple[float, float, float]:
    """(α, β, γ) with Rx(α) Ry(β) Rz(γ) = R (R = R_NT, i.e. R_WN^T R_WT).

    Ranges: α, γ in (-π, π], β in [-π/2, π/2]. At the singularity |cos β| < COS_BETA_MIN the
    split between α and γ is not unique; α = 0 is returned and γ carries the whole rotation
    about the common axis.
    """
    R = np.asarray(R, dtype=float)
    r02 = R[0, 2]
    cb = math.hypot(R[1, 2], R[2, 2])  # = |cos β| since β in [-π/2, π/2]
    beta = math.atan2(r02, cb)
    if cb < COS_BETA_MIN:
        return 0.0, beta, math.atan2(R[1, 0], R[1, 1])
    alpha = math.atan2(-R[1, 2], R[2, 2])
    gamma = math.atan2(-R[0, 1], R[0, 0])
    return alpha, beta, gamma


def angular_rate_matrix(alpha: float, beta: float) -> np.ndarray:
    """E(α, β) (3, 3) with ω_N = E [α̇ β̇ γ̇]^T: columns e_x, Rx(α) e_y, Rx(α) Ry(β) e_z."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    return np.array([[1.0, 0.0, sb], [0.0, ca, -sa * cb], [0.0, sa, ca * cb]])


def is_singular(beta: float, cos_min: float = COS_BETA_MIN) -> bool:
    """True at the representation singularity |cos β| < cos_min (E not invertible)."""
    return abs(math.cos(beta)) < cos_min


def angular_rate_matrix_inverse(
    alpha: float, beta: float, cos_min: float = COS_BETA_MIN
) -> tuple[np.ndarray, bool]:
    """(E^-1, singular): the closed-form inverse of ``angular_rate_matrix``.

    E^-1 = [[1, sα sβ/cβ, -cα sβ/cβ], [0, cα, sα], [0, -sα/cβ, cα/cβ]].
    Near the singularity (|cos β| < cos_min) cos β is clamped to ±cos_min (keeping its sign), so
    the result stays finite (entries bounded by 1/cos_min), and ``singular`` is True so the
    caller can flag it.
    """
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    singular = abs(cb) < cos_min
    if singular:
        cb = math.copysign(cos_min, cb)
    return (
        np.array(
            [[1.0, sa * sb / cb, -ca * sb / cb], [0.0, ca, sa], [0.0, -sa / cb, ca / cb]]
        ),
        singular,
    )


def orientation_of_vector(n_N: ArrayLike) -> tuple[float, float]:
    """(α_ref, β_ref) that put the tool z axis Rx(α) Ry(β) e_z on the direction of n (000 Table 1
    line 2, 000 §3.3).

    n_N: (3,) vector in the N frame (the caller applies R_WN^T to a world vector); it is
    normalised here. β = asin(n_x) (computed as atan2(n_x, hypot(n_y, n_z))), α = atan2(-n_y, n_z).
    γ is not determined by n (000 Level 3 uses it). At n = ±e_x (β = ±π/2) α is undefined and 0
    is returned.

    Raises:
        ValueError: n non-finite or of (near) zero length.
    """
    n = np.asarray(n_N, dtype=float)
    if n.shape != (3,) or not np.all(np.isfinite(n)):
        raise ValueError(f"n must be a finite 3-vector, got {n_N!r}")
    norm = math.sqrt(float(n @ n))
    if norm < 1e-12:
        raise ValueError("n has zero length")
    nx, ny, nz = n / norm
    h = math.hypot(ny, nz)
    beta = math.atan2(nx, h)
    alpha = math.atan2(-ny, nz) if h > 0.0 else 0.0
    return alpha, beta


def wrap_angle(a: ArrayLike) -> np.ndarray | float:
    """Wrap angle(s) to [-π, π): use on angle errors (e.g. γ_ref - γ of 000 Eq 23) and on
    backward differences of angles, since γ (and α far from the reference) may cross ±π."""
    w = (np.asarray(a, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi
    return float(w) if w.ndim == 0 else w


def tool_axis(alpha: float, beta: float) -> np.ndarray:
    """Tool z axis in the N frame, Rx(α) Ry(β) e_z = [sβ, -sα cβ, cα cβ] (independent of γ)."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    return np.array([sb, -sa * cb, ca * cb])


def analytic_jacobian(
    J_v: ArrayLike,
    J_w_W: ArrayLike,
    R_WN: ArrayLike,
    alpha: float,
    beta: float,
    cos_min: float = COS_BETA_MIN,
) -> np.ndarray:
    """Analytic Jacobian J (6, n) of p = [x y z α β γ]: J = [J_v ; E^-1 R_WN^T J_ω,W].

    Args:
        J_v: (3, n) translational Jacobian of the tool point, world frame (m/rad).
        J_w_W: (3, n) rotational Jacobian, world frame (dimensionless).
        R_WN: (3, 3) orientation reference of the cell.
        alpha, beta: current angles (rad), from ``angles_from_rotation(R_WN^T R_WT)``.
        cos_min: clamp of cos β, see ``angular_rate_matrix_inverse``; use ``is_singular`` to flag.
    """
    Jv = np.asarray(J_v, dtype=float)
    Jw = np.asarray(J_w_W, dtype=float)
    Einv, _ = angular_rate_matrix_inverse(alpha, beta, cos_min)
    return np.vstack([Jv, Einv @ (np.asarray(R_WN, dtype=float).T @ Jw)])


def tool_frame_jacobian(J_v: ArrayLike, J_w_W: ArrayLike, R_WT: ArrayLike) -> np.ndarray:
    """Geometric Jacobian in the tool frame J_n (6, n) = [R_WT^T J_v ; R_WT^T J_ω,W] (000 Eq 20).

    Linear rows first, so v_n = J_n q̇ = [v_x v_y v_z ω_x ω_y ω_z] in tool coordinates.
    """
    Rt = np.asarray(R_WT, dtype=float).T
    return np.vstack([Rt @ np.asarray(J_v, dtype=float), Rt @ np.asarray(J_w_W, dtype=float)])
