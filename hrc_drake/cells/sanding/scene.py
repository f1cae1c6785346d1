"""The sanding cell's scene (000_a0458bdf489b65e5.txt §5.1, Fig. 3) from Drake model directives.

models/scenes/sanding_cell.dmd.yaml, model instances in this order (the plant's model instance
and body indices and its state ordering follow it):

    kr6_r900_sixx     KUKA KR6 R900 sixx, base_link welded to the world origin     } models/scenes/
    sanding_tool      F/T sensor + sander + pad, ft_sensor welded to KR6 tool0    } kr6_sanding_tool.dmd.yaml
    cell_environment  floor and side table, floor welded to the world
    workpiece_stand   stand_base welded to the world at cfg.workpiece.stand_xyz_yaw (x, y, z, yaw)
    door_panel        panel frame O welded to the stand's "mount" at cfg.workpiece.X_mount_O_xyz_rpy

The two configured welds are written in the file with their nominal poses and replaced from the
configuration before processing (``add_sanding_scene``). kr6_sanding_tool.dmd.yaml alone is the
controller's model (``build_control_plant``, ``add_robot_and_tool``).

Collision filters (``filter_sanding_collisions``, applied by ``add_sanding_scene``): pairs of the
panel with anything but the tool, and pairs of the tool with the arm links, are filtered.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import ModelDirectives
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, ModelInstanceIndex

from hrc_drake.cells.common.scene import SCENES_DIR, add_scene, load_directives, set_weld_pose
from hrc_drake.paths import MODELS_DIR

if TYPE_CHECKING:
    from hrc_drake.cells.sanding.config import SandingCellConfig

#: Scene directive files.
SANDING_CELL_DMD = SCENES_DIR / "sanding_cell.dmd.yaml"
KR6_SANDING_TOOL_DMD = SCENES_DIR / "kr6_sanding_tool.dmd.yaml"
#: The model files the directives load (for code that parses one of them alone, e.g. tests).
TOOL_SDF = MODELS_DIR / "tools" / "sanding_tool.sdf"
PANEL_SDF = MODELS_DIR / "workpieces" / "door_panel.sdf"
STAND_SDF = MODELS_DIR / "workpieces" / "workpiece_stand.sdf"
ENV_SDF = MODELS_DIR / "workpieces" / "cell_environment.sdf"

#: Model instance names (= the models' own names; the code looks models up by them).
ROBOT_NAME = "kr6_r900_sixx"
TOOL_NAME = "sanding_tool"
ENV_NAME = "cell_environment"
STAND_NAME = "workpiece_stand"
PANEL_NAME = "door_panel"
#: The configured welds (parent, child) as named in sanding_cell.dmd.yaml.
STAND_WELD = ("world", f"{STAND_NAME}::stand_base")
PANEL_WELD = (f"{STAND_NAME}::mount", f"{PANEL_NAME}::O")
#: Frame of the tool point (000 Fig. 2; = the 000 Table 2 DH end frame, tool0 + 0.08 m).
TCP_FRAME = "tcp"


@dataclass(frozen=True)
class SandingScene:
    """The model instances of the sanding cell's scene, in plant order."""

    robot: ModelInstanceIndex
    tool: ModelInstanceIndex
    env: ModelInstanceIndex
    stand: ModelInstanceIndex
    panel: ModelInstanceIndex


def X_WS_from_config(stand_xyz_yaw: Sequence[float]) -> RigidTransform:
    """Pose of the stand's floor frame (stand_base) in W from [x y z yaw]."""
    x, y, z, yaw = (float(v) for v in stand_xyz_yaw)
    return RigidTransform(RotationMatrix.MakeZRotation(yaw), [x, y, z])


def X_MO_from_config(xyz_rpy: Sequence[float]) -> RigidTransform:
    """Pose of the panel frame O in the stand's mount frame from [x y z roll pitch yaw]."""
    v = np.asarray(xyz_rpy, float)
    return RigidTransform(RollPitchYaw(v[3:6]), v[:3])


def sanding_cell_directives(cfg: "SandingCellConfig") -> ModelDirectives:
    """sanding_cell.dmd.yaml (flattened) with the stand and panel welds from ``cfg.workpiece``."""
    directives = load_directives(SANDING_CELL_DMD)
    set_weld_pose(directives, *STAND_WELD, X_WS_from_config(cfg.workpiece.stand_xyz_yaw))
    set_weld_pose(directives, *PANEL_WELD, X_MO_from_config(cfg.workpiece.X_mount_O_xyz_rpy))
    return directives


