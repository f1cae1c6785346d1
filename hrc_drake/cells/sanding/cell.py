"""The sanding cell of 000_a0458bdf489b65e5.txt as one Drake diagram (000 Fig. 1, §3, Table 1).

Scene (000 §5.1, Fig. 3; models/scenes/sanding_cell.dmd.yaml, hrc_drake/cells/sanding/scene.py):
a KUKA KR6 R900 sixx on the floor, the guidance F/T sensor and the sander on its flange, a
car-door-like panel on a stand with PD-driven joints x, y, z, yaw that can relocate it, the floor
and a side table. MultibodyPlant discrete at plant_dt (2 ms), SAP, hydroelastic disc-panel contact.

Controller (000 Fig. 1 / Table 1), every system with state at T_s = 10 ms:

    plant ──► guidance sensor ──────────────────── F ─────────────────────────┐
      │  └──► workpiece pose (vision.mode) ─ X_WO ─┬► SurfaceProximity ─ d, n ─┐  │
      │                                            │                          ▼  ▼
      └──► [priority controller "robot": kinematics ─► Level 1 approach + boundary
                                                       Level 2 surface orientation
                                                       Level 3 operation mode ◄─ p_ref ─ AutomaticCycle
            ─► solver ─► q̈_c ─► double integration ─► joint PD] ─► plant

The workpiece pose reaches every consumer through one "X_WO" port; its source is chosen by
cfg.vision.mode (hrc_drake/cells/sanding/pose_sources.py), smoothed before the controllers.
With level1.moving_workpiece, its backward-difference velocity (PoseVelocity) gives Level 1 its
rates relative to the workpiece.
Human: HandModel (spring-damper hand on the tool's grip frame + placed weights) applies an
ExternallyAppliedSpatialForce on the sander, which the sensor weld then measures.

Signals (shared/spec/outputs.md): groups "robot", "workpiece" and "operator" at T_s, and the
pose source's own (the camera network's "vision").
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.cells.common.runtime import Cell
from hrc_drake.cells.common.start_configuration import solve_start_configuration
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.cells.sanding.parts import SandingCellParts
from hrc_drake.cells.sanding.pose_sources import POSE_SOURCES
from hrc_drake.cells.sanding.scene import add_sanding_scene, build_control_plant
from hrc_drake.cells.sanding.sensing import add_sanding_sensing
from hrc_drake.cells.sanding.signals import log_operator_signals, log_robot_signals, log_workpiece_signals
from hrc_drake.cells.sanding.stand import add_stand_drive, set_stand_gains
from hrc_drake.cells.sanding.visualization import add_sanding_visualization
from hrc_drake.control.switching import make_switching
from hrc_drake.levels.approach_and_boundary import ApproachAndBoundaryLevel
from hrc_drake.levels.base import PriorityLevel
from hrc_drake.levels.operation_mode import OperationModeLevel
from hrc_drake.levels.surface_orientation import SurfaceOrientationLevel
from hrc_drake.systems.controller.priority_controller import PriorityController, add_priority_controller
from hrc_drake.systems.operator.hand_model import OperatorScript, add_hand
from hrc_drake.systems.operator.meshcat_hand import add_meshcat_hand
from hrc_drake.systems.references.automatic_cycle import AutomaticCycle
from hrc_drake.systems.references.position_latch import PositionLatch
from hrc_drake.systems.references.workpiece_stand import RelocationScript
from hrc_drake.systems.sensors.pad_contact import PadContact
from hrc_drake.systems.sensors.surface_proximity import MeshProximityQuery
from hrc_drake.systems.signals.pose_smoother import PoseSmoother
from hrc_drake.systems.signals.pose_velocity import PoseVelocity
from hrc_drake.systems.signals.pose_vector import WorkpiecePoseFromPlant
from hrc_drake.workpieces.door_panel import door_panel

NUM_JOINTS = 6


def build_sanding_cell(cfg: SandingCellConfig, meshcat: Meshcat | None = None,
                       operator_script: OperatorScript | None = None,
                       relocation_script: RelocationScript | None = None, seed: int = 0,
                       live_hand: bool = False, calibration_log=None) -> Cell:
    """Builds the sanding-cell diagram (module docstring): cfg validated here; with `meshcat`
    the scene and overlays are drawn; the operator and stand follow their scripts (default:
    nobody, still); `seed` seeds the guidance sensor's noise. live_hand (needs `meshcat`): the
    operator is the person at the Meshcat page (MeshcatHand) instead of the script.
    calibration_log: takes the camera calibration's progress lines (default: stderr)."""
    if live_hand and meshcat is None:
        raise ValueError("build_sanding_cell: live_hand needs a meshcat")
    cfg.validate()
    operator_script, relocation_script = operator_script or OperatorScript(), relocation_script or RelocationScript()
    operator_script.validate()
    relocation_script.validate()
    T_s = cfg.T_s
    builder = DiagramBuilder()
    plant, scene_graph, scene = add_plant_and_scene(builder, cfg)
    mesh, panel_body = door_panel(), plant.GetBodyByName("door_panel", scene.panel)
    control_plant, tcp_c = build_control_plant()
    stand_q0 = np.asarray(relocation_script.initial, float)
    q0 = _start_configuration(cfg, plant, scene.stand, panel_body, mesh, stand_q0, control_plant, tcp_c)

    # --- the workpiece pose (000 §1.3.2): ground truth or the camera network, then smoothed
    true_pose = builder.AddNamedSystem("workpiece_true_pose", WorkpiecePoseFromPlant(panel_body.index()))
    builder.Connect(plant.get_body_poses_output_port(), true_pose.get_input_port(0))
    pose_src = POSE_SOURCES[cfg.vision.mode](SandingCellParts(
        cfg, builder, plant, scene_graph, scene.robot, scene.tool, scene.stand, scene.panel, mesh,
        true_pose, meshcat, operator_script, q0=q0, stand_q0=stand_q0, calibration_log=calibration_log))
    X_WO = pose_src.X_WO
    if cfg.vision.pose_smoothing > 0.0:
        smoother = builder.AddNamedSystem("workpiece_pose_smoother", PoseSmoother(
            T_s, cfg.vision.pose_smoothing, cfg.vision.pose_lead_baseline))
        builder.Connect(pose_src.X_WO, smoother.GetInputPort("X_in"))
        X_WO = smoother.GetOutputPort("X_WO")

    # --- the priority controller: Levels 1-3 (000 §3.2-3.4), solver, integrator, joint PD
    R_WN = RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy))
    levels = sanding_levels(cfg, R_WN)
    level1, level2, level3 = (level for _, level in levels)
    ctrl = add_priority_controller(
        builder, "robot", T_s, plant, scene.robot, control_plant, tcp_c, R_WN, levels, q0,
        cfg.robot.kp, cfg.robot.kd,
        sv_threshold=cfg.solver.sv_threshold, one_side_rows=(2,), qdd_max=cfg.robot.qdd_max,
        hold_decel=cfg.robot.hold_decel)
    sensing = add_sanding_sensing(builder, plant, cfg, scene.tool, mesh, ctrl.port("tool_p_W"), X_WO,
                                  true_pose.GetOutputPort("X_WO"), pose_src.valid, seed)
    for port, src in (("d", sensing.proximity.GetOutputPort("d")), ("n_W", sensing.proximity.GetOutputPort("n_W")),
                      ("X_WO", X_WO), ("vision_valid", sensing.vision_valid)):
        builder.Connect(src, level1.GetInputPort(port))
    if cfg.level1.moving_workpiece:     # Level 1's rates relative to the moving workpiece (not in 000)
        l1 = cfg.level1
        velocity = builder.AddNamedSystem("workpiece_velocity", PoseVelocity(
            T_s, l1.workpiece_speed_max, l1.workpiece_turn_rate_max))
        builder.Connect(X_WO, velocity.GetInputPort("X_WO"))
        builder.Connect(velocity.GetOutputPort("V_WO"), level1.GetInputPort("V_WO"))
    builder.Connect(sensing.proximity.GetOutputPort("n_W"), level2.GetInputPort("n_W"))
    builder.Connect(sensing.wrench, level3.GetInputPort("F"))
    builder.Connect(level2.GetOutputPort("o_ref"), level3.GetInputPort("o_ref"))

    # --- automatic operation (000 §3.4.2), or the latched position when it is off (§5.3)
    cycle = add_automatic_reference(builder, cfg, mesh, X_WO, ctrl)
    builder.Connect(level3.GetOutputPort("mode"), cycle.GetInputPort("mode"))
    builder.Connect(cycle.GetOutputPort("p_ref_position"), level3.GetInputPort("p_ref_position"))

    # --- the world around: stand, operator, disc contact; logging; Meshcat
    stand = add_stand_drive(builder, plant, scene.stand, panel_body, relocation_script)
    grip = plant.GetFrameByName("grip", scene.tool)
    hand = (add_meshcat_hand(builder, plant, grip, meshcat, max_force=cfg.hand.max_force,
                             max_torque=cfg.hand.max_torque, weight_mass=cfg.operator.weight_mass)
            if live_hand else add_hand(builder, plant, grip, operator_script, cfg.hand))
    pad = builder.AddNamedSystem("pad_contact", PadContact.for_tool(plant, scene_graph, scene.tool, scene.panel))
    builder.Connect(plant.get_contact_results_output_port(), pad.get_input_port(0))
    log_robot_signals(ctrl, sensing, cycle, pad)
    recorders = [ctrl.log, log_workpiece_signals(builder, plant, T_s, true_pose, pose_src, panel_body.index(), stand),
                 log_operator_signals(builder, T_s, hand), *pose_src.recorders]
    systems = dict(controller=ctrl, sensor=sensing.sensor, proximity=sensing.proximity, cycle=cycle,
                   hand=hand, stand=stand, true_pose=true_pose, robot=scene.robot, stand_instance=scene.stand,
                   control_plant=control_plant, q0=q0, camera_calibration=pose_src.calibration)
    if meshcat is not None:
        systems["overlays"] = add_sanding_visualization(builder, scene_graph, meshcat, cfg, X_WO, ctrl,
                                                        sensing.proximity)
    diagram = builder.Build()
    diagram.set_name("sanding_cell")
    return Cell(diagram=diagram, recorders=recorders, plant=plant,
                initial_positions=[(scene.robot, q0), (scene.stand, stand_q0)],
                initializers=[pose_src.initialize] if pose_src.initialize else [], meshcat=meshcat,
                recording_fps=cfg.visualization.recording_fps, systems=systems, chunk_seconds=5.0,
                events=list(pose_src.events))


