"""The guided-treatment cell of 001_920554ab7f6b80e6.txt as one Drake diagram (§4, §6 Table, §7).

Scene (§7.1, hrc_drake/cells/guided/scene.py): the Sawyer, the guide sensor, the T handle, the
treatment sensor and the tool on its flange, the plate on a table (a locked 6-DoF support; the
"held above" phase unlocks it). MultibodyPlant discrete at plant_dt, SAP, hydroelastic tool-plate
contact.

Controller (§6 Table), every system with state at T_s = 20 ms:

    plant ─► treatment sensor ─ −1 ─ F_t ─► Level 1 treatment force   (Eq 33) ┐
      │   └► guide sensor ─────── −1 ─ F_g ─► Level 2 guidance         (Eq 38) │ priority controller
      │                                        Level 3 speed reduction (Eq 40) │ "robot"
      └──────────────────────────────────────► Level 4 home config.    (Eq 41) ┘
            ─► solver ─► q̈_c ─► q̇_c = q̇_c,prev + T_s q̈_c (line 23) ─► joint velocity loop ─► plant

Both sensors report the wrench on the body below them (ForceTorqueSensor); the levels read the
wrench the robot side exerts (−1 ×), in the control frame "tcp_out" = tcp rotated by π about x
(z from the surface to the tool): the convention that makes F_z,ref = −10 N a push
(hrc_drake/levels/treatment_force.py).

Level 2 reads the guide sensor (level2.force = "guide", 001 §4.5) or, not in 001, the guide wrench
minus the treatment wrench ("guide_minus_treatment": what acts on the handle), because the guide
sensor above the handle also carries the treatment contact: its friction, up to μ |F_z| ≈ 3 N
with the paper's −10 N, is as large as F_l,0 and activates Level 2 with nobody guiding. The
difference is taken from readings of the same instant only (SameInstantDifference: a tick on which
one reading repeats bit for bit holds the last difference).

Signals: group "robot" (the controller's, plus F_treat, F_guide, F_level2, sigma1, phi1, sigma2,
phi2, active2), group "operator" (the hand).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import FixedOffsetFrame
from pydrake.systems.framework import Context, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.cells.common.runtime import Cell
from hrc_drake.cells.common.visualization import add_scene_visualizer
from hrc_drake.cells.common.wrench_sensor import add_guarded_wrench_sensor
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.cells.guided.checks import force_band
from hrc_drake.cells.guided.overlays import GuidedOverlays
from hrc_drake.cells.guided.scene import (GRIP_FRAME, GUIDE_SENSOR_WELD, HANDLE_BODY, ON_TABLE, PLATE_BODY, TCP_FRAME,
                                          HEAD_BODY, PLATE_FRAME, TREATMENT_SENSOR_WELD, GuidedScene, GuidedSceneParams,
                                          add_bump, add_guided_scene, add_robot_and_tool, lock_support,
                                          set_support_gains, support_gravity_feedforward)
from hrc_drake.control.switching import make_switching
from hrc_drake.levels.guidance import GuidanceLevel
from hrc_drake.levels.home_configuration import HomeConfigurationLevel
from hrc_drake.levels.path_tracking import PathTrackingLevel
from hrc_drake.levels.speed_reduction import SpeedReductionLevel
from hrc_drake.levels.treatment_force import TreatmentForceLevel
from hrc_drake.outputs import SignalRecorder
from hrc_drake.systems.controller.priority_controller import add_priority_controller
from hrc_drake.systems.operator.hand_model import OperatorScript, add_hand
from hrc_drake.systems.operator.meshcat_hand import add_meshcat_hand
from hrc_drake.systems.references.workpiece_stand import (RelocationMove, RelocationScript,
                                                          WorkpieceStandTrajectory)
from hrc_drake.systems.sensors.same_instant_difference import SameInstantDifference
from hrc_drake.systems.signals.pose_vector import WorkpiecePoseFromPlant

NUM_JOINTS = 7
#: the control frame: tcp turned by π about its x axis (z from the surface to the tool)
CONTROL_FRAME = "tcp_out"
X_TCP_OUT = RigidTransform(RotationMatrix.MakeXRotation(math.pi))


def build_control_plant() -> tuple[MultibodyPlant, object]:
    """Sawyer + tool (continuous, finalized) with the control frame "tcp_out"."""
    cp = MultibodyPlant(0.0)
    _, tool = add_robot_and_tool(cp, rigid_head=True)
    cp.AddFrame(FixedOffsetFrame(CONTROL_FRAME, cp.GetFrameByName(TCP_FRAME, tool), X_TCP_OUT))
    cp.Finalize()
    return cp, cp.GetFrameByName(CONTROL_FRAME)


def _circle_center(cfg: GuidedCellConfig, control_plant: MultibodyPlant, tcp_out) -> np.ndarray:
    """The §7.4 circle's centre (world x y): the tool at q0 is its start point (angle 0)."""
    ctx = control_plant.CreateDefaultContext()
    control_plant.SetPositions(ctx, np.asarray(cfg.robot.q0, float))
    return tcp_out.CalcPoseInWorld(ctx).translation()[:2] - np.array([cfg.path.radius, 0.0])


