"""The modified superellipse (hrc_drake/control/superellipse.py; 003 Eqs 28, 45-49, 59) and the
boundary plane."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.control.orientation import rotation_from_angles
from hrc_drake.control.superellipse import (
    boundary_plane_jacobian,
    boundary_plane_position,
    modified_superellipse_constraint,
    modified_superellipse_gradient,
    modified_superellipse_gradient_eq49_as_printed,
    modified_superellipse_sigma,
)


RNG = np.random.default_rng(7)


def test_modified_superellipse_shape():
    W, H, m = 0.1, 0.3, 4.0  # H > W as in 003
    assert modified_superellipse_sigma([0.0, 0.0], W, H, m) == -1.0
    # flat middle part: y up to H - W does not change sigma
    assert modified_superellipse_sigma([0.0, H - W], W, H, m) == -1.0
    assert modified_superellipse_sigma([0.0, -(H - W)], W, H, m) == -1.0
    for p in ([W, 0.0], [-W, 0.1], [0.0, H], [0.0, -H]):
        assert abs(modified_superellipse_sigma(p, W, H, m)) < 1e-12
    assert modified_superellipse_sigma([0.0, 1.01 * H], W, H, m) > 0.0
    assert modified_superellipse_sigma([1.01 * W, 0.0], W, H, m) > 0.0
    # Eq 28 literally
    x, y = 0.07, -0.25
    assert np.isclose(
        modified_superellipse_sigma([x, y], W, H, m), -1 + abs(x / W) ** m + (max(abs(y) - (H - W), 0) / W) ** m
    )
    # H < W is the mirrored shape
    assert np.isclose(modified_superellipse_sigma([x, y], W, H, m), modified_superellipse_sigma([y, x], H, W, m))
    # H = W is the ordinary superellipse (003 Eq 27)
    assert np.isclose(modified_superellipse_sigma([x, y], W, W, m), -1 + abs(x / W) ** m + abs(y / W) ** m)


@pytest.mark.parametrize("W,H", [(0.1, 0.3), (0.3, 0.1), (0.2, 0.2)])
@pytest.mark.parametrize("m", [2.5, 4.0])
def test_modified_superellipse_gradient_against_finite_differences(W, H, m, _fd_gradient):
    for _ in range(40):
        p = RNG.uniform(-1.2, 1.2, 2) * [W, H]
        s = min(W, H)
        # skip points within the difference step of the kink-free but piecewise join |p_i| = a_i - s
        if np.any(np.abs(np.abs(p) - (np.array([W, H]) - s)) < 1e-4):
            continue
        g = modified_superellipse_gradient(p, W, H, m)
        g_fd = _fd_gradient(lambda x: modified_superellipse_sigma(x, W, H, m), p)
        np.testing.assert_allclose(g, g_fd, rtol=1e-6, atol=1e-7)


def test_eq49_as_printed_is_not_the_gradient_for_negative_y():
    W, H, m = 0.1, 0.3, 4.0
    p = np.array([0.02, -0.28])
    true = modified_superellipse_gradient(p, W, H, m)
    printed = modified_superellipse_gradient_eq49_as_printed(p, W, H, m)
    assert np.isclose(true[0], printed[0])
    assert true[1] < 0.0 < printed[1]  # printed form pushes the wrong way on the y < 0 side
    assert np.isclose(-true[1] * (W / H) ** m, printed[1])


def test_boundary_plane_position_and_jacobian(H_FD):
    for _ in range(20):
        R_BF = rotation_from_angles(*RNG.uniform(-np.pi, np.pi, 3))
        c_F = RNG.uniform(-1, 1, 3)
        p_F = RNG.uniform(-1, 1, 3)
        np.testing.assert_allclose(boundary_plane_position(p_F, c_F, R_BF), (R_BF @ (p_F - c_F))[:2])
        J_v = RNG.standard_normal((3, 7))
        q_dot = RNG.standard_normal(7)
        J_sb = boundary_plane_jacobian(J_v, R_BF)
        assert J_sb.shape == (2, 7)
        v_F = J_v @ q_dot
        fd = (
            boundary_plane_position(p_F + H_FD * v_F, c_F, R_BF) - boundary_plane_position(p_F - H_FD * v_F, c_F, R_BF)
        ) / (2 * H_FD)
        np.testing.assert_allclose(J_sb @ q_dot, fd, atol=1e-8)


def test_modified_superellipse_constraint_gradient_in_3d(_fd_gradient):
    W, H, m = 0.12, 0.3, 4.0
    for _ in range(20):
        R_BF = rotation_from_angles(*RNG.uniform(-np.pi, np.pi, 3))
        c_F = RNG.uniform(-1, 1, 3)
        p_F = c_F + R_BF.T @ np.array([*(RNG.uniform(-1.1, 1.1, 2) * [W, H]), RNG.uniform(-0.05, 0.05)])
        sigma, g_F = modified_superellipse_constraint(p_F, c_F, R_BF, W, H, m)
        assert np.isclose(sigma, modified_superellipse_sigma(boundary_plane_position(p_F, c_F, R_BF), W, H, m))
        g_fd = _fd_gradient(lambda x: modified_superellipse_constraint(x, c_F, R_BF, W, H, m)[0], p_F)
        np.testing.assert_allclose(g_F, g_fd, rtol=1e-6, atol=1e-7)
        # no component along the boundary normal (its z axis)
        assert abs(g_F @ R_BF[2]) < 1e-12
