"""Levels 1 and 3 of the surface treatment robot, 003_add137451ab957de.txt §4.6.1 and §4.6.3
(Eqs 45-50, 58-61, Table 2), each alone: FixValue the inputs (a synthetic Kinematics and the
board pose X_WB), Eval the task against the equations, apply the discrete updates by hand."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from hrc_drake.control.smc import hybrid_tracking_rhs
from hrc_drake.control.switching import make_switching
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN
from hrc_drake.levels.surface_boundary import SurfaceBoundaryLevel
from hrc_drake.levels.surface_teleoperation import SurfaceTeleoperationLevel
from hrc_drake.systems.controller.types import Kinematics

N = 6
T_S = 1.0 / 75.0                                        # 003 §6.2, STR control rate
L1 = dict(W=0.07, H=0.12, m=4.0, K_s1=0.6, u_s1_plus=6.0)   # 003 §6.2, STR Level 1
L3 = dict(K_v=1.8, K_p=1.3, u_plus=0.01)                 # 003 §6.2, STR Level 3
X_WB0 = RigidTransform(RollPitchYaw(0.3, -0.2, 0.9), [0.6, -0.1, 0.25])


def kinematics(p_WT, seed: int = 0, valid: bool = True, qd_scale: float = 0.1) -> Kinematics:
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, N))
    qd = qd_scale * rng.normal(size=N)
    p = np.concatenate([np.asarray(p_WT, float), [0.1, -0.2, 0.3]])
    return Kinematics(q=rng.normal(size=N), qd=qd, p=p, pd=J @ qd, J=J,
                      J_n=rng.normal(size=(6, N)), R_WT=np.eye(3), p_WT=p[:3].copy(),
                      valid=valid, a_bias_W=rng.normal(size=3))


def sigma_eq45(x: float, y: float, W=L1["W"], H=L1["H"], m=L1["m"]) -> float:
    return -1.0 + abs(x / W) ** m + (max(abs(y) - (H - W), 0.0) / W) ** m


def sigma_world(lvl_X: RigidTransform, p_W) -> float:
    """σ_s1 of a world point, through Drake's own inverse transform (independent of Eq 46's code)."""
    p_B = lvl_X.inverse().multiply(np.asarray(p_W, float))
    return sigma_eq45(p_B[0], p_B[1])


def numeric_gradient(X_WB: RigidTransform, p_W, h: float = 1e-7) -> np.ndarray:
    return np.array([(sigma_world(X_WB, p_W + h * e) - sigma_world(X_WB, p_W - h * e)) / (2 * h)
                     for e in np.eye(3)])


def context(lvl, kin, X_WB, **vectors):
    ctx = lvl.CreateDefaultContext()
    lvl.GetInputPort("kinematics").FixValue(ctx, kin)
    lvl.GetInputPort("X_WB").FixValue(ctx, X_WB)
    for name, v in vectors.items():
        lvl.GetInputPort(name).FixValue(ctx, np.asarray(v, float))
    return ctx


def set_inputs(lvl, ctx, kin=None, X_WB=None, **vectors):
    if kin is not None:
        lvl.GetInputPort("kinematics").FixValue(ctx, kin)
    if X_WB is not None:
        lvl.GetInputPort("X_WB").FixValue(ctx, X_WB)
    for name, v in vectors.items():
        lvl.GetInputPort(name).FixValue(ctx, np.asarray(v, float))


def tick(lvl, ctx):
    """The periodic discrete update of the level, through Drake's own event machinery."""
    ctx.SetDiscreteState(lvl.EvalUniquePeriodicDiscreteUpdate(ctx).Clone())


def out(lvl, ctx, name):
    return np.asarray(lvl.GetOutputPort(name).Eval(ctx), float)


def boundary(activation="paper", **kw):
    return SurfaceBoundaryLevel(N, T_S, **L1, activation=activation, **kw)