def _bump_position_O(cfg: GuidedCellConfig, center: np.ndarray) -> np.ndarray:
    """The bump's centre on the plate (frame O at rest, x y): the circle point at bump_angle."""
    probe = MultibodyPlant(0.0)
    scene = add_guided_scene(probe, None, GuidedSceneParams())
    probe.Finalize()
    X_WO = probe.GetFrameByName(PLATE_FRAME, scene.plate).CalcPoseInWorld(probe.CreateDefaultContext())
    a = cfg.path.bump_angle
    p_W = np.array([center[0] + cfg.path.radius * math.cos(a), center[1] + cfg.path.radius * math.sin(a),
                    X_WO.translation()[2]])
    return (X_WO.inverse() @ p_W)[:2]


def add_plant_and_scene(builder: DiagramBuilder, cfg: GuidedCellConfig, control_plant, tcp_out):
    """The cell's simulation plant (discrete, SAP, hydroelastic with fallback) with its scene
    (and the bump of the circle path when configured), finalized, the support's held-phase PD
    gains set: (plant, scene_graph, GuidedScene). Also the physics floor's
    (cells/guided/physics_floor.py)."""
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=cfg.plant_dt, discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback"), builder)
    plant.set_name("plant")
    scene = add_guided_scene(plant, scene_graph, GuidedSceneParams(
        tool_modulus=cfg.contact.face_modulus, head_stiffness=cfg.contact.head_stiffness))
    if cfg.path.enabled and cfg.path.bump_height > 0:
        circle_center = _circle_center(cfg, control_plant, tcp_out)
        add_bump(plant, scene_graph, scene, _bump_position_O(cfg, circle_center),
                 cfg.path.bump_height, cfg.path.bump_radius)
    plant.Finalize()
    # the held phase's gains (model values in pydrake 1.51; unused while the joints are locked)
    set_support_gains(plant, scene.support, cfg.plate.held_kp, cfg.plate.held_kd)
    return plant, scene_graph, scene


def support_on_table(plant: MultibodyPlant, scene: GuidedScene) -> Callable[[Context], None]:
    """The initializer of every run: the plate's support locked on the table (ON_TABLE). Also the
    physics floor's."""
    def on_table(root_context: Context) -> None:
        lock_support(plant, plant.GetMyMutableContextFromRoot(root_context), scene.support, True, ON_TABLE.q)
    return on_table


