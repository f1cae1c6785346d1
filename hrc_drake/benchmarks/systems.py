"""Bench cases of the generic controller systems on the KR6 + sanding tool (000 platform).

Timed per call (µs): RobotKinematics (one kinematics evaluation after a state change),
TaskPrioritySolver (the 000 stack 2+2+6 on 6 DoF), CommandIntegrator (one update), the
ForceTorqueSensor sample, the "Drake systems tick" = one controller period T_s of
kinematics -> three pose levels (2+2+6 rows, the 000 stack shape) -> solver -> integrator on a
kinematic loop (the command fed back as the state, no plant), and, for comparison, Drake's
DoDifferentialInverseKinematics on the same KR6 and tool point.

The kinematic loop and its pose levels are hrc_drake/systems/controller/kinematic_loop.py and
hrc_drake/levels/pose_task.py, on the sanding cell's robot + tool (hrc_drake/cells/sanding/scene.py).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, ModelInstanceIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.cells.sanding.scene import add_robot_and_tool, build_control_plant
from hrc_drake.systems.controller.command_integrator import CommandIntegrator
from hrc_drake.systems.controller.kinematic_loop import build_kinematic_loop as kinematic_loop
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver
from hrc_drake.systems.controller.types import TaskEquation

GROUP = "drake systems"
#: The sanding tool model (F/T sensor weld + sander + pad), its sensor-side and tool-point frames
#: (the model is added by `add_kr6_with_sanding_tool`, from models/scenes/kr6_sanding_tool.dmd.yaml).
SANDING_TOOL_URL = "package://hrc_drake_models/tools/sanding_tool.sdf"
TOOL_MOUNT_FRAME = "ft_sensor"
TCP_FRAME = "tcp"
SENSOR_WELD = "ft_sensor_weld"
TOOL_BODY = "sander"
#: A KR6 configuration with the tool pointing down (z_T = -z_W) 0.73 m above the floor.
KR6_Q_TOOL_DOWN = np.array([0.0, -math.pi / 2, math.pi / 2, 0.0, math.pi / 2, 0.0])
#: Controller orientation reference of the sanding cell (COMMON.md): tool z pointing down.
R_WN_DOWN = RotationMatrix.MakeXRotation(math.pi)


def add_kr6_with_sanding_tool(plant: MultibodyPlant) -> tuple[ModelInstanceIndex, ModelInstanceIndex]:
    """Add the KR6 (base at the world origin) and the sanding tool welded to its tool0 frame to a
    not yet finalized ``plant``; return (robot instance, tool instance). The sanding cell's
    robot + tool (models/scenes/kr6_sanding_tool.dmd.yaml, hrc_drake.cells.sanding.scene)."""
    return add_robot_and_tool(plant)


def kr6_control_plant() -> tuple[MultibodyPlant, Frame]:
    """A finalized continuous control plant of KR6 + tool and its tool-point frame (the sanding
    cell's controller model, hrc_drake.cells.sanding.scene.build_control_plant)."""
    return build_control_plant()


def build_kinematic_loop(p_ref: Sequence[float], T_s: float = 0.01, q0: np.ndarray = KR6_Q_TOOL_DOWN,
                         **kw) -> tuple[Diagram, dict[str, LeafSystem]]:
    """hrc_drake.systems.controller.kinematic_loop.build_kinematic_loop on the KR6 + sanding tool."""
    control_plant, tcp = kr6_control_plant()
    return kinematic_loop(control_plant, tcp, R_WN_DOWN, p_ref, q0, T_s=T_s, **kw)


# ---------------------------------------------------------------------------------------------
def _kinematics_case(quick: bool) -> list[BenchCase]:
    plant, tcp = kr6_control_plant()
    kin = RobotKinematics(plant, tcp, R_WN_DOWN)
    ctx = kin.CreateDefaultContext()
    port = kin.GetInputPort("state")
    out = kin.GetOutputPort("kinematics")
    x = np.concatenate([KR6_Q_TOOL_DOWN, np.full(6, 0.1)])
    k = [0]

    def fn():
        k[0] += 1
        x[0] = 1e-6 * (k[0] % 1000)
        port.FixValue(ctx, x)
        return out.Eval(ctx)

    def compute():
        return kin.compute(x[:6], x[6:])

    calls = 300 if quick else 3000
    return [BenchCase("RobotKinematics KR6: FixValue state + Eval kinematics", fn, calls, GROUP),
            BenchCase("RobotKinematics KR6: compute (Drake pose + Jacobian + angles)", compute,
                      calls, GROUP)]


def _solver_case(quick: bool) -> list[BenchCase]:
    plant, tcp = kr6_control_plant()
    kin = RobotKinematics(plant, tcp, R_WN_DOWN)
    k = kin.compute(KR6_Q_TOOL_DOWN + 0.05, np.full(6, 0.1))
    rng = np.random.default_rng(0)
    tasks = [TaskEquation(rng.standard_normal((2, 3)) @ k.J[:3], rng.standard_normal(2)),
             TaskEquation(k.J[3:5], rng.standard_normal(2)),
             TaskEquation(k.J, rng.standard_normal(6))]
    solver = TaskPrioritySolver(6, 3)

    def fn():
        # The system's calculation without the framework (FixValue of an abstract input deep
        # copies the Python value and would dominate); the framework cost is in the tick case.
        return solver.solve(tasks)

    return [BenchCase("TaskPrioritySolver 2+2+6 on 6 DoF: solve (drop check + 000 Eqs 4-6)", fn,
                      300 if quick else 3000, GROUP)]


def _integrator_case(quick: bool) -> list[BenchCase]:
    integ = CommandIntegrator(6, 0.01, KR6_Q_TOOL_DOWN, qdd_max=50.0,
                              q_lower=np.full(6, -3.0), q_upper=np.full(6, 3.0))
    ctx = integ.CreateDefaultContext()
    integ.GetInputPort("qdd_cmd").FixValue(ctx, np.full(6, 0.3))
    t = [0.0]

    def fn():
        t[0] += 0.01
        ctx.SetTime(t[0])  # invalidates the cached update
        return integ.EvalUniquePeriodicDiscreteUpdate(ctx)

    return [BenchCase("CommandIntegrator update (6 joints, bound + limits)", fn,
                      300 if quick else 3000, GROUP)]


def _sensor_case(quick: bool) -> list[BenchCase]:
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensor

    b = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3,
                                                      discrete_contact_approximation="sap"), b)
    robot, tool = add_kr6_with_sanding_tool(plant)
    plant.Finalize()
    body = plant.GetBodyByName(TOOL_BODY, tool)
    tcp = plant.GetFrameByName(TCP_FRAME, tool)
    sensor = b.AddSystem(ForceTorqueSensor(
        plant, plant.GetJointByName(SENSOR_WELD, tool), body,
        tcp.GetFixedPoseInBodyFrame().translation(), 1e-3, cutoff_hz=50.0,
        noise_std=np.full(6, 0.05), seed=1))
    sensor.connect_to_plant(b, plant)
    diagram = b.Build()
    ctx = diagram.CreateDefaultContext()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(ctx), robot, KR6_Q_TOOL_DOWN)
    sim = Simulator(diagram, ctx)
    sim.AdvanceTo(0.002)
    sctx = sensor.GetMyContextFromRoot(ctx)
    t = [0.002]

    def fn():
        t[0] += 1e-3
        ctx.SetTime(t[0])  # a new sample time (root context), same plant outputs
        return sensor.EvalUniquePeriodicDiscreteUpdate(sctx)

    return [BenchCase("ForceTorqueSensor sample (KR6 cell plant, inertia comp., noise, filter)",
                      fn, 300 if quick else 3000, GROUP)]


