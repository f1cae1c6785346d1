"""The physics floor of a cell: its plant, scene and contact with every controller replaced by a
joint command that costs nothing to compute, the cost no controller can beat (`hrc-drake bench`,
goal "physics").

A cell's floor (cells/<cell>/physics_floor.py) builds the same MultibodyPlant (same
MultibodyPlantConfig: time step, SAP, hydroelastic with fallback), the same scene, collision
filters and PD gains as the cell's builder, and then, for each arm, the same joint tracking
loop (hrc_drake/systems/controller/joint_tracking.py: the plant's implicit PD actuators and the
model feed-forward) fed a precomputed desired state instead of the priority controller's:

- constant [q0, 0] (`HeldArm.command` None): the arm stays at its start configuration, with
  only the contacts of that pose (none for the sanding and guided tools, which start above the
  workpiece);
- the command the controller gave in a run of the cell (`HeldArm.command` = (t_k, [q_c, q̇_c]
  per tick), from the run's signals q_cmd, qd_cmd), held over each tick by a C++
  TrajectorySource: the arm moves as in the run, so the floor has the run's contacts too (the
  tool pressing on the workpiece costs the contact solver far more than free motion). This is
  the floor `hrc-drake bench` compares against.

Fixtures (the sanding stand, the guided cell's support) get their constant reference. Nothing
else: no kinematics, levels, solver or integrator, no sensors, no operator, no vision, no
loggers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from hrc_drake.cells.common.runtime import Cell
from hrc_drake.systems.controller.joint_tracking import add_joint_tracking


@dataclass(frozen=True)
class HeldArm:
    """One arm of the floor: its instance in the plant, its control plant (robot + tool, for the
    feed-forward), the start configuration q0, the joint servo gains the cell uses and, when
    replaying a run, `command` = (times (K,), desired states (K, 2n)) (None: constant [q0, 0])."""

    name: str
    instance: ModelInstanceIndex
    control_plant: MultibodyPlant
    q0: np.ndarray
    kp: Sequence[float] | None
    kd: Sequence[float] | None
    T_s: float
    command: tuple[np.ndarray, np.ndarray] | None = None


def hold_arm(builder: DiagramBuilder, plant: MultibodyPlant, arm: HeldArm) -> None:
    """The cell's joint tracking loop of `arm` with its precomputed desired state."""
    q0 = np.asarray(arm.q0, float)
    tracking = add_joint_tracking(builder, plant, arm.instance, arm.control_plant, arm.kp, arm.kd,
                                  command_period=arm.T_s, name=f"{arm.name}.joint_tracking")
    if arm.command is None:
        command = builder.AddNamedSystem(f"{arm.name}.constant_command",
                                         ConstantVectorSource(np.concatenate([q0, np.zeros(q0.size)])))
    else:
        times, states = (np.asarray(a, float) for a in arm.command)
        if states.ndim != 2 or states.shape != (times.size, 2 * q0.size) or times.size < 2:
            raise ValueError(f"{arm.name}: command needs (K,) times and (K, {2 * q0.size}) states, K >= 2; "
                             f"got {times.shape}, {states.shape}")
        command = builder.AddNamedSystem(f"{arm.name}.replayed_command", TrajectorySource(
            PiecewisePolynomial.ZeroOrderHold(times, states.T)))
    builder.Connect(command.get_output_port(), tracking.GetInputPort("desired_state"))


def hold_fixture(builder: DiagramBuilder, plant: MultibodyPlant, instance: ModelInstanceIndex, name: str,
                 q: Sequence[float], feedforward: Sequence[float]) -> None:
    """A PD-actuated fixture (stand, support) at the constant reference q with its actuation
    feed-forward."""
    q = np.asarray(q, float)
    ref = builder.AddNamedSystem(f"{name}.constant_reference",
                                 ConstantVectorSource(np.concatenate([q, np.zeros(q.size)])))
    builder.Connect(ref.get_output_port(), plant.get_desired_state_input_port(instance))
    ff = builder.AddNamedSystem(f"{name}.feedforward", ConstantVectorSource(np.asarray(feedforward, float)))
    builder.Connect(ff.get_output_port(), plant.get_actuation_input_port(instance))


def recorded_command(signals: Mapping[str, np.ndarray] | None, group: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(t_k, [q_c, q̇_c]) of controller group `group` from a run's signals (None without)."""
    if not signals:
        return None
    q, qd = np.atleast_2d(signals[f"{group}/q_cmd"]), np.atleast_2d(signals[f"{group}/qd_cmd"])
    return np.asarray(signals[f"{group}/time"], float), np.hstack([q, qd])


def floor_cell(builder: DiagramBuilder, plant: MultibodyPlant, name: str,
               initial_positions: list[tuple[ModelInstanceIndex, np.ndarray]],
               arms: Sequence[HeldArm], initializers: Sequence[Callable[[Context], None]] = ()) -> Cell:
    """Builds the floor's diagram into a Cell (no recorders) with the cell's initial state; the
    arms' control plants are kept in `Cell.systems` (the feed-forward systems hold them by
    reference only)."""
    diagram = builder.Build()
    diagram.set_name(f"{name}_physics_floor")
    return Cell(diagram=diagram, recorders=[], plant=plant, initial_positions=list(initial_positions),
                initializers=list(initializers), chunk_seconds=0.0,
                systems={f"{arm.name}.control_plant": arm.control_plant for arm in arms})
