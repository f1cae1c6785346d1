"""Orientation limits of the Workpiece Robot: three one-side constraints on the pose angles.

003_add137451ab957de.txt §4.5.2, Eqs 36-41 (Table 1 line 9), on p = [x y z α β γ]:

    σ_w2,i = |θ_i − θ_i,mid| − θ_i,max ≤ 0,      θ = (α, β, γ)                   (Eqs 36-38)
    φ_w2 = σ_w2 + K_w2 H_w2 ṗ,   ṗ = J q̇                                          (Eq 39)
    H_w2 = [0_3  v2dm(sign(θ − θ_mid))]   (3, 6)                                  (Eq 40)
    L_g φ_w2 = K_w2 H_w2 J                                                        (Eq 41)

H_w2 is ∂σ_w2/∂p: each σ_w2,i depends on one coordinate of p, so its gradient is that column
with the sign of the deviation (Eq 40 prints "β_w,ref", "γ_w,ref" in the signs of its last two
rows; the mid values of Eqs 36-38 are meant and used). The deviations θ − θ_mid are wrapped to
(−π, π], so an angle that crosses ±π keeps a continuous σ; θ_max must then be < π (a limit of π
or more is never reached).

The predictive activation (hrc_drake/control/one_side.py) needs φ at the next tick: the command
integrator (003 Table 1 lines 25-26) gives q̇' = q̇ + T_s q̈_c, q' = q + T_s q̇', and with J held
over the tick (J̇ q̇ neglected for the angles: the Kinematics carries J̇ q̇ for the linear rows
only) ṗ'_θ = ṗ_θ + T_s (J q̈_c)_θ, θ' = θ + T_s ṗ'_θ, so

    φ'_i = |wrap(θ'_i − θ_i,mid)| − θ_i,max + K_i sign(θ'_i − θ_i,mid) ṗ'_θ,i
         = φ_free,i + T_s l_i (J q̈_c)_θ,i,
    φ_free,i = φ'_i at q̈_c = 0,   l_i = s_i (T_s + K_i),
    s_i = sign(wrap(θ_i + T_s ṗ_θ,i − θ_i,mid)),

which is exact (σ is piecewise linear) as long as the command does not carry θ' across θ_mid,
where the constraint is |θ_max| away from active.

Pure numpy; angles in rad, rates in rad/s, K_w2 in s.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from hrc_drake.control.orientation import wrap_angle

#: Columns of the angles in p = [x y z α β γ].
ANGLES = slice(3, 6)


def wrap_deviation(angles: ArrayLike, mid: ArrayLike) -> np.ndarray:
    """θ − θ_mid wrapped to (−π, π] (rad), element-wise.

    control/orientation.wrap_angle wraps to [−π, π); its mirror −wrap_angle(−x) gives (−π, π],
    the range of the project's other angle errors (hrc_drake/levels/base.py wrap_angle)."""
    d = np.asarray(angles, dtype=float) - np.asarray(mid, dtype=float)
    return -np.asarray(wrap_angle(-d), dtype=float)


def orientation_sigma(angles: ArrayLike, mid: ArrayLike, max_dev: ArrayLike) -> np.ndarray:
    """σ_w2 = |θ − θ_mid| − θ_max (3,) of Eqs 36-38 (rad; ≤ 0 inside the limits)."""
    return np.abs(wrap_deviation(angles, mid)) - np.asarray(max_dev, dtype=float)


def orientation_selector(angles: ArrayLike, mid: ArrayLike) -> np.ndarray:
    """H_w2 (3, 6) of Eq 40: sign(θ_i − θ_i,mid) in column 3 + i, zero elsewhere (= ∂σ_w2/∂p)."""
    H = np.zeros((3, 6))
    H[:, ANGLES] = np.diag(np.sign(wrap_deviation(angles, mid)))
    return H


def orientation_phi(angles: ArrayLike, pd: ArrayLike, mid: ArrayLike, max_dev: ArrayLike,
                    K: ArrayLike) -> np.ndarray:
    """φ_w2 = σ_w2 + K_w2 H_w2 ṗ (3,) of Eq 39.

    Args:
        angles: (α, β, γ) = p[3:6] (rad). pd: ṗ = J q̇ (6,), rad/s on the angle rows.
        mid, max_dev: θ_mid, θ_max (3,) (rad). K: the diagonal of K_w2 (3,) (s).
    """
    sigma = orientation_sigma(angles, mid, max_dev)
    H = orientation_selector(angles, mid)
    return sigma + np.asarray(K, dtype=float) * (H @ np.asarray(pd, dtype=float))


def orientation_next_tick(angles: ArrayLike, pd: ArrayLike, mid: ArrayLike, max_dev: ArrayLike,
                          K: ArrayLike, T_s: float) -> tuple[np.ndarray, np.ndarray]:
    """One-tick prediction of φ_w2 (module docstring): φ_{k+1} ≈ φ_free + T_s l_H J q̈_c.

    Args: as ``orientation_phi``; T_s: controller period (s).

    Returns:
        (φ_free (3,), l_H (3, 6)) with l_H = v2dm(l) H' (H' the selector of Eq 40 at the
        predicted free angles), so the rows of the prediction are L = l_H J.
    """
    th = np.asarray(angles, dtype=float)
    rate = np.asarray(pd, dtype=float)[ANGLES]
    Kv = np.asarray(K, dtype=float)
    th1 = th + T_s * rate                       # θ' at q̈_c = 0 (ṗ'_θ = ṗ_θ)
    phi_free = orientation_phi(th1, np.concatenate([np.zeros(3), rate]), mid, max_dev, Kv)
    H1 = orientation_selector(th1, mid)
    return phi_free, (T_s + Kv)[:, None] * H1
