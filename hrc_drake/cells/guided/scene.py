"""The guided surface-treatment cell's scene (001_920554ab7f6b80e6.txt §7.1-7.3, Fig. 4) from Drake
model directives.

models/scenes/guided_cell.dmd.yaml, model instances in this order (the plant's model instance
and body indices and its state ordering follow it):

    sawyer         Rethink Sawyer, right arm on its pedestal; base (pedestal top) welded   } models/scenes/
                   to the world origin: W = the Sawyer base frame                            } sawyer_guided_
    guided_tool    guide sensor + T handle + treatment sensor + tool, welded to right_hand  } tool.dmd.yaml
    guided_table   floor (W z = -0.913 m, where the pedestal feet end) and table
                   (welded at params.table_xyz_yaw)
    plate_support  PD-driven x, y, z, yaw, pitch, roll chain, base welded to the table top
                   at params.support_xy_yaw
    guided_plate   the 190x95x3 mm plate, frame O (top face centre, z up) welded to the
                   support's `mount`

sawyer_guided_tool.dmd.yaml alone is the controller's model (``build_control_plant``,
``add_robot_and_tool``). Collision filters: ``filter_guided_collisions``.

Tool assembly (models/tools/guided_tool.sdf; all frames with the orientation of right_hand, z out
of the flange/tool towards the surface; distances along z from right_hand):

    body / joint / frame          z (mm)       mass (kg)   001 / chosen
    guide_sensor  (Nano25)         0 .. 21.6    0.0634      001 §7.1 type; Ø25 x 21.6 mm, mass: ATI data
      guide_sensor_weld, guide_ft  21.6                     (sensor = the weld's reaction)
    handle  (T, plastic)          21.6 .. 27.6  0.039744    001: 148x30x6 + 30x36x6 mm; layout, 1.2 g/cm³ chosen
      grip                         24.6                     on the axis, cross-bar centre (chosen)
    treatment_sensor  (Nano25)    27.6 .. 49.2  0.0634
      treatment_sensor_weld, treatment_ft 49.2
    head  (compliant head)        49.2          0.002       chosen (001's compliance: the Sawyer's elastic joints)
      head_spring (prismatic z, spring 3300 N/m, damping 8 N s/m, ±8 mm)
    tool  (cylinder)              49.2 .. 59.2  0.017426    001 "43x43x10mm" read as Ø43 x 10 mm; 1.2 g/cm³ chosen
      tcp                          59.2                     contact-face centre, z out of the tool

  Welded to right_hand, not right_l6 (SAWYER_FLANGE): right_hand is the Sawyer's end-effector
  mounting frame (hrc_drake.robots.loading.SAWYER_RIGHT_HAND, RobotInfo.tool_frame; z out of
  the flange, 24.5 mm beyond the joint-6 frame right_l6, rotated 90° about z), the frame the
  Intera SDK (used by 001 §7.1) reports as the endpoint; right_l6 is the joint-6 frame inside
  the wrist. Inertias: solid cylinders/boxes (guided_tool.sdf). Weight below the guide sensor
  (handle + treatment sensor + head + tool) 0.1225 kg = 1.20 N, below the treatment sensor
  0.0194 kg (head + tool).

  Tool-plate contact (not in 001): the tool's collision cylinder is compliant hydroelastic,
  E = 1.0e5 Pa, relaxation_time 0.005 s (the plate's and the table's too; Drake's SAP adds them:
  0.01 s for the pair), Hunt-Crossley 5 s/m, mu 0.3/0.4: K_face,z = E πr²/(L/2) = 2.9e4 N/m,
  K_face,α = 3.4 N m/rad (``face_stiffness``). In series with the head spring (3300 N/m):
  K_t,s,z = 2.96e3 N/m with the plate on the table (``contact_stiffness``). Measured in a 1 ms SAP
  plant, tool axis on the normal, 10 N against the rigid plate: 0.354 mm of face penetration and
  2.97 mm of spring compression (tests/cells/guided/test_scene.py). The sensors and the handle are
  compliant hydroelastic with E = 1e7 Pa (stiff; contact detected, none expected); the plate,
  table top and floor are rigid hydroelastic boxes.

Table and plate (models/workpieces/guided_table.sdf, plate_support.sdf, guided_plate.sdf; none
of it is in 001 except the plate's 190x95x3 mm): the table top (0.70 x 0.80 m) has its upper face
at W z = 0.015 m (0.928 m above the floor); the plate (plastic 1.2 g/cm³, 0.065 kg) rests on it
with O at W (0.615, 0.160, 0.018), long side along W x. At the 001 §7.2 vi home configuration
q0 = (1.04, -36.41, -1.39, 95.24, 2.08, 30.19, 188.29) deg the tcp is at
W (0.6142, 0.1614, 0.0218), 3.8 mm above O, with its z axis (0.0175, -0.0012, -0.99985), 1.0° from
straight down: the tool is above the plate, pointing down (the table height was chosen for it).

Plate support (the two phases of 001 §7.3; presets ``ON_TABLE`` and ``HELD_ABOVE``):

    resting on the table:  joints LOCKED at q = 0 (``lock_support``; Joint.Lock is a context
        parameter of a discrete plant, switchable during a run): rigid support, K_t,s,z ≈ 2.96e3
        N/m (the tool face and the head spring).
    held above the table:  joints unlocked, PD (drake:controller_gains of the SDF, = the
        HELD_ABOVE gains) towards q = (0, 0, 0.06 m, yaw 0, pitch 4°, roll 10°): O 6 cm higher
        and the plate tilted by 10.8°; kp = 1500 N/m (x, y, z), 20 N m/rad (yaw, pitch, roll), kd
        = 40 N s/m, 0.1 N m s/rad (hands holding a light plate, chosen). In series with the tool
        face and the head K_t,s,z ≈ 9.9e2 N/m, 3 times lower (001: lower stiffness, smaller
        chattering; the cell's plate section sets the gains and the held pose).
    The cell feeds the support's desired state (plant desired_state input of the instance; the
    PD acts only while it is connected) and the gravity feed-forward of the z joint
    (``support_gravity_feedforward``, actuation input). pydrake 1.51 has PD gains only as model
    values (JointActuator.set_controller_gains before the context is made, ``set_support_gains``),
    hence the lock for the stiff phase. Lifting the plate by 6 cm under a tool held at q0 would
    push through the tool: the cell lifts it while the controller yields (Level 1).

Sawyer model check (models/sawyer/sawyer.urdf, generated from hrc_drake/robots/data/sawyer.yaml,
which is identical to /work/shared/robot-data/sawyer.yaml): the 7 joint names, parent/child
links, origins, axes, position/velocity/effort limits, and the arm link masses, centres of mass
and inertia tensors are the data's (tests/modelgen/test_models.py checks names, limits, masses,
reference positions; tests/cells/guided/test_scene.py also origins, axes and inertias). Where the
model assumes (hrc_drake/modelgen/sawyer.py): head_pan welded at 0 (7 joints; the head's
1.5795 kg rides on right_l0); right_hand massless (the source's 1e-8 placeholder is not a valid
inertia); the source's dummy links (torso, *_itb, screen, *_2: 1e-4 / 1e-8 kg) and cameras left
out; joint damping 0.1 N m s/rad and no friction (the source has damping/friction for Gazebo
only); PD gains (10 Hz, ζ = 1) and no rotor inertia are chosen; collision geometry = the data's
suggested capsule envelopes (not measured) plus the source primitives of the pedestal, controller
box, feet, head, right_l6 and right_hand; the right_j6 limit is the gazebo:=false ±4.7124 rad
(q0's 188.29° = 3.286 rad is inside it, outside the gazebo:=true ±3.14); pedestal:=true; the
pedestal is welded to the world. Not in 001 (assumed): the robot's mounting (pedestal on the
floor, base at W), and that 001's tool frame is right_hand + the stack above. The right_hand
collision cylinder of the source (r 35 mm, 5..35 mm beyond right_hand) overlaps the guide sensor
and the handle: robot-tool pairs are filtered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from pydrake.geometry import (AddContactMaterial, AddRigidHydroelasticProperties, CollisionFilterDeclaration,
                              GeometrySet, ProximityProperties, RoleAssign, SceneGraph, Sphere)
from pydrake.multibody.plant import CoulombFriction
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import ModelDirectives
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.parsing import Parser
from pydrake.multibody.tree import Frame, ModelInstanceIndex, PdControllerGains, PrismaticSpring
from pydrake.systems.framework import Context

from hrc_drake.cells.common.scene import SCENES_DIR, add_scene, load_directives, set_weld_pose
from hrc_drake.paths import MODELS_DIR

#: Scene directive files.
GUIDED_CELL_DMD = SCENES_DIR / "guided_cell.dmd.yaml"
SAWYER_GUIDED_TOOL_DMD = SCENES_DIR / "sawyer_guided_tool.dmd.yaml"
#: The model files the directives load.
TOOL_SDF = MODELS_DIR / "tools" / "guided_tool.sdf"
TABLE_SDF = MODELS_DIR / "workpieces" / "guided_table.sdf"
SUPPORT_SDF = MODELS_DIR / "workpieces" / "plate_support.sdf"
PLATE_SDF = MODELS_DIR / "workpieces" / "guided_plate.sdf"

#: Model instance names (= the models' own names; the code looks models up by them).
ROBOT_NAME = "sawyer"
TOOL_NAME = "guided_tool"
TABLE_NAME = "guided_table"
SUPPORT_NAME = "plate_support"
PLATE_NAME = "guided_plate"
INSTANCE_NAMES = (ROBOT_NAME, TOOL_NAME, TABLE_NAME, SUPPORT_NAME, PLATE_NAME)

#: Frames of the tool model (guided_tool.sdf) and of the plate (guided_plate.sdf).
TCP_FRAME = "tcp"
GRIP_FRAME = "grip"
GUIDE_FT_FRAME = "guide_ft"
TREATMENT_FT_FRAME = "treatment_ft"
PLATE_FRAME = "O"
#: The Sawyer frame the tool's model frame (guide_sensor) is welded to.
TOOL_MOUNT_FRAME = "right_hand"
#: The F/T sensor welds (parent sensor body -> child) and the tool bodies.
GUIDE_SENSOR_WELD = "guide_sensor_weld"          # guide_sensor -> handle
TREATMENT_SENSOR_WELD = "treatment_sensor_weld"  # treatment_sensor -> head (the tool slides in it)
TOOL_BODIES = ("guide_sensor", "handle", "treatment_sensor", "tool")
TOOL_BODY = "tool"
HANDLE_BODY = "handle"
PLATE_BODY = "plate"
#: Positions along the tool axis from right_hand (m), guided_tool.sdf.
Z_GUIDE_FT = 0.0216
Z_GRIP = 0.0246
Z_TREATMENT_FT = 0.0492
Z_TCP = 0.0592

#: The configurable welds (parent, child) as named in guided_cell.dmd.yaml.
TABLE_WELD = ("world", f"{TABLE_NAME}::table")
SUPPORT_WELD = (f"{TABLE_NAME}::top", f"{SUPPORT_NAME}::support_base")
#: W z of the floor (where the Sawyer pedestal feet end) and of the table top.
FLOOR_Z = -0.913
TABLE_HEIGHT = 0.928
PLATE_THICKNESS = 0.003

#: The support joints in plant order (= SUPPORT q/v order): x, y, z (m), yaw, pitch, roll (rad).
SUPPORT_JOINTS = ("support_x_joint", "support_y_joint", "support_z_joint",
                  "support_yaw_joint", "support_pitch_joint", "support_roll_joint")
#: Support bodies lifted by the z joint (with the plate), for the gravity feed-forward.
_LIFTED = ("support_z", "support_yaw", "support_pitch", "support_roll")

#: The home configuration of 001 §7.2 vi (Level 4's q0), deg and rad, joints right_j0..right_j6.
Q0_DEG = (1.04, -36.41, -1.39, 95.24, 2.08, 30.19, 188.29)
Q0 = tuple(math.radians(v) for v in Q0_DEG)


@dataclass
class GuidedSceneParams:
    """The configurable poses of the scene (nominal values = guided_cell.dmd.yaml).

    Attributes:
        table_xyz_yaw: the table's floor frame in W, [x y z yaw] (m, rad); z = FLOOR_Z keeps it
            on the floor.
        support_xy_yaw: the plate support's base (= the resting plate's centre and heading) on
            the table top frame `top`, [x y yaw] (m, rad).
        tool_modulus: hydroelastic modulus E of the tool face (Pa), replacing the SDF's
            (``set_tool_modulus``).
        head_stiffness: the spring of the compliant head (N/m, ``add_head_spring``);
            ``contact_stiffness(E, head_stiffness)`` gives K_t,s,z and K_t,s,α.
    """

    table_xyz_yaw: list[float] = field(default_factory=lambda: [0.65, 0.15, FLOOR_Z, 0.0])
    support_xy_yaw: list[float] = field(default_factory=lambda: [-0.035, 0.01, 0.0])
    #: the tool face's hydroelastic modulus (Pa); None keeps the SDF's value
    tool_modulus: float | None = None
    #: the compliant head's spring (N/m)
    head_stiffness: float = 3300.0


@dataclass(frozen=True)
class SupportPhase:
    """A phase of the plate support: joint target q (x y z yaw pitch roll: m, rad), PD gains
    (kp, kd per joint) and whether the joints are locked (rigid support at q)."""

    name: str
    q: tuple[float, ...]
    kp: tuple[float, ...]
    kd: tuple[float, ...]
    locked: bool


#: Resting on the table: locked at zero (rigid); kp/kd = the SDF gains, unused while locked.
ON_TABLE = SupportPhase("on_table", (0.0,) * 6, (1500.0,) * 3 + (20.0,) * 3, (40.0,) * 3 + (0.1,) * 3,
                        locked=True)
#: Held above the table: O 6 cm higher, pitch 4°, roll 10° (tilt 10.8°), soft PD (= SDF gains).
HELD_ABOVE = SupportPhase("held_above", (0.0, 0.0, 0.06, 0.0, math.radians(4.0), math.radians(10.0)),
                          (1500.0,) * 3 + (20.0,) * 3, (40.0,) * 3 + (0.1,) * 3, locked=False)


@dataclass(frozen=True)
class GuidedScene:
    """The model instances of the guided cell's scene, in plant order."""

    robot: ModelInstanceIndex
    tool: ModelInstanceIndex
    table: ModelInstanceIndex
    support: ModelInstanceIndex
    plate: ModelInstanceIndex


