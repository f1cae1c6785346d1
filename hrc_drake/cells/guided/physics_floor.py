"""The guided cell's physics floor (hrc_drake/cells/common/physics_floor.py): the cell's plant
and scene (cell.add_plant_and_scene: Sawyer + two-sensor tool, the plate's support on the table,
SAP, hydroelastic with fallback), the Sawyer's joint loop replaying a run's command (or holding q0),
the support locked on the table as at the start of every run."""

from __future__ import annotations

from typing import Mapping

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.cells.common.physics_floor import HeldArm, floor_cell, hold_arm, recorded_command, hold_fixture
from hrc_drake.cells.common.runtime import Cell
from hrc_drake.cells.guided.cell import add_plant_and_scene, build_control_plant, support_on_table
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.cells.guided.scene import ON_TABLE, support_gravity_feedforward


def build_guided_physics_floor(cfg: GuidedCellConfig, cell: Cell, signals: Mapping[str, np.ndarray] | None = None) -> Cell:
    """The floor of `cell` (built from `cfg`): the same plant and scene and initial state;
    with `signals` of a run of it, the arms replay that run's joint commands."""
    builder = DiagramBuilder()
    control_plant, tcp_out = build_control_plant()
    plant, _, scene = add_plant_and_scene(builder, cfg, control_plant, tcp_out)
    start = {int(instance): np.asarray(q, float) for instance, q in cell.initial_positions}
    # the cell's joint command is q̇_c to a PI velocity loop (kd, kp its integral gain), as in the cell
    arm = HeldArm("robot", scene.robot, control_plant, start[int(scene.robot)], cfg.robot.kp, cfg.robot.kd,
                  cfg.T_s, recorded_command(signals, "robot"))
    hold_arm(builder, plant, arm)
    hold_fixture(builder, plant, scene.support, "plate_support", ON_TABLE.q, support_gravity_feedforward(plant, scene))
    return floor_cell(builder, plant, "guided_cell", cell.initial_positions, [arm], [support_on_table(plant, scene)])