def _tick_case(quick: bool) -> list[BenchCase]:
    T_s = 0.01
    p_ref = [0.5, 0.1, 0.6, 0.05, -0.05, 3.0]
    diagram, _ = build_kinematic_loop(p_ref, T_s)
    sim = Simulator(diagram)
    sim.Initialize()
    t = [0.0]

    def fn():
        t[0] += T_s
        sim.AdvanceTo(t[0])

    return [BenchCase("Drake systems tick KR6: kinematics + 3 pose levels (2+2+6) + solver + "
                      "integrator, one T_s via Simulator", fn, 200 if quick else 2000, GROUP)]


def _diff_ik_case(quick: bool) -> list[BenchCase]:
    from pydrake.multibody.inverse_kinematics import (
        DifferentialInverseKinematicsParameters,
        DoDifferentialInverseKinematics,
    )

    plant, tcp = kr6_control_plant()
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, KR6_Q_TOOL_DOWN + 0.05)
    params = DifferentialInverseKinematicsParameters(6, 6)
    params.set_time_step(0.01)
    V = SpatialVelocity(np.array([0.0, 0.0, 0.1]), np.array([0.02, 0.0, -0.05]))

    def fn():
        return DoDifferentialInverseKinematics(plant, ctx, V.get_coeffs(), tcp, params)

    return [BenchCase("Drake DoDifferentialInverseKinematics KR6 (QP, 6-D velocity, for comparison)",
                      fn, 300 if quick else 3000, GROUP)]


def cases(quick: bool) -> list[BenchCase]:
    out: list[BenchCase] = []
    for make in (_kinematics_case, _solver_case, _integrator_case, _sensor_case, _tick_case,
                 _diff_ik_case):
        out.extend(make(quick))
    return out


__all__ = ["cases", "add_kr6_with_sanding_tool", "kr6_control_plant", "build_kinematic_loop",
           "KR6_Q_TOOL_DOWN", "R_WN_DOWN"]
