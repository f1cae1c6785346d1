"""Minimum-jerk time law (not in the papers; the reference paths the project scripts use).

    s(u) = 10u³ − 15u⁴ + 6u⁵,   ds/du = 30u²(1 − u)²,   u ∈ [0, 1] (clamped outside)

zero velocity and acceleration at both ends; the peak of ds/du is MIN_JERK_PEAK_RATE = 1.875
(at u = 1/2), so a leg of length L covered in T = 1.875 L / v peaks at speed v. Used by the
automatic cycle's stages (hrc_drake/systems/references/automatic_cycle.py) and the operator's hand path
(hrc_drake/systems/operator/hand_model.py; people move point to point with bell-shaped speed profiles).
"""

from __future__ import annotations

#: max over u of ds/du.
MIN_JERK_PEAK_RATE: float = 1.875


def min_jerk(u: float) -> tuple[float, float]:
    """(s(u), ds/du) of the minimum-jerk blend (module docstring)."""
    u = min(max(float(u), 0.0), 1.0)
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)), u * u * (30.0 + u * (-60.0 + 30.0 * u))
