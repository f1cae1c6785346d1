"""The bimanual cell's scene (003_add137451ab957de.txt §6.1, Fig. 4): the workpiece robot (WR, a
KUKA LBR iiwa 14 R820 with the 0.026 m adapter) holding the methacrylate board, and the surface
treatment robot (STR, a KUKA KR6 R900 sixx with an Axia80 F/T sensor and a Ø140 mm brush).

World W = the STR's base frame (the KR6 base on the floor at the origin, z up): the STR's pose
vector p_s of 003 is expressed in it. The WR's base stands opposite, at params.wr_base_xyz_yaw
(default 1.2 m along W x, turned by π to face the KR6; not in 003). Both controllers work in W:
the WR's pose p_w is the adapter face's pose in W (003 Table 4 end frame, the board's back-face
centre, footnote 3: "the WR grasps the workpiece at its center"), and the STR reads it at its
own rate (GetWRPose, Table 2 line 3).

Model instances, in plant order: kr6_r900_sixx (STR), str_brush_tool (models/tools/
str_brush_tool.sdf, welded to the KR6 tool0), iiwa14_r820 (WR), bimanual_board (models/
workpieces/bimanual_board.sdf, a free body joined to the iiwa adapter face by a bushing).

Compliance (003 §6.3.2: "the workpiece is not a totally rigid surface ... especially when the tool
approaches the limits of the workpiece"; not in 003 as numbers, chosen so that F_z,ref = 20 N is
reached with §6.2's gains and the contact behaves like a brush on a flexible board):
- the brush: the bristle tips' compliant hydroelastic face (K_face,z = 2.5e4 N/m, K_face,α =
  30.7 N m/rad) in series with the bristles' travel, a prismatic spring of params.brush_stiffness
  (default 2000 N/m, 1 cm for 20 N);
- the board: a LinearBushingRollPitchYaw between the iiwa adapter face and the board (the
  adaptor and the plate's bending lumped at the adapter): params.board_force_stiffness (2e4 N/m
  per axis) and params.board_torque_stiffness (150 N m/rad about x and y, 300 about z), damping
  ζ ≈ 0.3. A push F at a distance r from the centre sinks the contact point by
  F (1/k_t + r²/k_r): 20 N at the centre 1.0 mm, at r = 0.12 m (the edge of the STR region)
  2.9 mm, with a tilt of 0.92°.
Effective contact stiffness K_ts (003 Eq 29, ``contact_stiffness``): z 1.70e3 N/m at the centre,
1.52e3 N/m at r = 0.12 m; α, β 25.5 N m/rad (the face and the board's tilt in series).

Collision: only the brush and the board touch (every other pair is filtered: the arms' capsule
envelopes are coarse, and 003's constraints keep them apart; no other contact is modelled).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (Frame, LinearBushingRollPitchYaw, ModelInstanceIndex,
                                    PrismaticSpring)

from hrc_drake.cells.bimanual.config import BimanualSceneConfig
from hrc_drake.paths import MODELS_DIR
from hrc_drake.robots.loading import IIWA_ADAPTER_FACE, KR6_TOOL0, add_package, add_robot

BRUSH_SDF = MODELS_DIR / "tools" / "str_brush_tool.sdf"
BOARD_SDF = MODELS_DIR / "workpieces" / "bimanual_board.sdf"

STR_NAME = "kr6_r900_sixx"
TOOL_NAME = "str_brush_tool"
WR_NAME = "iiwa14_r820"
BOARD_NAME = "bimanual_board"

#: frames and bodies of the tool and the board
TCP_FRAME = "tcp"
SENSOR_WELD = "str_sensor_weld"
HEAD_BODY = "brush_head"
BRUSH_BODY = "brush"
BRUSH_SPRING = "brush_spring"
BOARD_BODY = "board"
BOARD_FRAME = "B"
#: the WR's controlled frame (003 Table 4 end frame, z out of the adapter = the board normal)
WR_TOOL_FRAME = IIWA_ADAPTER_FACE
#: board sizes (m): 003 §6.1 28 x 38 cm; thickness 6 mm chosen
BOARD_SIZE = (0.28, 0.38, 0.006)
#: the brush (m): 003 §6.1 Ø14 cm; the bristle body's length and face modulus (Pa), models/tools
BRUSH_RADIUS = 0.07
BRUSH_LENGTH = 0.0246
BRUSH_MODULUS = 2.0e4


@dataclass(frozen=True)
class BimanualScene:
    """The model instances of the bimanual scene, in plant order."""

    str_robot: ModelInstanceIndex
    tool: ModelInstanceIndex
    wr_robot: ModelInstanceIndex
    board: ModelInstanceIndex


def face_stiffness(E: float = BRUSH_MODULUS) -> tuple[float, float]:
    """(K_face,z N/m, K_face,α N m/rad) of the brush face of modulus E (Pa) flat on a rigid
    board: Drake's compliant cylinder has p = E d/h, h = min(r, L/2): K_z = E πr²/h,
    K_α = E (πr⁴/4)/h."""
    h = min(BRUSH_RADIUS, BRUSH_LENGTH / 2)
    return float(E) * math.pi * BRUSH_RADIUS**2 / h, float(E) * math.pi * BRUSH_RADIUS**4 / 4 / h


def contact_stiffness(params: BimanualSceneConfig, r: float = 0.0) -> tuple[float, float]:
    """(K_ts,z N/m, K_ts,α N m/rad) of 003 Eq 29 for the brush pressing at a distance r (m) from
    the board centre: face, bristle spring and board bushing (force, and tilt r²/k_r) in series
    along z; face and board tilt in series about x, y."""
    kz, ka = face_stiffness()
    k_r = float(params.board_torque_stiffness[0])
    z = 1.0 / (1.0 / kz + 1.0 / params.brush_stiffness + 1.0 / params.board_force_stiffness + r * r / k_r)
    return z, 1.0 / (1.0 / ka + 1.0 / k_r)


def X_W_wr_base(params: BimanualSceneConfig) -> RigidTransform:
    x, y, z, yaw = (float(v) for v in params.wr_base_xyz_yaw)
    return RigidTransform(RotationMatrix.MakeZRotation(yaw), [x, y, z])


def X_W_board_start(params: BimanualSceneConfig) -> RigidTransform:
    """The board link frame (back-face centre) at the start: B at board_center_W, face level."""
    p = np.asarray(params.board_center_W, float) - np.array([0.0, 0.0, BOARD_SIZE[2]])
    return RigidTransform(RotationMatrix.MakeZRotation(float(params.board_yaw)), p)


def X_board_B() -> RigidTransform:
    """The treated-face centre B in the board link frame (models/workpieces/bimanual_board.sdf)."""
    return RigidTransform([0.0, 0.0, BOARD_SIZE[2]])


def add_str_robot_and_tool(plant: MultibodyPlant, parser: Parser | None = None, rigid_brush: bool = False
                           ) -> tuple[ModelInstanceIndex, ModelInstanceIndex]:
    """The KR6 (base at the W origin) and the brush tool welded to tool0; rigid_brush: the
    brush_spring joint welded (the controller's model)."""
    parser = parser or Parser(plant)
    add_package(parser)
    robot = add_robot(plant, parser, "kr6")
    sdf = BRUSH_SDF.read_text()
    if rigid_brush:
        prismatic = f'<joint name="{BRUSH_SPRING}" type="prismatic">'
        if sdf.count(prismatic) != 1:
            raise RuntimeError(f"{BRUSH_SDF.name}: expected one {prismatic}")
        sdf = sdf.replace(prismatic, f'<joint name="{BRUSH_SPRING}" type="fixed">')
    tool = parser.AddModelsFromString(sdf, "sdf")[0]
    plant.WeldFrames(plant.GetFrameByName(KR6_TOOL0, robot), plant.GetFrameByName("str_sensor", tool))
    return robot, tool


def add_wr_robot(plant: MultibodyPlant, params: BimanualSceneConfig, parser: Parser | None = None) -> ModelInstanceIndex:
    """The iiwa (with its adapter) at params.wr_base_xyz_yaw."""
    parser = parser or Parser(plant)
    return add_robot(plant, parser, "iiwa14", X_W_wr_base(params))


def add_bimanual_scene(plant: MultibodyPlant, scene_graph: SceneGraph | None, params: BimanualSceneConfig) -> BimanualScene:
    """Adds the scene (module docstring) to the not yet finalized plant; filters every collision
    pair but brush-board on scene_graph."""
    for key in ("brush_stiffness", "board_force_stiffness"):
        v = float(getattr(params, key))
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{key} must be > 0 (got {v})")
    parser = Parser(plant)
    str_robot, tool = add_str_robot_and_tool(plant, parser)
    wr_robot = add_wr_robot(plant, params, parser)
    board = parser.AddModels(str(BOARD_SDF))[0]
    plant.AddForceElement(PrismaticSpring(plant.GetJointByName(BRUSH_SPRING, tool), 0.0,
                                          float(params.brush_stiffness)))
    k_t = float(params.board_force_stiffness)
    k_r = np.asarray(params.board_torque_stiffness, float)
    m = plant.GetBodyByName(BOARD_BODY, board).default_mass()
    inertia = np.array([9.147e-3, 4.967e-3, 1.411e-2])
    plant.AddForceElement(LinearBushingRollPitchYaw(
        plant.GetFrameByName(WR_TOOL_FRAME, wr_robot), plant.GetBodyByName(BOARD_BODY, board).body_frame(),
        k_r, 2 * 0.3 * np.sqrt(k_r * inertia), np.full(3, k_t), np.full(3, 2 * 0.3 * math.sqrt(k_t * m))))
    scene = BimanualScene(str_robot, tool, wr_robot, board)
    if scene_graph is not None:
        filter_bimanual_collisions(plant, scene_graph, scene)
    return scene


def filter_bimanual_collisions(plant: MultibodyPlant, scene_graph: SceneGraph, scene: BimanualScene) -> None:
    """Every collision pair filtered except brush-board (module docstring)."""
    ids = []
    for inst in (scene.str_robot, scene.tool, scene.wr_robot, scene.board):
        for b in plant.GetBodyIndices(inst):
            ids += plant.GetCollisionGeometriesForBody(plant.get_body(b))
    brush = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(BRUSH_BODY, scene.tool))
    board = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(BOARD_BODY, scene.board))
    manager = scene_graph.collision_filter_manager()
    manager.Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(ids)))
    manager.Apply(CollisionFilterDeclaration().AllowBetween(GeometrySet(brush), GeometrySet(board)))


def build_str_control_plant() -> tuple[MultibodyPlant, Frame]:
    """KR6 + brush tool (brush welded), finalized, continuous; and its tcp frame."""
    plant = MultibodyPlant(0.0)
    _, tool = add_str_robot_and_tool(plant, rigid_brush=True)
    plant.Finalize()
    return plant, plant.GetFrameByName(TCP_FRAME, tool)


def build_wr_control_plant(params: BimanualSceneConfig) -> tuple[MultibodyPlant, Frame]:
    """The iiwa with its adapter at its base pose, finalized, continuous; and its adapter face."""
    plant = MultibodyPlant(0.0)
    robot = add_wr_robot(plant, params)
    plant.Finalize()
    return plant, plant.GetFrameByName(WR_TOOL_FRAME, robot)