def X_WT_from_params(table_xyz_yaw: Sequence[float]) -> RigidTransform:
    """Pose of the table's floor frame in W from [x y z yaw]."""
    x, y, z, yaw = (float(v) for v in table_xyz_yaw)
    return RigidTransform(RotationMatrix.MakeZRotation(yaw), [x, y, z])


def X_TopS_from_params(support_xy_yaw: Sequence[float]) -> RigidTransform:
    """Pose of the support base S on the table top frame from [x y yaw]."""
    x, y, yaw = (float(v) for v in support_xy_yaw)
    return RigidTransform(RotationMatrix.MakeZRotation(yaw), [x, y, 0.0])


def X_S_O(q: Sequence[float]) -> RigidTransform:
    """Pose of the plate frame O in the support base S at support joint values q
    (x y z yaw pitch roll): [RollPitchYaw(roll, pitch, yaw), (x, y, PLATE_THICKNESS + z)]."""
    x, y, z, yaw, pitch, roll = (float(v) for v in q)
    return RigidTransform(RollPitchYaw(roll, pitch, yaw), [x, y, PLATE_THICKNESS + z])


def guided_cell_directives(params: Any = None) -> ModelDirectives:
    """guided_cell.dmd.yaml (flattened) with the table and support welds from ``params`` (any
    object with ``table_xyz_yaw`` and ``support_xy_yaw``; default GuidedSceneParams())."""
    params = GuidedSceneParams() if params is None else params
    directives = load_directives(GUIDED_CELL_DMD)
    set_weld_pose(directives, *TABLE_WELD, X_WT_from_params(params.table_xyz_yaw))
    set_weld_pose(directives, *SUPPORT_WELD, X_TopS_from_params(params.support_xy_yaw))
    return directives