def build_guided_cell(cfg: GuidedCellConfig, meshcat: Meshcat | None = None,
                      operator_script: OperatorScript | None = None, seed: int = 0,
                      live_hand: bool = False) -> Cell:
    """Builds the guided-treatment diagram (module docstring); cfg validated here. live_hand
    (needs `meshcat`): the operator is the person at the Meshcat page (MeshcatHand)."""
    cfg.validate()
    if live_hand and meshcat is None:
        raise ValueError("build_guided_cell: live_hand needs a meshcat")
    operator_script = operator_script or OperatorScript()
    operator_script.validate()
    T_s, n = cfg.T_s, NUM_JOINTS
    builder = DiagramBuilder()
    control_plant, tcp_out = build_control_plant()
    plant, scene_graph, scene = add_plant_and_scene(builder, cfg, control_plant, tcp_out)
    circle_center = _circle_center(cfg, control_plant, tcp_out)
    q0 = np.asarray(cfg.robot.q0, float)

    # --- the sensors (§7.1: Nano25 guide sensor above the handle, treatment sensor above the tool)
    faults = cfg.faults
    treat, F_t, treat_stale = add_guarded_wrench_sensor(
        builder, plant, scene.tool, TREATMENT_SENSOR_WELD, HEAD_BODY, TCP_FRAME, X_TCP_OUT, cfg.treatment_sensor,
        "treatment_sensor", seed, faults.treatment_sensor, T_s, faults.stale_repeats)
    guide, F_g, guide_stale = add_guarded_wrench_sensor(
        builder, plant, scene.tool, GUIDE_SENSOR_WELD, HANDLE_BODY, TCP_FRAME, X_TCP_OUT, cfg.guide_sensor,
        "guide_sensor", seed + 1, faults.guide_sensor, T_s, faults.stale_repeats)

    # --- the priority controller: Levels 1-4 (§4.4-4.7), solver, q̇_c to the joint velocity loop
    l1, l2, l3, l4 = cfg.level1, cfg.level2, cfg.level3, cfg.level4
    level1 = TreatmentForceLevel(n, T_s, l1.F_z_ref, l1.K_1, l1.W1_bar, l1.u1_plus,
                                 switching=make_switching(l1.switching), F_xy_max=l1.F_xy_max,
                                 W1_xy_bar=l1.W1_xy_bar, switching_xy=make_switching(l1.switching, one_side=True),
                                 phi_scale=l1.phi_scale, contact_lost_fraction=l1.contact_lost_fraction,
                                 reapproach_speed=l1.reapproach_speed, derivative_ticks=l1.derivative_ticks,
                                 compensate_bias=l1.compensate_bias)
    level2 = path_level = None
    home = ("level4_home_configuration", HomeConfigurationLevel(n, cfg.q0(), l4.K_4p, l4.K_4v))
    if cfg.path.enabled:        # 001 §7.4: Levels 2 and 3 replaced by reference tracking
        pc = cfg.path
        path_level = PathTrackingLevel(n, circle_center, pc.radius, pc.period, pc.t_start, pc.ramp,
                                       pc.kp, pc.kd)
        levels = [("level1_treatment_force", level1), ("level2_path_tracking", path_level), home]
    else:
        level2 = GuidanceLevel(n, T_s, l2.F_l0, l2.K_2, l2.W2_bar, l2.u2_plus,
                               switching=make_switching(l2.switching, one_side=True),
                               derivative_ticks=l2.derivative_ticks)
        levels = [("level1_treatment_force", level1), ("level2_guidance", level2),
                  ("level3_speed_reduction", SpeedReductionLevel(n, T_s, l3.K_3v, l3.u3_plus,
                                                                 switching=make_switching(l3.switching))),
                  home]
    R_WN = RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy))
    ctrl = add_priority_controller(builder, "robot", T_s, plant, scene.robot, control_plant, tcp_out,
                                   R_WN, levels, q0, cfg.robot.kp, cfg.robot.kd, joint_command="velocity",
                                   sv_threshold=cfg.sv_threshold, qdd_max=cfg.robot.qdd_max,
                                   hold_decel=cfg.robot.hold_decel)
    builder.Connect(F_t, level1.GetInputPort("F_t"))
    F_l2 = F_g
    if l2.force == "guide_minus_treatment":    # the handle's own wrench: hand (+ handle weight)
        # from readings of the same instant only (a stalled reading's first repeats are held out)
        diff = builder.AddNamedSystem("guide_minus_treatment", SameInstantDifference(6, T_s))
        builder.Connect(F_g, diff.GetInputPort("a"))
        builder.Connect(F_t, diff.GetInputPort("b"))
        F_l2 = diff.GetOutputPort("a_minus_b")
    if level2 is not None:
        builder.Connect(F_l2, level2.GetInputPort("F_g"))

    # --- the world around: the plate support (on the table, then held: cfg.plate), the hand
    plate = cfg.plate
    lifted = plate.lift_time >= 0.0
    moves = [RelocationMove(t_start=plate.lift_time, duration=plate.lift_duration,
                            target=list(plate.held_q))] if lifted else []
    support_ref = builder.AddNamedSystem("plate_support_reference", WorkpieceStandTrajectory(
        RelocationScript(initial=list(ON_TABLE.q), moves=moves)))
    builder.Connect(support_ref.GetOutputPort("desired_state"),
                    plant.get_desired_state_input_port(scene.support))
    # the hands hold the plate's weight and, once it is off the table, push back against the
    # treatment force (they keep it where they took it instead of letting the tool press it
    # |F_z,ref|/kp lower); unused while the support is locked on the table
    hold_ff = support_gravity_feedforward(plant, scene) + np.array([0.0, 0.0, -l1.F_z_ref, 0.0, 0.0, 0.0])
    ff = builder.AddNamedSystem("plate_support_feedforward", ConstantVectorSource(hold_ff))
    builder.Connect(ff.get_output_port(), plant.get_actuation_input_port(scene.support))
    grip = plant.GetFrameByName(GRIP_FRAME, scene.tool)
    hand = (add_meshcat_hand(builder, plant, grip, meshcat, force=5.0, max_force=cfg.hand.max_force,
                             max_torque=cfg.hand.max_torque)
            if live_hand else add_hand(builder, plant, grip, operator_script, cfg.hand))

    # --- logging (shared/spec/outputs.md)
    log = ctrl.log
    log.add("F_treat", F_t)
    log.add("F_guide", F_g)
    log.add("F_level2", F_l2)          # what Level 2 reads (level2.force)
    log.add("F_treat_true", treat.GetOutputPort("wrench_true"))
    log.add("F_treat_stale", treat_stale)
    log.add("F_guide_stale", guide_stale)
    for name in ("sigma1", "phi1", "contact_lost") + (("sigma1_xy", "phi1_xy", "active1_xy") if l1.F_xy_max > 0 else ()):
        log.add(name, level1.GetOutputPort(name))
    if level2 is not None:
        for name in ("sigma2", "phi2", "active2"):
            log.add(name, level2.GetOutputPort(name))
    if path_level is not None:
        log.add("p_ref_xy", path_level.GetOutputPort("p_ref"))
    q0_source = builder.AddNamedSystem("home_configuration_q0", ConstantVectorSource(cfg.q0()))
    log.add("q0", q0_source.get_output_port())
    plate_pose = builder.AddNamedSystem("plate_pose", WorkpiecePoseFromPlant(
        plant.GetBodyByName(PLATE_BODY, scene.plate).index()))
    builder.Connect(plant.get_body_poses_output_port(), plate_pose.GetInputPort("body_poses"))
    plate_log = SignalRecorder(builder, "plate", T_s)
    plate_log.add("X_true", plate_pose.GetOutputPort("X_WO_vector"))     # frame O: top face, z up
    plate_log.add("support_q_ref", support_ref.GetOutputPort("stand_q"))
    op = SignalRecorder(builder, "operator", T_s)
    op.add("F_hand_W", hand.GetOutputPort("F_hand_W"))
    op.add("attached", hand.GetOutputPort("attached"))

    if meshcat is not None:
        add_scene_visualizer(builder, scene_graph, meshcat)
        overlays = builder.AddNamedSystem("overlays", GuidedOverlays(meshcat, l1.F_z_ref, force_band(cfg)))
        for port, src in (("tool_p_W", ctrl.port("tool_p_W")), ("tool_z_W", ctrl.port("tool_z_W")), ("F_t", F_t),
                          ("grip_p_W", hand.GetOutputPort("hand_target_W")), ("F_hand_W", hand.GetOutputPort("F_hand_W"))):
            builder.Connect(src, overlays.GetInputPort(port))
        if level2 is not None:
            builder.Connect(level2.GetOutputPort("active2"), overlays.GetInputPort("active2"))
    diagram = builder.Build()
    diagram.set_name("guided_cell")

    def held(root_context) -> None:        # someone takes the plate off the table
        lock_support(plant, plant.GetMyMutableContextFromRoot(root_context), scene.support, False)

    return Cell(diagram=diagram, recorders=[log, plate_log, op], plant=plant,
                initial_positions=[(scene.robot, q0)], initializers=[support_on_table(plant, scene)], meshcat=meshcat,
                events=[(plate.lift_time, held)] if lifted else [],
                systems=dict(controller=ctrl, treatment_sensor=treat, guide_sensor=guide, hand=hand,
                             support_reference=support_ref, lock_support=lambda ctx, locked: lock_support(
                                 plant, plant.GetMyMutableContextFromRoot(ctx), scene.support, locked),
                             robot=scene.robot, support=scene.support, control_plant=control_plant),
                chunk_seconds=5.0)
