"""The DC-motor laws of 001 §5 (hrc_drake/control/dc_motor_smc.py)."""

import pytest

from hrc_drake.control.dc_motor_smc import (
    DcMotorParameters,
    chattering_band,
    conventional_voltage,
    dc_motor_derivatives,
    lg_phi_magnitude,
    one_side_phi,
    one_side_voltage,
)


def test_motor_equations_match_eqs_42_43():
    p = DcMotorParameters()
    w_dot, i_dot = dc_motor_derivatives(p, omega=2.0, i_m=3.0, V_m=5.0)
    assert w_dot == pytest.approx((0.01 * 3.0 - 0.1 * 2.0) / 0.1)
    assert i_dot == pytest.approx((-1.0 * 3.0 + 5.0 - 0.01 * 2.0) / 0.5)


def test_lg_phi_matches_finite_difference_of_phi_dot():
    # φ = e + K ė, e = ω_ref − ω: ∂φ̇/∂V = −K ∂ω̈/∂V = −K K_t/(L J); |L_g φ| must equal it.
    p = DcMotorParameters()
    K = 0.1

    def omega_ddot(V):
        _, i_dot = dc_motor_derivatives(p, 0.3, 1.0, V)
        w_dot, _ = dc_motor_derivatives(p, 0.3, 1.0, V)
        return (p.K_m_t * i_dot - p.b_m * w_dot) / p.J_m

    h = 1e-3
    d_phidot_dV = -K * (omega_ddot(1.0 + h) - omega_ddot(1.0 - h)) / (2 * h)
    assert -d_phidot_dV == pytest.approx(lg_phi_magnitude(p, K), rel=1e-9)
    assert chattering_band(p, K, 30.0, 1e-3) == pytest.approx(1e-3 * lg_phi_magnitude(p, K) * 30.0)


def test_one_side_law_is_zero_inside_and_pushes_back_outside():
    assert one_side_voltage(0.01, one_side_phi(0.01, 0.0, 0.1, 0.02), 30.0) == 0.0
    assert one_side_voltage(0.03, one_side_phi(0.03, 0.0, 0.1, 0.02), 30.0) == 30.0
    assert one_side_voltage(-0.03, one_side_phi(-0.03, 0.0, 0.1, 0.02), 30.0) == -30.0
    # Inside but moving out fast: the modified constraint (001 Eq. 23) acts before the boundary.
    assert one_side_voltage(0.015, one_side_phi(0.015, 0.1, 0.1, 0.02), 30.0) == 30.0
    assert conventional_voltage(-1e-9, 30.0) == -30.0


def test_two_constraints_are_eq45_on_the_errors_side_and_see_the_far_bound_early():
    from hrc_drake.control.dc_motor_smc import one_side_two_constraints_phi, one_side_two_constraints_voltage

    K, e_max, u = 0.1, 0.02, 30.0
    for e, ed in [(0.015, 0.03), (0.025, -0.01), (-0.012, -0.04), (-0.03, 0.02)]:
        pp, pm = one_side_two_constraints_phi(e, ed, K, e_max)
        assert (pp if e > 0 else pm) == pytest.approx(one_side_phi(e, ed, K, e_max))
        assert pp + pm == pytest.approx(-2 * e_max)            # never both active
        assert one_side_two_constraints_voltage(pp, pm, u) == one_side_voltage(e, one_side_phi(e, ed, K, e_max), u)
    # e = +0.005 heading down at 0.45 rad/s²: Eq. 45 sees only the near row (inactive), the far
    # row φ₋ = −0.005 − 0.02 + 0.045 > 0 already pushes the motor back (negative error side:
    # the motor is too fast, a negative voltage).
    assert one_side_voltage(0.005, one_side_phi(0.005, -0.45, K, e_max), u) == 0.0
    pp, pm = one_side_two_constraints_phi(0.005, -0.45, K, e_max)
    assert pm > 0 and one_side_two_constraints_voltage(pp, pm, u) == -u
