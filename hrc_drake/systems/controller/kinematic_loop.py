"""build_kinematic_loop: the controller chain with perfect joint tracking, no plant.

Kinematics -> pose levels -> TaskPrioritySolver -> CommandIntegrator, the commanded state fed
back as the robot state (000_a0458bdf489b65e5.txt Table 1 lines 27-34 with d_c = 0). For tests
and benches of the chain itself: its convergence, its behaviour near singularities, its cost
per tick.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import VectorLogSink

from hrc_drake.levels.pose_task import PoseTaskLevel
from hrc_drake.systems.controller.command_integrator import CommandIntegrator
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver


def build_kinematic_loop(
    control_plant: MultibodyPlant,
    tool_frame: Frame,
    R_WN: RotationMatrix,
    p_ref: Sequence[float],
    q0: np.ndarray,
    T_s: float = 0.01,
    stack: Sequence[Sequence[int]] = ((2, 5), (3, 4), (0, 1, 2, 3, 4, 5)),
    kp: float = 2.0,
    kd: float = 4.2,
    qdd_max: float | None = None,
    log_period: float | None = None,
) -> tuple[Diagram, dict[str, LeafSystem]]:
    """The loop on `control_plant` (finalized, continuous) at T_s. Default stack: rows (z, γ),
    (α, β), full pose, the 000 2+2+6 shape; Kp, Kd = 000 §5.2 K_p3, K_d3. With `log_period`,
    VectorLogSinks of q̈_cmd, q̈_applied, the pose and the desired state are added (keys
    "log_..."). Returns the diagram and its systems by name ("kinematics", "solver",
    "integrator", "control_plant", the logs)."""
    n = control_plant.num_velocities()
    b = DiagramBuilder()
    kin = b.AddNamedSystem("kinematics", RobotKinematics(control_plant, tool_frame, R_WN))
    solver = b.AddNamedSystem("solver", TaskPrioritySolver(n, len(stack)))
    integ = b.AddNamedSystem("integrator", CommandIntegrator(n, T_s, q0, qdd_max=qdd_max))
    for i, rows in enumerate(stack):
        lvl = b.AddNamedSystem(f"level{i + 1}", PoseTaskLevel(n, rows, p_ref, kp, kd, f"level{i + 1}"))
        b.Connect(kin.GetOutputPort("kinematics"), lvl.GetInputPort("kinematics"))
        b.Connect(lvl.GetOutputPort("task"), solver.GetInputPort(f"task_{i}"))
    b.Connect(solver.GetOutputPort("qdd_cmd"), integ.GetInputPort("qdd_cmd"))
    b.Connect(integ.GetOutputPort("desired_state"), kin.GetInputPort("state"))
    systems: dict[str, LeafSystem] = {"kinematics": kin, "solver": solver, "integrator": integ}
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
