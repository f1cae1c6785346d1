"""The DC-motor study of 001 §5: motor model and the conventional / one-side SMC voltages.

Pure numpy. The Drake systems in hrc_drake/systems/plants/dc_motor*.py call these functions.

Reading of the paper: 001 Eq. 46 gives L_g φ_eq = −K_eq,m K_m,t / L_m. Differentiating
φ = e + K ė with e = ω_ref − ω and Eqs. 42-43 gives L_g φ = −K K_m,t / (L_m J_m): the paper drops
J_m (it says u⁺ "includes all the constants of the control action"). The chattering band of
001 Eq. 24 is computed here with the exact |L_g φ|, see `lg_phi_magnitude`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_drake.control.switching import pos, sign


@dataclass(frozen=True)
class DcMotorParameters:
    """DC motor of 001 §5 (Eqs. 42-43), values of the paper's simulation."""

    J_m: float = 0.1     # rotor moment of inertia, kg m^2
    b_m: float = 0.1     # viscous friction, N m s
    K_m_e: float = 0.01  # back-emf constant, V s
    K_m_t: float = 0.01  # torque constant, N m / A
    R_m: float = 1.0     # resistance, ohm
    L_m: float = 0.5     # inductance, H


def dc_motor_derivatives(p: DcMotorParameters, omega: float, i_m: float, V_m: float) -> tuple[float, float]:
    """(ω̇, i̇_m) of 001 Eqs. 42-43."""
    omega_dot = (p.K_m_t * i_m - p.b_m * omega) / p.J_m
    i_dot = (-p.R_m * i_m + V_m - p.K_m_e * omega) / p.L_m
    return omega_dot, i_dot


def conventional_phi(e: float, e_dot: float, K_eq: float) -> float:
    """φ_eq,m = e + K_eq,m ė (001 Eq. 44, modified constraint Eq. 22)."""
    return e + K_eq * e_dot


def one_side_phi(e: float, e_dot: float, K_in: float, e_max: float) -> float:
    """φ_in,m = |e| − e_max + K_in,m d|e|/dt, with d|e|/dt = sign(e) ė (001 Eq. 45, Eq. 23)."""
    return abs(e) - e_max + K_in * float(sign(e)) * e_dot


def conventional_voltage(phi: float, u_plus: float) -> float:
    """V_eq,m = sign(φ_eq,m) u⁺ (001 Eq. 46).

    With e = ω_ref − ω, a positive φ means the motor is too slow, and a positive voltage speeds it
    up, which is why the law has no minus sign although L_g φ < 0.
    """
    return float(sign(phi)) * u_plus


def one_side_voltage(e: float, phi: float, u_plus: float) -> float:
    """V_in,m = sign(e) pos(φ_in,m) u⁺ (001 Eq. 47): zero while the error is inside the allowed band."""
    return float(sign(e)) * float(pos(phi)) * u_plus


#: Values of the one-side controller's "one_side_form" (controller.one_side_form).
ONE_SIDE_FORMS: tuple[str, ...] = ("two_constraints", "paper")


def one_side_two_constraints_phi(e: float, e_dot: float, K_in: float, e_max: float) -> tuple[float, float]:
    """(φ₊, φ₋) of the two constraints behind |e| ≤ e_max, each with its own modified function
    (001 Eqs. 13, 23 applied per row; this project's default, not 001 Eq. 45):

        σ₊ = e − e_max ≤ 0,   φ₊ = e − e_max + K_in ė
        σ₋ = −e − e_max ≤ 0,  φ₋ = −e − e_max − K_in ė

    001 Eq. 45 writes both as one row |e| − e_max with d|e|/dt = sign(e) ė, i.e. evaluates only
    the row of the side the error is on. That φ jumps by 2 K_in |ė| when e crosses 0: a motor
    that coasts through e = 0 at |ė| > e_max/K_in (V = 0 inside the band, its current still high,
    L_m/R_m = 0.5 s) finds the far row's φ already positive, too late for u⁺ to stop the error
    within e_max (dc-motor campaign: 42 of 200 trials, |e| up to 0.038 rad/s against 0.0205).
    Evaluated on both sides, φ₊ and φ₋ are continuous and the far row acts as soon as the error
    heads for the far bound fast enough, before it crosses 0. Where e > 0 (< 0), φ₊ (φ₋) equals
    Eq. 45's φ; φ₊ + φ₋ = −2 e_max < 0, so at most one row is active.
    """
    return e - e_max + K_in * e_dot, -e - e_max - K_in * e_dot


def one_side_two_constraints_voltage(phi_plus: float, phi_minus: float, u_plus: float) -> float:
    """V = (pos(φ₊) − pos(φ₋)) u⁺: each active row pushes the error back from its bound (the sign
    of Eq. 47 per row: e > e_max means the motor is too slow, a positive voltage speeds it up)."""
    return (float(pos(phi_plus)) - float(pos(phi_minus))) * u_plus


def lg_phi_magnitude(p: DcMotorParameters, K: float) -> float:
    """|L_g φ| = K K_m,t / (L_m J_m), the sensitivity of φ̇ to the voltage (see module docstring)."""
    return K * p.K_m_t / (p.L_m * p.J_m)


def chattering_band(p: DcMotorParameters, K: float, u_plus: float, T_s: float) -> float:
    """Δφ = T_s |L_g φ u| (001 Eq. 24) for the DC motor."""
    return T_s * lg_phi_magnitude(p, K) * u_plus


def sinusoidal_reference(t: np.ndarray | float, offset: float, amplitude: float, frequency_factor: float) -> np.ndarray:
    """ω_ref(t) = offset + amplitude sin(frequency_factor π t) (001 §5: 0.05 + 0.1 sin(1.33 π t))."""
    return offset + amplitude * np.sin(frequency_factor * np.pi * np.asarray(t, dtype=float))