def _geometries(plant: MultibodyPlant, instance: ModelInstanceIndex) -> GeometrySet:
    ids = []
    for b in plant.GetBodyIndices(instance):
        ids += plant.GetCollisionGeometriesForBody(plant.get_body(b))
    return GeometrySet(ids)


def filter_guided_collisions(plant: MultibodyPlant, scene_graph: SceneGraph, scene: GuidedScene) -> None:
    """Filters the collision pairs that are not the treatment contact. Before or after Finalize.

    Kept: the tool assembly (tool face, sensors, handle) with the plate and with the table/floor.
    Filtered:
      * robot - tool: the tool is welded to right_hand, whose source collision cylinder overlaps
        the guide sensor and the handle at every configuration;
      * within the tool assembly: the tool face slides on head_spring against the treatment
        sensor's face (bodies on a moving joint are not filtered by Drake);
      * plate - table/floor: the plate's support chain models the table (a flush rigid-rigid
        pair would be a permanent point contact);
      * robot - plate, robot - table/floor: the arm's envelopes are coarse capsules, the pedestal
        stands on the floor; the treatment needs neither (001 has no obstacle in §7.3).
    The support chain has no collision geometry.
    """
    manager = scene_graph.collision_filter_manager()
    robot, tool = _geometries(plant, scene.robot), _geometries(plant, scene.tool)
    table, plate = _geometries(plant, scene.table), _geometries(plant, scene.plate)
    for a, b in ((robot, tool), (plate, table), (robot, plate), (robot, table)):
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(a, b))
    # the tool slides in its head (head_spring): Drake filters only bodies welded together
    manager.Apply(CollisionFilterDeclaration().ExcludeWithin(tool))


