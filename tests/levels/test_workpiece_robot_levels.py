"""The three constraint / teleoperation levels of the Workpiece Robot, 003_add137451ab957de.txt
§4.5.1-4.5.3 (Eqs 30-43), each alone on a synthetic Kinematics: FixValue the inputs, Eval the
outputs against the equations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hrc_drake.control.orientation import rot_x, rot_z, rotation_from_angles
from hrc_drake.control.orientation_limits import (orientation_next_tick, orientation_phi,
                                                  orientation_selector, orientation_sigma,
                                                  wrap_deviation)
from hrc_drake.control.smc import hybrid_tracking_rhs
from hrc_drake.control.superellipsoid import superellipsoid_hessian_diagonal
from hrc_drake.control.switching import SwitchingConfig, make_switching
from hrc_drake.levels.orientation_limits import OrientationLimitsLevel
from hrc_drake.levels.pose_teleoperation import PoseTeleoperationLevel
from hrc_drake.levels.workspace_boundary import WorkspaceBoundaryLevel
from hrc_drake.systems.controller.types import Kinematics

N = 7                                   # KUKA LBR iiwa (003 §6.1)
T_W = 0.005                             # 003 §6.2: 200 Hz
# 003 §6.2 Level 1 (K_w1, u_w1⁺, m), with three different semi-axes so that a W/H/M mix-up shows.
AXES = dict(W=0.06, H=0.08, M=0.10, m=4.0)
CENTER = np.array([0.5, 0.1, 0.4])
R_WB = rot_z(0.3) @ rot_x(0.2)
L1 = dict(K_w1=1.0, u_w1_plus=4.0)
# 003 §6.2 Level 2 (K_w2, u_w2⁺, 15° limits); W_w2 ≠ I to see each weight in its row.
MAX = math.radians(15.0)
L2 = dict(angles_mid=np.zeros(3), angles_max=np.full(3, MAX), K_w2=np.array([0.5, 0.5, 2.0]),
          W_w2=np.array([1.0, 2.0, 3.0]), u_w2_plus=1.0)
# 003 §6.2 Level 3.
L3 = dict(K_v=1.5, K_p=1.0, u_plus=0.001)


def kinematics(seed: int = 0, p=None, qd_scale: float = 0.1, valid: bool = True) -> Kinematics:
    """Random full-rank J (6, N), q̇, ṗ = J q̇ and a free acceleration a_bias_W; R_WN = I."""
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, N))
    qd = qd_scale * rng.normal(size=N)
    p = np.array([0.5, 0.1, 0.4, 0.02, -0.03, 0.04]) if p is None else np.asarray(p, float)
    return Kinematics(q=rng.normal(size=N), qd=qd, p=p, pd=J @ qd, J=J,
                      J_n=rng.normal(size=(6, N)), R_WT=rotation_from_angles(*p[3:]),
                      p_WT=p[:3].copy(), valid=valid, a_bias_W=rng.normal(scale=0.2, size=3))


def at_boundary_point(p_b, seed=0, qd_scale=0.1) -> Kinematics:
    """Kinematics with the tool point at p_b in the boundary frame."""
    p_W = CENTER + R_WB @ np.asarray(p_b, float)
    return kinematics(seed, p=np.concatenate([p_W, [0.0, 0.0, 0.0]]), qd_scale=qd_scale)


def evaluate(level, kin, ctx=None, **inputs):
    ctx = level.CreateDefaultContext() if ctx is None else ctx
    level.get_input_port(0).FixValue(ctx, kin)
    for name, v in inputs.items():
        level.GetInputPort(name).FixValue(ctx, np.asarray(v, float))
    return ctx, level.eval_result(ctx)


def tick(level, ctx):
    """Applies the level's periodic update (its discrete state at the next tick)."""
    ctx.SetDiscreteState(0, level.eval_result(ctx).x_next)


def sigma_w1(p_W):
    """Eq 30-31 written out."""
    x, y, z = R_WB.T @ (np.asarray(p_W, float) - CENTER)
    m = AXES["m"]
    return -1.0 + abs(x / AXES["W"]) ** m + abs(y / AXES["H"]) ** m + abs(z / AXES["M"]) ** m


