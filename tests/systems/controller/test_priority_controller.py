"""add_priority_controller: two arms in one diagram, each with its own controller, rate and log
group (the bimanual cell of 003_add137451ab957de.txt: an iiwa at 200 Hz, a KR6 at 75 Hz), with
joint position commands (000/003 Table 1) and with the joint velocity commands of
001_920554ab7f6b80e6.txt (Table, lines 23-24)."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.robots.loading import IIWA_EE, KR6_TOOL0, add_robot
from hrc_drake.systems.controller.priority_controller import add_priority_controller
from hrc_drake.systems.controller.types import TaskEquation

KR6_Q0 = np.array([0.0, -1.1709, 1.5903, 0.0, 1.1513, 3.1416])
IIWA_Q0 = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0])
IIWA_X_WB = RigidTransform([1.4, 0.0, 0.0])


class PoseHoldLevel(PriorityLevel):
    """Test level: the tool pose to "p_ref" (6), J q̈ = K_p e − K_d ṗ."""

    def __init__(self, n: int, K_p: float, K_d: float) -> None:
        super().__init__(n, "pose_hold")
        self._p_ref = self.declare_input("p_ref", 6)
        self._K_p, self._K_d = K_p, K_d
        self.declare_outputs(("e", 6))

    def calc_result(self, context) -> LevelResult:
        kin = self.kinematics_port.Eval(context)
        e = np.asarray(self._p_ref.Eval(context), float) - kin.p
        if not kin.valid:
            return self.hold_result(kin, e=np.full(6, np.nan))
        return LevelResult(TaskEquation(kin.J, self._K_p * e - self._K_d * kin.pd, "pose_hold"),
                           outputs={"e": e})


class JointDampingLevel(PriorityLevel):
    """Test level: the remaining freedom damped, A = I, b = −K q̇."""

    def __init__(self, n: int, K: float) -> None:
        super().__init__(n, "joint_damping")
        self._K = K
        self.declare_outputs()

    def calc_result(self, context) -> LevelResult:
        kin = self.kinematics_port.Eval(context)
        return LevelResult(TaskEquation(np.eye(self.n), -self._K * kin.qd, "joint_damping"))


def _arm_plant(robot: str, X_WB=None) -> tuple[MultibodyPlant, object]:
    cp = MultibodyPlant(0.0)
    add_robot(cp, Parser(cp), robot, X_WB)
    cp.Finalize()
    return cp


def _tool_pose(cp: MultibodyPlant, frame: str, q: np.ndarray, R_WN) -> np.ndarray:
    from hrc_drake.systems.controller.robot_kinematics import RobotKinematics

    return RobotKinematics(cp, cp.GetFrameByName(frame), R_WN).compute(q, np.zeros(len(q))).p


def _two_arm_diagram(joint_command: str = "position", T_kr6: float = 1.0 / 75.0, T_iiwa: float = 0.005):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="sap"),
                                 builder)
    parser = Parser(plant)
    kr6 = add_robot(plant, parser, "kr6")
    iiwa = add_robot(plant, parser, "iiwa14", IIWA_X_WB)
    plant.Finalize()
    R_WN = RotationMatrix.MakeXRotation(np.pi)
    K_p, K_d = 25.0, 10.0
    ctrls = {}
    for name, inst, robot, frame, q0, T_s, kp, kd, X_WB in (
            ("kr6", kr6, "kr6", KR6_TOOL0, KR6_Q0, T_kr6, [2e5, 2e5, 1e5, 2e4, 2e4, 1e4],
             [1.4e3, 1.9e3, 5.7e2, 42.0, 30.0, 4.2], None),
            ("iiwa", iiwa, "iiwa14", IIWA_EE, IIWA_Q0, T_iiwa, [2e4] * 7, [2e2] * 7, IIWA_X_WB)):
        cp = _arm_plant(robot, X_WB)
        n = cp.num_velocities()
        levels = [("level1_pose", PoseHoldLevel(n, K_p, K_d)), ("level2_damping", JointDampingLevel(n, 5.0))]
        ctrl = add_priority_controller(builder, name, T_s, plant, inst, cp, cp.GetFrameByName(frame), R_WN,
                                       levels, q0, kp if joint_command == "position" else None, kd,
                                       joint_command=joint_command, qdd_max=50.0)
        p_ref = builder.AddNamedSystem(f"{name}.p_ref", ConstantVectorSource(_tool_pose(cp, frame, q0, R_WN)))
        builder.Connect(p_ref.get_output_port(), ctrl.level(1).GetInputPort("p_ref"))
        stop = builder.AddNamedSystem(f"{name}.no_stop", ConstantVectorSource(np.zeros(1)))
        builder.Connect(stop.get_output_port(), ctrl.hold_input)
        ctrls[name] = ctrl
    diagram = builder.Build()
    return diagram, plant, (kr6, iiwa), ctrls


def _unconnected_inputs(diagram, root_context, plant, arms, prefixes) -> list[str]:
    """Input ports without a value: of every system of the controllers, and the arms' plant
    inputs (actuation, desired state)."""
    arm_ports = {f"{plant.GetModelInstanceName(a)}_{k}" for a in arms for k in ("actuation", "desired_state")}
    out = []
    for system in diagram.GetSystems():
        ctx = system.GetMyContextFromRoot(root_context)
        for i in range(system.num_input_ports()):
            port = system.get_input_port(i)
            mine = system.get_name().startswith(prefixes) or (system is plant and port.get_name() in arm_ports)
            if mine and not port.HasValue(ctx):
                out.append(f"{system.get_name()}.{port.get_name()}")
    return out


@pytest.mark.parametrize("joint_command", ["position", "velocity"])
def test_two_priority_controllers_at_two_rates_in_one_diagram(joint_command):
    diagram, plant, (kr6, iiwa), ctrls = _two_arm_diagram(joint_command)
    names = [s.get_name() for s in diagram.GetSystems()]
    assert len(names) == len(set(names))
    gains = [plant.get_joint_actuator(i).get_controller_gains() for inst in (kr6, iiwa)
             for i in plant.GetJointActuatorIndices(inst)]
    # 001 Table line 24: velocity commands; without an integral gain (kp None) the servo has no
    # position gain (a pure velocity loop)
    assert all((g.p == 0.0) == (joint_command == "velocity") and g.d > 0 for g in gains)
    assert {"kr6.kinematics", "iiwa.kinematics", "kr6.task_priority_solver", "iiwa.command_integrator"} <= set(names)
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetPositions(pc, kr6, KR6_Q0)
    plant.SetPositions(pc, iiwa, IIWA_Q0)
    assert _unconnected_inputs(diagram, ctx, plant, (kr6, iiwa), ("kr6.", "iiwa.")) == []
    sim = Simulator(diagram, ctx)
    sim.AdvanceTo(1.0)
    sig = {}
    for c in ctrls.values():
        sig.update(c.log.collect(sim.get_context()))
    for name, T_s, n in (("kr6", 1.0 / 75.0, 6), ("iiwa", 0.005, 7)):
        t = sig[f"{name}/time"]
        # one row per tick of the arm's own period (the last held row is dropped)
        assert len(t) in (int(1.0 / T_s), int(1.0 / T_s) + 1)
        np.testing.assert_allclose(np.diff(t), T_s, rtol=1e-9)
        for key in ("q", "qd", "q_cmd", "qdd_cmd", "qdd_level1", "qdd_level2",
                    "tool_p_W", "pose", "tracking_error", "hold", "solver_rank"):
            assert np.all(np.isfinite(sig[f"{name}/{key}"])), f"{name}/{key}"
        assert sig[f"{name}/q"].shape == (len(t), n)
        # each arm holds its tool under gravity: the pose level keeps it within 2 mm
        p = sig[f"{name}/tool_p_W"]
        assert np.max(np.linalg.norm(p - p[0], axis=1)) < 2e-3, name
        assert np.max(sig[f"{name}/hold"]) == 0.0
        assert np.all(sig[f"{name}/solver_rank"][:, 0] == 6)


def test_controller_ports_by_name_and_bad_arguments():
    diagram, plant, _, ctrls = _two_arm_diagram()
    kr6 = ctrls["kr6"]
    assert kr6.port("tool_p_W").size() == 3
    assert kr6.port("qdd_cmd").size() == 6
    with pytest.raises(KeyError, match="no port 'nope'"):
        kr6.port("nope")
    cp = _arm_plant("kr6")
    b = DiagramBuilder()
    p, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), b)
    inst = add_robot(p, Parser(p), "kr6")
    p.Finalize()
    with pytest.raises(ValueError, match="joint_command"):
        add_priority_controller(b, "x", 0.01, p, inst, cp, cp.GetFrameByName(KR6_TOOL0), np.eye(3),
                                [("l", JointDampingLevel(6, 1.0))], KR6_Q0, None, None, joint_command="torque")
    with pytest.raises(ValueError, match="at least one level"):
        add_priority_controller(b, "y", 0.01, p, inst, cp, cp.GetFrameByName(KR6_TOOL0), np.eye(3),
                                [], KR6_Q0, None, None)
