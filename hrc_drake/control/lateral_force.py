"""The one-side constraint on a lateral force, |F_xy| − F_max ≤ 0, of 001_920554ab7f6b80e6.txt:
Level 2's guidance row (§4.5, Eqs 35-38, Table line 7) and Level 1's lateral-force row of the
chattering-free experiment (§7.4, built the same way; 001 omits its details).

    σ = √(F_x² + F_y²) − F_max,   φ = σ + K (Ḟ_x F̄_x + Ḟ_y F̄_y),   L_g φ = K (F̄_x J_x + F̄_y J_y)

with F̄ = F_xy / |F_xy| and J_x, J_y the rows of the tool Jacobian along the force's axes (the
sensor stiffness folded into the switching weight, 001 Eqs 36, 39). Below MIN_FORCE the direction
is undefined: φ = σ and L_g φ = 0 (the row is inactive for any F_max > MIN_FORCE).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: below this lateral force (N) the direction F̄ is undefined
MIN_FORCE = 1e-9


def lateral_force_constraint(F_xy: ArrayLike, Fd_xy: ArrayLike, J_x: ArrayLike, J_y: ArrayLike,
                             F_max: float, K: float) -> tuple[float, float, np.ndarray]:
    """(σ, φ, L_g φ (n,)) of the lateral-force constraint (module docstring).

    Args: F_xy (2, N), its rate Fd_xy (2, N/s), J_x, J_y (n,) the Jacobian rows along the force
    axes, F_max (N), K (s).
    """
    F = np.asarray(F_xy, dtype=float)
    Fd = np.asarray(Fd_xy, dtype=float)
    F_l = float(np.hypot(F[0], F[1]))
    sigma = F_l - float(F_max)
    if F_l <= MIN_FORCE:
        return sigma, sigma, np.zeros(np.asarray(J_x).shape[0])
    u = F / F_l
    phi = sigma + K * float(Fd[0] * u[0] + Fd[1] * u[1])
    return sigma, phi, K * (u[0] * np.asarray(J_x, float) + u[1] * np.asarray(J_y, float))
