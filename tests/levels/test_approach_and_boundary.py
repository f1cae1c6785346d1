"""Level 1, approach and boundary (hrc_drake/levels/approach_and_boundary.py, 000 Eqs 10-18), alone:
FixValue the inputs, Eval the task."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from hrc_drake.levels.approach_and_boundary import ApproachAndBoundaryLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN


@pytest.fixture(scope="session", name="level1")
def level1_factory(N, L1):
    def level1(center=(0.0, 0.0, 0.1)):
        return ApproachAndBoundaryLevel(N, center_O=center, **L1)

    return level1


def eval_level1(sys, kin, d, n_W, X_WO=RigidTransform(), valid=1.0):
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("d").FixValue(ctx, [d])
    sys.GetInputPort("n_W").FixValue(ctx, n_W)
    sys.GetInputPort("X_WO").FixValue(ctx, X_WO)
    sys.GetInputPort("vision_valid").FixValue(ctx, [valid])
    task = sys.GetOutputPort("task").Eval(ctx)
    diag = sys.GetOutputPort("diagnostics").Eval(ctx)
    hold = sys.GetOutputPort("hold").Eval(ctx)[0]
    return task, diag, hold


def test_level1_approach_active_row_is_eq18_and_boundary_row_zero(random_kinematics, level1, N, L1):
    kin = random_kinematics(1)
    n_W = np.array([0.0, 0.6, -0.8])
    v = kin.J[:3] @ kin.qd
    # Choose d so that φ_d = ε_d − d + K_d1 nᵀv = +0.01 (active).
    d = L1["eps_d"] + L1["K_d1"] * (n_W @ v) - 0.01
    X_WO = RigidTransform([0.5, 0.0, 0.2])     # tool at O-coords (0, 0, 0.1) = centre: σ = −1
    task, diag, hold = eval_level1(level1(), kin, d, n_W, X_WO)
    assert hold == 0.0
    assert task.A.shape == (2, N) and task.b.shape == (2,)
    np.testing.assert_allclose(task.A[0], L1["K_d1"] * n_W @ kin.J[:3], rtol=1e-12)
    assert task.b[0] == pytest.approx(-L1["u1_plus"])
    np.testing.assert_array_equal(task.A[1], np.zeros(N))      # Eq 17: inactive row is 0 = 0
    assert task.b[1] == 0.0
    assert diag[0] == pytest.approx(0.01)
    assert diag[1] == 1.0 and diag[4] == 0.0
    assert diag[2] == pytest.approx(-1.0)
    np.testing.assert_allclose(diag[5:8], [0.0, 0.0, 0.1], atol=1e-12)


def test_level1_boundary_row_against_eqs_13_to_18_in_a_rotated_workpiece(random_kinematics, level1, N, L1):
    kin = random_kinematics(2)
    R_WO = RotationMatrix(RollPitchYaw(0.2, -0.1, 0.7))
    X_WO = RigidTransform(R_WO, [0.3, -0.1, 0.05])
    center = np.array([0.02, -0.03, 0.1])
    # Put the tool on the boundary surface, a little outside: p_O − c = 1.01 · (0.19, 0.1, 0.1)
    # scaled onto σ = 0.
    dirn = np.array([0.19, 0.1, 0.1])
    s = (np.sum(np.abs(dirn / [L1["W"], L1["H"], L1["M"]]) ** 4)) ** (-0.25)
    p_O = center + 1.01 * s * dirn
    kin.p_WT = X_WO.multiply(p_O)
    kin.p[:3] = kin.p_WT
    n_W = np.array([0.0, 0.0, -1.0])
    task, diag, _ = eval_level1(level1(center), kin, d=5.0, n_W=n_W, X_WO=X_WO)
    dx = p_O - center
    a = np.array([L1["W"], L1["H"], L1["M"]])
    sigma = -1 + np.sum(np.abs(dx / a) ** 4)                         # Eq 13
    C = 4 * np.sign(dx) * np.abs(dx) ** 3 / a ** 4                    # Eq 15
    Rw = R_WO.matrix()
    sigma_dot = C @ Rw.T @ kin.J[:3] @ kin.qd                         # Eq 14
    phi_b = sigma + L1["K_b1"] * sigma_dot                            # Eq 12
    assert diag[2] == pytest.approx(sigma, rel=1e-10)
    assert diag[3] == pytest.approx(phi_b, rel=1e-10)
    np.testing.assert_allclose(diag[5:8], p_O, atol=1e-12)
    if phi_b > 0:
        np.testing.assert_allclose(task.A[1], L1["K_b1"] * C @ Rw.T @ kin.J[:3], rtol=1e-10)
        assert task.b[1] == pytest.approx(-L1["u1_plus"]) and diag[4] == 1.0
    else:  # pragma: no cover - the chosen state is outside and moving either way
        pytest.fail("test state should violate the boundary")
    # Far from the surface, the approach row is inactive.
    np.testing.assert_array_equal(task.A[0], np.zeros(N))
    assert task.b[0] == 0.0 and diag[1] == 0.0


def test_level1_one_side_switching_on_approach_speed(level1, random_kinematics, L1):
    """Same distance, growing approach speed: inactive (zero rows) → active (Eq 17)."""
    sys = level1()
    kin = random_kinematics(3)
    n_W = np.array([0.0, 0.0, -1.0])
    J_v = kin.J[:3]
    d = 0.05
    results = []
    for speed in (0.0, 0.01, 0.019, 0.0195, 0.03):   # threshold (d − ε_d)/K_d1 = 0.0192 m/s
        # q̇ with J_v q̇ = speed along n (towards the surface).
        qd, *_ = np.linalg.lstsq(J_v, speed * n_W, rcond=None)
        kin.qd = qd
        task, diag, _ = eval_level1(sys, kin, d, n_W, RigidTransform([0.5, 0, 0.2]))
        results.append((speed, diag[1], task))
        assert diag[0] == pytest.approx(L1["eps_d"] - d + L1["K_d1"] * speed, abs=1e-12)
    actives = [r[1] for r in results]
    assert actives == [0.0, 0.0, 0.0, 1.0, 1.0]
    for speed, act, task in results:
        if act == 0.0:
            assert not task.A.any() and not task.b.any()
        else:
            assert np.linalg.norm(task.A[0]) > 0 and task.b[0] == -L1["u1_plus"]


@pytest.mark.parametrize("bad", ["d_nan", "n_nan", "pose_nan", "invalid_vision", "n_zero"])
def test_level1_holds_on_bad_input(bad, random_kinematics, level1):
    kin = random_kinematics(4)
    d, n_W, X_WO, valid = 0.05, np.array([0.0, 0.0, -1.0]), RigidTransform([0.5, 0, 0.2]), 1.0
    if bad == "d_nan":
        d = float("nan")
    elif bad == "n_nan":
        n_W = np.array([np.nan, 0.0, -1.0])
    elif bad == "pose_nan":
        X_WO = RigidTransform(RotationMatrix(), [np.nan, 0.0, 0.0])
    elif bad == "invalid_vision":
        valid = 0.0
    else:
        n_W = np.zeros(3)
    task, diag, hold = eval_level1(level1(), kin, d, n_W, X_WO, valid)
    assert hold == 1.0 and task.diagnostics["hold"] == 1.0
    np.testing.assert_allclose(task.A, kin.J)
    np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.pd)
    assert np.all(np.isfinite(task.A)) and np.all(np.isfinite(task.b))
    assert diag[1] == 0.0 and diag[4] == 0.0
    # While holding, the diagnostics keep what the finite inputs still give (stale vision: the
    # values on the last estimate), NaN only for what a non-finite input makes incomputable.
    if bad == "pose_nan":
        assert np.all(np.isnan(diag[[0, 2, 3, 5, 6, 7]]))
    else:
        assert np.all(np.isfinite(diag[2:]))
        assert math.isnan(diag[0]) == (bad != "invalid_vision")
    if bad == "invalid_vision":
        _, ok_diag, ok_hold = eval_level1(level1(), kin, d, n_W, X_WO, 1.0)
        assert ok_hold == 0.0
        np.testing.assert_allclose(diag[[0, 2, 3, 5, 6, 7]], ok_diag[[0, 2, 3, 5, 6, 7]])


def test_level1_switching_weights_scale_b_only(random_kinematics, N, L1, level1):
    kin = random_kinematics(1)
    n_W = np.array([0.0, 0.0, -1.0])
    v = kin.J[:3] @ kin.qd
    d = L1["eps_d"] + L1["K_d1"] * (n_W @ v) - 0.01          # approach active
    sys = ApproachAndBoundaryLevel(N, center_O=[0, 0, 0.1], switching_weights=(3.0, 5.0), **L1)
    task, _, _ = eval_level1(sys, kin, d, n_W, RigidTransform([0.5, 0.0, 0.2]))
    ref, _, _ = eval_level1(level1(), kin, d, n_W, RigidTransform([0.5, 0.0, 0.2]))
    np.testing.assert_allclose(task.A, ref.A)
    assert task.b[0] == pytest.approx(-3.0 * L1["u1_plus"])
    with pytest.raises(ValueError):
        ApproachAndBoundaryLevel(N, center_O=[0, 0, 0], switching_weights=(1.0, 0.0), **L1)


def test_level1_rejects_bad_superellipsoid(N, L1):
    with pytest.raises(ValueError):
        ApproachAndBoundaryLevel(N, center_O=[0, 0, 0], **{**L1, "m": 1.0})
    with pytest.raises(ValueError):
        ApproachAndBoundaryLevel(N, center_O=[0, 0, 0], **{**L1, "H": 0.0})


def test_level1_invalid_kinematics_gives_joint_space_hold(random_kinematics, N, level1):
    kin = random_kinematics(5)
    kin.valid = False
    task, _, hold = eval_level1(level1(), kin, 0.05, np.array([0, 0, -1.0]))
    assert hold == 1.0
    np.testing.assert_allclose(task.A, np.eye(N))
    np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.qd)
    kin.qd = np.full(N, np.nan)
    task, _, _ = eval_level1(level1(), kin, 0.05, np.array([0, 0, -1.0]))
    np.testing.assert_array_equal(task.b, np.zeros(N))


def test_level1_predictive_rows_predict_the_next_tick(N, random_kinematics, T_S, L1):
    """activation = "predictive" (hrc_drake/control/one_side.py): the task carries the one-tick
    prediction of both rows; φ_{k+1}(q̈_c) matches φ evaluated on the motion of the command
    integrator (v' = v + T_s (J̇_v q̇ + J_v q̈_c), p' = p + T_s v'), the approach row on the tangent
    plane d' = d − n·T_s v'; rows not violated now are left to the solver (zero rows)."""
    from hrc_drake.control.superellipsoid import superellipsoid_constraint, superellipsoid_hessian_diagonal

    center = np.array([0.45, 0.05, 0.25])
    sys = ApproachAndBoundaryLevel(N, center_O=center, activation="predictive", T_s=T_S, **L1)
    kin = random_kinematics(4, p=np.array([0.6, 0.1, 0.4, 0.0, 0.0, 0.2]))
    kin.a_bias_W = np.array([0.05, -0.02, 0.1])
    d, n_W = 0.05, np.array([0.0, 0.0, -1.0])
    task, diag, hold = eval_level1(sys, kin, d, n_W)
    rows = task.one_side
    assert hold == 0.0 and rows is not None
    assert diag[0] <= 0.0 and diag[3] <= 0.0 and not task.A.any()
    rng = np.random.default_rng(5)
    J_v = kin.J[:3]
    for _ in range(3):
        qdd = rng.normal(scale=2.0, size=N)
        v1 = J_v @ kin.qd + T_S * (kin.a_bias_W + J_v @ qdd)
        p1 = kin.p_WT + T_S * v1
        phi_d = L1["eps_d"] - (d - n_W @ (T_S * v1)) + L1["K_d1"] * n_W @ v1
        s, g = superellipsoid_constraint(p1, center, np.eye(3), L1["W"], L1["H"], L1["M"], L1["m"])
        phi_b = s + L1["K_b1"] * g @ v1
        pred = rows.predicted(qdd)
        assert pred[0] == pytest.approx(phi_d, abs=1e-12)
        # Neglected (superellipsoid_next_tick): terms of order T_s³ |∇²σ| |J_v q̈_c|².
        Hd = superellipsoid_hessian_diagonal(p1, center, L1["W"], L1["H"], L1["M"], L1["m"])
        a = J_v @ qdd
        bound = 2.0 * (0.5 * T_S + L1["K_b1"]) * T_S**3 * np.max(Hd) * float(a @ a)
        assert abs(pred[1] - phi_b) <= bound
    # Violated now (approaching much faster than (d − ε_d)/K_d1): active at once, b per (P2).
    kin.qd = 20.0 * np.linalg.pinv(J_v) @ np.array([0.0, 0.0, -0.05])
    kin.pd = kin.J @ kin.qd
    task, diag, _ = eval_level1(sys, kin, 0.01, n_W)
    assert diag[0] > 0.0 and task.A[0].any()
    assert task.b[0] == pytest.approx(task.one_side.rhs()[0])


def eval_level1_moving(sys, kin, d, n_W, X_WO, V_WO):
    ctx = sys.CreateDefaultContext()
    for name, value in (("kinematics", kin), ("d", [d]), ("n_W", n_W), ("X_WO", X_WO),
                        ("vision_valid", [1.0]), ("V_WO", V_WO)):
        sys.GetInputPort(name).FixValue(ctx, value)
    return (sys.GetOutputPort("task").Eval(ctx), sys.GetOutputPort("diagnostics").Eval(ctx),
            sys.GetOutputPort("hold").Eval(ctx)[0])


def test_level1_rates_are_relative_to_a_moving_workpiece(random_kinematics, N, T_S, L1):
    """V_WO (hrc_drake/systems/signals/pose_velocity.py): ḋ and σ̇_b use the tool's velocity
    relative to the workpiece's material point at the tool, v_WO + ω × (p − p_WO); a tool that
    moves with the workpiece has the rates of a still tool on a still workpiece; the one-tick
    predictions move with it too; V_WO = 0 is 000 Eqs 11 and 14 exactly; non-finite: hold."""
    center = np.array([0.0, 0.0, 0.1])
    X_WO = RigidTransform(RotationMatrix(RollPitchYaw(0.1, 0.2, -0.3)), [0.5, 0.05, 0.2])
    n_W = np.array([0.0, 0.6, -0.8])
    for activation in ("paper", "predictive"):
        sys = ApproachAndBoundaryLevel(N, center_O=center, activation=activation, T_s=T_S, **L1)
        kin = random_kinematics(7, p=np.array([0.6, 0.1, 0.4, 0.0, 0.0, 0.2]))
        v_tool = kin.J[:3] @ kin.qd
        omega = np.array([0.05, -0.1, 0.2])
        v_O = v_tool - np.cross(omega, kin.p_WT - X_WO.translation())   # the door moves with the tool
        _, diag_still, _ = eval_level1_moving(sys, kin, 0.05, n_W, X_WO, np.zeros(6))
        _, diag_none, _ = eval_level1(sys, kin, 0.05, n_W, X_WO)
        np.testing.assert_array_equal(diag_still, diag_none)
        task, diag, hold = eval_level1_moving(sys, kin, 0.05, n_W, X_WO, np.concatenate([omega, v_O]))
        assert hold == 0.0
        np.testing.assert_allclose(diag[8:], v_tool, atol=1e-12)
        assert diag[0] == pytest.approx(L1["eps_d"] - 0.05, abs=1e-12)    # ḋ = 0
        assert diag[3] == pytest.approx(diag[2], abs=1e-12)               # σ̇_b = 0
        if activation == "predictive":
            kin_still = random_kinematics(7, p=np.array([0.6, 0.1, 0.4, 0.0, 0.0, 0.2]))
            kin_still.qd = np.zeros(N)
            kin_still.a_bias_W = kin.a_bias_W
            t_still, _, _ = eval_level1(sys, kin_still, 0.05, n_W, X_WO)
            np.testing.assert_allclose(task.one_side.phi_free, t_still.one_side.phi_free, atol=1e-12)
        _, _, hold = eval_level1_moving(sys, kin, 0.05, n_W, X_WO, np.full(6, np.nan))
        assert hold == 1.0


def test_level1_sees_a_receding_boundary_leave_a_still_tool(N, L1):
    """A still tool on the boundary (σ_b = 0) while the workpiece recedes at v_O: 000 Eq 14's
    σ̇_b = ∇σ_b·J_v q̇ reads 0, so φ_b = 0 and nothing acts while the tool falls behind; the
    relative rate reads σ̇_b = −∇σ_b·v_O > 0, so φ_b = −K_b1 ∇σ_b·v_O > 0 and the row acts."""
    from hrc_drake.control.superellipsoid import superellipsoid_constraint
    from hrc_drake.systems.controller.types import Kinematics

    X_WO = RigidTransform([0.5, 0.0, 0.2])
    p = X_WO.translation() + np.array([L1["W"], 0.0, 0.0])
    J = np.zeros((6, N))
    J[:3, :3] = np.eye(3)
    kin = Kinematics(q=np.zeros(N), qd=np.zeros(N), p=np.concatenate([p, np.zeros(3)]), pd=np.zeros(6),
                     J=J, J_n=J, R_WT=np.eye(3), p_WT=p)
    sys = ApproachAndBoundaryLevel(N, center_O=[0.0, 0.0, 0.0], **L1)
    v_O = np.array([-0.02, 0.0, 0.0])
    n_W = np.array([0.0, 0.0, -1.0])
    _, still, _ = eval_level1(sys, kin, 0.3, n_W, X_WO)
    _, moving, _ = eval_level1_moving(sys, kin, 0.3, n_W, X_WO, np.concatenate([np.zeros(3), v_O]))
    _, g = superellipsoid_constraint(p, X_WO.translation(), np.eye(3), L1["W"], L1["H"], L1["M"], L1["m"])
    assert still[2] == pytest.approx(0.0, abs=1e-12) and still[3] == pytest.approx(0.0, abs=1e-12)
    assert moving[3] == pytest.approx(-L1["K_b1"] * float(g @ v_O), abs=1e-12)
    assert moving[3] > 0.0 and moving[4] == 1.0


def test_level1_violated_rows_come_back_at_least_at_the_follow_acceleration(N, random_kinematics, T_S, L1):
    """next_tick_rows: a violated row's reaching rate is max(W u1⁺, follow_acceleration |l|),
    l the row's gradient in the tool acceleration (the approach row: (T_s + K_d1) n); 0 keeps
    000's W u1⁺."""
    n_W = np.array([0.0, 0.0, -1.0])
    kin = random_kinematics(4, p=np.array([0.6, 0.1, 0.4, 0.0, 0.0, 0.2]))
    kin.qd = 20.0 * np.linalg.pinv(kin.J[:3]) @ np.array([0.0, 0.0, -0.05])
    kin.pd = kin.J @ kin.qd
    rates = {}
    for a in (0.0, 1.0):
        sys = ApproachAndBoundaryLevel(N, center_O=[0.45, 0.05, 0.25], activation="predictive", T_s=T_S,
                                       follow_acceleration=a, **L1)
        task, diag, _ = eval_level1(sys, kin, 0.01, n_W)
        assert diag[0] > 0.0
        rates[a] = task.one_side.reach_rate[0]
    assert rates[0.0] == pytest.approx(L1["u1_plus"])
    assert rates[1.0] == pytest.approx(max(L1["u1_plus"], T_S + L1["K_d1"]))
    with pytest.raises(ValueError, match="follow_acceleration"):
        ApproachAndBoundaryLevel(N, center_O=[0, 0, 0], follow_acceleration=-1.0, **L1)