#: the tool face (guided_tool.sdf tool_collision): radius, length of the collision cylinder
TOOL_RADIUS = 0.0215
TOOL_COLLISION_LENGTH = 0.010
#: the compliant head: its body (the treatment sensor's child) and the tool's prismatic joint
HEAD_BODY = "head"
HEAD_SPRING = "head_spring"


def face_stiffness(E: float) -> tuple[float, float]:
    """(K_face,z N/m, K_face,α N m/rad) of the tool face of hydroelastic modulus E (Pa) pressed
    flat on a rigid plate, small tilt about a diameter.

    Drake's compliant hydroelastic cylinder has the pressure field p = E·d/h at depth d below its
    surface, h = min(r, L/2) = L/2 = 5 mm its extent; a flat face pressed by δ < h carries
    p = E δ/h over πr²: K_z = E πr²/h; tilted by θ the pressure varies as E θ x/h: K_α = E (πr⁴/4)/h.
    """
    h = TOOL_COLLISION_LENGTH / 2
    return float(E) * math.pi * TOOL_RADIUS**2 / h, float(E) * math.pi * TOOL_RADIUS**4 / 4 / h


def contact_stiffness(E: float, head_stiffness: float) -> tuple[float, float]:
    """(K_t,s,z, K_t,s,α) of 001 Eq 34 with the plate on the table: the face in series with the
    head spring along z; about x and y the face's alone (the head does not tilt)."""
    kz, ka = face_stiffness(E)
    return 1.0 / (1.0 / kz + 1.0 / float(head_stiffness)), ka


