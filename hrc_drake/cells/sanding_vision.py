"""The camera network as the sanding cell's workpiece-pose source: vision.mode = "cameras".

000 §1.3.2, §2.1, §5.1: three Kinect RGB-D cameras in eye-to-hand configuration give "the
workpiece location accurately and in real-time" by ICP against the known model, without a
previous scan, so the door can be moved; the cameras are redundant, so the robot or the operator
hiding the panel from one camera does not lose it; maximum position error "around 1 mm".

`camera_pose_source` (registered as "cameras" with hrc_drake.cells.sanding.register_pose_source)
adds to the cell:
- the operator's hand and forearm as perception geometry while they hold the tool
  (hrc_drake/systems/operator_occluder.py, cfg.vision.operator_hand), so that both the robot arm
  and the operator occlude the panel in the depth images;
- hrc_drake.systems.camera_network.add_vision on the door-panel body with cfg.camera_config()
  (= vision.cameras with stale_time = vision.stale_stop_time and the faults of faults.cameras):
  RgbdSensors (VTK), CameraNetwork, WorkpiecePoseEstimator.
The cell's "X_WO" is the estimate; its validity for the controller is the estimator's "usable"
(1 until the estimate is older than stale_stop_time): Level 1's "vision_valid" then drops to 0
and it outputs its holding equation (the tool decelerates to a stop and waits); when the view
returns, global registration re-acquires the panel, "usable" returns to 1 and the run continues.

Extra signals in the "workpiece" group (besides X_true, X_est, est_valid = usable, icp_fitness,
pose_error of the cell): est_registered (the last frame was registered and accepted), est_stale,
est_age (s), icp_rmse (m), icp_inliers, icp_mode (hrc_drake/vision/tracker.py MODE_*),
icp_eig_min, vision_frame (index of the last processed frame), icp_ms / icp_cpu_ms (wall / CPU
time of the last estimator update), render_ms / render_cloud_ms (wall time of the last camera
frame's rendering, and of rendering + cloud building), num_points (merged cloud), camera_ok (3). The timings are
diagnostics of this machine, not simulated quantities.
"""

from __future__ import annotations

from hrc_drake.cells.sanding import PoseSourcePorts, SandingCellParts, register_pose_source
from hrc_drake.systems.camera_network import add_vision
from hrc_drake.systems.operator_occluder import add_operator_hand_geometry
from hrc_drake.systems.workpiece_pose_estimator import DIAGNOSTICS

MODE = "cameras"


def camera_pose_source(parts: SandingCellParts) -> PoseSourcePorts:
    """Adds the operator geometry and the camera network + estimator; returns the ports."""
    cfg = parts.cfg
    plant, sg = parts.plant, parts.scene_graph
    oh = cfg.vision.operator_hand
    script = parts.operator_script
    if oh.enabled and script is not None and script.segments:
        add_operator_hand_geometry(
            parts.builder, sg, plant, plant.GetFrameByName("grip", parts.tool),
            [(s.t_attach, s.t_detach) for s in script.segments], hand_size=oh.hand_size,
            forearm_radius=oh.forearm_radius, forearm_length=oh.forearm_length,
            forearm_direction_W=oh.forearm_direction_W)
    body = plant.GetBodyByName("door_panel", parts.panel)
    ports = add_vision(parts.builder, plant, sg, body, parts.mesh, cfg.camera_config())
    D = {n: i for i, n in enumerate(DIAGNOSTICS)}
    diag = ports["diagnostics"]
    extra = {
        "est_registered": (ports["valid"], None),
        "est_stale": (ports["stale"], None),
        "est_age": (ports["age"], None),
        "icp_rmse": (ports["inlier_rmse"], None),
        "icp_inliers": (diag, [D["num_inliers"]]),
        "icp_mode": (diag, [D["mode"]]),
        "icp_eig_min": (diag, [D["eig_min"]]),
        "vision_frame": (diag, [D["frame"]]),
        "icp_ms": (diag, [D["update_wall_ms"]]),
        "icp_cpu_ms": (diag, [D["update_cpu_ms"]]),
        "render_ms": (ports["camera_wall_ms"], [0]),
        "render_cloud_ms": (ports["camera_wall_ms"], [1]),
        "num_points": (ports["num_points"], [0]),
        "camera_ok": (ports["camera_ok"], None),
    }
    if "wait_ms" in ports:   # pipeline = process: wall time the simulation waited for the worker
        extra["vision_wait_ms"] = (ports["wait_ms"], None)
    return PoseSourcePorts(X_WO=ports["X_WO"], valid=ports["usable"], fitness=ports["fitness"], extra=extra)


register_pose_source(MODE, camera_pose_source)
