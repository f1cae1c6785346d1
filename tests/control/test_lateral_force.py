"""The lateral-force constraint of 001_920554ab7f6b80e6.txt (Level 2's guidance row, Eqs 35-38,
and Level 1's lateral row of §7.4): hrc_drake/control/lateral_force.py."""

import numpy as np

from hrc_drake.control.lateral_force import lateral_force_constraint


def test_the_row_points_along_the_force_and_phi_adds_its_rate():
    J_x, J_y = np.array([1.0, 0.0, 2.0]), np.array([0.0, 1.0, -1.0])
    sigma, phi, Lg = lateral_force_constraint([3.0, 4.0], [10.0, 0.0], J_x, J_y, F_max=3.0, K=0.1)
    assert sigma == 2.0                                    # |(3, 4)| − 3
    assert np.isclose(phi, 2.0 + 0.1 * 10.0 * 0.6)         # + K Ḟ·F̄
    np.testing.assert_allclose(Lg, 0.1 * (0.6 * J_x + 0.8 * J_y))


def test_without_a_lateral_force_the_row_is_empty():
    sigma, phi, Lg = lateral_force_constraint([0.0, 0.0], [5.0, 5.0], np.ones(7), np.ones(7), 3.0, 0.075)
    assert sigma == phi == -3.0 and Lg.shape == (7,) and not Lg.any()