def _geometries(plant: MultibodyPlant, instance: ModelInstanceIndex) -> GeometrySet:
    ids = []
    for b in plant.GetBodyIndices(instance):
        ids += plant.GetCollisionGeometriesForBody(plant.get_body(b))
    return GeometrySet(ids)


def filter_sanding_collisions(plant: MultibodyPlant, scene_graph: SceneGraph, scene: SandingScene) -> None:
    """Collision pairs with the panel other than the tool are filtered, and so are the pairs
    between the tool (sensor, sander, pad) and the arm links. Before or after Finalize.

    Why: the panel collision geometry is a non-convex mesh; only hydroelastic contact (against
    the compliant pad/sander/sensor) uses the true mesh, a point-contact fallback would use its
    convex hull (filling the window and the pocket). The arm links are kept away from the panel
    by the boundary constraint (000 §1.3.4); the stand and the table are welded to/near it.
    """
    panel_set = _geometries(plant, scene.panel)
    manager = scene_graph.collision_filter_manager()
    for other in (scene.robot, scene.stand, scene.env):
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(panel_set, _geometries(plant, other)))
    # The tool is welded to the flange; its envelope overlaps the primitive envelope of the
    # wrist (link_5) at every configuration, which would be a permanent internal contact.
    manager.Apply(CollisionFilterDeclaration().ExcludeBetween(_geometries(plant, scene.tool),
                                                              _geometries(plant, scene.robot)))


def add_sanding_scene(plant: MultibodyPlant, scene_graph: SceneGraph | None,
                      cfg: "SandingCellConfig") -> SandingScene:
    """Add the sanding cell's scene (module docstring) to the not yet finalized ``plant`` and apply
    its collision filters on ``scene_graph`` (the plant's SceneGraph; None only for a plant
    without one). The caller finalizes the plant (and then sets the stand's PD gains).

    The stand and panel welds come from cfg.workpiece.stand_xyz_yaw and
    cfg.workpiece.X_mount_O_xyz_rpy.
    """
    instances = add_scene(plant, sanding_cell_directives(cfg))
    expected = [ROBOT_NAME, TOOL_NAME, ENV_NAME, STAND_NAME, PANEL_NAME]
    if list(instances) != expected:
        raise RuntimeError(f"{SANDING_CELL_DMD.name}: model instances {list(instances)}, expected {expected}")
    scene = SandingScene(*(instances[name] for name in expected))
    if scene_graph is not None:
        filter_sanding_collisions(plant, scene_graph, scene)
    elif plant.geometry_source_is_registered():
        raise ValueError("the plant has a SceneGraph: pass it for the collision filters")
    return scene


def add_robot_and_tool(plant: MultibodyPlant) -> tuple[ModelInstanceIndex, ModelInstanceIndex]:
    """Add the KR6 (base at the world origin) and the sanding tool welded to its tool0 frame
    (kr6_sanding_tool.dmd.yaml) to a not yet finalized ``plant``; returns (robot, tool)."""
    instances = add_scene(plant, load_directives(KR6_SANDING_TOOL_DMD))
    if list(instances) != [ROBOT_NAME, TOOL_NAME]:
        raise RuntimeError(f"{KR6_SANDING_TOOL_DMD.name}: model instances {list(instances)}")
    return instances[ROBOT_NAME], instances[TOOL_NAME]


def build_control_plant() -> tuple[MultibodyPlant, Frame]:
    """Robot + tool only (the controller's model; 000 §4.1 uses the DH kinematics of Table 2,
    whose end frame coincides with the tcp frame: tool0 + 0.08 m): a finalized continuous
    plant and its tcp frame."""
    plant = MultibodyPlant(0.0)
    _, tool = add_robot_and_tool(plant)
    plant.Finalize()
    return plant, plant.GetFrameByName(TCP_FRAME, tool)


__all__ = ["SandingScene", "add_sanding_scene", "filter_sanding_collisions", "add_robot_and_tool",
           "build_control_plant", "sanding_cell_directives", "X_WS_from_config", "X_MO_from_config",
           "SANDING_CELL_DMD", "KR6_SANDING_TOOL_DMD", "TOOL_SDF", "PANEL_SDF", "STAND_SDF", "ENV_SDF",
           "TCP_FRAME", "STAND_WELD", "PANEL_WELD", "ROBOT_NAME", "TOOL_NAME", "ENV_NAME",
           "STAND_NAME", "PANEL_NAME"]