def set_tool_modulus(plant: MultibodyPlant, scene_graph: SceneGraph, tool: ModelInstanceIndex,
                     E: float) -> None:
    """Replace the hydroelastic modulus of the tool face's collision geometry (Pa)."""
    if not (math.isfinite(E) and E > 0):
        raise ValueError(f"tool_modulus must be > 0 (got {E})")
    inspector = scene_graph.model_inspector()
    for gid in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(TOOL_BODY, tool)):
        props = ProximityProperties(inspector.GetProximityProperties(gid))
        props.UpdateProperty("hydroelastic", "hydroelastic_modulus", float(E))
        scene_graph.AssignRole(plant.get_source_id(), gid, props, RoleAssign.kReplace)


def add_guided_scene(plant: MultibodyPlant, scene_graph: SceneGraph | None,
                     params: Any = None) -> GuidedScene:
    """Add the guided cell's scene (module docstring) to the not yet finalized ``plant`` and apply
    its collision filters on ``scene_graph`` (the plant's SceneGraph; None only for a plant
    without one). ``params``: see ``guided_cell_directives``. The caller finalizes the plant;
    for the "held" phase it may first change the support gains (``set_support_gains``).
    """
    instances = add_scene(plant, guided_cell_directives(params))
    if list(instances) != list(INSTANCE_NAMES):
        raise RuntimeError(f"{GUIDED_CELL_DMD.name}: model instances {list(instances)}, "
                           f"expected {list(INSTANCE_NAMES)}")
    scene = GuidedScene(*(instances[name] for name in INSTANCE_NAMES))
    add_head_spring(plant, scene.tool, getattr(params, "head_stiffness", GuidedSceneParams.head_stiffness))
    if scene_graph is not None:
        filter_guided_collisions(plant, scene_graph, scene)
        if params is not None and getattr(params, "tool_modulus", None) is not None:
            set_tool_modulus(plant, scene_graph, scene.tool, params.tool_modulus)
    elif plant.geometry_source_is_registered():
        raise ValueError("the plant has a SceneGraph: pass it for the collision filters")
    return scene


