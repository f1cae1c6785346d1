"""The bimanual cell's physics floor (hrc_drake/cells/common/physics_floor.py): the cell's plant
and scene (cell.add_plant_and_scene: the iiwa WR holding the free board on its adapter, the KR6
STR with the brush, SAP, hydroelastic with fallback), both arms' joint PD loops replaying a run's
commands (or holding q0), the board on the adapter as at the start of every run."""

from __future__ import annotations

from typing import Mapping

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.cells.bimanual.cell import add_plant_and_scene, board_on_adapter
from hrc_drake.cells.bimanual.config import BimanualCellConfig
from hrc_drake.cells.bimanual.scene import build_str_control_plant, build_wr_control_plant
from hrc_drake.cells.common.physics_floor import HeldArm, floor_cell, hold_arm, recorded_command
from hrc_drake.cells.common.runtime import Cell


def build_bimanual_physics_floor(cfg: BimanualCellConfig, cell: Cell, signals: Mapping[str, np.ndarray] | None = None) -> Cell:
    """The floor of `cell` (built from `cfg`): the same plant and scene and initial state;
    with `signals` of a run of it, the arms replay that run's joint commands."""
    builder = DiagramBuilder()
    plant, _, scene = add_plant_and_scene(builder, cfg)
    start = {int(instance): np.asarray(q, float) for instance, q in cell.initial_positions}
    wr_cp, _ = build_wr_control_plant(cfg.scene)
    str_cp, _ = build_str_control_plant()
    arms = [HeldArm("wr", scene.wr_robot, wr_cp, start[int(scene.wr_robot)], cfg.wr.arm.kp, cfg.wr.arm.kd,
                    cfg.wr.T_w, recorded_command(signals, "wr")),
            HeldArm("str", scene.str_robot, str_cp, start[int(scene.str_robot)], cfg.str.arm.kp, cfg.str.arm.kd,
                    cfg.str.T_s, recorded_command(signals, "str"))]
    for arm in arms:
        hold_arm(builder, plant, arm)
    return floor_cell(builder, plant, "bimanual_cell", cell.initial_positions, arms,
                      [board_on_adapter(plant, scene, cfg)])
