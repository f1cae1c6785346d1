"""The superellipsoid (hrc_drake/control/superellipsoid.py; 000 Eqs 13, 15; 003 Eqs 30-33): σ, its
gradient, the constraint in another frame, the one-tick prediction, the Hessian, distances and
the mesh on σ = 0."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.control.orientation import rotation_from_angles
from hrc_drake.control.superellipsoid import (
    superellipsoid_constraint,
    superellipsoid_distance_outside,
    superellipsoid_gradient,
    superellipsoid_hessian_diagonal,
    superellipsoid_mesh,
    superellipsoid_next_tick,
    superellipsoid_ray_distance,
    superellipsoid_sigma,
)


RNG = np.random.default_rng(7)


def test_superellipsoid_values():
    c = np.array([0.1, -0.2, 0.3])
    W, H, M, m = 0.4, 0.3, 0.2, 4.0
    assert superellipsoid_sigma(c, c, W, H, M, m) == -1.0
    for axis, a in enumerate((W, H, M)):
        e = np.zeros(3)
        e[axis] = a
        assert abs(superellipsoid_sigma(c + e, c, W, H, M, m)) < 1e-12
        assert abs(superellipsoid_sigma(c - e, c, W, H, M, m)) < 1e-12
        assert superellipsoid_sigma(c + 1.01 * e, c, W, H, M, m) > 0.0
        assert superellipsoid_sigma(c + 0.99 * e, c, W, H, M, m) < 0.0
    # m = 2 is the ellipsoid
    p = np.array([0.3, 0.1, -0.05])
    assert np.isclose(
        superellipsoid_sigma(p, np.zeros(3), W, H, M, 2.0), -1 + (0.3 / W) ** 2 + (0.1 / H) ** 2 + (0.05 / M) ** 2
    )


@pytest.mark.parametrize("m", [2.0, 2.5, 4.0, 8.0])
def test_superellipsoid_gradient_against_finite_differences(m, _fd_gradient):
    c = np.array([0.5, 0.0, -0.1])
    W, H, M = 0.6, 0.35, 0.25
    for _ in range(30):
        p = c + RNG.uniform(-1.2, 1.2, 3) * [W, H, M]
        g = superellipsoid_gradient(p, c, W, H, M, m)
        g_fd = _fd_gradient(lambda x: superellipsoid_sigma(x, c, W, H, M, m), p)
        np.testing.assert_allclose(g, g_fd, rtol=1e-6, atol=1e-7)


def test_superellipsoid_constraint_in_another_frame(_fd_gradient):
    W, H, M, m = 0.5, 0.4, 0.3, 4.0
    for _ in range(20):
        R_BF = rotation_from_angles(*RNG.uniform(-np.pi, np.pi, 3))
        c_F = RNG.uniform(-1, 1, 3)
        p_F = c_F + R_BF.T @ (RNG.uniform(-1.1, 1.1, 3) * [W, H, M])
        sigma, g_F = superellipsoid_constraint(p_F, c_F, R_BF, W, H, M, m)
        assert np.isclose(sigma, superellipsoid_sigma(R_BF @ (p_F - c_F), np.zeros(3), W, H, M, m))
        g_fd = _fd_gradient(lambda x: superellipsoid_constraint(x, c_F, R_BF, W, H, M, m)[0], p_F)
        np.testing.assert_allclose(g_F, g_fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("args", [(0.0, 1, 1, 4), (1, -1, 1, 4), (1, 1, 1, 1.0), (1, 1, np.nan, 4)])
def test_superellipsoid_rejects_bad_parameters(args):
    with pytest.raises(ValueError):
        superellipsoid_sigma(np.zeros(3), np.zeros(3), *args)


@pytest.fixture(scope="session", name="_phi_next_exact")
def phi_next_exact_factory(T_S, AXES, M_EXP):
    def _phi_next_exact(p, v, a0, acc, K, R=np.eye(3), c=np.zeros(3)):
        v1 = v + T_S * (a0 + acc)
        p1 = p + T_S * v1
        s, g = superellipsoid_constraint(p1, c, R, *AXES, M_EXP)
        return s + K * g @ v1

    return _phi_next_exact


def test_next_tick_prediction_is_exact_at_zero_command_and_first_order_in_it(M_EXP, K_B1, T_S, AXES, _phi_next_exact):
    rng = np.random.default_rng(3)
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    for _ in range(20):
        p = rng.uniform(-0.25, 0.25, 3)
        v = rng.normal(scale=0.3, size=3)
        a0 = rng.normal(scale=0.2, size=3)
        f, l = superellipsoid_next_tick(p, v, a0, np.zeros(3), R, *AXES, M_EXP, K_B1, T_S)
        assert f == pytest.approx(_phi_next_exact(p, v, a0, np.zeros(3), K_B1, R), rel=1e-12, abs=1e-12)
        h = 1e-4
        for e in np.eye(3):
            fd = (_phi_next_exact(p, v, a0, h * e, K_B1, R) - _phi_next_exact(p, v, a0, -h * e, K_B1, R)) / (2 * h)
            assert T_S * (l @ e) == pytest.approx(fd, rel=1e-6, abs=1e-10)


def test_hessian_diagonal_matches_finite_differences_of_the_gradient(M_EXP, AXES):
    p = np.array([0.13, -0.2, 0.3])
    h = 1e-6
    Hd = superellipsoid_hessian_diagonal(p, np.zeros(3), *AXES, M_EXP)
    for i in range(3):
        e = np.eye(3)[i] * h
        fd = (superellipsoid_gradient(p + e, np.zeros(3), *AXES, M_EXP)
              - superellipsoid_gradient(p - e, np.zeros(3), *AXES, M_EXP)) / (2 * h)
        assert fd[i] == pytest.approx(Hd[i], rel=1e-6)
        assert np.allclose(np.delete(fd, i), 0.0, atol=1e-6)


def test_distance_outside_is_the_euclidean_distance_to_the_region(M_EXP, AXES):
    c = np.array([0.1, -0.05, 0.2])
    P = c + np.array([[0.21, 0.0, 0.0], [0.0, 0.0, -0.36], [0.1, 0.0, 0.0], [0.3, 0.3, 0.3]])
    d = superellipsoid_distance_outside(P, c, *AXES, M_EXP)
    assert d[0] == pytest.approx(0.01, abs=1e-12) and d[1] == pytest.approx(0.01, abs=1e-12)
    assert d[2] == 0.0
    # brute force: the nearest of many surface points
    rng = np.random.default_rng(0)
    u = rng.normal(size=(300_000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    rho = np.sum(np.abs(u / np.array(AXES)) ** M_EXP, axis=1) ** (1 / M_EXP)
    S = c + u / rho[:, None]
    assert superellipsoid_sigma(S[0], c, *AXES, M_EXP) == pytest.approx(0.0, abs=1e-12)
    brute = np.min(np.linalg.norm(S - P[3], axis=1))
    assert d[3] == pytest.approx(brute, abs=2e-4) and d[3] <= brute + 1e-12


def test_ray_distance_reaches_the_surface(M_EXP, AXES):
    c = np.array([0.1, -0.05, 0.2])
    assert superellipsoid_ray_distance(c + [0.1, 0, 0], [1, 0, 0], c, *AXES, M_EXP) == pytest.approx(0.1, abs=1e-12)
    assert superellipsoid_ray_distance(c, [0, 0, -2.0], c, *AXES, M_EXP) == pytest.approx(0.35, abs=1e-12)
    p, e = c + np.array([0.05, 0.1, -0.1]), np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)
    s = superellipsoid_ray_distance(p, e, c, *AXES, M_EXP)
    assert superellipsoid_sigma(p + s * e, c, *AXES, M_EXP) == pytest.approx(0.0, abs=1e-9)
    assert superellipsoid_ray_distance(c + [0.3, 0, 0], [1, 0, 0], c, *AXES, M_EXP) == 0.0   # outside


def test_superellipsoid_mesh_lies_on_sigma_zero():
    c = np.array([0.1, -0.2, 0.05])
    X, Y, Z = superellipsoid_mesh(c, 0.2, 0.25, 0.35, 4.0)
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    sig = [superellipsoid_sigma(p, c, 0.2, 0.25, 0.35, 4.0) for p in P]
    np.testing.assert_allclose(sig, 0.0, atol=1e-12)
