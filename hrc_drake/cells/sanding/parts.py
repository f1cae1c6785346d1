"""SandingCellParts: handles to the sanding cell's pieces while it is built, given to the
workpiece-pose sources (hrc_drake/cells/sanding/pose_sources.py)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydrake.geometry import Meshcat, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.systems.operator.hand_model import OperatorScript
from hrc_drake.systems.signals.pose_vector import WorkpiecePoseFromPlant
from hrc_drake.workpieces.door_panel import DoorPanelMesh


@dataclass
class SandingCellParts:
    """The builder, the finalized plant and scene graph, the model instances, the panel mesh,
    the true-pose system, the optional Meshcat and the operator script."""

    cfg: Any                      # SandingCellConfig
    builder: DiagramBuilder
    plant: MultibodyPlant
    scene_graph: SceneGraph
    robot: ModelInstanceIndex
    tool: ModelInstanceIndex
    stand: ModelInstanceIndex
    panel: ModelInstanceIndex
    mesh: DoorPanelMesh
    true_pose: WorkpiecePoseFromPlant
    meshcat: Meshcat | None = None
    operator_script: OperatorScript | None = None
    q0: Any = None                # the arm's start configuration (the camera calibration moves around it)
    stand_q0: Any = None          # the stand's start positions
    calibration_log: Any = None   # takes the camera calibration's progress lines (None: stderr)