def grad_fd(f, x, h=1e-6):
    x = np.asarray(x, float)
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        cols.append((np.atleast_1d(f(x + e)) - np.atleast_1d(f(x - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def wr1(activation="paper", T_s=T_W, **kw):
    return WorkspaceBoundaryLevel(N, T_s, CENTER, R_WB, **AXES, **L1, activation=activation, **kw)


# --- Level 1: workspace boundary ---------------------------------------------------------------
def test_wr1_sigma_phi_p_b_are_eqs_30_to_32_and_inside_is_0_eq_0():
    p_b = np.array([0.02, -0.03, 0.05])
    kin = at_boundary_point(p_b, seed=1)
    m = AXES["m"]
    sigma = -1 + (0.02 / 0.06) ** m + (0.03 / 0.08) ** m + (0.05 / 0.10) ** m   # M on z
    C = m * np.sign(p_b) * np.abs(p_b) ** (m - 1) / np.array([0.06, 0.08, 0.10]) ** m
    H_w1 = np.concatenate([C @ R_WB.T, np.zeros(3)])                            # Eq 33
    phi = sigma + L1["K_w1"] * H_w1 @ kin.J @ kin.qd                            # Eq 32
    assert phi < 0.0
    for activation in ("paper", "predictive"):
        lvl = wr1(activation)
        ctx, r = evaluate(lvl, kin)
        np.testing.assert_allclose(lvl.GetOutputPort("p_b").Eval(ctx), p_b, atol=1e-12)
        assert lvl.GetOutputPort("sigma").Eval(ctx)[0] == pytest.approx(sigma, abs=1e-12)
        assert lvl.GetOutputPort("phi").Eval(ctx)[0] == pytest.approx(phi, abs=1e-12)
        assert lvl.GetOutputPort("active").Eval(ctx)[0] == 0.0
        assert lvl.GetOutputPort("hold").Eval(ctx)[0] == 0.0
        task = lvl.GetOutputPort("task").Eval(ctx)
        assert task.A.shape == (1, N) and not task.A.any() and not task.b.any()   # 0 = 0
        assert (task.one_side is not None) == (activation == "predictive")


def test_wr1_paper_outside_is_eq_35_with_H_w1_the_gradient_of_sigma():
    kin = at_boundary_point([0.065, 0.01, -0.02], seed=2, qd_scale=1e-3)
    _, r = evaluate(wr1("paper"), kin)
    assert r.outputs["sigma"][0] > 0.0 and r.outputs["phi"][0] > 0.0
    assert r.outputs["active"][0] == 1.0
    g_fd = grad_fd(sigma_w1, kin.p_WT)[0]                       # ∂σ/∂p_W, H_w1 = [g 0]
    np.testing.assert_allclose(r.task.A[0], L1["K_w1"] * g_fd @ kin.J[:3], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(r.task.b, [-L1["u_w1_plus"]])


def test_wr1_predictive_row_predicts_a_double_integrator_tick_to_second_order():
    p_b = np.array([0.05, -0.04, 0.06])
    kin = at_boundary_point(p_b, seed=3)
    qdd = np.random.default_rng(4).normal(scale=2.0, size=N)
    J_v, K = kin.J[:3], L1["K_w1"]
    a = J_v @ qdd
    errors = []
    for T in (0.004, 0.002, 0.001):
        _, r = evaluate(wr1("predictive", T_s=T), kin)
        rows = r.task.one_side
        v1 = J_v @ kin.qd + T * (kin.a_bias_W + a)              # Table 1 lines 25-26
        p1 = kin.p_WT + T * v1
        phi1 = sigma_w1(p1) + K * grad_fd(sigma_w1, p1)[0] @ v1
        err = abs(rows.predicted(qdd)[0] - phi1)
        Hd = superellipsoid_hessian_diagonal(R_WB.T @ (p1 - CENTER), np.zeros(3), **AXES)
        assert err <= 2.0 * (0.5 * T + K) * T**3 * Hd.max() * float(a @ a) + 1e-8
        errors.append(err)
    assert errors[0] > 1e-6                                     # the test is not vacuous
    assert errors[0] / errors[1] > 6.0 and errors[1] / errors[2] > 6.0   # O(T³)


def test_wr1_predictive_violated_row_is_brought_back_at_u_plus():
    kin = at_boundary_point([0.062, 0.0, 0.0], seed=5, qd_scale=1e-3)
    _, r = evaluate(wr1("predictive"), kin)
    phi = r.outputs["phi"][0]
    assert phi > 0.0 and r.outputs["active"][0] == 1.0
    v1 = kin.J[:3] @ kin.qd + T_W * kin.a_bias_W
    p1 = kin.p_WT + T_W * v1
    phi_free = sigma_w1(p1) + L1["K_w1"] * grad_fd(sigma_w1, p1)[0] @ v1
    target = max(phi - T_W * L1["u_w1_plus"], 0.0)              # rule P2
    assert r.task.b[0] == pytest.approx((target - phi_free) / T_W, rel=1e-6)
    np.testing.assert_allclose(r.task.A, r.task.one_side.L)


def test_wr1_one_side_switching_replaces_pos_and_memory_restarts_on_hold():
    width = 0.5
    kin = at_boundary_point([0.0605, 0.0, 0.0], seed=6, qd_scale=1e-4)
    lvl = wr1("paper", switching=make_switching(SwitchingConfig(name="sat", width=width),
                                                one_side=True))
    _, r = evaluate(lvl, kin)
    phi = r.outputs["phi"][0]
    assert 0.0 < phi < width
    assert r.task.b[0] == pytest.approx(-phi / width * L1["u_w1_plus"])
    assert r.task.A.any()
    # Predictive: the violated row is brought back at the rate s(φ) u⁺ instead of u⁺.
    sat = make_switching(SwitchingConfig(name="sat", width=width), one_side=True)
    _, r = evaluate(wr1("predictive", switching=sat), kin)
    rows = r.task.one_side
    target = max(phi - T_W * phi / width * L1["u_w1_plus"], 0.0)
    assert r.task.b[0] == pytest.approx((target - rows.phi_free[0]) / T_W)
    st = wr1("paper", switching=make_switching(SwitchingConfig(name="super_twisting", k1=1.0,
                                                               k2=1.0), one_side=True))
    ctx, r = evaluate(st, kin)
    assert r.x_next.shape == (1,) and r.x_next[0] != 0.0
    tick(st, ctx)
    _, r = evaluate(st, kinematics(valid=False), ctx)
    assert r.hold == 1.0 and r.x_next[0] == 0.0
    with pytest.raises(ValueError, match="one-side"):
        wr1(switching=make_switching())


@pytest.mark.parametrize("activation", ["paper", "predictive"])
@pytest.mark.parametrize("bad", ["invalid", "nan_J", "nan_bias"])
def test_wr1_holds_on_unusable_kinematics(activation, bad):
    kin = at_boundary_point([0.07, 0.0, 0.0], seed=7)
    if bad == "invalid":
        kin.valid = False
    elif bad == "nan_J":
        kin.J = kin.J.copy()
        kin.J[2, 3] = np.nan
    else:
        kin.a_bias_W = np.array([np.nan, 0.0, 0.0])
    lvl = wr1(activation)
    ctx, r = evaluate(lvl, kin)
    expect_hold = not (bad == "nan_bias" and activation == "paper")
    assert lvl.GetOutputPort("hold").Eval(ctx)[0] == float(expect_hold)
    task = lvl.GetOutputPort("task").Eval(ctx)
    assert np.all(np.isfinite(task.A)) and np.all(np.isfinite(task.b))
    if expect_hold:
        assert lvl.GetOutputPort("active").Eval(ctx)[0] == 0.0
        assert lvl.GetOutputPort("sigma").Eval(ctx)[0] == pytest.approx(sigma_w1(kin.p_WT))


def test_wr1_rejects_bad_parameters():
    with pytest.raises(ValueError, match="R_WB"):
        WorkspaceBoundaryLevel(N, T_W, CENTER, 2.0 * np.eye(3), **AXES, **L1)
    with pytest.raises(ValueError, match="m must"):
        WorkspaceBoundaryLevel(N, T_W, CENTER, R_WB, 0.06, 0.06, 0.06, 1.0, **L1)
    with pytest.raises(ValueError, match="activation"):
        wr1("sometimes")


# --- Level 2: orientation limits ---------------------------------------------------------------
def test_orientation_limits_math_is_eqs_36_to_40_with_wrapped_deviations():
    mid, mx, K = np.array([0.1, -0.2, 3.0]), np.array([0.2, 0.3, 0.25]), np.array([0.5, 0.5, 2.0])
    th = np.array([0.35, -0.25, -3.1])      # γ crosses ±π: −3.1 − 3.0 ≡ 2π − 6.1 = 0.1832
    d = np.array([0.25, -0.05, 2 * np.pi - 6.1])
    np.testing.assert_allclose(wrap_deviation(th, mid), d, atol=1e-12)
    np.testing.assert_allclose(orientation_sigma(th, mid, mx), np.abs(d) - mx, atol=1e-12)
    H = orientation_selector(th, mid)
    expected_H = np.zeros((3, 6))
    expected_H[[0, 1, 2], [3, 4, 5]] = [1.0, -1.0, 1.0]
    np.testing.assert_array_equal(H, expected_H)
    p = np.concatenate([[0.4, 0.0, 0.3], th])
    H_fd = grad_fd(lambda x: orientation_sigma(x[3:], mid, mx), p)     # ∂σ/∂p (3, 6)
    np.testing.assert_allclose(H, H_fd, atol=1e-8)
    pd = np.array([0.1, 0.2, 0.3, -0.4, 0.5, -0.6])
    np.testing.assert_allclose(orientation_phi(th, pd, mid, mx, K),
                               np.abs(d) - mx + K * np.array([-0.4, -0.5, -0.6]), atol=1e-12)
    # Range (−π, π]: a deviation of exactly π is +π.
    assert wrap_deviation([np.pi], [0.0])[0] == pytest.approx(np.pi)
    assert wrap_deviation([-np.pi], [0.0])[0] == pytest.approx(np.pi)


def test_orientation_next_tick_is_the_double_integrator_tick():
    mid, mx, K, T = np.zeros(3), np.full(3, MAX), np.array([0.5, 0.5, 2.0]), T_W
    kin = kinematics(8, p=[0.5, 0.1, 0.4, 0.25, -0.2, 0.1])
    qdd = np.random.default_rng(9).normal(scale=3.0, size=N)
    phi_free, l_H = orientation_next_tick(kin.p[3:], kin.pd, mid, mx, K, T)
    pd1 = kin.pd + T * kin.J @ qdd
    th1 = kin.p[3:] + T * pd1[3:]
    exact = orientation_phi(th1, pd1, mid, mx, K)
    np.testing.assert_allclose(phi_free + T * l_H @ kin.J @ qdd, exact, atol=1e-12)


def test_wr2_paper_rows_are_eq_42():
    th = np.array([0.30, -0.10, -0.28])         # α, γ beyond 15°, β inside
    kin = kinematics(10, p=np.concatenate([[0.5, 0.1, 0.4], th]), qd_scale=1e-3)
    lvl = OrientationLimitsLevel(N, T_W, **L2, activation="paper")
    ctx, r = evaluate(lvl, kin)
    sigma = np.abs(th) - MAX
    phi = sigma + L2["K_w2"] * np.sign(th) * kin.pd[3:]
    np.testing.assert_allclose(lvl.GetOutputPort("sigma").Eval(ctx), sigma, atol=1e-12)
    np.testing.assert_allclose(lvl.GetOutputPort("phi").Eval(ctx), phi, atol=1e-12)
    np.testing.assert_array_equal(lvl.GetOutputPort("active").Eval(ctx), [1.0, 0.0, 1.0])
    task = lvl.GetOutputPort("task").Eval(ctx)
    np.testing.assert_allclose(task.A[0], 0.5 * kin.J[3])
    assert not task.A[1].any() and task.b[1] == 0.0                     # 0 = 0
    np.testing.assert_allclose(task.A[2], -2.0 * kin.J[5])
    np.testing.assert_allclose(task.b, [-1.0, 0.0, -3.0])               # −W pos(φ) u⁺


def test_wr2_predictive_rows_inside_are_free_and_violated_rows_follow_P2():
    th = np.array([0.05, -0.30, 0.10])         # β beyond −15° (its weight W_w2 = 2)
    kin = kinematics(11, p=np.concatenate([[0.5, 0.1, 0.4], th]), qd_scale=1e-3)
    lvl = OrientationLimitsLevel(N, T_W, **L2)               # predictive by default
    _, r = evaluate(lvl, kin)
    rows = r.task.one_side
    assert rows is not None
    qdd = np.random.default_rng(12).normal(size=N)
    pd1 = kin.pd + T_W * kin.J @ qdd
    th1 = th + T_W * pd1[3:]
    exact = np.abs(th1) - MAX + L2["K_w2"] * np.sign(th1) * pd1[3:]
    np.testing.assert_allclose(rows.predicted(qdd), exact, atol=1e-12)
    np.testing.assert_array_equal(r.outputs["active"], [0.0, 1.0, 0.0])
    assert not r.task.A[[0, 2]].any() and not r.task.b[[0, 2]].any()
    phi = r.outputs["phi"][1]
    target = max(phi - T_W * L2["W_w2"][1] * L2["u_w2_plus"], 0.0)     # rule P2
    th_free = th[1] + T_W * kin.pd[4]                          # θ' at q̈_c = 0
    free = abs(th_free) - MAX + L2["K_w2"][1] * np.sign(th_free) * kin.pd[4]
    assert r.task.b[1] == pytest.approx((target - free) / T_W, rel=1e-9)
    np.testing.assert_allclose(r.task.A[1], -(T_W + 0.5) * kin.J[4])


def test_wr2_holds_on_invalid_kinematics_and_rejects_bad_limits():
    lvl = OrientationLimitsLevel(N, T_W, **L2)
    ctx, r = evaluate(lvl, kinematics(valid=False))
    assert lvl.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    task = lvl.GetOutputPort("task").Eval(ctx)
    assert task.A.shape == (N, N)
    assert np.all(np.isfinite(task.A)) and np.all(np.isfinite(task.b))
    np.testing.assert_array_equal(lvl.GetOutputPort("active").Eval(ctx), np.zeros(3))
    with pytest.raises(ValueError, match="angles_max"):
        OrientationLimitsLevel(N, T_W, **{**L2, "angles_max": [0.2, 0.2, 4.0]})
    with pytest.raises(ValueError, match="K_w2"):
        OrientationLimitsLevel(N, T_W, **{**L2, "K_w2": [0.5, 0.0, 2.0]})


# --- Level 3: pose teleoperation ---------------------------------------------------------------
P0 = np.array([0.5, 0.1, 0.4, 0.02, -0.03, 0.04])


def law(kin, p_ref, pd_ref, pdd_ref):
    e = p_ref - kin.p
    e[3:] = (e[3:] + np.pi) % (2 * np.pi) - np.pi
    return hybrid_tracking_rhs(pdd_ref, e, pd_ref - kin.pd, L3["K_p"], L3["K_v"], L3["u_plus"])


def test_wr3_is_eq_43_with_the_backward_differences_of_lines_5_6():
    lvl = PoseTeleoperationLevel(N, T_W, **L3)
    kin = kinematics(13, p=P0)
    step = np.array([1e-3, -5e-4, 2e-4, 1e-3, 5e-4, -1e-3])
    refs = [P0 + step, P0 + 2.2 * step, P0 + 3.1 * step]
    ctx = None
    pd_prev = np.zeros(6)
    for k, ref in enumerate(refs):
        ctx, r = evaluate(lvl, kin, ctx, p_ref=ref)
        pd_ref = np.zeros(6) if k == 0 else (ref - refs[k - 1]) / T_W
        pdd_ref = np.zeros(6) if k < 2 else (pd_ref - pd_prev) / T_W
        assert r.hold == 0.0 and r.outputs["ref_limited"][0] == 0.0
        np.testing.assert_allclose(r.outputs["p_ref_used"], ref, atol=0)
        np.testing.assert_allclose(r.task.A, kin.J)
        np.testing.assert_allclose(r.task.b, law(kin, ref, pd_ref, pdd_ref), rtol=1e-9, atol=1e-9)
        pd_prev = pd_ref
        tick(lvl, ctx)
    assert np.abs(pdd_ref).max() > 1.0          # the last tick's p̈_ref really entered b


def test_wr3_angle_error_is_wrapped():
    p = P0.copy()
    p[5] = np.pi - 0.001
    ref = p.copy()
    ref[5] = -np.pi + 0.001
    lvl = PoseTeleoperationLevel(N, T_W, **L3)
    ctx, r = evaluate(lvl, kinematics(14, p=p), p_ref=ref)
    assert r.outputs["e"][5] == pytest.approx(0.002, abs=1e-12)
    assert r.outputs["p_ref_used"][5] == ref[5] and r.outputs["ref_limited"][0] == 0.0


def test_wr3_rate_limiter_caps_a_1_m_jump_and_a_1_rad_jump():
    lvl = PoseTeleoperationLevel(N, T_W, **L3)
    kin = kinematics(15, p=P0)
    ctx, r = evaluate(lvl, kin, p_ref=P0)
    assert r.outputs["ref_limited"][0] == 0.0
    tick(lvl, ctx)
    jump = P0 + np.array([0.6, 0.8, 0.0, 0.0, 0.0, 1.0])        # 1 m and 1 rad
    for k in (1, 2):
        _, r = evaluate(lvl, kin, ctx, p_ref=jump)
        used = r.outputs["p_ref_used"]
        np.testing.assert_allclose(used[:3] - P0[:3], k * 0.5 * T_W * np.array([0.6, 0.8, 0.0]),
                                   atol=1e-15)
        np.testing.assert_allclose(used[3:] - P0[3:], [0.0, 0.0, k * 1.0 * T_W], atol=1e-15)
        assert r.outputs["ref_limited"][0] == 1.0
        e = used - kin.p
        np.testing.assert_allclose(r.outputs["e"], e, atol=1e-12)
        tick(lvl, ctx)
    # The first reference is limited from the current pose.
    fresh = PoseTeleoperationLevel(N, T_W, **L3, max_ref_speed=0.2)
    _, r = evaluate(fresh, kin, p_ref=P0 + np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose(r.outputs["p_ref_used"][:3] - P0[:3], [0, 0, -0.2 * T_W],
                               atol=1e-15)


def test_wr3_nan_reference_is_not_followed():
    lvl = PoseTeleoperationLevel(N, T_W, **L3)
    kin = kinematics(16, p=P0)
    ctx, r = evaluate(lvl, kin, p_ref=[np.nan] * 6)              # nothing good yet: hold the arm
    assert r.hold == 1.0 and np.isnan(r.outputs["p_ref_used"]).all()
    assert r.outputs["ref_limited"][0] == 1.0
    assert np.all(np.isfinite(r.task.A)) and np.all(np.isfinite(r.task.b))
    tick(lvl, ctx)
    good = P0 + np.array([1e-3, 0, 0, 0, 0, 0])
    _, r = evaluate(lvl, kin, ctx, p_ref=good)
    assert r.hold == 0.0
    tick(lvl, ctx)
    bad = good.copy()
    bad[4] = np.nan
    _, r = evaluate(lvl, kin, ctx, p_ref=bad)
    assert r.hold == 0.0 and r.outputs["ref_limited"][0] == 1.0
    np.testing.assert_array_equal(r.outputs["p_ref_used"], good)       # last good one held
    assert np.all(np.isfinite(r.task.b))
    np.testing.assert_allclose(r.task.b, law(kin, good, np.zeros(6), np.zeros(6)), atol=1e-12)
    # Back to a finite reference: the differences restart from the held one (p̈_ref = 0).
    tick(lvl, ctx)
    again = good + np.array([0, 1e-3, 0, 0, 0, 0])
    _, r = evaluate(lvl, kin, ctx, p_ref=again)
    assert r.outputs["ref_limited"][0] == 0.0
    np.testing.assert_allclose(r.task.b, law(kin, again, (again - good) / T_W, np.zeros(6)),
                               atol=1e-9)


def test_wr3_invalid_kinematics_holds_and_restarts_the_differences():
    lvl = PoseTeleoperationLevel(N, T_W, **L3)
    kin = kinematics(17, p=P0)
    r0 = P0 + np.array([1e-3, 0, 0, 0, 0, 0])
    ctx, r = evaluate(lvl, kin, p_ref=r0)
    tick(lvl, ctx)
    r1 = r0 + np.array([1e-3, 0, 0, 0, 0, 0])
    _, r = evaluate(lvl, kinematics(17, p=P0, valid=False), ctx, p_ref=r1)
    assert r.hold == 1.0
    assert np.all(np.isfinite(r.task.A)) and np.all(np.isfinite(r.task.b))
    np.testing.assert_array_equal(r.outputs["p_ref_used"], r0)
    tick(lvl, ctx)
    _, r = evaluate(lvl, kin, ctx, p_ref=r1)
    assert r.hold == 0.0
    np.testing.assert_array_equal(r.outputs["p_ref_used"], r1)
    # History restarted: ṗ_ref = 0 although the reference moved by 1 mm since the last good tick.
    np.testing.assert_allclose(r.task.b, law(kin, r1, np.zeros(6), np.zeros(6)), atol=1e-12)
    assert not np.allclose(r.task.b, law(kin, r1, (r1 - r0) / T_W, np.zeros(6)))


def test_wr3_rejects_bad_parameters():
    with pytest.raises(ValueError, match="max_ref_speed"):
        PoseTeleoperationLevel(N, T_W, **L3, max_ref_speed=0.0)
    with pytest.raises(ValueError, match="K_v"):
        PoseTeleoperationLevel(N, T_W, K_v=-1.0, K_p=1.0, u_plus=0.001)
    with pytest.raises(ValueError, match="two-sided"):
        PoseTeleoperationLevel(N, T_W, **L3, switching=make_switching(one_side=True))