def add_head_spring(plant: MultibodyPlant, tool: ModelInstanceIndex, stiffness: float) -> None:
    """The compliant head's spring on the tool's prismatic joint (nominal position 0, N/m)."""
    if not (math.isfinite(stiffness) and stiffness > 0):
        raise ValueError(f"head_stiffness must be > 0 (got {stiffness})")
    plant.AddForceElement(PrismaticSpring(plant.GetJointByName(HEAD_SPRING, tool), 0.0, float(stiffness)))


def add_bump(plant: MultibodyPlant, scene_graph: SceneGraph, scene: GuidedScene, xy_O: Sequence[float],
             height: float, sphere_radius: float) -> None:
    """A fixed obstacle on the plate (001 §7.4: "a fixed obstacle"; its shape is not in 001): a
    rigid hydroelastic spherical cap of `height` (m) above the plate's top face at (x, y) of O,
    cut from a sphere of `sphere_radius` (m) welded to the plate body (before Finalize). Its
    pairs with the table are filtered like the plate's."""
    if not (0 < height < sphere_radius):
        raise ValueError(f"need 0 < height < sphere_radius (got {height}, {sphere_radius})")
    body = plant.GetBodyByName(PLATE_BODY, scene.plate)
    X_OB = RigidTransform([float(xy_O[0]), float(xy_O[1]), float(height) - float(sphere_radius)])
    props = ProximityProperties()
    AddRigidHydroelasticProperties(0.002, props)
    AddContactMaterial(friction=CoulombFriction(0.3, 0.3), properties=props)
    props.AddProperty("hydroelastic", "relaxation_time", 0.005)
    plant.RegisterCollisionGeometry(body, X_OB, Sphere(sphere_radius), "bump_collision", props)
    plant.RegisterVisualGeometry(body, X_OB, Sphere(sphere_radius), "bump_visual", [0.2, 0.2, 0.8, 1.0])
    filter_guided_collisions(plant, scene_graph, scene)


def add_robot_and_tool(plant: MultibodyPlant, rigid_head: bool = False
                       ) -> tuple[ModelInstanceIndex, ModelInstanceIndex]:
    """Add the Sawyer (base at the world origin) and the guided tool welded to its right_hand
    frame (sawyer_guided_tool.dmd.yaml) to a not yet finalized ``plant``; returns (robot, tool).
    rigid_head: the tool's head_spring joint welded at 0 (the controller's model, 7 joints); else
    the joint stays and the caller adds its spring (``add_head_spring``)."""
    directives = load_directives(SAWYER_GUIDED_TOOL_DMD)
    if not rigid_head:
        instances = add_scene(plant, directives)
        if list(instances) != [ROBOT_NAME, TOOL_NAME]:
            raise RuntimeError(f"{SAWYER_GUIDED_TOOL_DMD.name}: model instances {list(instances)}")
        return instances[ROBOT_NAME], instances[TOOL_NAME]
    robot_only = ModelDirectives(directives=[d for d in directives.directives
                                             if TOOL_NAME not in str(getattr(d, "add_model", None) or "")
                                             and TOOL_NAME not in str(getattr(d, "add_weld", None) or "")])
    robot = add_scene(plant, robot_only)[ROBOT_NAME]
    sdf = TOOL_SDF.read_text()
    prismatic = f'<joint name="{HEAD_SPRING}" type="prismatic">'
    if sdf.count(prismatic) != 1:
        raise RuntimeError(f"{TOOL_SDF.name}: expected one {prismatic}")
    tool = Parser(plant).AddModelsFromString(sdf.replace(prismatic, f'<joint name="{HEAD_SPRING}" type="fixed">'),
                                            "sdf")[0]
    plant.WeldFrames(plant.GetFrameByName(TOOL_MOUNT_FRAME, robot), plant.GetFrameByName("guide_sensor", tool))
    return robot, tool


def build_control_plant() -> tuple[MultibodyPlant, Frame]:
    """Sawyer + guided tool only (the controller's model, the head welded): a finalized
    continuous plant and its tcp frame (W = the Sawyer base frame, as in the cell's scene)."""
    plant = MultibodyPlant(0.0)
    _, tool = add_robot_and_tool(plant, rigid_head=True)
    plant.Finalize()
    return plant, plant.GetFrameByName(TCP_FRAME, tool)