# --- Level 1 ---------------------------------------------------------------------------------

@pytest.mark.parametrize("activation", ["paper", "predictive"])
def test_p_sb_and_sigma_are_eqs_45_46_on_a_rotated_translated_board(activation):
    p_B = np.array([0.031, -0.0873, 0.004])          # 4 mm above the face, y beyond H − W
    kin = kinematics(X_WB0.multiply(p_B), seed=1)
    lvl = boundary(activation)
    ctx = context(lvl, kin, X_WB0)
    np.testing.assert_allclose(out(lvl, ctx, "p_sb"), p_B[:2], atol=1e-12)
    sigma = -1.0 + (0.031 / 0.07) ** 4 + ((0.0873 - 0.05) / 0.07) ** 4
    assert sigma < 0.0
    assert out(lvl, ctx, "sigma")[0] == pytest.approx(sigma, rel=1e-12)
    assert out(lvl, ctx, "phi")[0] == pytest.approx(sigma, rel=1e-12)   # first sample: σ̇ = 0
    assert out(lvl, ctx, "active")[0] == 0.0 and out(lvl, ctx, "hold")[0] == 0.0


def test_paper_row_outside_is_eq_50_with_the_true_gradient_and_b_minus_u_plus():
    p_B = np.array([-0.058, -0.11, 0.0])               # outside, x < 0 and y < 0
    assert sigma_eq45(*p_B[:2]) > 0.0
    p_W = X_WB0.multiply(p_B)
    kin = kinematics(p_W, seed=2)
    lvl = boundary("paper")
    ctx = context(lvl, kin, X_WB0)
    task = lvl.GetOutputPort("task").Eval(ctx)
    assert task.A.shape == (1, N) and task.one_side is None
    # Eq 48: K_s1 H_s1 J_s, H_s1 the gradient of σ w.r.t. the world position (finite differences).
    np.testing.assert_allclose(task.A[0], L1["K_s1"] * numeric_gradient(X_WB0, p_W) @ kin.J[:3],
                               rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(task.b, [-L1["u_s1_plus"]])
    assert out(lvl, ctx, "active")[0] == 1.0


def test_predictive_row_outside_brings_phi_back_at_u_plus():
    p_B = np.array([0.075, 0.0, 0.0])
    kin = kinematics(X_WB0.multiply(p_B), seed=3)
    lvl = boundary("predictive")
    ctx = context(lvl, kin, X_WB0)
    task = lvl.GetOutputPort("task").Eval(ctx)
    rows = task.one_side
    phi = out(lvl, ctx, "phi")[0]
    assert phi > 0.0 and rows is not None
    np.testing.assert_allclose(rows.reach_rate, [L1["u_s1_plus"]])
    target = max(0.0, phi - T_S * L1["u_s1_plus"])
    np.testing.assert_allclose(task.A, rows.L)
    np.testing.assert_allclose(task.b, (target - rows.phi_free) / T_S)


@pytest.mark.parametrize("activation", ["paper", "predictive"])
def test_inactive_row_is_0_equals_0_inside(activation):
    kin = kinematics(X_WB0.multiply([0.01, 0.02, 0.0]), seed=4, qd_scale=0.01)
    lvl = boundary(activation)
    ctx = context(lvl, kin, X_WB0)
    task = lvl.GetOutputPort("task").Eval(ctx)
    assert out(lvl, ctx, "phi")[0] < 0.0
    assert task.A.shape == (1, N)
    np.testing.assert_array_equal(task.A, np.zeros((1, N)))
    np.testing.assert_array_equal(task.b, [0.0])
    assert out(lvl, ctx, "active")[0] == 0.0


def test_phi_is_the_backward_difference_of_line_13_and_restarts_after_a_hold():
    lvl = boundary("paper")
    p_B0 = np.array([0.05, 0.06, 0.0])
    kin0 = kinematics(X_WB0.multiply(p_B0), seed=5)
    ctx = context(lvl, kin0, X_WB0)
    s0 = sigma_eq45(*p_B0[:2])
    assert out(lvl, ctx, "phi")[0] == pytest.approx(s0, rel=1e-12)
    tick(lvl, ctx)
    # The board moves under a tool that stays in place: σ̇ ≠ ∇σ J_v q̇ (q̇ = 0 here).
    X_WB1 = RigidTransform(RollPitchYaw(0.3, -0.2, 0.93), [0.597, -0.104, 0.25])
    kin1 = kinematics(kin0.p_WT, seed=5, qd_scale=0.0)
    set_inputs(lvl, ctx, kin1, X_WB1)
    s1 = sigma_world(X_WB1, kin0.p_WT)
    assert abs(s1 - s0) > 1e-3
    phi1 = s1 + L1["K_s1"] * (s1 - s0) / T_S
    assert out(lvl, ctx, "sigma")[0] == pytest.approx(s1, rel=1e-12)
    assert out(lvl, ctx, "phi")[0] == pytest.approx(phi1, rel=1e-10)
    assert phi1 > 0.0 and out(lvl, ctx, "active")[0] == 1.0          # anticipation (§6.3.2)
    tick(lvl, ctx)
    set_inputs(lvl, ctx, X_WB=RigidTransform([np.nan, 0.0, 0.0]))
    assert out(lvl, ctx, "hold")[0] == 1.0
    tick(lvl, ctx)
    set_inputs(lvl, ctx, X_WB=X_WB0)
    s2 = sigma_world(X_WB0, kin0.p_WT)
    assert out(lvl, ctx, "hold")[0] == 0.0
    assert out(lvl, ctx, "phi")[0] == pytest.approx(s2, rel=1e-12)   # no σ_prev after the hold


def _board(t: float) -> RigidTransform:
    """A board accelerating in translation and rotation (the workpiece robot moving it)."""
    R = RotationMatrix(RollPitchYaw(0.2 * t + 0.4 * t**2, -0.3 * t - 0.3 * t**2, 0.4 * t + 0.5 * t**2))
    p = (np.array([0.6, -0.1, 0.25]) + np.array([0.1, -0.05, 0.03]) * t
         + 0.5 * np.array([0.4, 0.6, -0.2]) * t**2)
    return RigidTransform(X_WB0.rotation().multiply(R), p)


def _prediction_errors(T_s: float, qdd_scale: float = 1.0) -> tuple[float, float, float]:
    """(|σ_pred − σ_exact|, same for a prediction on a static board, relative error of the
    row's q̈_c term) at the next tick for the command q̈_c below; the tool moves exactly as the
    integrator moves it (Table 2 lines 26-27)."""
    lvl = SurfaceBoundaryLevel(N, T_s, **L1, activation="predictive")
    p_B = np.array([0.06, 0.09, 0.0])
    kin = kinematics(_board(0.0).multiply(p_B), seed=6)
    ctx = context(lvl, kin, _board(-T_s))
    tick(lvl, ctx)
    set_inputs(lvl, ctx, X_WB=_board(0.0))
    rows = lvl.GetOutputPort("task").Eval(ctx).one_side
    qdd = qdd_scale * np.random.default_rng(7).normal(size=N)
    J_v = kin.J[:3]
    v1 = J_v @ kin.qd + T_s * (kin.a_bias_W + J_v @ qdd)
    p1 = kin.p_WT + T_s * v1
    sigma_k = sigma_world(_board(0.0), kin.p_WT)
    c = L1["K_s1"] / T_s
    sigma_pred = (rows.predicted(qdd)[0] + c * sigma_k) / (1.0 + c)
    sigma_exact = sigma_world(_board(T_s), p1)
    sigma_static = sigma_world(_board(0.0), p1)
    # the part of φ_{k+1} that the command moves: T_s L q̈_c against the exact change
    sigma_exact0 = sigma_world(_board(T_s), kin.p_WT + T_s * (J_v @ kin.qd + T_s * kin.a_bias_W))
    d_exact = (1.0 + c) * (sigma_exact - sigma_exact0)
    d_row = rows.predicted(qdd)[0] - rows.phi_free[0]
    return (abs(sigma_pred - sigma_exact), abs(sigma_static - sigma_exact),
            abs(d_row - d_exact) / abs(d_exact))


def test_predictive_row_matches_the_exact_next_tick_on_a_moving_board_to_second_order():
    """σ_{k+1} recovered from the row's φ_{k+1}(q̈_c) = (1 + K/T_s) σ_{k+1} − (K/T_s) σ_k against σ
    at the exact next tool point in the exact next board pose: the error falls 4× per halving of
    T_s, whereas a prediction on a board taken as static falls only 2×."""
    T = (0.01, 0.005, 0.0025)
    errs = np.array([_prediction_errors(t) for t in T])
    e, static = errs[:, 0], errs[:, 1]
    assert np.all(e > 0.0)
    ratios = e[:-1] / e[1:]
    assert np.all((ratios > 3.5) & (ratios < 4.5)), ratios             # O(T_s²)
    static_ratios = static[:-1] / static[1:]
    assert np.all((static_ratios > 1.7) & (static_ratios < 2.3)), static_ratios   # O(T_s)
    assert e[-1] < 0.1 * static[-1], (e, static)
    assert np.all(errs[:, 2] < 5e-3), errs[:, 2]          # L = (T_s + K_s1) ∇σ J_v: linear in q̈_c


@pytest.mark.parametrize("cls_kw", [(SurfaceBoundaryLevel, dict(T_s=T_S, **L1)),
                                    (SurfaceTeleoperationLevel, dict(T_s=T_S, **L3))])
@pytest.mark.parametrize("bad", ["nan_X_WB", "invalid_kinematics"])
def test_non_finite_board_pose_or_invalid_kinematics_hold(cls_kw, bad):
    cls, kw = cls_kw
    lvl = cls(N, **kw)
    kin = kinematics(X_WB0.multiply([0.01, 0.0, 0.0]), seed=8, valid=bad != "invalid_kinematics")
    X = RigidTransform(RollPitchYaw(0.1, 0.0, 0.0), [0.5, np.nan, 0.2]) if bad == "nan_X_WB" else X_WB0
    extra = {"p_ref": [0.0, 0.0]} if cls is SurfaceTeleoperationLevel else {}
    ctx = context(lvl, kin, X, **extra)
    assert out(lvl, ctx, "hold")[0] == 1.0
    task = lvl.GetOutputPort("task").Eval(ctx)
    assert np.all(np.isfinite(task.A)) and np.all(np.isfinite(task.b))
    if bad == "nan_X_WB":                                 # usable kinematics: the Cartesian stop
        np.testing.assert_allclose(task.A, kin.J)
        np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.pd)
    else:
        np.testing.assert_allclose(task.A, np.eye(N))
    assert np.all(np.isnan(out(lvl, ctx, "p_sb"))) == (bad == "nan_X_WB")