def add_plant_and_scene(builder: DiagramBuilder, cfg: SandingCellConfig):
    """The cell's simulation plant (discrete, SAP, hydroelastic with fallback) with its scene,
    finalized, the stand's PD gains set: (plant, scene_graph, SandingScene). Also the physics
    floor's (cells/sanding/physics_floor.py)."""
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=cfg.plant_dt, discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback"), builder)
    plant.set_name("plant")
    scene = add_sanding_scene(plant, scene_graph, cfg)
    plant.Finalize()
    set_stand_gains(plant, scene.stand, cfg.workpiece.stand_kp, cfg.workpiece.stand_kd)
    return plant, scene_graph, scene


def sanding_levels(cfg: SandingCellConfig, R_WN: RotationMatrix) -> list[tuple[str, PriorityLevel]]:
    """Levels 1-3 of 000 §3.2-3.4 in priority order, with the values of cfg.level1-3 (and their
    switching, 001_920554ab7f6b80e6.txt §7.4: one-side for Level 1's rows of 000 Eq 17)."""
    l1, l2, l3 = cfg.level1, cfg.level2, cfg.level3
    return [
        ("level1_approach_boundary", ApproachAndBoundaryLevel(
            NUM_JOINTS, l1.eps_d, l1.K_d1, l1.K_b1, l1.u1_plus, l1.W, l1.H, l1.M, l1.m, l1.center,
            activation=l1.activation, T_s=cfg.T_s,
            switching=make_switching(l1.switching, one_side=True, prefix="level1.switching"),
            follow_acceleration=l1.follow_acceleration)),
        ("level2_orientation", SurfaceOrientationLevel(
            NUM_JOINTS, cfg.T_s, l2.K_p2, l2.K_d2, l2.u2_plus, R_WN,
            switching=make_switching(l2.switching, prefix="level2.switching"))),
        ("level3_operation_mode", OperationModeLevel(
            NUM_JOINTS, cfg.T_s, l3.M3, l3.C3, l3.F_th, l3.u3m_plus, l3.u3a_plus, l3.K_p3, l3.K_d3,
            switching=make_switching(l3.switching, prefix="level3.switching"))),
    ]