def support_joints(plant: MultibodyPlant, support: ModelInstanceIndex) -> list:
    """The six support joints in SUPPORT_JOINTS order."""
    return [plant.GetJointByName(name, support) for name in SUPPORT_JOINTS]


def set_support_gains(plant: MultibodyPlant, support: ModelInstanceIndex,
                      kp: Sequence[float], kd: Sequence[float]) -> None:
    """PD gains of the six support actuators (SUPPORT_JOINTS order; before the plant's context
    is made: pydrake 1.51 keeps them in the model)."""
    if len(kp) != 6 or len(kd) != 6:
        raise ValueError("kp and kd need 6 values (x y z yaw pitch roll)")
    by_joint = {plant.get_joint_actuator(a).joint().name(): plant.get_joint_actuator(a)
                for a in plant.GetJointActuatorIndices(support)}
    if set(by_joint) != set(SUPPORT_JOINTS):
        raise RuntimeError(f"the plate support must have actuators on {SUPPORT_JOINTS}, found {sorted(by_joint)}")
    for name, p, d in zip(SUPPORT_JOINTS, kp, kd):
        by_joint[name].set_controller_gains(PdControllerGains(p=float(p), d=float(d)))


def lock_support(plant: MultibodyPlant, context: Context, support: ModelInstanceIndex,
                 locked: bool, q: Sequence[float] | None = None) -> None:
    """Lock (rigid support, "resting on the table") or unlock the six support joints in the
    plant ``context`` (discrete plant). With ``q``, the joints are first set to q (zero velocity);
    locking also zeroes their velocities."""
    joints = support_joints(plant, support)
    if q is not None:
        if len(q) != 6:
            raise ValueError("q needs 6 values (x y z yaw pitch roll)")
        # the instance's positions/velocities are its six joints in SUPPORT_JOINTS order
        plant.SetPositions(context, support, np.asarray(q, float))
        plant.SetVelocities(context, support, np.zeros(6))
    for joint in joints:
        if locked:
            joint.Lock(context)
        else:
            joint.Unlock(context)


def support_gravity_feedforward(plant: MultibodyPlant, scene: GuidedScene) -> np.ndarray:
    """Actuation feed-forward of the support (SUPPORT_JOINTS order): the weight of what the z
    joint lifts (support_z, the rotary links and the plate) on the z actuator, zero elsewhere."""
    mass = sum(plant.GetBodyByName(name, scene.support).default_mass() for name in _LIFTED)
    mass += sum(plant.get_body(b).default_mass() for b in plant.GetBodyIndices(scene.plate))
    g = float(-plant.gravity_field().gravity_vector()[2])
    return np.array([0.0, 0.0, mass * g, 0.0, 0.0, 0.0])


__all__ = ["GuidedScene", "GuidedSceneParams", "SupportPhase", "ON_TABLE", "HELD_ABOVE",
           "TOOL_RADIUS", "TOOL_COLLISION_LENGTH", "HEAD_BODY", "HEAD_SPRING", "face_stiffness",
           "contact_stiffness", "set_tool_modulus", "add_head_spring", "add_bump",
           "add_guided_scene", "filter_guided_collisions", "add_robot_and_tool", "build_control_plant",
           "guided_cell_directives", "set_support_gains", "lock_support", "support_joints",
           "support_gravity_feedforward", "X_WT_from_params", "X_TopS_from_params", "X_S_O",
           "GUIDED_CELL_DMD", "SAWYER_GUIDED_TOOL_DMD", "TOOL_SDF", "TABLE_SDF", "SUPPORT_SDF",
           "PLATE_SDF", "ROBOT_NAME", "TOOL_NAME", "TABLE_NAME", "SUPPORT_NAME", "PLATE_NAME",
           "INSTANCE_NAMES", "TCP_FRAME", "GRIP_FRAME", "GUIDE_FT_FRAME", "TREATMENT_FT_FRAME",
           "PLATE_FRAME", "TOOL_MOUNT_FRAME", "GUIDE_SENSOR_WELD", "TREATMENT_SENSOR_WELD",
           "TOOL_BODIES", "TOOL_BODY", "HANDLE_BODY", "PLATE_BODY", "TABLE_WELD", "SUPPORT_WELD",
           "SUPPORT_JOINTS", "FLOOR_Z", "TABLE_HEIGHT", "PLATE_THICKNESS", "Z_GUIDE_FT", "Z_GRIP",
           "Z_TREATMENT_FT", "Z_TCP", "Q0_DEG", "Q0"]
