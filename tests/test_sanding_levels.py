"""Sanding-cell levels (000 Eqs 10-23) and the automatic cycle (000 §3.4.2), each system alone,
plus a closed loop of the three levels on an ideal Cartesian tool (000 §5.3, first experiment)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

from hrc_drake.control.orientation import (
    angular_rate_matrix,
    orientation_of_vector,
    rot_x,
    rotation_from_angles,
)
from hrc_drake.control.task_priority import solve_task_priority
from hrc_drake.levels.approach_and_boundary import ApproachAndBoundaryLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN
from hrc_drake.levels.operation_mode import OperationModeLevel
from hrc_drake.levels.surface_orientation import SurfaceOrientationLevel
from hrc_drake.systems.references.automatic_cycle import AutomaticCycle, segment_duration
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

N = 6
T_S = 0.01
# 000 §5.2 parameters.
L1 = dict(eps_d=0.002, K_d1=2.5, K_b1=1.6, u1_plus=0.65, W=0.2, H=0.25, M=0.35, m=4.0)
L2 = dict(K_p2=1.5, K_d2=1.8, u2_plus=0.01)
L3 = dict(M3=10.0, C3=70.0, F_th=1.0, u3m_plus=0.01, u3a_plus=0.01, K_p3=2.0, K_d3=4.2)
R_WN = rot_x(math.pi)


def random_kinematics(seed: int = 0, p: np.ndarray | None = None) -> Kinematics:
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, N))
    qd = 0.1 * rng.normal(size=N)
    p = np.array([0.5, 0.0, 0.3, 0.02, -0.03, 0.4]) if p is None else np.asarray(p, float)
    R_WT = R_WN @ rotation_from_angles(*p[3:])
    return Kinematics(q=rng.normal(size=N), qd=qd, p=p, pd=J @ qd, J=J,
                      J_n=rng.normal(size=(6, N)), R_WT=R_WT, p_WT=p[:3].copy())


def sign(x):
    return np.sign(x)


def reach_tick(sim, k):
    """Brings the simulator to tick t_k = k T_s with the discrete updates of t_k still pending
    (outputs then show what the controller computes at t_k from the inputs fixed now)."""
    if k == 0:
        sim.Initialize()
    else:
        sim.AdvanceTo(k * T_S)


def run_tick_updates(sim, k):
    """Runs the pending discrete updates of t_k with the inputs fixed now (Drake handles the
    events due at the current time when asked to advance to it)."""
    sim.AdvanceTo(k * T_S)


# ---------------------------------------------------------------------------------------------
# Level 1

def level1(center=(0.0, 0.0, 0.1)):
    return ApproachAndBoundaryLevel(N, center_O=center, **L1)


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


def test_level1_approach_active_row_is_eq18_and_boundary_row_zero():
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
    np.testing.assert_allclose(diag[5:], [0.0, 0.0, 0.1], atol=1e-12)


def test_level1_boundary_row_against_eqs_13_to_18_in_a_rotated_workpiece():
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
    np.testing.assert_allclose(diag[5:], p_O, atol=1e-12)
    if phi_b > 0:
        np.testing.assert_allclose(task.A[1], L1["K_b1"] * C @ Rw.T @ kin.J[:3], rtol=1e-10)
        assert task.b[1] == pytest.approx(-L1["u1_plus"]) and diag[4] == 1.0
    else:  # pragma: no cover - the chosen state is outside and moving either way
        pytest.fail("test state should violate the boundary")
    # Far from the surface, the approach row is inactive.
    np.testing.assert_array_equal(task.A[0], np.zeros(N))
    assert task.b[0] == 0.0 and diag[1] == 0.0


def test_level1_one_side_switching_on_approach_speed():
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
def test_level1_holds_on_bad_input(bad):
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


def test_level1_switching_weights_scale_b_only():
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


def test_level1_rejects_bad_superellipsoid():
    with pytest.raises(ValueError):
        ApproachAndBoundaryLevel(N, center_O=[0, 0, 0], **{**L1, "m": 1.0})
    with pytest.raises(ValueError):
        ApproachAndBoundaryLevel(N, center_O=[0, 0, 0], **{**L1, "H": 0.0})


def test_level1_invalid_kinematics_gives_joint_space_hold():
    kin = random_kinematics(5)
    kin.valid = False
    task, _, hold = eval_level1(level1(), kin, 0.05, np.array([0, 0, -1.0]))
    assert hold == 1.0
    np.testing.assert_allclose(task.A, np.eye(N))
    np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.qd)
    kin.qd = np.full(N, np.nan)
    task, _, _ = eval_level1(level1(), kin, 0.05, np.array([0, 0, -1.0]))
    np.testing.assert_array_equal(task.b, np.zeros(N))


# ---------------------------------------------------------------------------------------------
# Level 2

def level2():
    return SurfaceOrientationLevel(N, T_S, R_WN=RotationMatrix(R_WN), **L2)


def expected_b2(kin, o_ref, od_ref, odd_ref):
    e = o_ref - kin.p[3:5]
    ed = od_ref - kin.pd[3:5]
    K_p2, K_d2, u2 = L2["K_p2"], L2["K_d2"], L2["u2_plus"]
    return odd_ref + K_d2 * ed + K_p2 * e + sign(ed + K_p2 / K_d2 * e) * u2


def test_level2_first_tick_against_eq19():
    sys = level2()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(6)
    n_W = np.array([0.1, -0.2, -1.0])
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("n_W").FixValue(ctx, n_W)
    task = sys.GetOutputPort("task").Eval(ctx)
    o_ref = np.array(orientation_of_vector(R_WN.T @ n_W))
    # α_ref, β_ref put the tool z axis on n (000 §3.3).
    z = R_WN @ rotation_from_angles(o_ref[0], o_ref[1], 0.7)[:, 2]
    np.testing.assert_allclose(z, n_W / np.linalg.norm(n_W), atol=1e-12)
    np.testing.assert_allclose(sys.GetOutputPort("o_ref").Eval(ctx), o_ref)
    np.testing.assert_allclose(task.A, kin.J[3:5])                       # A_2 = M_2 J
    np.testing.assert_allclose(task.b, expected_b2(kin, o_ref, np.zeros(2), np.zeros(2)))
    np.testing.assert_allclose(sys.GetOutputPort("e_o").Eval(ctx), o_ref - kin.p[3:5])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 0.0


def test_level2_backward_differences_table1_lines_8_9():
    sys = level2()
    sim = Simulator(sys)
    ctx = sim.get_mutable_context()
    kin = random_kinematics(7)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    normals = [np.array([0.0, 0.0, -1.0]), np.array([0.05, 0.0, -1.0]),
               np.array([0.12, 0.03, -1.0]), np.array([0.15, 0.1, -1.0])]
    o = [np.array(orientation_of_vector(R_WN.T @ n)) for n in normals]
    od = [np.zeros(2)] + [(o[k] - o[k - 1]) / T_S for k in range(1, 4)]
    odd = [np.zeros(2), np.zeros(2)] + [(od[k] - od[k - 1]) / T_S for k in range(2, 4)]
    for k, n_W in enumerate(normals):
        sys.GetInputPort("n_W").FixValue(ctx, n_W)
        reach_tick(sim, k)
        b = sys.GetOutputPort("task").Eval(ctx).b
        np.testing.assert_allclose(b, expected_b2(kin, o[k], od[k], odd[k]), rtol=1e-9,
                                   err_msg=f"tick {k}")
        run_tick_updates(sim, k)


def test_level2_hold_on_nan_normal_and_restart_of_differences():
    sys = level2()
    sim = Simulator(sys)
    ctx = sim.get_mutable_context()
    kin = random_kinematics(8)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    n1 = np.array([0.05, 0.0, -1.0])
    for k in range(2):
        sys.GetInputPort("n_W").FixValue(ctx, n1 * (1 + k))
        reach_tick(sim, k)
        run_tick_updates(sim, k)
    assert ctx.get_discrete_state(0).get_value()[4] == 2.0      # full history
    sys.GetInputPort("n_W").FixValue(ctx, [np.nan, 0.0, -1.0])
    reach_tick(sim, 2)
    task = sys.GetOutputPort("task").Eval(ctx)
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    np.testing.assert_allclose(task.A, kin.J)
    np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.pd)
    assert np.all(np.isnan(sys.GetOutputPort("o_ref").Eval(ctx)))
    run_tick_updates(sim, 2)
    # Valid again: derivatives restart from zero (no spike from the stale history).
    n3 = np.array([0.3, 0.0, -1.0])
    sys.GetInputPort("n_W").FixValue(ctx, n3)
    reach_tick(sim, 3)
    o3 = np.array(orientation_of_vector(R_WN.T @ n3))
    np.testing.assert_allclose(sys.GetOutputPort("task").Eval(ctx).b,
                               expected_b2(kin, o3, np.zeros(2), np.zeros(2)), rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# Level 3

def level3():
    return OperationModeLevel(N, T_S, **L3)


def test_level3_manual_mode_is_eq22():
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(9)
    F = np.array([0.5, -0.3, 1.7, 0.02, 0.0, -0.01])
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("F").FixValue(ctx, F)
    sys.GetInputPort("p_ref_position").FixValue(ctx, [0.0, 0.0, 0.0])
    task = sys.GetOutputPort("task").Eval(ctx)
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    v_n = kin.J_n @ kin.qd
    np.testing.assert_allclose(task.A, L3["M3"] * kin.J_n)
    np.testing.assert_allclose(
        task.b, F - L3["C3"] * v_n - sign(L3["C3"] * v_n - F) * L3["u3m_plus"])


def test_level3_mode_threshold_uses_norm_of_6d_wrench():
    sys = level3()
    ctx = sys.CreateDefaultContext()
    port = sys.GetInputPort("F")
    port.FixValue(ctx, [0.6, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 0.0
    port.FixValue(ctx, [0.6, 0.6, 0.6, 0.0, 0.0, 0.0])            # |F| = 1.04 >= 1
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    port.FixValue(ctx, [0.0, 0.0, 0.0, 0.6, 0.0, 0.9])            # torques count too
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    port.FixValue(ctx, [np.nan, 0, 0, 0, 0, 0])                   # untrustworthy → manual
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    # "mode" depends on F only: no feedthrough from the cycle's reference.
    for name in ("p_ref_position", "kinematics", "o_ref"):
        assert not sys.HasDirectFeedthrough(sys.GetInputPort(name).get_index(),
                                            sys.GetOutputPort("mode").get_index())


def test_level3_automatic_mode_is_eq23_with_level2_references():
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(10)
    pbar = np.array([0.52, 0.01, 0.28])
    o_ref = np.array([0.05, -0.01])
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("F").FixValue(ctx, np.zeros(6))
    sys.GetInputPort("p_ref_position").FixValue(ctx, pbar)
    sys.GetInputPort("o_ref").FixValue(ctx, o_ref)
    task = sys.GetOutputPort("task").Eval(ctx)
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 0.0
    p_ref = np.concatenate([pbar, o_ref, [kin.p[5]]])         # yaw held at its current value
    np.testing.assert_allclose(sys.GetOutputPort("p_ref").Eval(ctx), p_ref)
    e = p_ref - kin.p
    ed = -kin.pd                                              # first automatic tick: ṗ_ref = 0
    Kp, Kd, u = L3["K_p3"], L3["K_d3"], L3["u3a_plus"]
    np.testing.assert_allclose(task.A, kin.J)
    np.testing.assert_allclose(task.b, Kd * ed + Kp * e + sign(ed + Kp / Kd * e) * u)


def test_level3_without_o_ref_uses_current_roll_pitch():
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(11)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("F").FixValue(ctx, np.zeros(6))
    sys.GetInputPort("p_ref_position").FixValue(ctx, kin.p[:3])
    np.testing.assert_allclose(sys.GetOutputPort("p_ref").Eval(ctx), kin.p)


def test_level3_yaw_held_from_activation_and_differences_restart():
    sys = level3()
    sim = Simulator(sys)
    ctx = sim.get_mutable_context()
    F_port, k_port = sys.GetInputPort("F"), sys.GetInputPort("kinematics")
    sys.GetInputPort("p_ref_position").FixValue(ctx, [0.5, 0.0, 0.3])
    sys.GetInputPort("o_ref").FixValue(ctx, [0.0, 0.0])

    def tick(k, gamma, F, update=True):
        kin = random_kinematics(12, p=[0.5, 0.0, 0.3, 0.0, 0.0, gamma])
        k_port.FixValue(ctx, kin)
        F_port.FixValue(ctx, F)
        reach_tick(sim, k)
        out = sys.GetOutputPort("p_ref").Eval(ctx)[5], sys.GetOutputPort("mode").Eval(ctx)[0]
        if update:
            run_tick_updates(sim, k)
        return out

    zero, push = np.zeros(6), np.array([0, 0, 5.0, 0, 0, 0])
    assert tick(0, 0.3, zero) == (pytest.approx(0.3), 0.0)
    assert tick(1, 0.5, zero) == (pytest.approx(0.3), 0.0)      # held
    assert tick(2, 0.6, zero) == (pytest.approx(0.3), 0.0)
    assert tick(3, 0.7, push) == (pytest.approx(0.7), 1.0)      # manual: current yaw
    assert tick(4, 0.9, zero) == (pytest.approx(0.9), 0.0)      # re-activated: new held yaw
    assert tick(5, 1.0, zero, update=False) == (pytest.approx(0.9), 0.0)
    # On re-activation the difference history restarted: at tick 4 ṗ_ref = 0, so b has no
    # p̈_ref spike although p_ref's yaw jumped from 0.3 to 0.9 between automatic phases.
    kin = random_kinematics(12, p=[0.5, 0.0, 0.3, 0.0, 0.0, 1.0])
    b = sys.GetOutputPort("task").Eval(ctx).b
    p_ref = np.array([0.5, 0.0, 0.3, 0.0, 0.0, 0.9])
    e = p_ref - kin.p
    ed = np.zeros(6) - kin.pd    # tick 5: count 1 → ṗ_ref = (p_ref − p_ref,prev)/T_s = 0
    Kp, Kd, u = L3["K_p3"], L3["K_d3"], L3["u3a_plus"]
    np.testing.assert_allclose(b, Kd * ed + Kp * e + sign(ed + Kp / Kd * e) * u, atol=1e-12)


def test_level3_hold_rules():
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(13)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    # Automatic with a non-finite reference → hold.
    sys.GetInputPort("F").FixValue(ctx, np.zeros(6))
    sys.GetInputPort("p_ref_position").FixValue(ctx, [np.nan, 0.0, 0.3])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    task = sys.GetOutputPort("task").Eval(ctx)
    np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.pd)
    # Manual mode does not use the reference → no hold.
    sys.GetInputPort("F").FixValue(ctx, [0, 0, 3.0, 0, 0, 0])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 0.0
    # Non-finite wrench → manual, hold.
    sys.GetInputPort("F").FixValue(ctx, [0, 0, np.inf, 0, 0, 0])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    assert np.all(np.isfinite(sys.GetOutputPort("task").Eval(ctx).b))


# ---------------------------------------------------------------------------------------------
# Automatic cycle

POINTS = [[0.0, 0.0, 0.0], [0.1, 0.05, 0.0]]
CYCLE = dict(approach_distance=0.05, fast_speed=0.1, slow_speed=0.02, dwell_time=0.5, T_s=T_S)


def run_cycle(duration, mode_fn=lambda t: 0.0, X_fn=lambda t: RigidTransform([0.5, 0.0, 0.1]),
              tool_fn=None, p0=(0.5, 0.0, 0.3), hold_fn=None, **extra):
    """Cycle alone; the tool follows p_ref exactly (one tick late) unless tool_fn(t, p_ref);
    hold_fn(t) feeds the "hold" input (unconnected when None)."""
    cyc = AutomaticCycle(POINTS, None, **CYCLE, **extra)
    sim = Simulator(cyc)
    ctx = sim.get_mutable_context()
    tool = np.asarray(p0, float)
    log = []
    for k in range(int(round(duration / T_S)) + 1):
        t = k * T_S
        cyc.GetInputPort("mode").FixValue(ctx, [mode_fn(t)])
        cyc.GetInputPort("X_WO").FixValue(ctx, X_fn(t))
        cyc.GetInputPort("tool_p_W").FixValue(ctx, tool)
        if hold_fn is not None:
            cyc.GetInputPort("hold").FixValue(ctx, [hold_fn(t)])
        reach_tick(sim, k)
        p_ref = cyc.GetOutputPort("p_ref_position").Eval(ctx).copy()
        stage = cyc.GetOutputPort("auto_stage").Eval(ctx)[0]
        point = cyc.GetOutputPort("auto_point").Eval(ctx)[0]
        run_tick_updates(sim, k)
        log.append((t, mode_fn(t), stage, point, p_ref, tool.copy()))
        tool = p_ref if tool_fn is None else tool_fn(t, p_ref)
    return cyc, log


def compress(log):
    seq = []
    for _, _, s, p, _, _ in log:
        if not seq or seq[-1] != (int(p), int(s)):
            seq.append((int(p), int(s)))
    return seq


def test_cycle_visits_stages_in_order_and_cycles_over_points():
    cyc, log = run_cycle(30.0)
    seq = compress(log)
    expected = [(p, s) for _ in range(3) for p in (0, 1) for s in (1, 2, 3, 4)]
    assert len(seq) >= 9
    assert seq == expected[:len(seq)]
    assert (1, 4) in seq and seq.count((0, 1)) >= 2           # wrapped around to point 0
    # Stage 3 holds the surface point for dwell_time; stage 2 ends at it; stage 4 ends at A_k.
    X = RigidTransform([0.5, 0.0, 0.1])
    P0, A0 = (X.multiply(np.array(v)) for v in cyc.targets_O(0))
    def first_run(stage, point):
        idx = [k for k, r in enumerate(log) if r[2] == stage and r[3] == point]
        end = next((j for j, k in enumerate(idx) if j and k != idx[j - 1] + 1), len(idx))
        return [log[k] for k in idx[:end]]

    st3 = first_run(3, 0)
    dwell = len(st3) * T_S
    assert dwell == pytest.approx(CYCLE["dwell_time"], abs=2.5 * T_S)
    for r in st3:
        np.testing.assert_allclose(r[4], P0, atol=1e-12)
    last4 = first_run(4, 0)[-1]
    np.testing.assert_allclose(last4[4], A0, atol=1e-9)
    # Stage 2 is a slow straight line: peak speed = slow_speed, points on the segment A0-P0.
    st2 = np.array([r[4] for r in first_run(2, 0)])
    speed = np.linalg.norm(np.diff(st2, axis=0), axis=1) / T_S
    assert speed.max() == pytest.approx(CYCLE["slow_speed"], rel=0.02)
    u = (st2 - A0) @ (P0 - A0) / np.dot(P0 - A0, P0 - A0)
    np.testing.assert_allclose(st2, A0 + u[:, None] * (P0 - A0), atol=1e-12)
    dur2 = len(st2) * T_S
    assert dur2 == pytest.approx(segment_duration(CYCLE["approach_distance"],
                                                  CYCLE["slow_speed"]), abs=2.5 * T_S)


def test_cycle_pauses_in_manual_and_resumes_the_stage_it_was_in():
    # Interrupt during stage 2 of point 0; the operator moves the tool away meanwhile.
    t_int, t_res = 3.2, 5.0
    mode = lambda t: 1.0 if t_int <= t < t_res else 0.0
    away = np.array([0.47, 0.03, 0.2])

    def tool_fn(t, p_ref):
        return away if t_int <= t < t_res else p_ref

    _, log = run_cycle(25.0, mode_fn=mode, tool_fn=tool_fn)
    before = [r for r in log if r[0] < t_int][-1]
    during = [r for r in log if t_int <= r[0] < t_res]
    after = [r for r in log if r[0] >= t_res]
    assert before[2] == 2.0
    assert {(r[2], r[3]) for r in during} == {(2.0, 0.0)}     # paused
    assert (after[0][2], after[0][3]) == (2.0, 0.0)            # resumed the same stage
    # While paused the reference tracks the tool (no jump when automatic returns) ...
    np.testing.assert_allclose(during[-1][4], away, atol=1e-12)
    np.testing.assert_allclose(after[0][4], away, atol=1e-12)
    # ... and the resumed stage 2 still ends at the surface point, then 3, 4 follow.
    seq = compress(log)
    assert seq[:5] == [(0, 1), (0, 2), (0, 3), (0, 4), (1, 1)]
    P0 = RigidTransform([0.5, 0.0, 0.1]).multiply(np.zeros(3))
    st3 = [r for r in after if r[2] == 3.0]
    np.testing.assert_allclose(st3[0][4], P0, atol=1e-9)


def test_cycle_pauses_while_the_levels_hold():
    # A hold (e.g. stale vision) during stage 3's dwell: the robot stops where it is (here: stays
    # at the point), the cycle's time must not run on; afterwards the full dwell follows.
    _, ref = run_cycle(8.0)
    t3 = next(r[0] for r in ref if r[2] == 3.0)
    t_h, t_r = t3 + 0.1, t3 + 2.0              # longer than the dwell (0.5 s)
    hold = lambda t: 1.0 if t_h <= t < t_r else 0.0
    _, log = run_cycle(16.0, hold_fn=hold)
    during = [r for r in log if t_h <= r[0] < t_r]
    assert {(r[2], r[3]) for r in during} == {(3.0, 0.0)}
    after = [r for r in log if r[0] >= t_r]
    assert (after[0][2], after[0][3]) == (3.0, 0.0)
    dwell_after = sum(1 for r in after if r[2] == 3.0 and r[3] == 0.0) * T_S
    assert dwell_after == pytest.approx(CYCLE["dwell_time"], abs=2.5 * T_S)
    assert compress(log)[:5] == [(0, 1), (0, 2), (0, 3), (0, 4), (1, 1)]
    # Without the hold input the same run is the reference one (the port is optional).
    _, log0 = run_cycle(12.0, hold_fn=lambda t: 0.0)
    _, ref12 = run_cycle(12.0)
    assert [r[2:4] for r in log0] == [r[2:4] for r in ref12]


def test_cycle_resumed_dwell_returns_to_point_and_dwells_fully():
    # Reach stage 3 of point 0, interrupt in the middle of the dwell, resume.
    _, ref = run_cycle(8.0)
    t3 = next(r[0] for r in ref if r[2] == 3.0)
    t_int, t_res = t3 + 0.2, t3 + 1.5
    mode = lambda t: 1.0 if t_int <= t < t_res else 0.0
    away = np.array([0.5, 0.0, 0.2])          # lifted 0.1 m above the point
    _, log = run_cycle(25.0, mode_fn=mode,
                       tool_fn=lambda t, p: away if t_int <= t < t_res else p)
    after3 = [r for r in log if r[0] >= t_res and r[2] == 3.0]
    T_back = segment_duration(0.1, CYCLE["slow_speed"])
    assert len(after3) * T_S == pytest.approx(T_back + CYCLE["dwell_time"], abs=3 * T_S)
    assert compress(log)[:5] == [(0, 1), (0, 2), (0, 3), (0, 4), (1, 1)]


def test_cycle_follows_a_relocated_workpiece():
    X0, X1 = RigidTransform([0.5, 0.0, 0.1]), RigidTransform(RotationMatrix.MakeZRotation(0.3),
                                                             [0.6, 0.1, 0.1])
    _, log = run_cycle(9.0, X_fn=lambda t: X0 if t < 1.0 else X1)
    st3 = [r for r in log if r[2] == 3.0 and r[3] == 0.0]
    assert st3
    for r in st3:
        np.testing.assert_allclose(r[4], X1.multiply(np.zeros(3)), atol=1e-9)


def test_cycle_output_has_no_feedthrough_from_mode_and_validates():
    cyc = AutomaticCycle(POINTS, [[0, 0, 2.0], [0, 0.1, 1.0]], **CYCLE)
    out = cyc.GetOutputPort("p_ref_position").get_index()
    assert not cyc.HasDirectFeedthrough(cyc.GetInputPort("mode").get_index(), out)
    P, A = cyc.targets_O(1)
    np.testing.assert_allclose(A - P, 0.05 * np.array([0, 0.1, 1.0]) / np.hypot(0.1, 1.0))
    with pytest.raises(ValueError):
        AutomaticCycle([], None, **CYCLE)
    with pytest.raises(ValueError):
        AutomaticCycle(POINTS, None, **{**CYCLE, "slow_speed": 0.0})
    with pytest.raises(ValueError):
        AutomaticCycle(POINTS, [[0, 0, 0], [0, 0, 1]], **CYCLE)


# ---------------------------------------------------------------------------------------------
# Closed loop on an ideal Cartesian tool: the three levels + task priority + double integration.

class CartesianTool(LeafSystem):
    """A 6-DOF 'robot' whose joints are the pose p = [x y z α β γ] itself (J = I), tracking the
    commanded acceleration exactly; solves the task stack (000 Eqs 4-6) and integrates at T_s
    (Table 1 lines 27-33). Outputs the Kinematics the levels read."""

    def __init__(self, p0, num_levels=3):
        super().__init__()
        self._tasks = [self.DeclareAbstractInputPort(
            f"task_{i}", AbstractValue.Make(TaskEquation.empty(N))) for i in range(num_levels)]
        self._x = self.DeclareDiscreteState(np.concatenate([p0, np.zeros(6)]))
        self.DeclarePeriodicDiscreteUpdateEvent(T_S, 0.0, self._update)
        self.DeclareAbstractOutputPort("kinematics", lambda: AbstractValue.Make(Kinematics.empty(N)),
                                       self._calc_kin, {self.xd_ticket()})
        self.DeclareVectorOutputPort("tool_p_W", 3, lambda c, o: o.SetFromVector(
            c.get_discrete_state(self._x).get_value()[:3]), {self.xd_ticket()})
        self.DeclareVectorOutputPort("qdd_levels", 3 * N, self._calc_contrib)

    def kinematics(self, x):
        p, pd = x[:6], x[6:]
        R_NT = rotation_from_angles(*p[3:])
        R_WT = R_WN @ R_NT
        E = angular_rate_matrix(p[3], p[4])
        J_n = np.zeros((6, 6))
        J_n[:3, :3] = R_WT.T
        J_n[3:, 3:] = R_WT.T @ R_WN @ E
        return Kinematics(q=p.copy(), qd=pd.copy(), p=p.copy(), pd=pd.copy(), J=np.eye(6),
                          J_n=J_n, R_WT=R_WT, p_WT=p[:3].copy())

    def _calc_kin(self, context, out):
        out.set_value(self.kinematics(context.get_discrete_state(self._x).CopyToVector()))

    def _solve(self, context):
        tasks = [(t.A, t.b) for t in (port.Eval(context) for port in self._tasks)]
        return solve_task_priority(tasks, N, sv_threshold=1e-6)

    def _calc_contrib(self, context, out):
        out.SetFromVector(np.concatenate(self._solve(context).contributions))

    def _update(self, context, xd):
        x = context.get_discrete_state(self._x).CopyToVector()
        qdd = self._solve(context).qdd
        qd = x[6:] + qdd * T_S
        xd.get_mutable_vector(self._x).SetFromVector(np.concatenate([x[:6] + qd * T_S, qd]))


class FlatSurface(LeafSystem):
    """Plane z = 0 of the world: d = z of the tool, n = −e_z; F = weight after t_weight."""

    def __init__(self, weight, t_weight):
        super().__init__()
        self._p = self.DeclareVectorInputPort("tool_p_W", 3)
        self._kin = self.DeclareAbstractInputPort("kinematics",
                                                  AbstractValue.Make(Kinematics.empty(N)))
        self.DeclareVectorOutputPort("d", 1, lambda c, o: o.SetAtIndex(0, self._p.Eval(c)[2]))
        self.DeclareVectorOutputPort("n_W", 3, lambda c, o: o.SetFromVector([0.0, 0.0, -1.0]))
        self.DeclareVectorOutputPort("F", 6, self._calc_F)
        self._w, self._tw = weight, t_weight

    def _calc_F(self, context, out):
        f_W = np.array([0.0, 0.0, -self._w * 9.81]) if context.get_time() >= self._tw else np.zeros(3)
        R_WT = self._kin.Eval(context).R_WT
        out.SetFromVector(np.concatenate([R_WT.T @ f_W, np.zeros(3)]))


def run_approach_closed_loop(duration=30.0):
    p0 = np.array([0.5, 0.0, 0.25, 0.03, -0.02, 0.2])
    b = DiagramBuilder()
    robot = b.AddSystem(CartesianTool(p0))
    surf = b.AddSystem(FlatSurface(0.175, 2.3))
    l1 = b.AddSystem(ApproachAndBoundaryLevel(N, center_O=[0.0, 0.0, 0.1], **L1))
    l2 = b.AddSystem(SurfaceOrientationLevel(N, T_S, R_WN=R_WN, **L2))
    l3 = b.AddSystem(OperationModeLevel(N, T_S, **L3))
    X = b.AddSystem(ConstantValueSource(AbstractValue.Make(RigidTransform([0.5, 0.0, 0.0]))))
    one = b.AddSystem(ConstantVectorSource([1.0]))
    pref = b.AddSystem(ConstantVectorSource(p0[:3]))
    kin = robot.GetOutputPort("kinematics")
    b.Connect(robot.GetOutputPort("tool_p_W"), surf.GetInputPort("tool_p_W"))
    b.Connect(kin, surf.GetInputPort("kinematics"))
    for lv in (l1, l2, l3):
        b.Connect(kin, lv.GetInputPort("kinematics"))
    b.Connect(surf.GetOutputPort("d"), l1.GetInputPort("d"))
    b.Connect(surf.GetOutputPort("n_W"), l1.GetInputPort("n_W"))
    b.Connect(X.get_output_port(), l1.GetInputPort("X_WO"))
    b.Connect(one.get_output_port(), l1.GetInputPort("vision_valid"))
    b.Connect(surf.GetOutputPort("n_W"), l2.GetInputPort("n_W"))
    b.Connect(surf.GetOutputPort("F"), l3.GetInputPort("F"))
    b.Connect(pref.get_output_port(), l3.GetInputPort("p_ref_position"))
    b.Connect(l2.GetOutputPort("o_ref"), l3.GetInputPort("o_ref"))
    for i, lv in enumerate((l1, l2, l3)):
        b.Connect(lv.GetOutputPort("task"), robot.GetInputPort(f"task_{i}"))
    diagram = b.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    rows = []
    steps = int(round(duration / T_S))
    for k in range(steps + 1):
        reach_tick(sim, k)
        c_r = robot.GetMyContextFromRoot(ctx)
        x = c_r.get_discrete_state(0).CopyToVector()
        kinv = robot.kinematics(x)
        diag = l1.GetOutputPort("diagnostics").Eval(l1.GetMyContextFromRoot(ctx))
        F = surf.GetOutputPort("F").Eval(surf.GetMyContextFromRoot(ctx))
        mode = l3.GetOutputPort("mode").Eval(l3.GetMyContextFromRoot(ctx))[0]
        o_ref = l2.GetOutputPort("o_ref").Eval(l2.GetMyContextFromRoot(ctx))
        contrib = robot.GetOutputPort("qdd_levels").Eval(c_r)
        twist = kinv.J_n @ kinv.qd
        rows.append(dict(t=k * T_S, p=x[:6].copy(), F=F.copy(), diag=diag.copy(), mode=mode,
                         o_ref=o_ref.copy(), twist=twist, R=kinv.R_WT.copy(),
                         contrib=contrib.copy()))
    t = np.array([r["t"] for r in rows])
    P = np.array([r["p"] for r in rows])
    R = np.array([r["R"] for r in rows])
    rpy = np.array([RollPitchYaw(RotationMatrix(Rk)).vector() for Rk in R])
    contrib = np.array([r["contrib"] for r in rows])
    signals = {
        "robot/time": t, "robot/tool_p_W": P[:, :3], "robot/d": P[:, 2], "robot/d_true": P[:, 2],
        "robot/n_W": np.tile([0.0, 0.0, -1.0], (len(t), 1)),
        "robot/F_guide": np.array([r["F"] for r in rows]),
        "robot/tool_twist_T": np.array([r["twist"] for r in rows]),
        "robot/tool_rpy_W": rpy, "robot/tool_z_W": R[:, :, 2],
        "robot/approach_phi": np.array([r["diag"][0] for r in rows]),
        "robot/approach_active": np.array([r["diag"][1] for r in rows]),
        "robot/boundary_sigma": np.array([r["diag"][2] for r in rows]),
        "robot/boundary_phi": np.array([r["diag"][3] for r in rows]),
        "robot/boundary_active": np.array([r["diag"][4] for r in rows]),
        "robot/tool_p_boundary": np.array([r["diag"][5:] for r in rows]),
        "robot/mode": np.array([r["mode"] for r in rows]),
        "robot/o_ref": np.array([r["o_ref"] for r in rows]),
        "robot/q": P, "robot/q_cmd": P, "robot/qd_cmd": np.gradient(P, t, axis=0),
        "robot/qdd_cmd": contrib.reshape(len(t), 3, N).sum(axis=1),
        "robot/qdd_level1": contrib[:, :N], "robot/qdd_level2": contrib[:, N:2 * N],
        "robot/qdd_level3": contrib[:, 2 * N:],
    }
    return signals


def sanding_cfg():
    return SimpleNamespace(
        T_s=T_S,
        level1=SimpleNamespace(center=[0.0, 0.0, 0.1], **L1),
        level3=SimpleNamespace(**L3),
        automatic=SimpleNamespace(points=POINTS, dwell_time=CYCLE["dwell_time"]))


@pytest.fixture(scope="module")
def approach_signals():
    return run_approach_closed_loop(30.0)


def test_closed_loop_approach_reproduces_first_experiment(approach_signals):
    """Ideal tool, 000 §5.2 gains: the weight drives the tool down at F/C3, Level 1 takes over,
    the tool stops at ε_d; Level 2 keeps the axis on n; yaw does not move (000 Figs. 5-7)."""
    from hrc_drake.cells.sanding.checks import approach_checks

    s = approach_signals
    d = s["robot/d"]
    t = s["robot/time"]
    assert d.min() > 0.0
    assert L1["eps_d"] - 1e-3 <= d[-1] <= L1["eps_d"] + T_S * L1["u1_plus"]
    # The descent before activation is at the admittance speed m g / C3 (Fig. 5a, 2.3-6.3 s).
    t_act = t[np.argmax(s["robot/approach_active"] > 0.5)]
    assert 6.0 < t_act < 14.0
    mid = (t > 4.0) & (t < t_act - 0.2)
    v = -np.gradient(d, t)[mid]
    np.testing.assert_allclose(v, 0.175 * 9.81 / L3["C3"], rtol=0.03)
    checks = approach_checks(s, sanding_cfg())
    failed = [c for c in checks if not c.passed]
    assert not failed, failed


def test_level1_predictive_rows_predict_the_next_tick():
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


def test_cycle_waits_for_the_tool_to_reach_the_point_before_the_dwell():
    """reach_distance: stage 2 ends only when the tool is within reach_distance of P_k (the tool
    lags here like one slowed by Level 1's approach constraint), and the dwell is then complete;
    the wait is capped by reach_timeout."""
    X = RigidTransform([0.5, 0.0, 0.1])
    P0 = X.multiply(np.array(POINTS[0]))

    def lagging(t, p_ref, tool=[np.array([0.5, 0.0, 0.3])]):
        tool[0] = tool[0] + 0.01 * (p_ref - tool[0])          # first-order lag, τ ≈ 1 s
        return tool[0].copy()

    def stage_runs(log):
        runs = []
        for t, _, s_, p_, _, tool in log:
            if not runs or runs[-1][0] != (int(p_), int(s_)):
                runs.append([(int(p_), int(s_)), t, tool])
        return runs

    _, log = run_cycle(15.0, tool_fn=lagging, reach_distance=0.004, reach_timeout=10.0)
    runs = stage_runs(log)
    start3 = next(r for r in runs if r[0] == (0, 3))
    assert np.linalg.norm(start3[2] - P0) <= 0.004 + 1e-9          # at the point when dwelling
    t_end3 = next(r for r in runs if r[0] == (0, 4))[1]
    assert t_end3 - start3[1] == pytest.approx(CYCLE["dwell_time"], abs=2.5 * T_S)
    # Time based (no reach_distance): stage 3 starts while the tool is still far behind.
    _, log = run_cycle(15.0, tool_fn=lambda t, p, tool=[np.array([0.5, 0.0, 0.3])]:
                       (tool.__setitem__(0, tool[0] + 0.01 * (p - tool[0])), tool[0].copy())[1])
    start3_tb = next(r for r in stage_runs(log) if r[0] == (0, 3))
    assert np.linalg.norm(start3_tb[2] - P0) > 0.004
    # A point never reached: the wait ends after reach_timeout and the cycle goes on.
    _, log = run_cycle(12.0, tool_fn=lambda t, p: np.array([0.5, 0.0, 0.3]),
                       reach_distance=0.004, reach_timeout=1.0)
    assert (0, 4) in [r[0] for r in stage_runs(log)]
