"""Workpiece pose tracking logic (pure; wrapped by hrc_drake.perception.workpiece_pose_estimator).

Per camera frame (000 §1.3.2: "the workpiece location is updated in real-time and, hence, the
workpiece can be moved"; "no previous phase is required"):

1. no estimate yet, or tracking lost (`lost_after` consecutive failed frames): global
   registration (FPFH + RANSAC + ICP, hrc_drake.vision.global_registration) on the whole cloud,
   at most every `global_retry_period` s of simulated time while it keeps failing;
2. otherwise: ICP warm-started from the last estimate, extrapolated to the new capture time
   with the velocity of the last two estimates (`predict`; constant-velocity model);
3. a registration is accepted when
   - fitness >= fitness_min (inlier fraction of the scene points near the model) and inlier
     rmse <= rmse_max,
   - enough of the workpiece is seen: inliers >= max(min_inliers, min_coverage · A / voxel²),
     A = area of the model's visible surface, voxel = scene voxel (a fully seen door panel gives
     ~0.9 · A / voxel²); this rejects a fit to a small piece of something else (the stand),
   - the fit constrains all six degrees of freedom: smallest normalised eigenvalue of the
     point-to-plane information matrix >= min_eigenvalue (hrc_drake.vision.icp.conditioning;
     the door panel gives ~0.04 with three cameras, ~0.006 with the +x camera blocked, when
     sliding along the door's length is held only by the pocket, window and far rim walls);
   a frame with fewer than `min_points` points (all cameras blocked) fails without trying.
   A failed frame keeps the last estimate (its age then grows).

All of the tracker's memory is the `TrackerState` value (stored in the estimator's context).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from hrc_drake.vision.cloud import PointCloudFrame
from hrc_drake.vision.global_registration import GlobalParams, global_register
from hrc_drake.vision.icp import IcpResult, IcpStage, conditioning, register, so3_exp
from hrc_drake.vision.workpiece_model import WorkpieceModel

MODE_NONE = 0      # no frame processed yet / frame without points
MODE_TRACK = 1     # accepted by warm-started ICP
MODE_GLOBAL = 2    # accepted after global registration
MODE_FAILED = 3    # registration tried and rejected


@dataclass(frozen=True)
class TrackerParams:
    """Acceptance and re-acquisition settings (chosen; 000 gives none). The values, and what each
    one means, are the user's `vision.cameras.registration` keys (RegistrationConfig in
    hrc_drake/perception/vision_config.py, which holds the defaults), mapped onto this by
    hrc_drake.perception.camera_network.tracker_params; `stages` are the tracking ICP stages and
    `method` the tracking ICP ("fast" grid or "open3d", hrc_drake/vision/icp.py register)."""

    stages: tuple[IcpStage, ...]
    tolerance: float
    fitness_min: float
    rmse_max: float
    min_inliers: int
    min_coverage: float
    min_eigenvalue: float
    scene_voxel: float
    min_points: int
    lost_after: int
    global_retry_period: float
    predict: bool
    velocity_window: int
    global_params: GlobalParams
    seed: int
    method: str
    max_predict_gap: float = 0.1


@dataclass
class TrackerState:
    """Memory of the tracker (abstract state of the estimator).

    X_WO: 4×4 held estimate of the workpiece pose; has_estimate: False until the first success.
    t_estimate: capture time of the frame the held estimate comes from (-inf if none).
    valid: the last processed frame was registered and accepted.
    fitness, inlier_rmse, num_inliers, iterations: of the last registration tried.
    failures: consecutive frames not accepted; mode: MODE_* of the last frame.
    history: ((t_capture, X_WO), ...) of the last accepted estimates of the current track, oldest
        first, at most velocity_window (the held one last); emptied on re-acquisition.
    velocity: (ω_W, v_W) of the current track, `track_velocity` of the history, computed when the
        history changes (at each accepted estimate), or None.
    frame: index of the last processed camera frame.
    num_global: global registrations run so far.
    eig_min, condition: conditioning of the last accepted registration (normalised eigenvalue).
    wall_time, cpu_time: wall-clock and process CPU seconds of the last update (diagnostic only).
    t_global_failed: simulated time of the last global attempt that failed (-inf after a success);
        while lost, global registration is retried at most every global_retry_period.
    num_points: points in the last processed frame.
    """

    X_WO: np.ndarray = field(default_factory=lambda: np.eye(4))
    has_estimate: bool = False
    t_estimate: float = float("-inf")
    valid: bool = False
    fitness: float = 0.0
    inlier_rmse: float = float("inf")
    num_inliers: int = 0
    iterations: int = 0
    failures: int = 0
    mode: int = MODE_NONE
    history: tuple = ()
    velocity: tuple | None = None
    frame: int = -1
    num_global: int = 0
    eig_min: float = 0.0
    condition: float = float("inf")
    wall_time: float = 0.0
    cpu_time: float = 0.0
    t_global_failed: float = float("-inf")
    num_points: int = 0


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    th = float(np.arccos(c))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-9:
        return 0.5 * w
    if np.pi - th < 1e-6:
        # Near π: axis from the symmetric part.
        A = 0.5 * (R + np.eye(3))
        axis = np.sqrt(np.clip(np.diag(A), 0.0, None))
        k = int(np.argmax(axis))
        axis = A[:, k] / max(np.sqrt(A[k, k]), 1e-12)
        return th * axis / np.linalg.norm(axis)
    return th / (2.0 * np.sin(th)) * w


def velocity(X0: np.ndarray, t0: float, X1: np.ndarray, t1: float) -> tuple[np.ndarray, np.ndarray]:
    """(angular velocity ω_W, velocity v_W of the frame origin) from two poses, finite difference."""
    dt = t1 - t0
    w = so3_log(X1[:3, :3] @ X0[:3, :3].T) / dt
    v = (X1[:3, 3] - X0[:3, 3]) / dt
    return w, v


def extrapolate(X1: np.ndarray, w: np.ndarray, v: np.ndarray, dt: float) -> np.ndarray:
    """Pose X1 moved for dt with constant (ω_W, v_W of the origin)."""
    X = np.eye(4)
    X[:3, :3] = so3_exp(w * dt) @ X1[:3, :3]
    X[:3, 3] = X1[:3, 3] + v * dt
    return X


def track_velocity(state: TrackerState, params: TrackerParams) -> tuple[np.ndarray, np.ndarray] | None:
    """(ω_W, v_W) of the workpiece from the oldest and newest estimates of the current track
    (a baseline of up to velocity_window − 1 frames: 3 frames = 0.1 s at 30 Hz, so the
    ~0.1 mm frame-to-frame registration noise becomes ~1.5 mm/s of velocity noise), or None
    when the track is shorter than two estimates or has a gap longer than max_predict_gap."""
    h = state.history
    if len(h) < 2:
        return None
    ts = np.array([t for t, _ in h])
    if np.any(np.diff(ts) <= 0) or np.any(np.diff(ts) > params.max_predict_gap):
        return None
    return velocity(h[0][1], h[0][0], h[-1][1], h[-1][0])


def predicted_pose(state: TrackerState, t: float, params: TrackerParams) -> np.ndarray:
    """Warm start for a frame captured at t: constant-velocity extrapolation when possible."""
    if params.predict and t - state.t_estimate <= params.max_predict_gap and state.velocity is not None:
        return extrapolate(state.X_WO, state.velocity[0], state.velocity[1], t - state.t_estimate)
    return state.X_WO


def required_inliers(model: WorkpieceModel, params: TrackerParams) -> int:
    return int(max(params.min_inliers, params.min_coverage * model.visible_area / params.scene_voxel ** 2))


def accepted(model: WorkpieceModel, res: IcpResult | None, params: TrackerParams) -> bool:
    if res is None or not np.all(np.isfinite(res.T_OW)):
        return False  # a non-finite pose never leaves the estimator
    if not (res.fitness >= params.fitness_min and res.inlier_rmse <= params.rmse_max
            and res.num_inliers >= required_inliers(model, params)):
        return False
    return bool(conditioning(res).eigenvalues[0] >= params.min_eigenvalue)


def _success(state: TrackerState, res: IcpResult, frame: PointCloudFrame, mode: int,
             params: TrackerParams) -> TrackerState:
    X_WO = np.linalg.inv(res.T_OW)
    c = conditioning(res)
    new = replace(state, X_WO=X_WO, has_estimate=True, t_estimate=frame.t_capture, valid=True,
                  fitness=res.fitness, inlier_rmse=res.inlier_rmse, num_inliers=res.num_inliers,
                  iterations=res.iterations, failures=0, mode=mode,
                  history=(tuple(state.history) + ((frame.t_capture, X_WO),))[-max(2, params.velocity_window):],
                  frame=frame.frame, eig_min=float(c.eigenvalues[0]), condition=c.condition)
    return replace(new, velocity=track_velocity(new, params))


def lose_track(state: TrackerState, params: TrackerParams) -> TrackerState:
    """The state after frames were lost without being processed (the vision worker process died,
    hrc_drake/perception/vision_worker.py): the held estimate, its capture time and its track
    velocity are kept, so that "age", "stale" and the (capped) extrapolation of the output go on
    as when every camera is blocked; the track is marked lost (failures >= lost_after, the global
    retry timer cleared), so the next processed frame runs global registration on the whole
    cloud, as the first frame at start-up does (the ICP from the held pose is the other
    candidate, as after every camera was blocked), and that re-acquisition starts a new track."""
    return replace(state, valid=False, mode=MODE_NONE, fitness=0.0, inlier_rmse=float("inf"), num_inliers=0,
                   iterations=0, failures=max(state.failures, params.lost_after), t_global_failed=float("-inf"))


def tracker_step(model: WorkpieceModel, params: TrackerParams, state: TrackerState,
                 frame: PointCloudFrame, t_now: float) -> TrackerState:
    """Processes one camera frame; returns the new state (the input state is not modified)."""
    if frame.frame < 0 or frame.frame == state.frame:
        return state
    t0 = time.perf_counter()
    c0 = time.process_time()
    new = _step(model, params, state, frame, t_now)
    return replace(new, wall_time=time.perf_counter() - t0, cpu_time=time.process_time() - c0,
                   num_points=frame.num_points)


def _step(model: WorkpieceModel, params: TrackerParams, state: TrackerState,
          frame: PointCloudFrame, t_now: float) -> TrackerState:
    pts = frame.points
    failed = replace(state, valid=False, failures=state.failures + 1, frame=frame.frame)
    if len(pts) < params.min_points:
        return replace(failed, mode=MODE_NONE, fitness=0.0, inlier_rmse=float("inf"), num_inliers=0)
    lost = (not state.has_estimate) or state.failures >= params.lost_after
    res_local: IcpResult | None = None
    if state.has_estimate:
        X0 = predicted_pose(state, frame.t_capture, params) if not lost else state.X_WO
        res_local = register(params.method, model, pts, np.linalg.inv(X0), params.stages, params.tolerance)
        if not lost and accepted(model, res_local, params):
            return _success(state, res_local, frame, MODE_TRACK, params)
    if lost and t_now - state.t_global_failed >= params.global_retry_period - 1e-9:
        # Rotation prior (global_registration.py): the held estimate, or before the first one
        # the workpiece's nominal placement (the state's initial X_WO).
        res_g = global_register(model, pts, frame.camera_positions, params.global_params,
                                seed=params.seed + state.num_global, prior_X_WO=state.X_WO)
        failed = replace(failed, num_global=state.num_global + 1, t_global_failed=t_now)
        cands = [r for r in (res_g, res_local) if accepted(model, r, params)]
        if cands:
            best = max(cands, key=lambda r: r.num_inliers * r.fitness)
            # A re-acquired pose does not continue the old motion: a new track (no velocity yet).
            return _success(replace(state, num_global=failed.num_global, t_global_failed=float("-inf"), history=()),
                            best, frame, MODE_GLOBAL, params)
        res_local = res_g if res_g is not None else res_local
    r = res_local
    return replace(failed, mode=MODE_FAILED,
                   fitness=r.fitness if r else 0.0, inlier_rmse=r.inlier_rmse if r else float("inf"),
                   num_inliers=r.num_inliers if r else 0, iterations=r.iterations if r else 0)