def test_boundary_level_rejects_bad_parameters():
    with pytest.raises(ValueError, match="activation"):
        SurfaceBoundaryLevel(N, T_S, **L1, activation="eager")
    with pytest.raises(ValueError, match="one-side"):
        SurfaceBoundaryLevel(N, T_S, **L1, switching=make_switching())
    with pytest.raises(ValueError, match="W"):
        SurfaceBoundaryLevel(N, T_S, W=0.0, H=0.12, m=4.0, K_s1=0.6, u_s1_plus=6.0)
    with pytest.raises(ValueError, match="two-sided"):
        SurfaceTeleoperationLevel(N, T_S, **L3, switching=make_switching(one_side=True))
    with pytest.raises(ValueError, match="max_ref_speed"):
        SurfaceTeleoperationLevel(N, T_S, **L3, max_ref_speed=0.0)


# --- Level 3 ---------------------------------------------------------------------------------

def test_teleoperation_is_eq_58_with_the_backward_differences_of_lines_9_to_11():
    lvl = SurfaceTeleoperationLevel(N, T_S, **L3)
    boards = [_board(k * T_S) for k in range(3)]
    p_B = [np.array([0.010, 0.020, 0.0]), np.array([0.0108, 0.0205, 0.0]),
           np.array([0.0119, 0.0209, 0.0])]
    refs = [np.array([0.020, 0.030]), np.array([0.0215, 0.0302]), np.array([0.0232, 0.0301])]
    kins = [kinematics(boards[k].multiply(p_B[k]), seed=9 + k) for k in range(3)]
    ctx = context(lvl, kins[0], boards[0], p_ref=refs[0])
    for k in (1, 2):
        tick(lvl, ctx)
        set_inputs(lvl, ctx, kins[k], boards[k], p_ref=refs[k])
    task = lvl.GetOutputPort("task").Eval(ctx)
    R_BW = boards[2].rotation().matrix().T
    np.testing.assert_allclose(task.A, (R_BW @ kins[2].J[:3])[:2], rtol=1e-12)    # Eq 59
    p_sb = [b.inverse().multiply(k.p_WT)[:2] for b, k in zip(boards, kins)]
    np.testing.assert_allclose(out(lvl, ctx, "p_sb"), p_sb[2], atol=1e-12)
    pd_sb = (p_sb[2] - p_sb[1]) / T_S                                    # line 9
    pd_ref1, pd_ref2 = (refs[1] - refs[0]) / T_S, (refs[2] - refs[1]) / T_S  # line 10
    pdd_ref = (pd_ref2 - pd_ref1) / T_S                                  # line 11
    e = refs[2] - p_sb[2]
    ed = pd_ref2 - pd_sb
    # ṗ_sb from q̇ alone (J_sb q̇) is not what the level uses: the board moves.
    assert np.linalg.norm(task.A @ kins[2].qd - pd_sb) > 0.01
    b = pdd_ref + 1.8 * ed + 1.3 * e + np.sign(ed + (1.3 / 1.8) * e) * 0.01         # Eq 58
    np.testing.assert_allclose(task.b, b, rtol=1e-9)
    np.testing.assert_allclose(task.b, hybrid_tracking_rhs(pdd_ref, e, ed, 1.3, 1.8, 0.01), rtol=1e-9)
    np.testing.assert_allclose(out(lvl, ctx, "e"), e, atol=1e-12)
    np.testing.assert_allclose(out(lvl, ctx, "p_ref_used"), refs[2])
    assert out(lvl, ctx, "ref_limited")[0] == 0.0 and out(lvl, ctx, "hold")[0] == 0.0


