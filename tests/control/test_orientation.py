"""Orientation parametrization R = R_WN Rx(α) Ry(β) Rz(γ): round trips, E, Jacobians vs finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hrc_drake.control.orientation import (
    COS_BETA_MIN,
    analytic_jacobian,
    angles_from_rotation,
    angular_rate_matrix,
    angular_rate_matrix_inverse,
    is_singular,
    orientation_of_vector,
    rot_x,
    rot_y,
    rot_z,
    rotation_from_angles,
    tool_axis,
    tool_frame_jacobian,
    wrap_angle,
)

RNG = np.random.default_rng(20240601)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.standard_normal(4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _vee(S: np.ndarray) -> np.ndarray:
    return np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2.0


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def test_rotation_is_product_of_elementary_rotations():
    for _ in range(20):
        a, b, g = RNG.uniform(-np.pi, np.pi, 3)
        np.testing.assert_allclose(
            rotation_from_angles(a, b, g), rot_x(a) @ rot_y(b) @ rot_z(g), atol=1e-14
        )


def test_angles_round_trip():
    for _ in range(200):
        a, g = RNG.uniform(-np.pi, np.pi, 2)
        b = RNG.uniform(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3)
        got = np.array(angles_from_rotation(rotation_from_angles(a, b, g)))
        np.testing.assert_allclose(_wrap(got - [a, b, g]), 0.0, atol=1e-9)


def test_rotation_round_trip_from_random_rotations():
    for _ in range(200):
        R = _random_rotation(RNG)
        a, b, g = angles_from_rotation(R)
        assert -np.pi <= a <= np.pi and -np.pi / 2 <= b <= np.pi / 2 and -np.pi <= g <= np.pi
        np.testing.assert_allclose(rotation_from_angles(a, b, g), R, atol=1e-12)


@pytest.mark.parametrize("beta", [np.pi / 2, -np.pi / 2])
def test_rotation_round_trip_at_gimbal_lock(beta):
    R = rotation_from_angles(0.7, beta, -0.4)
    a, b, g = angles_from_rotation(R)
    assert a == 0.0 and abs(abs(b) - np.pi / 2) < 1e-6
    np.testing.assert_allclose(rotation_from_angles(a, b, g), R, atol=1e-6)


def test_yaw_never_tilts_tool_axis():
    for _ in range(50):
        a = RNG.uniform(-np.pi, np.pi)
        b = RNG.uniform(-1.5, 1.5)
        z = rotation_from_angles(a, b, 0.0)[:, 2]
        np.testing.assert_allclose(tool_axis(a, b), z, atol=1e-14)
        for g in RNG.uniform(-np.pi, np.pi, 5):
            np.testing.assert_allclose(rotation_from_angles(a, b, g)[:, 2], z, atol=1e-14)


def test_orientation_of_vector_puts_tool_axis_on_n():
    for _ in range(200):
        n = RNG.standard_normal(3) * RNG.uniform(0.1, 10.0)
        a, b = orientation_of_vector(n)
        n_hat = n / np.linalg.norm(n)
        np.testing.assert_allclose(tool_axis(a, b), n_hat, atol=1e-12)
        for g in RNG.uniform(-np.pi, np.pi, 3):
            np.testing.assert_allclose(rotation_from_angles(a, b, g)[:, 2], n_hat, atol=1e-12)
        assert math.isclose(b, math.asin(n_hat[0]), abs_tol=1e-9)
        assert math.isclose(a, math.atan2(-n_hat[1], n_hat[2]), abs_tol=1e-12)


def test_orientation_of_vector_default_reference_frame():
    # R_WN = Rx(pi): a tool normal to a horizontal surface below it (n_W = -e_z) gives alpha = beta = 0.
    R_WN = rot_x(np.pi)
    a, b = orientation_of_vector(R_WN.T @ np.array([0.0, 0.0, -1.0]))
    assert abs(a) < 1e-12 and abs(b) < 1e-12
    a, b = orientation_of_vector(np.array([1.0, 0.0, 0.0]))
    assert a == 0.0 and math.isclose(b, np.pi / 2)


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0], [np.nan, 0.0, 1.0], [np.inf, 0.0, 0.0], [1.0, 2.0]])
def test_orientation_of_vector_rejects_bad_input(bad):
    with pytest.raises(ValueError):
        orientation_of_vector(np.array(bad))


def test_angular_rate_matrix_against_finite_differences():
    h = 1e-6
    for _ in range(50):
        ang = np.array([RNG.uniform(-3, 3), RNG.uniform(-1.4, 1.4), RNG.uniform(-3, 3)])
        rate = RNG.standard_normal(3)
        R = rotation_from_angles(*ang)
        R_dot = (rotation_from_angles(*(ang + h * rate)) - rotation_from_angles(*(ang - h * rate))) / (2 * h)
        omega_N = _vee(R_dot @ R.T)
        np.testing.assert_allclose(angular_rate_matrix(ang[0], ang[1]) @ rate, omega_N, atol=1e-8)


def test_angular_rate_matrix_inverse_and_singularity():
    for _ in range(50):
        a, b = RNG.uniform(-3, 3), RNG.uniform(-1.5, 1.5)
        Einv, singular = angular_rate_matrix_inverse(a, b)
        assert not singular
        E = angular_rate_matrix(a, b)
        np.testing.assert_allclose(Einv @ E, np.eye(3), atol=1e-9)
        assert math.isclose(np.linalg.det(E), math.cos(b), abs_tol=1e-12)
    for b in (np.pi / 2, -np.pi / 2, np.pi / 2 + 1e-9):
        Einv, singular = angular_rate_matrix_inverse(0.3, b)
        assert singular and is_singular(b)
        assert np.all(np.isfinite(Einv)) and np.abs(Einv).max() <= 1.0 / COS_BETA_MIN + 1.0
    assert not is_singular(1.0)


class _RandomLinkage:
    """Random spatial serial chain of revolute joints (joint i rotates about its local z)."""

    def __init__(self, n: int, rng: np.random.Generator):
        self.n = n
        self.R_fixed = [_random_rotation(rng) for _ in range(n + 1)]
        self.p_fixed = [rng.uniform(-0.3, 0.3, 3) for _ in range(n + 1)]

    def fk(self, q: np.ndarray):
        R, p = np.eye(3), np.zeros(3)
        axes, origins = [], []
        for i in range(self.n):
            p = p + R @ self.p_fixed[i]
            R = R @ self.R_fixed[i]
            axes.append(R[:, 2].copy())
            origins.append(p.copy())
            R = R @ rot_z(q[i])
        p = p + R @ self.p_fixed[self.n]
        R = R @ self.R_fixed[self.n]
        return p, R, axes, origins

    def geometric(self, q: np.ndarray):
        p, R, axes, origins = self.fk(q)
        J_v = np.column_stack([np.cross(z, p - o) for z, o in zip(axes, origins)])
        J_w = np.column_stack(axes)
        return p, R, J_v, J_w


@pytest.mark.parametrize("n", [6, 7])
def test_analytic_jacobian_against_finite_differences(n):
    rng = np.random.default_rng(n)
    link = _RandomLinkage(n, rng)
    R_WN = rot_x(np.pi)
    h = 1e-6
    checked = 0
    while checked < 10:
        q = rng.uniform(-np.pi, np.pi, n)
        p, R_WT, J_v, J_w = link.geometric(q)
        a, b, g = angles_from_rotation(R_WN.T @ R_WT)
        if abs(math.cos(b)) < 0.2:
            continue  # keep away from the representation singularity for the difference quotient
        J = analytic_jacobian(J_v, J_w, R_WN, a, b)
        assert J.shape == (6, n)

        def pose(qq):
            pp, RR, _, _ = link.fk(qq)
            return np.concatenate([pp, angles_from_rotation(R_WN.T @ RR)])

        J_fd = np.zeros((6, n))
        for k in range(n):
            dq = np.zeros(n)
            dq[k] = h
            diff = pose(q + dq) - pose(q - dq)
            diff[3:] = _wrap(diff[3:])
            J_fd[:, k] = diff / (2 * h)
        np.testing.assert_allclose(J, J_fd, atol=1e-6)
        checked += 1


def test_tool_frame_jacobian_against_finite_differences():
    rng = np.random.default_rng(3)
    link = _RandomLinkage(7, rng)
    h = 1e-6
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, 7)
        q_dot = rng.standard_normal(7)
        p, R, J_v, J_w = link.geometric(q)
        J_n = tool_frame_jacobian(J_v, J_w, R)
        p_plus, R_plus, _, _ = link.fk(q + h * q_dot)
        p_minus, R_minus, _, _ = link.fk(q - h * q_dot)
        v_W = (p_plus - p_minus) / (2 * h)
        omega_T = _vee(R.T @ (R_plus - R_minus) / (2 * h))  # body angular velocity, tool frame
        np.testing.assert_allclose(J_n @ q_dot, np.concatenate([R.T @ v_W, omega_T]), atol=1e-7)


def test_wrap_angle():
    assert wrap_angle(np.pi + 0.1) == pytest.approx(-np.pi + 0.1)
    assert wrap_angle(-np.pi - 0.1) == pytest.approx(np.pi - 0.1)
    assert wrap_angle(0.3) == pytest.approx(0.3)
    a = RNG.uniform(-20, 20, 100)
    w = wrap_angle(a)
    assert np.all((-np.pi <= w) & (w < np.pi))
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
