"""The camera network as the sanding cell's workpiece-pose source: vision.mode = "cameras".

000 §1.3.2, §2.1, §5.1: three Kinect RGB-D cameras in eye-to-hand configuration give "the
workpiece location accurately and in real-time" by ICP against the known model, without a
previous scan, so the door can be moved; the cameras are redundant, so the robot or the operator
hiding the panel from one camera does not lose it; maximum position error "around 1 mm".

`camera_pose_source` (vision.mode "cameras" in hrc_drake/cells/sanding/pose_sources.py)
adds to the cell:
- the operator's hand and forearm as perception geometry while they hold the tool
  (hrc_drake/perception/operator_occluder.py, cfg.vision.operator_hand), so that both the robot arm
  and the operator occlude the panel in the depth images;
- hrc_drake.perception.camera_network.add_vision on the door-panel body with cfg.camera_config()
  (= vision.cameras with stale_time = vision.stale_stop_time and the faults of faults.cameras):
  RgbdSensors (VTK), CameraNetwork, WorkpiecePoseEstimator.
The camera network runs before the robot program starts: when the cell's context is created, a
frame captured at t = 0 is registered (global registration, no prior) so that an estimate
exists at t = 0. The cell's "X_WO" is the estimate; its validity for the controller is the estimator's "usable"
(1 until the estimate is older than stale_stop_time): Level 1's "vision_valid" then drops to 0
and it outputs its holding equation (the tool decelerates to a stop and waits); when the view
returns, global registration re-acquires the panel, "usable" returns to 1 and the run continues.

Signals: the cell logs X_true, X_est, est_valid (= "usable"), icp_fitness, pose_error (|Δp| m,
rotation angle rad) and pose_error_xyz in the "workpiece" group at T_s; this source adds the
group "vision", one row per camera frame (period 1/rate_hz; the values right after that frame's
update): frame, registered (the frame was registered and accepted), mode
(hrc_drake/vision/tracker.py MODE_*: 1 tracked, 2 global registration, 3 rejected, 0 no data),
t_estimate (capture time of the held estimate, −1 before any), fitness, rmse (m), inliers,
iterations, eig_min, num_global, num_points (merged, then per camera), camera_ok (per camera),
render_ms and render_cloud_ms (wall time of rendering, and of rendering + cloud building, for
the frame processed last), icp_ms / icp_cpu_ms (wall / CPU time of its registration) and, with
pipeline = process, wait_ms (how long the simulation waited for the worker) and the worker
process's faults (hrc_drake/perception/vision_worker.py VisionPipeline: a dead worker is handled
as all cameras blocked, then restarted): worker_restarts (restarts so far), worker_died (1 at the
frame at which the worker was found dead), worker_exit_code (its exit code there, -9 = killed by
SIGKILL; 0 elsewhere), worker_down (1 at the frames that got no image because of it). The timings
are diagnostics of this machine, not simulated quantities. The camera extrinsics (ground truth,
for logs and checks; hrc_drake/perception/workpiece_pose_estimator.py ExtrinsicErrorMonitor), per
camera: extrinsic_error (m) and extrinsic_error_rot (rad) of the believed pose, camera_status
(0 trusted, 1 recalibrating after a bump, 2 dropped), camera_correction (m, the last online
refinement's rms correction) and extrinsic_error_at_workpiece (m, how far the belief misplaces
the workpiece's origin); refine_ms (wall time of the online refinement run with that frame, 0
when none; a diagnostic). (One log group at the camera rate:
~20 more signals at T_s cost the simulation ~0.2 s of CPU per simulated second.)
"""

from __future__ import annotations

import sys

from hrc_drake.cells.common.pose_source import PoseSourcePorts
from hrc_drake.cells.sanding.parts import SandingCellParts
from hrc_drake.outputs import SignalRecorder
from hrc_drake.perception.add_vision import add_vision
from hrc_drake.perception.camera_calibration import CalibrationReference, calibration_line
from hrc_drake.perception.operator_occluder import add_operator_hand_geometry
from hrc_drake.perception.workpiece_pose_estimator import DIAGNOSTIC_INDEX as D
from hrc_drake.perception.workpiece_pose_estimator import EXTRINSIC_ERROR_BLOCKS

def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


#: The "vision" signals of the worker process (pipeline = process), in the order of the
#: VisionPipeline's "worker" output.
WORKER_SIGNALS = ("worker_restarts", "worker_died", "worker_exit_code", "worker_down")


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
    cam = cfg.camera_config()
    reference = None
    if parts.q0 is not None:
        others = [(parts.stand, parts.stand_q0)] if parts.stand_q0 is not None else []
        reference = CalibrationReference(parts.robot, [parts.robot, parts.tool], parts.q0, others)
    ports = add_vision(parts.builder, plant, sg, body, parts.mesh, cam, reference,
                       log=parts.calibration_log or _stderr)
    if ports["calibration"] is not None:
        (parts.calibration_log or _stderr)(calibration_line(ports["calibration"]))
    diag = ports["diagnostics"]
    # One row per camera frame; every port is the estimator's / network's state, so held=True:
    # row k = the values right after the update at the k-th camera instant.
    rec = SignalRecorder(parts.builder, "vision", cam.period)
    for name, port, idx in (
            ("frame", diag, [D["frame"]]), ("registered", ports["valid"], None),
            ("mode", diag, [D["mode"]]), ("t_estimate", diag, [D["t_estimate"]]),
            ("fitness", ports["fitness"], None), ("rmse", ports["inlier_rmse"], None),
            ("inliers", diag, [D["num_inliers"]]), ("iterations", diag, [D["iterations"]]),
            ("eig_min", diag, [D["eig_min"]]), ("num_global", diag, [D["num_global"]]),
            ("num_points", ports["num_points"], None), ("camera_ok", ports["camera_ok"], None),
            ("render_ms", ports["camera_wall_ms"], [0]), ("render_cloud_ms", ports["camera_wall_ms"], [1]),
            ("icp_ms", diag, [D["update_wall_ms"]]), ("icp_cpu_ms", diag, [D["update_cpu_ms"]])):
        rec.add(name, port, idx, held=True)
    k = len(ports["cameras"])
    for b, name in enumerate(EXTRINSIC_ERROR_BLOCKS):
        rec.add(name, ports["extrinsic_error"], list(range(b * k, (b + 1) * k)), held=True)
    rec.add("refine_ms", ports["refine_ms"], held=True)
    if "wait_ms" in ports:
        rec.add("wait_ms", ports["wait_ms"], held=True)
    if "worker" in ports:
        for i, name in enumerate(WORKER_SIGNALS):
            rec.add(name, ports["worker"], [i], held=True)
    return PoseSourcePorts(X_WO=ports["X_WO"], valid=ports["usable"], fitness=ports["fitness"], recorders=[rec],
                           initialize=ports["initialize"], calibration=ports["calibration"],
                           events=ports["events"])

