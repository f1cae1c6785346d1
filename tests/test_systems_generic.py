"""Generic controller systems, each alone (CreateDefaultContext, FixValue, Eval, assert), a
kinematic closed loop, the F/T sensor on small discrete SAP plants, and the KR6 joint tracking."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    DiscreteContactApproximation,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
    WeldJoint,
)
from pydrake.geometry import Box, HalfSpace, ProximityProperties
from pydrake.multibody.plant import CoulombFriction
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, Sine, VectorLogSink

from hrc_drake.benchmarks.systems import (
    KR6_Q_TOOL_DOWN,
    R_WN_DOWN,
    SENSOR_WELD,
    TCP_FRAME,
    TOOL_BODY,
    add_kr6_with_sanding_tool,
    build_kinematic_loop,
    cases,
    kr6_control_plant,
)
from hrc_drake.control.orientation import rotation_from_angles
from hrc_drake.control.task_priority import solve_task_priority
from hrc_drake.systems.controller.command_integrator import CommandIntegrator
from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensor
from hrc_drake.systems.controller.joint_tracking import (
    JointTrackingReference,
    add_joint_tracking,
    pd_gains_for_bandwidth,
)
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

RNG_SEED = 7


@pytest.fixture(scope="module")
def kr6():
    plant, tcp = kr6_control_plant()
    kin = RobotKinematics(plant, tcp, R_WN_DOWN)
    return plant, tcp, kin


def _random_q(plant, rng):
    lo, hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    lo = np.maximum(lo, -2.5)
    hi = np.minimum(hi, 2.5)
    return lo + (hi - lo) * (0.2 + 0.6 * rng.random(len(lo)))


def _eval_kin(kin, q, qd):
    ctx = kin.CreateDefaultContext()
    kin.GetInputPort("state").FixValue(ctx, np.concatenate([q, qd]))
    return ctx, kin.GetOutputPort("kinematics").Eval(ctx)


# ------------------------------------------------------------------ RobotKinematics
def test_kinematics_ports_and_pose_match_drake(kr6):
    plant, tcp, kin = kr6
    rng = np.random.default_rng(RNG_SEED)
    q = _random_q(plant, rng)
    qd = rng.standard_normal(6) * 0.3
    ctx, k = _eval_kin(kin, q, qd)
    assert isinstance(k, Kinematics) and k.valid
    pctx = plant.CreateDefaultContext()
    plant.SetPositions(pctx, q)
    X = tcp.CalcPoseInWorld(pctx)
    np.testing.assert_allclose(k.p_WT, X.translation(), atol=1e-12)
    np.testing.assert_allclose(k.R_WT, X.rotation().matrix(), atol=1e-12)
    # p[3:] is the controller parametrization R_WT = R_WN Rx(α) Ry(β) Rz(γ)
    np.testing.assert_allclose(R_WN_DOWN.matrix() @ rotation_from_angles(*k.p[3:]), k.R_WT, atol=1e-10)
    np.testing.assert_allclose(kin.GetOutputPort("pose").Eval(ctx), k.p)
    np.testing.assert_allclose(kin.GetOutputPort("tool_p_W").Eval(ctx), X.translation())
    np.testing.assert_allclose(kin.GetOutputPort("tool_rpy_W").Eval(ctx),
                               RollPitchYaw(X.rotation()).vector(), atol=1e-12)
    np.testing.assert_allclose(k.pd, k.J @ qd, atol=1e-12)
    # tool twist = Drake's spatial velocity of the TCP frame, expressed in the tool frame
    plant.SetVelocities(pctx, qd)
    V_W = tcp.CalcSpatialVelocityInWorld(pctx)
    R_TW = X.rotation().matrix().T
    twist = kin.GetOutputPort("tool_twist_T").Eval(ctx)
    np.testing.assert_allclose(twist[:3], R_TW @ V_W.translational(), atol=1e-12)
    np.testing.assert_allclose(twist[3:], R_TW @ V_W.rotational(), atol=1e-12)
    assert kin.GetOutputPort("valid").Eval(ctx)[0] == 1.0
    # cached: a second evaluation returns the same object without recomputing
    assert kin.GetOutputPort("kinematics").Eval(ctx) is k


def test_analytic_jacobian_against_finite_differences(kr6):
    plant, _, kin = kr6
    rng = np.random.default_rng(RNG_SEED + 1)
    h = 1e-6
    for _ in range(5):
        q = _random_q(plant, rng)
        k = kin.compute(q, np.zeros(6))
        if abs(math.cos(k.p[4])) < 0.2:
            continue  # stay away from the parametrization singularity for the difference test
        J_fd = np.zeros((6, 6))
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            pp, pm = kin.compute(q + dq, np.zeros(6)).p, kin.compute(q - dq, np.zeros(6)).p
            d = pp - pm
            d[3:] = (d[3:] + math.pi) % (2 * math.pi) - math.pi
            J_fd[:, i] = d / (2 * h)
        np.testing.assert_allclose(k.J, J_fd, atol=2e-7, rtol=1e-6)


def test_tool_frame_jacobian_against_finite_differences_of_drake_transform(kr6):
    plant, tcp, kin = kr6
    rng = np.random.default_rng(RNG_SEED + 2)
    pctx = plant.CreateDefaultContext()

    def X(q):
        plant.SetPositions(pctx, q)
        return tcp.CalcPoseInWorld(pctx)

    h = 1e-6
    for _ in range(4):
        q = _random_q(plant, rng)
        k = kin.compute(q, np.zeros(6))
        R = X(q).rotation().matrix()
        Jn_fd = np.zeros((6, 6))
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            Xp, Xm = X(q + dq), X(q - dq)
            Jn_fd[:3, i] = R.T @ (Xp.translation() - Xm.translation()) / (2 * h)
            # ω_W from dR: R(q+h) R(q-h)^T ≈ exp([ω_W] 2h)
            dR = (Xp.rotation() @ Xm.rotation().inverse()).matrix()
            w_W = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / 2
            Jn_fd[3:, i] = R.T @ w_W / (2 * h)
        np.testing.assert_allclose(k.J_n, Jn_fd, atol=2e-7)


def test_yaw_rows_never_tilt_the_tool_axis(kr6):
    """Moving along the null space of the (α, β) rows only changes γ and position: z_T fixed."""
    plant, _, kin = kr6
    q = KR6_Q_TOOL_DOWN + np.array([0.1, 0.05, -0.1, 0.2, -0.1, 0.3])
    k = kin.compute(q, np.zeros(6))
    # joint direction that produces pure yaw rate (γ̇ = 1, everything else 0)
    dq = np.linalg.solve(k.J, np.array([0, 0, 0, 0, 0, 1.0]))
    k2 = kin.compute(q + 1e-5 * dq, np.zeros(6))
    np.testing.assert_allclose(k2.R_WT[:, 2], k.R_WT[:, 2], atol=1e-9)
    assert abs(k2.p[5] - k.p[5] - 1e-5) < 1e-9


def test_kinematics_invalid_on_non_finite_state_and_at_cos_beta_zero(kr6):
    plant, tcp, kin = kr6
    q = KR6_Q_TOOL_DOWN.copy()
    q[2] = np.nan
    ctx, k = _eval_kin(kin, q, np.zeros(6))
    assert not k.valid and kin.GetOutputPort("valid").Eval(ctx)[0] == 0.0
    assert np.all(k.J == 0.0) and np.all(k.J_n == 0.0)
    assert np.all(np.isfinite(kin.GetOutputPort("pose").Eval(ctx)))
    qd = np.zeros(6)
    qd[0] = np.inf
    _, k = _eval_kin(kin, KR6_Q_TOOL_DOWN, qd)
    assert not k.valid

    # A reference R_WN that puts the current tool orientation at β = π/2 exactly.
    R_WT = kin.compute(KR6_Q_TOOL_DOWN, np.zeros(6)).R_WT
    R_WN = R_WT @ RotationMatrix.MakeYRotation(math.pi / 2).matrix().T
    kin_s = RobotKinematics(plant, tcp, RotationMatrix(R_WN))
    ks = kin_s.compute(KR6_Q_TOOL_DOWN, np.ones(6))
    assert not ks.valid
    assert abs(abs(ks.p[4]) - math.pi / 2) < 1e-9
    assert np.all(np.isfinite(ks.J)) and np.all(np.isfinite(ks.pd))
    # slightly off the singularity it is valid again
    assert kin_s.compute(KR6_Q_TOOL_DOWN + np.array([0, 0, 0, 0, 0.05, 0]), np.zeros(6)).valid


# ------------------------------------------------------------------ TaskPrioritySolver
def _tasks(rng, n=6, rows=(2, 2, 6)):
    return [TaskEquation(rng.standard_normal((m, n)), rng.standard_normal(m), f"l{i}")
            for i, m in enumerate(rows)]


def _solver_ctx(solver, tasks):
    ctx = solver.CreateDefaultContext()
    for i, t in enumerate(tasks):
        solver.GetInputPort(f"task_{i}").FixValue(ctx, AbstractValue.Make(t))
    return ctx


def test_solver_matches_priority_recursion_and_reports_levels():
    rng = np.random.default_rng(RNG_SEED)
    tasks = _tasks(rng)
    solver = TaskPrioritySolver(6, 3, sv_threshold=1e-6)
    ctx = _solver_ctx(solver, tasks)
    ref = solve_task_priority([(t.A, t.b) for t in tasks], 6, 1e-6)
    qdd = solver.GetOutputPort("qdd_cmd").Eval(ctx)
    np.testing.assert_allclose(qdd, ref.qdd, atol=1e-12)
    levels = [solver.GetOutputPort(f"qdd_level{i + 1}").Eval(ctx) for i in range(3)]
    np.testing.assert_allclose(sum(levels), qdd, atol=1e-12)
    for lv, c in zip(levels, ref.contributions):
        np.testing.assert_allclose(lv, c, atol=1e-12)
    np.testing.assert_array_equal(solver.GetOutputPort("solver_rank").Eval(ctx), [2, 2, 2])
    np.testing.assert_array_equal(solver.GetOutputPort("level_dropped").Eval(ctx), [0, 0, 0])
    # level 1 is satisfied exactly (highest priority, full row rank)
    np.testing.assert_allclose(tasks[0].A @ qdd, tasks[0].b, atol=1e-10)


def test_solver_drops_non_finite_level_and_never_outputs_nan():
    rng = np.random.default_rng(RNG_SEED + 3)
    tasks = _tasks(rng)
    bad = TaskEquation(tasks[1].A.copy(), tasks[1].b.copy(), "bad")
    bad.b[1] = np.nan
    solver = TaskPrioritySolver(6, 3)
    ctx = _solver_ctx(solver, [tasks[0], bad, tasks[2]])
    qdd = solver.GetOutputPort("qdd_cmd").Eval(ctx)
    assert np.all(np.isfinite(qdd))
    np.testing.assert_array_equal(solver.GetOutputPort("level_dropped").Eval(ctx), [0, 1, 0])
    np.testing.assert_array_equal(solver.GetOutputPort("solver_rank").Eval(ctx), [2, 0, 4])
    np.testing.assert_array_equal(solver.GetOutputPort("qdd_level2").Eval(ctx), np.zeros(6))
    ref = solve_task_priority([(tasks[0].A, tasks[0].b), (np.zeros((0, 6)), np.zeros(0)),
                               (tasks[2].A, tasks[2].b)], 6)
    np.testing.assert_allclose(qdd, ref.qdd, atol=1e-12)
    # infinite entry in A of the top level: dropped too
    top = TaskEquation(tasks[0].A.copy(), tasks[0].b.copy())
    top.A[0, 0] = np.inf
    solver.GetInputPort("task_0").FixValue(ctx, AbstractValue.Make(top))
    assert np.all(np.isfinite(solver.GetOutputPort("qdd_cmd").Eval(ctx)))
    np.testing.assert_array_equal(solver.GetOutputPort("level_dropped").Eval(ctx), [1, 1, 0])


def test_solver_empty_levels_and_shape_errors():
    solver = TaskPrioritySolver(6, 2)
    ctx = _solver_ctx(solver, [TaskEquation.empty(6), TaskEquation.empty(6)])
    np.testing.assert_array_equal(solver.GetOutputPort("qdd_cmd").Eval(ctx), np.zeros(6))
    np.testing.assert_array_equal(solver.GetOutputPort("solver_rank").Eval(ctx), [0, 0])
    solver.GetInputPort("task_1").FixValue(ctx, AbstractValue.Make(TaskEquation(np.ones((2, 5)), np.ones(2))))
    with pytest.raises(ValueError, match="task_1"):
        solver.GetOutputPort("qdd_cmd").Eval(ctx)


# ------------------------------------------------------------------ CommandIntegrator
def test_integrator_follows_table1_lines_32_33():
    T_s = 0.01
    q0 = np.array([0.1, -0.2, 0.3])
    qdd = np.array([1.0, -2.0, 0.5])
    integ = CommandIntegrator(3, T_s, q0)
    ctx = integ.CreateDefaultContext()
    np.testing.assert_array_equal(integ.GetOutputPort("desired_state").Eval(ctx), np.r_[q0, 0, 0, 0])
    integ.GetInputPort("qdd_cmd").FixValue(ctx, qdd)
    q, qd = q0.copy(), np.zeros(3)
    for _ in range(5):
        xd = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
        ctx.SetDiscreteState(0, xd)
        qd = qd + qdd * T_s          # line 32
        q = q + qd * T_s             # line 33
        np.testing.assert_allclose(integ.GetOutputPort("q_cmd").Eval(ctx), q, atol=1e-15)
        np.testing.assert_allclose(integ.GetOutputPort("qd_cmd").Eval(ctx), qd, atol=1e-15)
        np.testing.assert_allclose(integ.GetOutputPort("qdd_applied").Eval(ctx), qdd)
        assert integ.GetOutputPort("fault").Eval(ctx)[0] == 0.0
    # outputs are state only (the joint loop receives what was held during the period)
    for i in range(integ.num_input_ports()):
        for o in range(integ.num_output_ports()):
            assert not integ.HasDirectFeedthrough(i, o)


def test_integrator_in_simulator_periodic_at_T_s():
    T_s = 0.01
    integ = CommandIntegrator(2, T_s, [0.0, 0.0])
    b = DiagramBuilder()
    b.AddSystem(integ)
    src = b.AddSystem(ConstantVectorSource([2.0, -1.0]))
    b.Connect(src.get_output_port(), integ.GetInputPort("qdd_cmd"))
    d = b.Build()
    sim = Simulator(d)
    sim.AdvanceTo(0.095)  # updates at t = 0, 0.01, ..., 0.09: 10 ticks
    ctx = integ.GetMyContextFromRoot(sim.get_context())
    k = 10
    np.testing.assert_allclose(integ.GetOutputPort("qd_cmd").Eval(ctx), [2.0 * k * T_s, -1.0 * k * T_s])
    # q after k semi-implicit steps: a T_s^2 k (k + 1) / 2
    np.testing.assert_allclose(integ.GetOutputPort("q_cmd").Eval(ctx),
                               np.array([2.0, -1.0]) * T_s**2 * k * (k + 1) / 2)


def test_integrator_hold_decelerates_to_a_stop_together():
    T_s = 0.01
    integ = CommandIntegrator(3, T_s, np.zeros(3), hold_decel=4.0)
    ctx = integ.CreateDefaultContext()
    integ.set_commanded_state(ctx, np.zeros(3), [0.8, -0.4, 0.2])
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [10.0, 10.0, 10.0])  # ignored while holding
    integ.GetInputPort("hold").FixValue(ctx, [1.0])
    speeds = []
    for _ in range(40):
        x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
        ctx.SetDiscreteState(0, x)
        qd = x[3:6]
        speeds.append(qd.copy())
        a = x[6:9]
        assert np.max(np.abs(a)) <= 4.0 + 1e-12
        # direction kept: velocity stays parallel to the initial one
        np.testing.assert_allclose(np.cross(qd, [0.8, -0.4, 0.2]), 0.0, atol=1e-12)
    speeds = np.array(speeds)
    norms = np.abs(speeds[:, 0])
    assert np.all(np.diff(norms) <= 1e-12)
    stop = int(np.argmax(norms == 0.0))
    assert stop == 19  # 0.8 rad/s at 4 rad/s² -> 0.2 s = 20 ticks
    assert np.all(speeds[stop:] == 0.0)
    assert integ.GetOutputPort("fault").Eval(ctx)[0] == 0.0


def test_integrator_non_finite_input_holds_and_faults():
    integ = CommandIntegrator(2, 0.01, [0.5, 0.5])
    ctx = integ.CreateDefaultContext()
    integ.set_commanded_state(ctx, [0.5, 0.5], [0.01, -0.02])
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [np.nan, 1.0])
    x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
    ctx.SetDiscreteState(0, x)
    assert np.all(np.isfinite(integ.GetOutputPort("desired_state").Eval(ctx)))
    assert integ.GetOutputPort("fault").Eval(ctx)[0] == 1.0
    np.testing.assert_allclose(integ.GetOutputPort("qd_cmd").Eval(ctx), [0.0, 0.0], atol=1e-15)
    # a non-finite hold signal also holds
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [1.0, 1.0])
    integ.GetInputPort("hold").FixValue(ctx, [np.nan])
    x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
    np.testing.assert_array_equal(x[2:4], [0.0, 0.0])


def test_integrator_acceleration_bound_keeps_direction_and_limits_clamp():
    integ = CommandIntegrator(2, 0.01, [0.0, 0.0], qdd_max=[1.0, 4.0], q_lower=[-1, -1], q_upper=[1, 0.0005])
    ctx = integ.CreateDefaultContext()
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [2.0, 4.0])
    x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
    np.testing.assert_allclose(x[4:6], [1.0, 2.0])  # scaled by 1/2: direction kept
    ctx.SetDiscreteState(0, x)
    for _ in range(3):
        x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
        ctx.SetDiscreteState(0, x)
    assert x[1] == 0.0005 and x[3] == 0.0  # joint 2 clamped at its upper limit, velocity zeroed
    assert x[0] > 0.0 and x[2] > 0.0
    with pytest.raises(ValueError):
        CommandIntegrator(2, 0.01, [2.0, 0.0], q_lower=[-1, -1], q_upper=[1, 1])
    with pytest.raises(ValueError):
        CommandIntegrator(2, 0.0, [0.0, 0.0])


# ------------------------------------------------------------------ closed loop
def test_kinematic_closed_loop_reaches_pose_target():
    """Kinematics -> 3 pose levels -> solver -> integrator with q = q_c: the tool converges to
    the target pose (000 Eq 23 shape, K_p3 = 2, K_d3 = 4.2)."""
    p_ref = [0.50, 0.08, 0.62, 0.10, -0.08, 2.90]  # start: [0.445, 0, 0.73, 0, 0, ±π]
    diagram, s = build_kinematic_loop(p_ref, T_s=0.01, qdd_max=20.0)
    sim = Simulator(diagram)
    sim.AdvanceTo(14.0)  # slow pole of s² + 4.2 s + 2: τ = 1.8 s
    kin = s["kinematics"]
    k = kin.GetOutputPort("kinematics").Eval(kin.GetMyContextFromRoot(sim.get_context()))
    assert k.valid
    np.testing.assert_allclose(k.p, p_ref, atol=5e-4)
    assert np.linalg.norm(k.qd) < 2e-2
    ictx = s["integrator"].GetMyContextFromRoot(sim.get_context())
    assert s["integrator"].GetOutputPort("fault").Eval(ictx)[0] == 0.0


def test_near_wrist_singularity_the_applied_acceleration_stays_bounded():
    """Start 0.6° from the KR6 wrist singularity (A5 = 0) and ask for a roll (about the axis normal to A5 and A4 = A6) + position change: the
    priority solution grows large (small singular values), the integrator's bound keeps the
    applied q̈ within qdd_max and every command finite."""
    q0 = np.array([0.0, -1.0, 2.57, 0.0, 0.01, 0.0])
    plant, tcp = kr6_control_plant()
    p0 = RobotKinematics(plant, tcp, R_WN_DOWN).compute(q0, np.zeros(6)).p
    p_ref = p0 + np.array([0.05, 0.05, 0.0, 0.3, 0.0, 0.0])  # roll about x: the lost direction
    qdd_max = 10.0
    diagram, s = build_kinematic_loop(p_ref, T_s=0.01, q0=q0, qdd_max=qdd_max, log_period=0.01)
    sim = Simulator(diagram)
    sim.AdvanceTo(3.0)
    ctx = sim.get_context()
    raw = s["log_qdd_cmd"].FindLog(ctx).data()
    applied = s["log_qdd_applied"].FindLog(ctx).data()
    xd = s["log_desired_state"].FindLog(ctx).data()
    assert np.all(np.isfinite(raw)) and np.all(np.isfinite(xd))
    assert np.max(np.abs(raw)) > 3 * qdd_max         # the singular direction is really excited
    assert np.max(np.abs(applied)) == pytest.approx(qdd_max)  # the bound was active and held


# ------------------------------------------------------------------ ForceTorqueSensor
class _WrenchOnTool(LeafSystem):
    """Applies a constant wrench F_T (tool frame, about p_BP) to the tool, optionally from t_on."""

    def __init__(self, body, p_BP, R_BT, F_T, t_on=0.0):
        super().__init__()
        self._body, self._p, self._R_BT = body, np.asarray(p_BP, float), R_BT
        self._F, self._t_on = np.asarray(F_T, float), t_on
        self.DeclareAbstractInputPort("poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, output):
        X_WB = self.get_input_port(0).Eval(context)[self._body.index()]
        R_WT = (X_WB.rotation() @ self._R_BT).matrix()
        F = self._F if context.get_time() >= self._t_on else np.zeros(6)
        e = ExternallyAppliedSpatialForce()
        e.body_index = self._body.index()
        e.p_BoBq_B = self._p
        e.F_Bq_W = SpatialForce(R_WT @ F[3:], R_WT @ F[:3])
        output.set_value([e])


def _sensor_rig(moving: bool, F_T, sensor_kwargs=None, t_on=0.0):
    """Sensor body on the world (welded, tilted) or on a 2-joint swinging arm; the tool welded to
    it through frames with offsets and rotations; a known wrench on the tool."""
    b = DiagramBuilder()
    plant = b.AddSystem(MultibodyPlant(1e-3))
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    sensor_body = plant.AddRigidBody("sensor", SpatialInertia.SolidBoxWithMass(0.3, .05, .05, .02))
    tool = plant.AddRigidBody("tool", SpatialInertia.SolidBoxWithMass(1.2, .1, .1, .15).Shift([-0.01, 0.02, -0.07]))
    if moving:
        arm = plant.AddRigidBody("arm", SpatialInertia.SolidBoxWithMass(2, .5, .05, .05).Shift([-0.25, 0, 0]))
        j1 = plant.AddJoint(RevoluteJoint("j1", plant.world_frame(), arm.body_frame(), [0, 1, 0]))
        plant.AddJointActuator("a1", j1)
        F = plant.AddFrame(FixedOffsetFrame("Fa", arm.body_frame(), RigidTransform([0.5, 0, 0])))
        j2 = plant.AddJoint(RevoluteJoint("j2", F, sensor_body.body_frame(), [1, 0, 0]))
        plant.AddJointActuator("a2", j2)
    else:
        plant.WeldFrames(plant.world_frame(), sensor_body.body_frame(),
                         RigidTransform(RollPitchYaw(0.3, -0.5, 1.0), [0, 0, 1]))
    Jp = plant.AddFrame(FixedOffsetFrame("Jp", sensor_body.body_frame(),
                                         RigidTransform(RollPitchYaw(0.1, 0.2, 0.3), [0, 0, 0.02])))
    Jc = plant.AddFrame(FixedOffsetFrame("Jc", tool.body_frame(),
                                         RigidTransform(RollPitchYaw(-0.3, 0.1, 0.5), [0.01, 0, -0.03])))
    weld = plant.AddJoint(WeldJoint("ft_weld", Jp, Jc, RigidTransform()))
    plant.Finalize()
    if moving:
        sine = b.AddSystem(Sine([8.0, 0.5], [3.0, 7.0], [0.0, 1.0]))
        b.Connect(sine.get_output_port(0), plant.get_actuation_input_port())
    p_BP = np.array([0.0, 0.0, 0.1])
    R_BT = RotationMatrix(RollPitchYaw(0.2, -0.1, 0.4))
    kw = dict(period=1e-3)
    kw.update(sensor_kwargs or {})
    sensor = b.AddSystem(ForceTorqueSensor(plant, weld, tool, p_BP, R_tool_body_to_tool=R_BT, **kw))
    push = b.AddSystem(_WrenchOnTool(tool, p_BP, R_BT, F_T, t_on))
    b.Connect(plant.get_body_poses_output_port(), push.get_input_port(0))
    b.Connect(push.get_output_port(0), plant.get_applied_spatial_force_input_port())
    return b, plant, sensor


F_KNOWN = np.array([0.5, -2.0, 3.0, 0.1, 0.2, -0.05])


def test_reaction_forces_of_the_weld_give_the_external_wrench_static():
    """Drake 1.51's discrete SAP plant reports weld reaction forces; the sensor turns them into
    the external wrench on the tool, weight compensated, about the tool point, in the tool frame."""
    b, plant, sensor = _sensor_rig(False, F_KNOWN)
    sensor.connect_to_plant(b, plant, compensate_inertia=False)
    d = b.Build()
    sim = Simulator(d)
    sim.AdvanceTo(0.05)
    ctx = sensor.GetMyContextFromRoot(sim.get_context())
    np.testing.assert_allclose(sensor.GetOutputPort("wrench").Eval(ctx), F_KNOWN, atol=1e-9)
    assert sensor.GetOutputPort("valid").Eval(ctx)[0] == 1.0
    # the raw reaction carries the tool weight (12 N) that the reading does not show
    raw = plant.get_reaction_forces_output_port().Eval(plant.GetMyContextFromRoot(sim.get_context()))
    assert np.linalg.norm(raw[sensor._joint_index].translational()) > 8.0


def test_tool_weight_is_compensated_and_push_along_tool_z_reads_positive():
    b, plant, sensor = _sensor_rig(False, [0, 0, 4.0, 0, 0, 0], t_on=0.02)
    sensor.connect_to_plant(b, plant, compensate_inertia=False)
    sim = Simulator(b.Build())
    sim.AdvanceTo(0.015)
    ctx = sensor.GetMyContextFromRoot(sim.get_context())
    np.testing.assert_allclose(sensor.GetOutputPort("wrench").Eval(ctx), np.zeros(6), atol=1e-9)
    sim.AdvanceTo(0.05)
    w = sensor.GetOutputPort("wrench").Eval(ctx)
    assert w[2] == pytest.approx(4.0, abs=1e-9)
    np.testing.assert_allclose(np.delete(w, 2), 0.0, atol=1e-9)


def test_sensor_inertia_compensation_on_a_swinging_arm():
    """With velocities and accelerations connected, the reading stays at the applied wrench while
    the tool swings at tens of m/s²; without them it is off by the inertial load."""
    errs = {}
    for comp in (True, False):
        b, plant, sensor = _sensor_rig(True, F_KNOWN)
        sensor.connect_to_plant(b, plant, compensate_inertia=comp)
        sim = Simulator(b.Build())
        ctx = sensor.GetMyContextFromRoot(sim.get_context())
        e = 0.0
        for t in np.arange(0.05, 1.0, 0.05):
            sim.AdvanceTo(t)
            e = max(e, np.max(np.abs(sensor.GetOutputPort("wrench").Eval(ctx) - F_KNOWN)))
        errs[comp] = e
    assert errs[True] < 0.02
    assert errs[False] > 10.0


def test_contact_force_on_the_tool_is_measured():
    """A tool resting on the ground below a free-sliding sensor body: the sensor reads the ground
    contact force on the tool = (m_sensor + m_tool) g, with the tool weight compensated."""
    b = DiagramBuilder()
    plant, sg = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"), b)
    m_s, m_t = 0.4, 1.0
    sensor_body = plant.AddRigidBody("sensor", SpatialInertia.SolidBoxWithMass(m_s, .05, .05, .02))
    tool = plant.AddRigidBody("tool", SpatialInertia.SolidBoxWithMass(m_t, .1, .1, .1))
    plant.AddJoint(PrismaticJoint("slide", plant.world_frame(), sensor_body.body_frame(), [0, 0, 1]))
    weld = plant.AddJoint(WeldJoint("ft_weld", sensor_body.body_frame(), tool.body_frame(),
                                    RigidTransform([0, 0, -0.06])))
    props = ProximityProperties()
    from pydrake.geometry import AddContactMaterial
    AddContactMaterial(dissipation=5.0, point_stiffness=1e5, friction=CoulombFriction(0.5, 0.5),
                       properties=props)
    plant.RegisterCollisionGeometry(tool, RigidTransform(), Box(.1, .1, .1), "tool_box", props)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", props)
    plant.Finalize()
    sensor = b.AddSystem(ForceTorqueSensor(plant, weld, tool, [0, 0, -0.05], 1e-3))
    sensor.connect_to_plant(b, plant)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(ctx), [0.115])
    sim = Simulator(d, ctx)
    sim.AdvanceTo(1.0)
    w = sensor.GetOutputPort("wrench").Eval(sensor.GetMyContextFromRoot(ctx))
    g = 9.81
    assert w[2] == pytest.approx((m_s + m_t) * g, rel=2e-3)
    np.testing.assert_allclose(w[[0, 1, 3, 4, 5]], 0.0, atol=1e-6)


def test_sensor_filter_noise_bias_and_faults():
    cutoff, period = 20.0, 1e-3
    std = np.array([0.1, 0.1, 0.2, 0.01, 0.01, 0.01])
    bias = np.array([0.3, 0, 0, 0, 0, 0.02])
    faults = [(0.20, 0.25, "nan"), (0.30, 0.35, "freeze")]
    F = np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0])

    def run(seed, noise):
        kw = dict(period=period, cutoff_hz=cutoff, seed=seed, faults=faults,
                  noise_std=std if noise else None, bias=bias if noise else None)
        b, plant, sensor = _sensor_rig(False, F, kw, t_on=0.1)
        sensor.connect_to_plant(b, plant, compensate_inertia=False)
        log = b.AddSystem(VectorLogSink(6, period))
        b.Connect(sensor.GetOutputPort("wrench"), log.get_input_port())
        vlog = b.AddSystem(VectorLogSink(1, period))
        b.Connect(sensor.GetOutputPort("valid"), vlog.get_input_port())
        sim = Simulator(b.Build())
        sim.AdvanceTo(0.6)
        L = log.FindLog(sim.get_context())
        return L.sample_times(), L.data().T, vlog.FindLog(sim.get_context()).data()[0]

    t, w, valid = run(1, noise=False)
    a = 1.0 - math.exp(-2 * math.pi * cutoff * period)
    # first-order step response: the force is applied by the plant step starting at t = 0.1, the
    # sensor sees it from the sample at 0.101 on.
    k = np.round((t - 0.1) / period).astype(int)
    sel = (k >= 1) & (t < 0.2)
    np.testing.assert_allclose(w[sel, 2], 5.0 * (1 - (1 - a) ** k[sel]), atol=1e-8)
    nan_sel = (t > 0.2005) & (t < 0.2495)
    assert np.all(np.isnan(w[nan_sel])) and np.all(valid[nan_sel] == 0.0)
    after = (t > 0.251) & (t < 0.3)
    assert np.all(np.isfinite(w[after])) and np.all(valid[after] == 1.0)
    frz = (t > 0.3005) & (t < 0.3495)
    assert np.all(w[frz] == w[np.argmin(np.abs(t - 0.3))])
    assert np.all(valid[frz] == 1.0)

    t1, w1, _ = run(1, noise=True)
    t2, w2, _ = run(1, noise=True)
    t3, w3, _ = run(2, noise=True)
    np.testing.assert_array_equal(w1[np.isfinite(w1)], w2[np.isfinite(w2)])  # same seed: same noise
    steady = (t1 > 0.4)
    assert not np.allclose(w1[steady], w3[steady])
    # steady mean = F + bias; std of the filtered noise = std sqrt(a / (2 - a))
    sd = std * math.sqrt(a / (2 - a))  # std of first-order-filtered white noise
    # ~200 samples, correlated over ~1/a = 8 samples: ~25 independent ones
    assert np.all(np.abs(w1[steady].mean(0) - (F + bias)) < 4 * sd / math.sqrt(25))
    ratio = w1[steady].std(0) / sd
    assert np.all((ratio > 0.6) & (ratio < 1.4))


def test_sensor_rejects_bad_arguments():
    b, plant, _ = _sensor_rig(False, F_KNOWN)
    weld = plant.GetJointByName("ft_weld")
    tool = plant.GetBodyByName("tool")
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, tool, [0, 0, 0], period=0.0)
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, tool, [0, 0, 0], 1e-3, faults=[(0.2, 0.1, "nan")])
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, tool, [0, 0, 0], 1e-3, faults=[(0.1, 0.2, "spike")])
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, plant.world_body(), [0, 0, 0], 1e-3)  # not on the weld


# ------------------------------------------------------------------ joint tracking (KR6)
def _tracking_rig(mode, kp, kd, command_period=0.01, push_N=0.0, T_s=0.01):
    control_plant, _ = kr6_control_plant()
    b = DiagramBuilder()
    plant = b.AddSystem(MultibodyPlant(1e-3))
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    robot, tool = add_kr6_with_sanding_tool(plant)
    plant.Finalize()
    ref = add_joint_tracking(b, plant, robot, control_plant, kp, kd, mode=mode,
                             command_period=command_period)
    q0 = KR6_Q_TOOL_DOWN
    integ = b.AddSystem(CommandIntegrator(6, T_s, q0))
    b.Connect(integ.GetOutputPort("desired_state"), ref.GetInputPort("desired_state"))
    w = 2 * math.pi * 0.5
    amp = np.array([0.5, 0.4, -0.4, 1.0, 0.8, 1.5]) * 0.5 * w
    acc = b.AddSystem(Sine(amp, np.full(6, w), np.full(6, math.pi / 2)))  # amp w cos(w t)
    b.Connect(acc.get_output_port(0), integ.GetInputPort("qdd_cmd"))
    body = plant.GetBodyByName(TOOL_BODY, tool)
    class _WorldPush(LeafSystem):
        def __init__(s):
            super().__init__()
            s.DeclareAbstractOutputPort(
                "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), s._calc)

        def _calc(s, context, output):
            e = ExternallyAppliedSpatialForce()
            e.body_index = body.index()
            e.p_BoBq_B = np.zeros(3)
            f = push_N if context.get_time() >= 1.0 else 0.0
            e.F_Bq_W = SpatialForce(np.zeros(3), np.array([f, 0.0, 0.0]))
            output.set_value([e])

    wp = b.AddSystem(_WorldPush())
    b.Connect(wp.get_output_port(0), plant.get_applied_spatial_force_input_port())
    log = b.AddSystem(VectorLogSink(6, T_s))
    b.Connect(ref.GetOutputPort("tracking_error"), log.get_input_port())
    qlog = b.AddSystem(VectorLogSink(12, T_s))
    b.Connect(plant.get_state_output_port(robot), qlog.get_input_port())
    d = b.Build()
    ctx = d.CreateDefaultContext()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(ctx), robot, q0)
    sim = Simulator(d, ctx)
    sim.AdvanceTo(2.0)
    L = log.FindLog(ctx)
    return L.sample_times(), L.data().T, qlog.FindLog(ctx).data().T[:, :6]


def test_kr6_pd_tracking_of_a_smooth_joint_trajectory():
    control_plant, _ = kr6_control_plant()
    kp, kd = pd_gains_for_bandwidth(control_plant, KR6_Q_TOOL_DOWN, 100.0)
    t, e, q = _tracking_rig("pd", kp, kd, push_N=10.0)
    free = (t > 0.2) & (t < 1.0)
    pushed = t > 1.05
    assert np.max(np.abs(e[free])) < 5e-5       # < 0.05 mrad on every joint
    assert np.max(np.abs(e[pushed])) < 5e-4     # 10 N on the tool: < 0.5 mrad
    # The robot really follows the command: q_c(t) of the integrator in closed form (q̈ = a w
    # cos(w t) sampled at T_s) against the measured joints, to within d_c.
    w = 2 * math.pi * 0.5
    amp = np.array([0.5, 0.4, -0.4, 1.0, 0.8, 1.5]) * 0.5 * w
    T_s = 0.01
    qd_c, q_c, q_cmd = np.zeros(6), KR6_Q_TOOL_DOWN.copy(), []
    for k in range(len(t)):
        q_cmd.append(q_c.copy())  # logged at t_k: the command issued at t_{k-1}, target for t_k
        qd_c = qd_c + amp * np.cos(w * k * T_s) * T_s
        q_c = q_c + qd_c * T_s
    q_cmd = np.array(q_cmd)
    np.testing.assert_allclose(q_cmd[free] - q[free], e[free], atol=1e-9)
    assert np.max(np.abs(q[:, 5] - KR6_Q_TOOL_DOWN[5])) > 0.4  # joint 6 swung by ~0.48 rad


def test_kr6_inverse_dynamics_tracking_and_staircase_reference_is_worse():
    t, e, _ = _tracking_rig("inverse_dynamics", (2 * math.pi * 50) ** 2, 2 * 2 * math.pi * 50)
    assert np.max(np.abs(e[t > 0.2])) < 1e-4
    control_plant, _ = kr6_control_plant()
    kp, kd = pd_gains_for_bandwidth(control_plant, KR6_Q_TOOL_DOWN, 100.0)
    t2, e2, _ = _tracking_rig("pd", kp, kd, command_period=None)
    # holding q_c for the period (no interpolation) lags by about q̇ T_s
    assert np.max(np.abs(e2[t2 > 0.2])) > 20 * np.max(np.abs(e[t > 0.2]))


def test_joint_tracking_rejects_mismatched_control_plant():
    b = DiagramBuilder()
    plant = b.AddSystem(MultibodyPlant(1e-3))
    robot, _ = add_kr6_with_sanding_tool(plant)
    plant.Finalize()
    other = MultibodyPlant(0.0)
    body = other.AddRigidBody("b", SpatialInertia.SolidBoxWithMass(1, .1, .1, .1))
    other.AddJoint(RevoluteJoint("j", other.world_frame(), body.body_frame(), [0, 0, 1]))
    other.Finalize()
    with pytest.raises(ValueError):
        add_joint_tracking(b, plant, robot, other, 1.0, 1.0)


def test_tracking_reference_interpolates_the_held_command():
    ref = JointTrackingReference(2, command_period=0.01, lookahead=0.001)
    ctx = ref.CreateDefaultContext()
    q_c, qd_c = np.array([1.0, 2.0]), np.array([0.5, -1.0])
    ref.GetInputPort("desired_state").FixValue(ctx, np.r_[q_c, qd_c])
    ref.GetInputPort("measured_state").FixValue(ctx, np.zeros(4))
    for t, remaining in [(0.0, 0.0), (0.003, 0.007), (0.01, 0.0), (0.0199, 0.0001)]:
        ctx.SetTime(t)
        np.testing.assert_allclose(ref.GetOutputPort("tracking_error").Eval(ctx), q_c - qd_c * remaining, atol=1e-12)
        r = ref.GetOutputPort("reference_state").Eval(ctx)
        np.testing.assert_allclose(r[:2], q_c - qd_c * (remaining - 0.001), atol=1e-12)
        np.testing.assert_array_equal(r[2:], qd_c)
    # reference_state does not depend on the measured state (no loop through the plant)
    assert not ref.HasDirectFeedthrough(1, 0)


# ------------------------------------------------------------------ bench cases
def test_bench_cases_run():
    cs = cases(quick=True)
    names = [c.name for c in cs]
    assert len(set(names)) == len(names) and any("tick" in n for n in names)
    for c in cs:
        c.fn()


def test_solver_activates_predictive_one_side_rows_one_step_ahead():
    """A level carrying OneSideRows (hrc_drake/control/one_side.py): the solver adds the row that
    the lower level's command would violate at the next tick, holds it at φ_{k+1} = 0, and says so
    on "one_side_active"; without a prediction, the level's non-zero rows are reported."""
    from hrc_drake.control.one_side import OneSideRows
    from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver
    from hrc_drake.systems.controller.types import TaskEquation

    n, T_s = 2, 0.01
    rows = OneSideRows(phi=np.array([-0.01, -0.5]), phi_free=np.array([-0.01, -0.5]),
                       L=np.array([[1.0, 0.0], [0.0, 1.0]]), T_s=T_s, reach_rate=np.array([0.65, 0.65]))
    level1 = TaskEquation(A=np.zeros((2, n)), b=np.zeros(2), name="l1", one_side=rows)
    level2 = TaskEquation(A=np.eye(n), b=np.array([5.0, 5.0]), name="l2")
    solver = TaskPrioritySolver(n, 2, one_side_rows=(2,))
    ctx = solver.CreateDefaultContext()
    solver.GetInputPort("task_0").FixValue(ctx, level1)
    solver.GetInputPort("task_1").FixValue(ctx, level2)
    qdd = solver.GetOutputPort("qdd_cmd").Eval(ctx)
    assert list(solver.GetOutputPort("one_side_active").Eval(ctx)) == [1.0, 0.0]
    assert rows.predicted(qdd)[0] == pytest.approx(0.0, abs=1e-12)   # held on φ = 0
    assert qdd[1] == pytest.approx(5.0)                               # the free row lets level 2 act
    paper = TaskEquation(A=np.array([[0.0, 0.0], [0.0, 2.0]]), b=np.array([0.0, -0.65]), name="l1")
    solver.GetInputPort("task_0").FixValue(ctx, paper)
    assert list(solver.GetOutputPort("one_side_active").Eval(ctx)) == [0.0, 1.0]