def add_automatic_reference(builder: DiagramBuilder, cfg: SandingCellConfig, mesh, X_WO,
                            ctrl: PriorityController):
    """Level 3's automatic position reference: the 4-stage AutomaticCycle over cfg.automatic's
    points (paused while the controller holds), or, with automatic.enabled = false, the tool
    position latched when the automatic mode starts. Inputs "mode" and the outputs are the
    caller's to connect; "tool_p_W" (and "X_WO", "hold") are connected here."""
    a, T_s = cfg.automatic, cfg.T_s
    if a.enabled:
        normals = a.normals or [list(mesh.skin_normal(p[0], p[1])) for p in a.points]
        cycle = builder.AddNamedSystem("automatic_cycle", AutomaticCycle(
            a.points, normals, a.approach_distance, a.fast_speed, a.slow_speed, a.dwell_time, T_s,
            reach_distance=a.reach_distance if a.reach_distance > 0 else None, reach_timeout=a.reach_timeout))
        builder.Connect(X_WO, cycle.GetInputPort("X_WO"))
        builder.Connect(ctrl.port("hold"), cycle.GetInputPort("hold"))   # a hold pauses the cycle
    else:
        cycle = builder.AddNamedSystem("position_latch", PositionLatch(T_s))
    builder.Connect(ctrl.port("tool_p_W"), cycle.GetInputPort("tool_p_W"))
    return cycle


def _start_configuration(cfg: SandingCellConfig, plant, stand, panel_body, mesh, stand_q0, control_plant,
                         tcp_c) -> np.ndarray:
    """cfg.robot.q0, or, with cfg.robot.start_tool_position_W, the IK solution with the tool
    point there and the tool axis on the panel's normal at the closest skin point."""
    q0 = np.asarray(cfg.robot.q0, float)
    if not cfg.robot.start_tool_position_W:
        return q0
    ctx0 = plant.CreateDefaultContext()
    plant.SetPositions(ctx0, stand, stand_q0)
    X_WO0 = panel_body.EvalPoseInWorld(ctx0)
    p_start = np.asarray(cfg.robot.start_tool_position_W, float)
    _, u_O, _ = MeshProximityQuery(mesh.vertices, mesh.triangles).query(X_WO0.inverse().multiply(p_start)[None, :])
    n_W = X_WO0.rotation().matrix() @ u_O[0]
    return solve_start_configuration(control_plant, tcp_c, p_start, n_W, q0)