def test_a_jumping_reference_is_rate_limited_and_kept_in_the_state():
    lvl = SurfaceTeleoperationLevel(N, T_S, **L3, max_ref_speed=0.3)
    kin = kinematics(X_WB0.multiply([0.0, 0.0, 0.0]), seed=12)
    ctx = context(lvl, kin, X_WB0, p_ref=[0.0, 0.0])
    np.testing.assert_allclose(out(lvl, ctx, "p_ref_used"), [0.0, 0.0])
    step = 0.3 * T_S
    used = np.zeros(2)
    jump = np.array([0.06, -0.08])                                   # 0.1 m in one tick
    for k in range(1, 4):
        tick(lvl, ctx)
        set_inputs(lvl, ctx, p_ref=jump)
        used = used + step * jump / np.linalg.norm(jump)
        np.testing.assert_allclose(out(lvl, ctx, "p_ref_used"), used, atol=1e-15)
        assert out(lvl, ctx, "ref_limited")[0] == 1.0
    # the feed-forward sees the limited reference: ṗ_ref = 0.3 m/s along the jump, p̈_ref = 0
    e = used - out(lvl, ctx, "p_sb")
    ed = 0.3 * jump / np.linalg.norm(jump)                          # the tool is still: ṗ_sb = 0
    np.testing.assert_allclose(lvl.GetOutputPort("task").Eval(ctx).b,
                               hybrid_tracking_rhs(np.zeros(2), e, ed, 1.3, 1.8, 0.01), atol=1e-9)
    # A small move (within 0.3 m/s) is followed exactly.
    tick(lvl, ctx)
    small = used + np.array([0.001, 0.002])
    set_inputs(lvl, ctx, p_ref=small)
    np.testing.assert_allclose(out(lvl, ctx, "p_ref_used"), small)
    assert out(lvl, ctx, "ref_limited")[0] == 0.0


