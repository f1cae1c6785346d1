"""add_priority_controller: one whole task-priority controller for one arm, added to a diagram.

The controller of every paper is the same chain, at the arm's own period T_s:

    plant state ─► RobotKinematics ─ kinematics ─► level 1 … level K ─ task_i ─► TaskPrioritySolver
        ─ q̈_c ─► CommandIntegrator ─ (q_c, q̇_c) ─► joint tracking ─► plant

In every paper the levels are equations on the joint accelerations, A q̈ = b, and the solver
(000 Eqs 4-6, 001 Eqs 5-7) gives q̈_c; what the joint controllers receive differs:
- 000_a0458bdf489b65e5.txt Table 1 lines 32-34 (and 003_add137451ab957de.txt, per arm): q̈_c
  integrated twice, q_c sent to position controllers: joint_command = "position" (the joint PD
  servo tracks q_c and q̇_c).
- 001_920554ab7f6b80e6.txt Table lines 23-24: q̈_c integrated once, q̇_c sent to the robot's joint
  velocity controllers: joint_command = "velocity" (the joint servo tracks q̇_c with the velocity
  gain kd; kp is the integral gain of a PI velocity loop, which acts on ∫(q̇_c − q̇) dt = q_c − q,
  the integral of q̇_c being the q_c of the integrator; kp = 0 is a pure velocity loop, back-
  drivable by any external force as a damper of kd).

The caller builds the levels (each a LeafSystem with a "kinematics" input and "task" / "hold"
outputs, hrc_drake/levels/base.py) and connects their other inputs; this function adds the
rest, connects every level's "kinematics" and "task", and logs the controller under its own
group `name` (so two arms in one diagram, at two rates, are logged apart). Every system it adds is
named "<name>.<part>", so several controllers live in one diagram.

Logged (group `name`, period T_s; shared/spec/outputs.md): q, qd (measured), q_cmd, qd_cmd,
qdd_applied, command_fault (the integrator's state, held), qdd_cmd and qdd_level<i> (the solver's
q̈_c and each level's share), solver_rank, tool_p_W, tool_rpy_W, tool_twist_T,
pose, tool_z_W, tracking_error and hold. A cell adds its own signals with `controller.log`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder, InputPort, LeafSystem, OutputPort

from hrc_drake.outputs import SignalRecorder
from hrc_drake.systems.controller.command_integrator import DEFAULT_HOLD_DECEL, CommandIntegrator
from hrc_drake.systems.controller.hold_monitor import HoldMonitor
from hrc_drake.systems.controller.joint_tracking import PD, add_joint_tracking
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver

JOINT_COMMANDS = ("position", "velocity")


@dataclass
class PriorityController:
    """Handles to one added controller. Ports by name: `port("tool_p_W")`, `port("hold")`, …"""

    name: str
    T_s: float
    kinematics: RobotKinematics
    levels: list[LeafSystem]
    solver: TaskPrioritySolver
    integrator: CommandIntegrator
    tracking: LeafSystem
    monitor: HoldMonitor
    log: SignalRecorder
    joint_command: str               # "position" or "velocity": what the joint loop tracks
    _ports: dict[str, OutputPort] = field(default_factory=dict)

    @property
    def hold_input(self) -> InputPort:
        """The integrator's "hold" (1): > 0.5 stops the arm (optional; e.g. an emergency stop)."""
        return self.integrator.GetInputPort("hold")

    def port(self, name: str) -> OutputPort:
        """A named output of the controller: "kinematics", "pose", "tool_p_W", "tool_rpy_W",
        "tool_twist_T", "tool_z_W", "qdd_cmd", "one_side_active",
        "desired_state", "q_cmd", "qd_cmd", "fault", "tracking_error", "hold"."""
        if name not in self._ports:
            raise KeyError(f"{self.name}: no port {name!r} (ports: {', '.join(self._ports)})")
        return self._ports[name]

    @property
    def port_names(self) -> list[str]:
        return list(self._ports)

    def level(self, i: int) -> LeafSystem:
        """Level i, 1-based as in the papers (level(1) has the highest priority)."""
        return self.levels[i - 1]


