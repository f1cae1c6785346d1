"""The controller systems in a kinematic closed loop on the KR6 + sanding tool: RobotKinematics ->
pose levels -> TaskPrioritySolver -> CommandIntegrator, the command fed back as the robot state
(perfect joint tracking, no plant)."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import VectorLogSink

from hrc_drake.cells.sanding.scene import build_control_plant
from hrc_drake.systems.controller.command_integrator import CommandIntegrator
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


class PoseTaskLevel(LeafSystem):
    """A minimal PD pose task: rows S of J q̈ = Kp (p_ref - p) - Kd ṗ.

    Input "kinematics"; output "task" (TaskEquation). Angle errors are wrapped to (-π, π].
    Holds (J q̈ = -Kd ṗ on the rows, zero if the state is non-finite) when kinematics are invalid.
    """

    def __init__(self, n: int, rows: Sequence[int], p_ref: Sequence[float], kp: float, kd: float,
                 name: str = "pose") -> None:
        super().__init__()
        self._rows = np.asarray(rows, dtype=int)
        self._p_ref = np.asarray(p_ref, dtype=float).reshape(6)
        self._kp, self._kd = float(kp), float(kd)
        self._name = name
        self._kin = self.DeclareAbstractInputPort("kinematics", AbstractValue.Make(Kinematics.empty(n)))
        self.DeclareAbstractOutputPort(
            "task", lambda: AbstractValue.Make(TaskEquation.empty(n, name)), self._calc,
            prerequisites_of_calc={self.input_port_ticket(self._kin.get_index())})

    def _calc(self, context: Context, output: AbstractValue) -> None:
        k: Kinematics = self._kin.Eval(context)
        r = self._rows
        A = k.J[r]
        if not k.valid:
            b = -self._kd * k.pd[r] if np.isfinite(k.pd).all() else np.zeros(len(r))
            output.set_value(TaskEquation(A, b, self._name))
            return
        e = self._p_ref - k.p
        e[3:] = (e[3:] + math.pi) % (2.0 * math.pi) - math.pi
        output.set_value(TaskEquation(A, self._kp * e[r] - self._kd * k.pd[r], self._name))


@pytest.fixture(scope="session", name="build_kinematic_loop")
def build_kinematic_loop_factory(KR6_Q_TOOL_DOWN, R_WN_DOWN):
    def build_kinematic_loop(
        p_ref: Sequence[float],
        T_s: float = 0.01,
        q0: np.ndarray = KR6_Q_TOOL_DOWN,
        stack: Sequence[Sequence[int]] = ((2, 5), (3, 4), (0, 1, 2, 3, 4, 5)),
        kp: float = 2.0,
        kd: float = 4.2,
        qdd_max: float | None = None,
        log_period: float | None = None,
    ) -> tuple[Diagram, dict[str, LeafSystem]]:
        """Kinematics -> pose levels -> solver -> integrator, the command fed back as the robot state
        (perfect joint tracking). Default stack: rows (z, γ), (α, β), full pose, the 000 2+2+6 shape;
        Kp, Kd = 000 §5.2 K_p3, K_d3. With ``log_period``, VectorLogSinks of q̈_cmd, q̈_applied, the
        pose and the desired state are added (keys "log_...")."""
        control_plant, tcp = build_control_plant()
        n = control_plant.num_velocities()
        b = DiagramBuilder()
        kin = b.AddNamedSystem("kinematics", RobotKinematics(control_plant, tcp, R_WN_DOWN))
        solver = b.AddNamedSystem("solver", TaskPrioritySolver(n, len(stack)))
        integ = b.AddNamedSystem("integrator", CommandIntegrator(n, T_s, q0, qdd_max=qdd_max))
        for i, rows in enumerate(stack):
            lvl = b.AddNamedSystem(f"level{i + 1}", PoseTaskLevel(n, rows, p_ref, kp, kd, f"level{i + 1}"))
            b.Connect(kin.GetOutputPort("kinematics"), lvl.GetInputPort("kinematics"))
            b.Connect(lvl.GetOutputPort("task"), solver.GetInputPort(f"task_{i}"))
        b.Connect(solver.GetOutputPort("qdd_cmd"), integ.GetInputPort("qdd_cmd"))
        b.Connect(integ.GetOutputPort("desired_state"), kin.GetInputPort("state"))
        systems = {"kinematics": kin, "solver": solver, "integrator": integ}
        if log_period is not None:
            for key, port in (("log_qdd_cmd", solver.GetOutputPort("qdd_cmd")),
                              ("log_qdd_applied", integ.GetOutputPort("qdd_applied")),
                              ("log_pose", kin.GetOutputPort("pose")),
                              ("log_desired_state", integ.GetOutputPort("desired_state"))):
                systems[key] = b.AddSystem(VectorLogSink(port.size(), log_period))
                b.Connect(port, systems[key].get_input_port())
        diagram = b.Build()
        systems["control_plant"] = control_plant
        return diagram, systems

    return build_kinematic_loop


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
