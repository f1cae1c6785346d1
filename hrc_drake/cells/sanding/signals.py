"""The sanding cell's own signals (shared/spec/outputs.md), beyond those every priority
controller logs (hrc_drake/systems/controller/priority_controller.py): group "robot" gets the
sensor, vision data {d, n}, Level 1-3 diagnostics, the automatic cycle and the disc contact;
groups "workpiece" (true and estimated pose) and "operator" (the hand) are added here."""

from __future__ import annotations

from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from hrc_drake.cells.common.pose_source import PoseSourcePorts
from hrc_drake.cells.sanding.sensing import SandingSensing
from hrc_drake.outputs import SignalRecorder
from hrc_drake.perception.workpiece_pose_estimator import PoseErrorMonitor
from hrc_drake.systems.controller.priority_controller import PriorityController
from hrc_drake.systems.signals.pose_vector import PoseToVector


def log_robot_signals(ctrl: PriorityController, sensing: SandingSensing, cycle: LeafSystem,
                      pad: LeafSystem) -> None:
    """Adds the sanding signals of group "robot" to the controller's log."""
    log, n = ctrl.log, ctrl.kinematics.num_joints
    level1, level2, level3 = ctrl.levels
    ft, prox = sensing.sensor, sensing.proximity
    log.add("F_guide", ft.GetOutputPort("wrench"))
    log.add("F_guide_true", ft.GetOutputPort("wrench_true"))
    log.add("F_valid", ft.GetOutputPort("valid"))
    log.add("F_guide_stale", sensing.wrench_stale)
    log.add("d", prox.GetOutputPort("d"))
    log.add("n_W", prox.GetOutputPort("n_W"))
    log.add("vision_valid", sensing.vision_valid)
    log.add("d_true", sensing.proximity_true.GetOutputPort("d"))
    diag = level1.GetOutputPort("diagnostics")
    for i, name in ((0, "approach_phi"), (2, "boundary_sigma"), (3, "boundary_phi")):
        log.add(name, diag, [i])
    # Active rows of Level 1 as the solver applied them (with level1.activation = predictive the
    # solver activates a row one step ahead; with paper, these are Eq 17's pos(φ)).
    log.add("approach_active", ctrl.port("one_side_active"), [0])
    log.add("boundary_active", ctrl.port("one_side_active"), [1])
    log.add("tool_p_boundary", diag, [5, 6, 7])
    # The workpiece's velocity at the tool point that Level 1's rates are relative to (world, m/s).
    log.add("v_workpiece", diag, [8, 9, 10])
    # L_g φ rows of Level 1 (000 Eq 18), as the paper's law uses them (diagnostics).
    log.add("approach_Lg", level1.GetOutputPort("Lg_phi"), list(range(n)))
    log.add("boundary_Lg", level1.GetOutputPort("Lg_phi"), list(range(n, 2 * n)))
    log.add("o_ref", level2.GetOutputPort("o_ref"))
    log.add("e_o", level2.GetOutputPort("e_o"))
    log.add("mode", level3.GetOutputPort("mode"))
    log.add("p_ref", level3.GetOutputPort("p_ref"))
    log.add("auto_stage", cycle.GetOutputPort("auto_stage"))
    log.add("auto_point", cycle.GetOutputPort("auto_point"))
    # Sanding-disc normal force on the door (N) and contact of the rigid tool parts (0/1).
    log.add("pad_contact_force", pad.GetOutputPort("pad_contact_force"))
    log.add("rigid_contact", pad.GetOutputPort("rigid_contact"))


def log_workpiece_signals(builder: DiagramBuilder, plant: MultibodyPlant, T_s: float,
                          true_pose: LeafSystem, pose_src: PoseSourcePorts, panel_body_index,
                          stand_traj: LeafSystem) -> SignalRecorder:
    """Group "workpiece": the true pose, the estimate and its error, the stand reference."""
    wp = SignalRecorder(builder, "workpiece", T_s)
    wp.add("X_true", true_pose.GetOutputPort("X_WO_vector"))
    est_vec = builder.AddNamedSystem("workpiece_estimate_vector", PoseToVector())
    builder.Connect(pose_src.X_WO, est_vec.get_input_port(0))
    wp.add("X_est", est_vec.get_output_port(0))
    wp.add("est_valid", pose_src.valid)
    wp.add("icp_fitness", pose_src.fitness)
    est_err = builder.AddNamedSystem("workpiece_estimate_error", PoseErrorMonitor(panel_body_index))
    builder.Connect(pose_src.X_WO, est_err.GetInputPort("X_WO"))
    builder.Connect(plant.get_body_poses_output_port(), est_err.GetInputPort("body_poses"))
    wp.add("pose_error", est_err.GetOutputPort("error"), [0, 1])      # |Δp| (m), rotation angle (rad)
    wp.add("pose_error_xyz", est_err.GetOutputPort("error"), [2, 3, 4])   # p_est − p_true in W (m)
    for name, (port, indices) in pose_src.extra.items():
        wp.add(name, port, indices)
    wp.add("stand_q_ref", stand_traj.GetOutputPort("stand_q"))
    return wp


def log_operator_signals(builder: DiagramBuilder, T_s: float, hand: LeafSystem) -> SignalRecorder:
    """Group "operator": the hand's wrench, target and whether it holds the tool."""
    op = SignalRecorder(builder, "operator", T_s)
    op.add("F_hand_W", hand.GetOutputPort("F_hand_W"))
    op.add("hand_target_W", hand.GetOutputPort("hand_target_W"))
    op.add("attached", hand.GetOutputPort("attached"))
    return op