def add_priority_controller(
    builder: DiagramBuilder,
    name: str,
    T_s: float,
    plant: MultibodyPlant,
    robot: ModelInstanceIndex,
    control_plant: MultibodyPlant,
    tool_frame: Frame,
    R_WN: RotationMatrix | np.ndarray,
    levels: Sequence[tuple[str, LeafSystem]],
    q0: ArrayLike,
    kp: float | Sequence[float] | None,
    kd: float | Sequence[float] | None,
    joint_command: str = "position",
    sv_threshold: float = 1e-6,
    one_side_rows: Sequence[int] = (),
    qdd_max: float | None = None,
    hold_decel: float | Sequence[float] = DEFAULT_HOLD_DECEL,
    joint_limits: bool = True,
    tracking_mode: str = PD,
) -> PriorityController:
    """Adds kinematics, the given levels, solver, integrator, joint tracking and the log group.

    Args:
        builder: the diagram builder holding `plant`.
        name: the controller's name: prefix of its systems and its log group (e.g. "robot").
        T_s: the controller period (s).
        plant: the simulation plant (finalized).
        robot: the arm's model instance in `plant`.
        control_plant: the controller's model of the arm (+ tool), finalized, continuous.
        tool_frame: the tool frame T of `control_plant` whose pose the levels control.
        R_WN: the cell's constant orientation reference N (RobotKinematics).
        levels: (short name, level system) in priority order; each has a "kinematics" input and
            a "task" and "hold" output; the caller connects the levels' other inputs.
        q0: the initial commanded configuration (n,).
        kp, kd: joint servo gains (see add_joint_tracking); with joint_command = "velocity" kd is
            the velocity gain and kp the integral gain of the PI velocity loop (None: 0).
        joint_command: "position" (q_c to the joint servo, 000/003) or "velocity" (q̇_c, 001).
        sv_threshold: the solver's singular-value threshold.
        one_side_rows: one-side rows per level (TaskPrioritySolver).
        qdd_max: |q̈| bound of the integrator (None or <= 0: none).
        hold_decel: deceleration of a hold (rad/s²).
        joint_limits: clamp q_c to the plant's joint position limits.
        tracking_mode: "pd" or "inverse_dynamics" (add_joint_tracking).
    """
    if joint_command not in JOINT_COMMANDS:
        raise ValueError(f"joint_command must be one of {JOINT_COMMANDS}, got {joint_command!r}")
    if not levels:
        raise ValueError(f"{name}: a priority controller needs at least one level")
    n = control_plant.num_velocities()
    if joint_command == "velocity":
        if kd is None:
            raise ValueError(f"{name}: joint_command 'velocity' needs the velocity gains kd")
        kp = np.zeros(n) if kp is None else kp

    def add(part: str, system: LeafSystem) -> LeafSystem:
        return builder.AddNamedSystem(f"{name}.{part}", system)

    kin = add("kinematics", RobotKinematics(control_plant, tool_frame, R_WN))
    builder.Connect(plant.get_state_output_port(robot), kin.GetInputPort("state"))
    level_systems = []
    for part, level in levels:
        level_systems.append(add(part, level))
        builder.Connect(kin.GetOutputPort("kinematics"), level.GetInputPort("kinematics"))
    solver = add("task_priority_solver", TaskPrioritySolver(
        n, len(levels), sv_threshold, one_side_rows=one_side_rows))
    for i, level in enumerate(level_systems):
        builder.Connect(level.GetOutputPort("task"), solver.GetInputPort(f"task_{i}"))
    lower = upper = None
    if joint_limits:
        lower = plant.GetPositionsFromArray(robot, plant.GetPositionLowerLimits())
        upper = plant.GetPositionsFromArray(robot, plant.GetPositionUpperLimits())
    integrator = add("command_integrator", CommandIntegrator(
        n, T_s, q0, qdd_max=(qdd_max if qdd_max is not None and qdd_max > 0 else None),
        q_lower=lower, q_upper=upper, hold_decel=hold_decel))
    builder.Connect(solver.GetOutputPort("qdd_cmd"), integrator.GetInputPort("qdd_cmd"))
    tracking = add_joint_tracking(builder, plant, robot, control_plant, kp, kd, mode=tracking_mode,
                                  command_period=T_s, name=f"{name}.joint_tracking")
    builder.Connect(integrator.GetOutputPort("desired_state"), tracking.GetInputPort("desired_state"))
    monitor = add("hold_monitor", HoldMonitor(len(levels) + 1))
    for i, level in enumerate(level_systems):
        builder.Connect(level.GetOutputPort("hold"), monitor.GetInputPort(f"hold_{i}"))
    builder.Connect(integrator.GetOutputPort("fault"), monitor.GetInputPort(f"hold_{len(levels)}"))

    ports: dict[str, OutputPort] = {p: kin.GetOutputPort(p) for p in (
        "kinematics", "pose", "tool_p_W", "tool_rpy_W", "tool_twist_T", "tool_z_W")}
    ports["qdd_cmd"] = solver.GetOutputPort("qdd_cmd")
    ports["one_side_active"] = solver.GetOutputPort("one_side_active")
    for p in ("desired_state", "q_cmd", "qd_cmd", "fault"):
        ports[p] = integrator.GetOutputPort(p)
    ports["tracking_error"] = tracking.GetOutputPort("tracking_error")
    ports["hold"] = monitor.GetOutputPort("hold")

    log = SignalRecorder(builder, name, T_s)
    st = plant.get_state_output_port(robot)
    log.add("q", st, list(range(n)))
    log.add("qd", st, list(range(n, 2 * n)))
    log.add("q_cmd", integrator.GetOutputPort("q_cmd"), held=True)
    log.add("qd_cmd", integrator.GetOutputPort("qd_cmd"), held=True)
    log.add("qdd_applied", integrator.GetOutputPort("qdd_applied"), held=True)
    log.add("command_fault", integrator.GetOutputPort("fault"), held=True)
    log.add("qdd_cmd", ports["qdd_cmd"])
    for i in range(len(levels)):
        log.add(f"qdd_level{i + 1}", solver.GetOutputPort(f"qdd_level{i + 1}"))
    log.add("solver_rank", solver.GetOutputPort("solver_rank"))
    for p in ("tool_p_W", "tool_rpy_W", "tool_twist_T", "pose"):
        log.add(p, kin.GetOutputPort(p))
    log.add("tracking_error", ports["tracking_error"])
    log.add("hold", ports["hold"])
    log.add("tool_z_W", ports["tool_z_W"])
    return PriorityController(name=name, T_s=float(T_s), kinematics=kin, levels=level_systems,
                              solver=solver, integrator=integrator, tracking=tracking,
                              monitor=monitor, log=log, joint_command=joint_command, _ports=ports)

