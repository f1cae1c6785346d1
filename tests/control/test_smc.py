"""SMC laws (001 Eqs 10-24, 40; 000 Eqs 9, 19, 22, 23) on a discrete-time toy double integrator.

Toy plant: q̈ = u + d(t), with u = q̈_c from the task-priority solver, computed at the controller
period T_s and held (zero-order hold) while the plant is integrated exactly on a finer grid, and
a bounded unmeasured disturbance d (001 Eq 4's d_c).

Chattering band, and the factor 2 allowed: 001 Eq 24 gives Δφ = T_s u+ diag(W), the change of φ
that the switching action alone produces in one period. With a drift L_f φ the change in one
period is T_s (L_f φ ∓ W u+); the existence conditions 001 Eq 11 / Eq 14 (u+ > |L_f φ| / W) make
that at most 2 T_s W u+ and keep φ monotone within a period, so once φ has crossed zero it stays
within ±2 Δφ (for the one-side law: φ <= 2 Δφ). The tests pick u+ satisfying Eq 11 / Eq 14 along
the whole trajectory and assert |φ| <= 2 Δφ after the reaching time, and that the reaching time
obeys the Lyapunov bound |φ(0)| / (W u+ - sup |L_f φ|) of the proofs (001 Eq 21), plus one period.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import pytest

from hrc_drake.control.smc import (
    admittance_rhs,
    chattering_band,
    equality_smc,
    home_configuration_rhs,
    hybrid_tracking_rhs,
    modified_constraint,
    one_side_smc,
    speed_reduction_rhs,
    teleoperation_rhs,
)
from hrc_drake.control.switching import positive_saturation, saturation, sign
from hrc_drake.control.task_priority import solve_task_priority

T_S = 0.01  # s, the 000 controller period
SUBSTEPS = 10


@dataclass
class Trace:
    t: np.ndarray  # (N,) fine-grid times
    q: np.ndarray  # (N, k)
    v: np.ndarray  # (N, k)
    u: np.ndarray  # (N, k) held command
    d: np.ndarray  # (N, k) disturbance


def simulate(
    controller: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    q0: np.ndarray,
    v0: np.ndarray,
    disturbance: Callable[[float], np.ndarray],
    duration: float,
) -> Trace:
    """Double integrator q̈ = u + d, u held over T_s, exact integration on T_s / SUBSTEPS."""
    q, v = np.array(q0, float), np.array(v0, float)
    h = T_S / SUBSTEPS
    ts, qs, vs, us, ds = [], [], [], [], []
    t = 0.0
    for _ in range(int(round(duration / T_S))):
        u = np.asarray(controller(t, q.copy(), v.copy()), float)
        for _ in range(SUBSTEPS):
            d = np.asarray(disturbance(t), float)
            ts.append(t), qs.append(q.copy()), vs.append(v.copy()), us.append(u), ds.append(d)
            a = u + d
            q = q + h * v + 0.5 * h * h * a
            v = v + h * a
            t += h
    return Trace(np.array(ts), np.array(qs), np.array(vs), np.array(us), np.array(ds))


def bounded_disturbance(D: float, k: int = 1) -> Callable[[float], np.ndarray]:
    w = np.array([3.0, 5.3, 7.1])[:k]
    return lambda t: D * np.sin(w * t + 0.4)


def reaching_index(phi: np.ndarray, band: float) -> int:
    inside = np.flatnonzero(np.abs(phi) <= band)
    assert inside.size, "never reached the manifold"
    return int(inside[0])


# ------------------------------------------------------------------ basic algebra of the laws


def test_laws_match_their_equations():
    phi = np.array([0.3, -0.2, 0.0])
    W = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(equality_smc(phi, W, 4.0), [-4.0, 8.0, 0.0])
    np.testing.assert_allclose(equality_smc(phi, np.diag(W), 4.0), [-4.0, 8.0, 0.0])
    np.testing.assert_allclose(equality_smc(phi, 2.0, 4.0), [-8.0, 8.0, 0.0])
    Lg = np.arange(9.0).reshape(3, 3)
    A, b = one_side_smc(phi, Lg, W, 4.0)
    np.testing.assert_allclose(A, np.diag([1.0, 0.0, 0.0]) @ Lg)  # pos(0) = 0 (000 footnote 2)
    np.testing.assert_allclose(b, [-4.0, 0.0, 0.0])
    np.testing.assert_allclose(modified_constraint([1.0, 2.0], [0.5, -1.0], [0.2, 0.1]), [1.1, 1.9])
    np.testing.assert_allclose(modified_constraint(1.0, -2.0, 0.5), [0.0])
    np.testing.assert_allclose(chattering_band(0.01, 5.0, W), [0.05, 0.1, 0.15])
    np.testing.assert_allclose(chattering_band(0.01, 5.0, 2.0, size=2), [0.1, 0.1])
    e, e_dot = np.array([0.1, -0.2]), np.array([-0.3, 0.1])
    Kp, Kd = 4.0, 2.0
    np.testing.assert_allclose(
        hybrid_tracking_rhs([1.0, 2.0], e, e_dot, Kp, Kd, 0.5),
        np.array([1.0, 2.0]) + Kd * e_dot + Kp * e + np.sign(e_dot + Kp / Kd * e) * 0.5,
    )
    assert teleoperation_rhs is hybrid_tracking_rhs
    F, C, v = np.array([10.0, -5, 0, 1, 0, 0]), np.array([50.0, 50, 50, 2, 2, 2]), np.array([0.1, 0, 0, 1, 0, 0])
    np.testing.assert_allclose(admittance_rhs(F, C, v, 3.0), F - C * v - np.sign(C * v - F) * 3.0)
    pd = np.array([0.2, -0.1, 0.0])
    np.testing.assert_allclose(speed_reduction_rhs(pd, 2.0, 0.5), -2.0 * pd - np.sign(pd) * 0.5)
    np.testing.assert_allclose(
        home_configuration_rhs([0.1, 0.2], [1.0, -1.0], [0.0, 0.0], 4.0, [2.0, 3.0]), [-2.4, 2.2]
    )


def test_gain_shape_errors():
    with pytest.raises(ValueError):
        equality_smc([1.0, 2.0], np.ones(3), 1.0)
    with pytest.raises(ValueError):
        equality_smc([1.0, 2.0], np.array([[1.0, 0.1], [0.0, 1.0]]), 1.0)  # not diagonal
    with pytest.raises(ValueError):
        one_side_smc([1.0, 2.0], np.ones((3, 4)), 1.0, 1.0)
    with pytest.raises(ValueError):  # NaN must not read as "inactive"
        one_side_smc([np.nan, -1.0], np.ones((2, 4)), 1.0, 1.0)


def test_one_side_smc_is_zero_inside_allowed_region():
    rng = np.random.default_rng(0)
    for _ in range(50):
        phi = -rng.uniform(0.0, 1.0, 4)  # all inside (phi <= 0)
        A, b = one_side_smc(phi, rng.standard_normal((4, 7)), rng.uniform(0.5, 2, 4), 3.0)
        assert not A.any() and not b.any()
        # such a level leaves the solution of the other levels untouched
        A3, b3 = rng.standard_normal((6, 7)), rng.standard_normal(6)
        res = solve_task_priority([(A, b), (A3, b3)], 7)
        np.testing.assert_allclose(res.qdd, solve_task_priority([(A3, b3)], 7).qdd, atol=1e-12)
        assert res.ranks[0] == 0


# ------------------------------------------------------------------ conventional SMC (001 Thm 3.1)


def _equality_run(switch=sign, duration=4.0):
    """sigma = q - q_ref, phi = sigma + K sigma_dot = 0 (001 Eqs 9, 10, 22)."""
    K, W, u_plus, D = 0.2, 1.0, 3.0, 0.5
    q_ref = 0.0

    def controller(t, q, v):
        phi = modified_constraint(q - q_ref, v, K)
        A = np.array([[K]])  # L_g phi = K d sigma / d q
        b = equality_smc(phi, W, u_plus, switch)
        return solve_task_priority([(A, b)], 1).qdd

    tr = simulate(controller, [0.3], [0.0], bounded_disturbance(D), duration)
    phi = tr.q[:, 0] - q_ref + K * tr.v[:, 0]
    Lf = tr.v[:, 0] + K * tr.d[:, 0]  # L_f phi = d phi/d q q̇ + d phi/d q̇ d (001 Eq 27)
    return tr, phi, Lf, K, W, u_plus


def test_equality_smc_reaches_manifold_in_finite_time_and_stays_in_band():
    tr, phi, Lf, K, W, u_plus = _equality_run()
    assert np.abs(Lf).max() < W * u_plus  # existence condition 001 Eq 11 holds on the whole run
    band = float(chattering_band(T_S, u_plus, W)[0])
    k = reaching_index(phi, band)
    t_bound = abs(phi[0]) / (W * u_plus - np.abs(Lf[:k + 1]).max()) + T_S
    assert tr.t[k] <= t_bound
    assert np.abs(phi[k:]).max() <= 2.0 * band
    # the discrete sign law does chatter at the scale of Eq 24 (it is not trivially zero)
    assert np.abs(phi[k:]).max() >= 0.3 * band
    # on the manifold the original constraint sigma decays: |q - q_ref| -> within K-filtered band
    assert np.abs(tr.q[-SUBSTEPS * 50:, 0]).max() <= 2.0 * band * 1.05


def test_boundary_layer_switching_plugs_in_and_reduces_chattering():
    _, phi_sign, _, K, W, u_plus = _equality_run()
    band = float(chattering_band(T_S, u_plus, W)[0])
    tr, phi_sat, _, _, _, _ = _equality_run(switch=saturation(2.0 * band))
    late = slice(len(phi_sat) // 2, None)
    assert np.abs(phi_sat[late]).max() <= 2.0 * band
    assert np.abs(phi_sat[late]).max() < 0.5 * np.abs(phi_sign[late]).max()
    # the commanded acceleration no longer switches between ±W u+/K every period
    u = tr.u[late, 0]
    assert np.abs(np.diff(u)).max() < 0.5 * 2 * W * u_plus / K


# ------------------------------------------------------------------ one-side SMC (001 Thm 3.2)


def _one_side_run(q_max, target, K, activation=None, duration=6.0):
    k = len(q_max)
    W, u_plus, D = 1.0, 3.0, 0.5
    kp, kd = 4.0, 4.0
    levels_log: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def controller(t, q, v):
        phi = modified_constraint(q - q_max, v, K)  # phi_in = sigma + K sigma_dot <= 0 (001 Eq 23)
        Lg = np.diag(np.full(k, K))
        kwargs = {} if activation is None else {"activation": activation}
        A1, b1 = one_side_smc(phi, Lg, W, u_plus, **kwargs)
        levels_log.append((phi, A1, b1))
        A2, b2 = np.eye(k), kp * (target - q) - kd * v  # lower priority: a tracker pushing outwards
        return solve_task_priority([(A1, b1), (A2, b2)], k).qdd

    tr = simulate(controller, np.zeros(k), np.zeros(k), bounded_disturbance(D, k), duration)
    phi = tr.q - q_max + K * tr.v
    return tr, phi, levels_log, W, u_plus


@pytest.mark.parametrize("q_max,target", [([0.5], [1.0]), ([0.5, 0.4], [1.0, 1.2])])
def test_one_side_smc_keeps_constraint_within_band(q_max, target):
    q_max, target, K = np.array(q_max), np.array(target), 0.2
    tr, phi, log, W, u_plus = _one_side_run(q_max, target, K)
    band = float(chattering_band(T_S, u_plus, W)[0])
    # inside the allowed region the level is the trivial 0 = 0 and the tracker moves freely
    inactive = [(A, b) for p, A, b in log if np.all(p <= 0.0)]
    assert len(inactive) > 10
    assert all(not A.any() and not b.any() for A, b in inactive)
    assert np.all(tr.q[: SUBSTEPS * 20] < q_max)  # tracker moving freely at first
    # the tracker alone would overshoot the limit; with Level 1 phi never exceeds the band
    for i in range(len(q_max)):
        active = np.flatnonzero(phi[:, i] > 0.0)
        assert active.size, "constraint never became active"
        assert phi[:, i].max() <= 2.0 * band
        # the original constraint sigma = q - q_max (first-order filtered phi) also stays within it
        assert (tr.q[:, i] - q_max[i]).max() <= 2.0 * band
        # and the tool is held at the boundary, not pushed back (sliding on phi = 0)
        assert tr.q[-1, i] > q_max[i] - 2.0 * band


def test_one_side_smc_with_positive_saturation():
    q_max, target, K = np.array([0.5]), np.array([1.0]), 0.2
    band = float(chattering_band(T_S, 3.0, 1.0)[0])
    tr, phi, log, W, u_plus = _one_side_run(q_max, target, K, activation=positive_saturation(2 * band))
    assert all(not A.any() and not b.any() for p, A, b in log if np.all(p <= 0.0))
    assert phi[:, 0].max() <= 2.0 * band
    late = slice(len(phi) // 2, None)
    assert np.abs(np.diff(tr.u[late, 0])).max() < 2 * W * u_plus / K * 0.5


# ------------------------------------------------------------------ hybrid laws (000 Eqs 19, 22, 23; 001 Eq 40)


def test_hybrid_tracking_reaches_sliding_manifold_and_tracks():
    """J q̈_c = p̈_ref + Kd ė + Kp e + sign(ė + Kp/Kd e) u+ with J = I and an unknown drift
    (standing in for -J̇ q̇ and d_c); manifold s = ė + (Kp/Kd) e = 0, switching weight 1."""
    Kp, Kd, u_plus, D = 4.0, 4.0, 1.0, 0.3
    ref = lambda t: np.array([0.1 * np.sin(t), 0.05 * np.cos(2 * t)])
    ref_d = lambda t: np.array([0.1 * np.cos(t), -0.1 * np.sin(2 * t)])
    ref_dd = lambda t: np.array([-0.1 * np.sin(t), -0.2 * np.cos(2 * t)])

    def controller(t, q, v):
        e, e_dot = ref(t) - q, ref_d(t) - v
        b = hybrid_tracking_rhs(ref_dd(t), e, e_dot, Kp, Kd, u_plus)
        return solve_task_priority([(np.eye(2), b)], 2).qdd

    tr = simulate(controller, [0.2, -0.1], [0.0, 0.0], bounded_disturbance(D, 2), 8.0)
    e = np.array([ref(t) for t in tr.t]) - tr.q
    e_dot = np.array([ref_d(t) for t in tr.t]) - tr.v
    s = e_dot + Kp / Kd * e
    band = float(chattering_band(T_S, u_plus, 1.0)[0])
    # existence: u+ > |(Kp/Kd) ė + d| (drift of s besides the stabilising -Kd s)
    assert np.abs(Kp / Kd * e_dot + tr.d).max() < u_plus
    for i in range(2):
        k = reaching_index(s[:, i], band)
        assert tr.t[k] <= abs(s[0, i]) / (u_plus - np.abs(Kp / Kd * e_dot[:, i] + tr.d[:, i]).max()) + T_S
        assert np.abs(s[k:, i]).max() <= 2.0 * band
    # on the manifold e decays with rate Kp/Kd to within the band
    assert np.abs(e[-SUBSTEPS * 100:]).max() <= 2.0 * band * Kd / Kp


def test_admittance_law_tracks_force_over_damping():
    """M J_n q̈_c = F - C v - sign(C v - F) u+ with J_n = I: manifold C v = F, weight C/M."""
    M, C, u_plus, D = 5.0, 50.0, 5.0, 0.3
    F = lambda t: np.array([10.0 * np.sin(0.5 * t)])

    def controller(t, q, v):
        b = admittance_rhs(F(t), C, v, u_plus)
        return solve_task_priority([(np.array([[M]]), b)], 1).qdd

    tr = simulate(controller, [0.0], [0.3], bounded_disturbance(D), 6.0)
    s = C * tr.v[:, 0] - np.array([F(t)[0] for t in tr.t])
    band = float(chattering_band(T_S, u_plus, C / M)[0])
    # existence: u+ > M |d| + (M / C) |F_dot|
    assert M * D + M / C * 5.0 < u_plus
    k = reaching_index(s, band)
    assert np.abs(s[k:]).max() <= 2.0 * band
    assert tr.t[k] <= abs(s[0]) / (C / M * u_plus - C * D - 5.0) + T_S


def test_speed_reduction_law_stops_the_tool():
    """J q̈_c = -K_v ṗ - sign(ṗ) u+ (001 Eq 40), J = I: manifold ṗ = 0, weight 1."""
    K_v, u_plus, D = 2.0, 1.0, 0.4

    def controller(t, q, v):
        return solve_task_priority([(np.eye(3), speed_reduction_rhs(v, K_v, u_plus))], 3).qdd

    tr = simulate(controller, np.zeros(3), [0.5, -0.3, 0.1], bounded_disturbance(D, 3), 3.0)
    band = float(chattering_band(T_S, u_plus, 1.0)[0])
    for i in range(3):
        k = reaching_index(tr.v[:, i], band)
        assert tr.t[k] <= abs(tr.v[0, i]) / (u_plus - D) + T_S
        assert np.abs(tr.v[k:, i]).max() <= 2.0 * band


def test_home_configuration_law_converges():
    def controller(t, q, v):
        return solve_task_priority([(np.eye(2), home_configuration_rhs(q, v, [0.3, -0.2], 4.0, 4.0))], 2).qdd

    tr = simulate(controller, [0.0, 0.0], [0.0, 0.0], lambda t: np.zeros(2), 6.0)
    np.testing.assert_allclose(tr.q[-1], [0.3, -0.2], atol=1e-3)
