"""The sanding cell's physics floor (hrc_drake/cells/common/physics_floor.py): the cell's plant
and scene (cell.add_plant_and_scene: KR6 + sanding tool, stand, door panel, SAP, hydroelastic
with fallback), the KR6's joint PD loop replaying a run's command (or holding q0), the stand at its initial pose."""

from __future__ import annotations

from typing import Mapping

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.cells.common.physics_floor import HeldArm, floor_cell, hold_arm, recorded_command, hold_fixture
from hrc_drake.cells.common.runtime import Cell
from hrc_drake.cells.sanding.cell import add_plant_and_scene
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.cells.sanding.scene import build_control_plant
from hrc_drake.cells.sanding.stand import stand_gravity_feedforward


def build_sanding_physics_floor(cfg: SandingCellConfig, cell: Cell, signals: Mapping[str, np.ndarray] | None = None) -> Cell:
    """The floor of `cell` (built from `cfg`): the same plant and scene, its initial state
    (`cell.initial_positions`: the KR6's start configuration and the stand's pose); with
    `signals` of a run of it, the KR6 replays that run's joint commands."""
    builder = DiagramBuilder()
    plant, _, scene = add_plant_and_scene(builder, cfg)
    start = {int(instance): np.asarray(q, float) for instance, q in cell.initial_positions}
    control_plant, _ = build_control_plant()
    arm = HeldArm("robot", scene.robot, control_plant, start[int(scene.robot)], cfg.robot.kp, cfg.robot.kd,
                  cfg.T_s, recorded_command(signals, "robot"))
    hold_arm(builder, plant, arm)
    panel_body = plant.GetBodyByName("door_panel", scene.panel)
    hold_fixture(builder, plant, scene.stand, "workpiece_stand", start[int(scene.stand)],
                 stand_gravity_feedforward(plant, scene.stand, panel_body))
    return floor_cell(builder, plant, "sanding_cell", cell.initial_positions, [arm])