def test_pose_smoother_turns_steps_into_a_smooth_pose_and_holds_on_bad_input():
    """hrc_drake/systems/signals/pose_smoother.py: a 0.1 mm / 0.05° step of the input reaches the output
    with a continuous rate (no backward-difference spike), converges to it, and a non-finite input
    leaves the output where it was."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.systems.analysis import Simulator

    from hrc_drake.systems.signals.pose_smoother import PoseSmoother

    T_s, tau = 0.01, 0.05
    sm = PoseSmoother(T_s, tau)
    sim = Simulator(sm)
    ctx = sim.get_mutable_context()
    X0 = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3), [0.7, 0.0, 0.3])
    X1 = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3 + np.radians(0.05)), [0.7, 0.0, 0.3001])
    sm.GetInputPort("X_in").FixValue(ctx, X0)
    sim.AdvanceTo(0.1)
    out = lambda: sm.GetOutputPort("X_WO").Eval(ctx)  # noqa: E731
    assert np.allclose(out().GetAsMatrix4(), X0.GetAsMatrix4())
    sm.GetInputPort("X_in").FixValue(ctx, X1)
    z = []
    for k in range(1, 80):
        sim.AdvanceTo(0.1 + (k + 0.5) * T_s)    # between two updates
        z.append(out().translation()[2])
    acc = np.diff(np.asarray(z), 2) / T_s**2
    assert np.max(np.abs(acc)) < 0.1 * 1e-4 / T_s**2            # a raw step: 1e-4 / T_s² = 1 m/s²
    assert z[-1] == pytest.approx(0.3001, abs=2e-6)
    assert np.allclose(out().rotation().matrix(), X1.rotation().matrix(), atol=1e-6)
    M = X1.GetAsMatrix4()
    M[0, 3] = np.nan
    sm.GetInputPort("X_in").FixValue(ctx, RigidTransform(M))
    sim.AdvanceTo(sim.get_context().get_time() + 0.1)
    assert np.all(np.isfinite(out().GetAsMatrix4()))
    with pytest.raises(ValueError):
        PoseSmoother(T_s, 0.0)