def test_a_nan_reference_is_not_followed_and_the_task_stays_finite():
    lvl = SurfaceTeleoperationLevel(N, T_S, **L3)
    kin = kinematics(X_WB0.multiply([0.01, 0.0, 0.0]), seed=13)
    ctx = context(lvl, kin, X_WB0, p_ref=[np.nan, 0.0])
    assert out(lvl, ctx, "hold")[0] == 1.0                           # no good reference yet
    assert np.all(np.isfinite(lvl.GetOutputPort("task").Eval(ctx).b))
    tick(lvl, ctx)
    set_inputs(lvl, ctx, p_ref=[0.01, 0.02])
    assert out(lvl, ctx, "hold")[0] == 0.0
    tick(lvl, ctx)
    set_inputs(lvl, ctx, p_ref=[0.0105, 0.0204])
    tick(lvl, ctx)
    set_inputs(lvl, ctx, p_ref=[np.nan, np.nan])
    task = lvl.GetOutputPort("task").Eval(ctx)
    assert out(lvl, ctx, "hold")[0] == 0.0
    np.testing.assert_allclose(out(lvl, ctx, "p_ref_used"), [0.0105, 0.0204])
    assert out(lvl, ctx, "ref_limited")[0] == 1.0
    assert np.all(np.isfinite(task.A)) and np.all(np.isfinite(task.b))
    # kept at rest: ṗ_ref = p̈_ref = 0 (no deceleration spike); the tool has not moved (ṗ_sb = 0)
    e = np.array([0.0105, 0.0204]) - out(lvl, ctx, "p_sb")
    np.testing.assert_allclose(task.b, hybrid_tracking_rhs(np.zeros(2), e, np.zeros(2), 1.3, 1.8,
                                                           0.01), atol=1e-12)


def test_a_switching_with_memory_is_stepped_and_restarts_on_hold():
    """001 §7.4 switching in Level 1: one-side super-twisting memory grows while φ > 0 and is
    reset by a hold (and the row pushes inwards, b < 0)."""
    from hrc_drake.control.switching import SwitchingConfig
    sw = make_switching(SwitchingConfig(name="super_twisting", k1=2.0, k2=5.0), one_side=True)
    lvl = SurfaceBoundaryLevel(N, T_S, **L1, activation="paper", switching=sw)
    kin = kinematics(X_WB0.multiply([0.075, 0.0, 0.0]), seed=14)
    ctx = context(lvl, kin, X_WB0)
    assert lvl.GetOutputPort("task").Eval(ctx).b[0] < 0.0
    tick(lvl, ctx)
    memory = ctx.get_discrete_state_vector().CopyToVector()[14:]
    assert memory.shape == (1,) and memory[0] != 0.0
    set_inputs(lvl, ctx, X_WB=RigidTransform([np.nan, 0.0, 0.0]))
    tick(lvl, ctx)
    np.testing.assert_array_equal(ctx.get_discrete_state_vector().CopyToVector()[[1, 14]], [0.0, 0.0])
