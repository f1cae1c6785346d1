"""The controller systems in a kinematic closed loop on the KR6 + sanding tool: RobotKinematics ->
pose levels -> TaskPrioritySolver -> CommandIntegrator, the command fed back as the robot state
(perfect joint tracking, no plant)."""

from __future__ import annotations


import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.sanding.scene import build_control_plant
from hrc_drake.systems.controller.kinematic_loop import build_kinematic_loop
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics


@pytest.fixture(scope="session", name="build_kinematic_loop")
def build_kinematic_loop_factory(KR6_Q_TOOL_DOWN, R_WN_DOWN):
    """hrc_drake.systems.controller.kinematic_loop.build_kinematic_loop on the KR6 + sanding tool."""
    def build(p_ref, T_s: float = 0.01, q0=KR6_Q_TOOL_DOWN, **kw):
        control_plant, tcp = build_control_plant()
        return build_kinematic_loop(control_plant, tcp, R_WN_DOWN, p_ref, q0, T_s=T_s, **kw)
    return build


def test_kinematic_closed_loop_reaches_pose_target(build_kinematic_loop):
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


def test_near_wrist_singularity_the_applied_acceleration_stays_bounded(build_kinematic_loop, R_WN_DOWN):
    """Start 0.6° from the KR6 wrist singularity (A5 = 0) and ask for a roll (about the axis normal to A5 and A4 = A6) + position change: the
    priority solution grows large (small singular values), the integrator's bound keeps the
    applied q̈ within qdd_max and every command finite."""
    q0 = np.array([0.0, -1.0, 2.57, 0.0, 0.01, 0.0])
    plant, tcp = build_control_plant()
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
