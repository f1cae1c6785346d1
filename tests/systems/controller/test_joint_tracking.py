"""Joint tracking (hrc_drake/systems/controller/joint_tracking.py) of the KR6 + sanding tool on a
discrete SAP plant: PD and inverse dynamics following the CommandIntegrator, a push on the tool,
the interpolated reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import DiscreteContactApproximation, ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Sine, VectorLogSink

from hrc_drake.cells.sanding.scene import add_robot_and_tool, build_control_plant
from hrc_drake.systems.controller.command_integrator import CommandIntegrator
from hrc_drake.systems.controller.joint_tracking import (
    JointTrackingReference,
    add_joint_tracking,
    pd_gains_for_bandwidth,
)

#: The sander body of the sanding tool (models/tools/sanding_tool.sdf).
TOOL_BODY = "sander"


@pytest.fixture(scope="session", name="_tracking_rig")
def tracking_rig_factory(KR6_Q_TOOL_DOWN):
    def _tracking_rig(mode, kp, kd, command_period=0.01, push_N=0.0, T_s=0.01):
        control_plant, _ = build_control_plant()
        b = DiagramBuilder()
        plant = b.AddSystem(MultibodyPlant(1e-3))
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
        robot, tool = add_robot_and_tool(plant)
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

    return _tracking_rig


def test_kr6_pd_tracking_of_a_smooth_joint_trajectory(KR6_Q_TOOL_DOWN, _tracking_rig):
    control_plant, _ = build_control_plant()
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


def test_kr6_inverse_dynamics_tracking_and_staircase_reference_is_worse(_tracking_rig, KR6_Q_TOOL_DOWN):
    t, e, _ = _tracking_rig("inverse_dynamics", (2 * math.pi * 50) ** 2, 2 * 2 * math.pi * 50)
    assert np.max(np.abs(e[t > 0.2])) < 1e-4
    control_plant, _ = build_control_plant()
    kp, kd = pd_gains_for_bandwidth(control_plant, KR6_Q_TOOL_DOWN, 100.0)
    t2, e2, _ = _tracking_rig("pd", kp, kd, command_period=None)
    # holding q_c for the period (no interpolation) lags by about q̇ T_s
    assert np.max(np.abs(e2[t2 > 0.2])) > 20 * np.max(np.abs(e[t > 0.2]))


def test_joint_tracking_rejects_mismatched_control_plant():
    b = DiagramBuilder()
    plant = b.AddSystem(MultibodyPlant(1e-3))
    robot, _ = add_robot_and_tool(plant)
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
