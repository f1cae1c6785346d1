"""Online refinement of the camera extrinsics during a run, and what it does with a camera that
is bumped on its mount (pure numpy / open3d; VisionConfig.calibration.refine).

After the calibration before work (hrc_drake/perception/camera_calibration.py) a real cell's
cameras still drift and get knocked. Every `period` seconds of capture time, for the frame just
registered, each camera's own points (camera frame, at most max_points) are registered against
the known geometry it sees: the workpiece at the pose just estimated and the arm at the joint
state of the capture (hrc_drake/vision/extrinsic_calibration.py, one camera, coarse to fine:
3 cm then 1 cm gates). The result X_new moves the camera's points by e (rms, m) from where the
current belief X puts them. Then, per camera status:

- trusted (its points make the workpiece estimate): if the camera with the largest e has
  e > bump_threshold while every other trusted camera's e is below half of it (the others agree
  with each other and the estimate; with fewer than three trusted cameras nothing is
  attributed), it counts; after bump_frames refinements in a row it is "recalibrating":
  out of the estimate, its belief set to X_new. When every trusted camera has e ≤
  bump_threshold (a quiet refinement), each belief moves `gain` of the way to X_new (slowly:
  one frame's result is mostly noise); otherwise the trusted beliefs stay.
- recalibrating: its belief is set to X_new at every refinement (the estimate now comes from
  the other cameras, so the reference is unbiased); after bump_frames refinements in a row
  with e < settle_threshold it is trusted again; if that takes longer than drop_after seconds
  it is dropped.
- dropped: never used again in this run (reported).
A camera whose belief would move more than max_correction or max_rotation from its belief at
the start is dropped at once (knocked off its mount, not bumped). A camera with fewer than
min_inliers inliers or a smallest normalised information eigenvalue below min_eigenvalue is
not refined that time (its status and timers go on), unless it gave LOST_POINTS_FACTOR ·
min_inliers points or more and still could not be registered: then it counts as disagreeing
without bound ("lost": flagged as a bumped one is and, never settling, dropped after
drop_after).

`ExtrinsicsState` is immutable; `refine_extrinsics` returns a new one.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from hrc_drake.vision.extrinsic_calibration import (MeshSurface, Observation, point_displacement, pose_difference,
                                                    solve_extrinsics)
from hrc_drake.vision.icp import IcpStage, so3_exp

#: Camera status values (the "camera_status" signal).
CAMERA_TRUSTED, CAMERA_RECALIBRATING, CAMERA_DROPPED = 0, 1, 2
STATUS_NAMES = {CAMERA_TRUSTED: "trusted", CAMERA_RECALIBRATING: "recalibrating", CAMERA_DROPPED: "dropped"}

#: Stages of one refinement (gate, Tukey width, iterations).
REFINE_STAGES: tuple[IcpStage, ...] = (IcpStage(0.03, 0.02, 2), IcpStage(0.01, 0.006, 2))

#: A camera with at least this many times min_inliers points that cannot be registered on the
#: known geometry is "lost" (e = inf): knocked so far that what it sees does not match.
LOST_POINTS_FACTOR = 3

#: Capture instants within this of a refinement instant count as due (s).
_T_EPS = 1e-9


@dataclass(frozen=True)
class RefineParams:
    """The values of ExtrinsicRefinementConfig (hrc_drake/perception/vision_config.py), SI."""

    period: float = 0.2
    gain: float = 0.1
    bump_threshold: float = 0.002
    settle_threshold: float = 0.0005
    bump_frames: int = 2
    drop_after: float = 5.0
    max_correction: float = 0.1
    max_rotation: float = math.radians(5.0)
    max_points: int = 2000
    min_inliers: int = 200
    min_eigenvalue: float = 1e-4


@dataclass(frozen=True)
class ReferenceMesh:
    """Known geometry that moves with frame `frame` (index into the reference poses): its
    triangles in that frame."""

    frame: int
    vertices_F: np.ndarray
    triangles: np.ndarray


def reference_surface(meshes: list[ReferenceMesh], X_WF: np.ndarray) -> MeshSurface | None:
    """The known geometry at poses X_WF (R, 4, 4) as one world surface (None without meshes)."""
    if not meshes or len(X_WF) == 0:
        return None
    vs, ts, n = [], [], 0
    for m in meshes:
        X = X_WF[m.frame]
        vs.append(m.vertices_F @ X[:3, :3].T + X[:3, 3])
        ts.append(m.triangles + n)
        n += len(m.vertices_F)
    return MeshSurface(np.vstack(vs), np.vstack(ts))


class PosedSurface:
    """A surface given in a body frame (e.g. a workpiece model's closest-point grid), at pose
    X_WB, as a world `Surface`."""

    def __init__(self, surface, X_WB: np.ndarray) -> None:
        self.surface = surface
        self.X_WB = np.asarray(X_WB, float)
        self._X_BW = np.linalg.inv(self.X_WB)

    def closest(self, points: np.ndarray):
        q = points @ self._X_BW[:3, :3].T + self._X_BW[:3, 3]
        c, n, ok = self.surface.closest(q)
        return c @ self.X_WB[:3, :3].T + self.X_WB[:3, 3], n @ self.X_WB[:3, :3].T, ok


@dataclass(frozen=True)
class ExtrinsicsState:
    """The cell's belief of its camera poses and the status of each camera.

    X_WC: belief per camera (4×4). X_start: belief at the start of the run. status:
    CAMERA_* per camera. count: refinements in a row towards the next status change. since:
    time the status was entered (s). correction: e of the camera's last refinement (m; nan
    before any). t_last: capture time of the last refinement (-inf: none). refinements: count.
    events: ((t, camera, status), ...) of every status change. wall_time: wall seconds the last
    refinement took (diagnostic only)."""

    X_WC: tuple
    X_start: tuple
    status: tuple
    count: tuple
    since: tuple
    correction: tuple
    t_last: float = float("-inf")
    refinements: int = 0
    events: tuple = ()
    wall_time: float = 0.0

    def __deepcopy__(self, memo) -> "ExtrinsicsState":
        return self       # never modified in place

    @property
    def num_cameras(self) -> int:
        return len(self.X_WC)

    def excluded(self) -> list[bool]:
        """Cameras whose points do not go into the workpiece estimate (not trusted)."""
        return [s != CAMERA_TRUSTED for s in self.status]


def initial_extrinsics(X_WC: list[np.ndarray]) -> ExtrinsicsState:
    X = tuple(np.array(x, float) for x in X_WC)
    k = len(X)
    return ExtrinsicsState(X, X, (CAMERA_TRUSTED,) * k, (0,) * k, (0.0,) * k, (float("nan"),) * k)


def refinement_due(state: ExtrinsicsState, params: RefineParams, t_capture: float) -> bool:
    return t_capture - state.t_last >= params.period - _T_EPS


def _towards(X: np.ndarray, Y: np.ndarray, gain: float) -> np.ndarray:
    """The pose `gain` of the way from X to Y (rotation along the geodesic, translation linear)."""
    from hrc_drake.vision.tracker import so3_log

    if gain >= 1.0:
        return np.array(Y, float)
    Z = np.eye(4)
    Z[:3, :3] = so3_exp(gain * so3_log(Y[:3, :3] @ X[:3, :3].T)) @ X[:3, :3]
    Z[:3, 3] = X[:3, 3] + gain * (Y[:3, 3] - X[:3, 3])
    return Z


def refine_extrinsics(state: ExtrinsicsState, params: RefineParams, t: float, points_C: list[np.ndarray],
                      arm=None, workpiece=None) -> ExtrinsicsState:
    """One refinement at capture time t (module docstring). points_C: per camera, its points in
    the camera frame (empty: nothing seen); arm: world Surface of the known moving geometry (or
    None); workpiece: world Surface of the workpiece at its estimate (or None: not registered
    this frame)."""
    t0 = time.perf_counter()
    K = state.num_cameras
    surfaces = [s for s in (arm, workpiece) if s is not None]
    X = list(state.X_WC)
    status, count, since, corr = list(state.status), list(state.count), list(state.since), list(state.correction)
    events = list(state.events)
    X_new: list[np.ndarray | None] = [None] * K
    e = [float("nan")] * K
    if surfaces:
        for k in range(K):
            p = points_C[k] if k < len(points_C) else np.zeros((0, 3))
            if status[k] == CAMERA_DROPPED or len(p) < params.min_inliers:
                continue
            if len(p) > params.max_points:
                p = p[::int(math.ceil(len(p) / params.max_points))]
            obs = [Observation(0, p, s) for s in surfaces]
            sol = solve_extrinsics(obs, [X[k]], stages=REFINE_STAGES, min_inliers=params.min_inliers).cameras[0]
            if sol.inliers < params.min_inliers or sol.eigenvalues[0] < params.min_eigenvalue:
                if len(p) >= LOST_POINTS_FACTOR * params.min_inliers:
                    e[k] = corr[k] = float("inf")  # plenty of points, not registrable on the known geometry
                continue
            X_new[k] = sol.X_WC
            e[k] = point_displacement(X[k], sol.X_WC, p)
            corr[k] = e[k]

    def set_status(k: int, s: int) -> None:
        status[k], count[k], since[k] = s, 0, t
        events.append((float(t), k, s))

    trusted = [k for k in range(K) if status[k] == CAMERA_TRUSTED and not math.isnan(e[k])]
    quiet = all(e[k] <= params.bump_threshold for k in trusted)
    if not quiet and len(trusted) >= 3:
        worst = max(trusted, key=lambda k: e[k])
        others = [e[k] for k in trusted if k != worst]
        if e[worst] > params.bump_threshold and max(others) < 0.5 * e[worst]:
            count[worst] += 1
            for k in trusted:
                if k != worst:
                    count[k] = 0
            if count[worst] >= params.bump_frames:
                set_status(worst, CAMERA_RECALIBRATING)
                if X_new[worst] is not None:
                    X[worst] = X_new[worst]
        else:
            for k in trusted:
                count[k] = 0
    for k in range(K):
        if status[k] == CAMERA_TRUSTED and X_new[k] is not None:
            if quiet:
                count[k] = 0
                X[k] = _towards(X[k], X_new[k], params.gain)
        elif status[k] == CAMERA_RECALIBRATING:
            if X_new[k] is not None and since[k] < t:    # (not at the refinement that flagged it)
                X[k] = X_new[k]
                count[k] = count[k] + 1 if e[k] < params.settle_threshold else 0
                if count[k] >= params.bump_frames:
                    set_status(k, CAMERA_TRUSTED)
            if status[k] == CAMERA_RECALIBRATING and t - since[k] > params.drop_after:
                set_status(k, CAMERA_DROPPED)
        if status[k] != CAMERA_DROPPED:
            dp, dr = pose_difference(X[k], state.X_start[k])
            if dp > params.max_correction or dr > params.max_rotation:
                set_status(k, CAMERA_DROPPED)
                X[k] = state.X_WC[k]
    return replace(state, X_WC=tuple(X), status=tuple(status), count=tuple(count), since=tuple(since),
                   correction=tuple(corr), t_last=float(t), refinements=state.refinements + 1, events=tuple(events),
                   wall_time=time.perf_counter() - t0)


def extrinsic_errors(state: ExtrinsicsState, X_true: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(position error m, rotation error rad) of every camera's belief against its true pose
    (simulation only: for logs and checks)."""
    out = [pose_difference(X, T) for X, T in zip(state.X_WC, X_true)]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


def register_and_refine(model, tracker_params, refine: RefineParams | None, reference: list[ReferenceMesh],
                        tracker_prior, extrinsics: ExtrinsicsState | None, frame, t_now: float,
                        allow_refine: bool = True):
    """One camera frame: the workpiece tracker step (hrc_drake/vision/tracker.py tracker_step)
    and, when due, the refinement of the extrinsics with this frame (its per-camera points, the
    arm at frame.reference_poses, the workpiece at the pose just estimated if this frame was
    accepted; not for a frame the tracker had already processed). Returns (tracker state,
    extrinsics state). The in-diagram estimator and the
    vision worker both call this, so both give the same numbers."""
    from hrc_drake.vision.extrinsic_calibration import GridSurface
    from hrc_drake.vision.tracker import tracker_step

    tracker = tracker_step(model, tracker_params, tracker_prior, frame, t_now)
    if (tracker is tracker_prior or refine is None or extrinsics is None or not allow_refine or not frame.camera_points_C
            or not refinement_due(extrinsics, refine, frame.t_capture)):
        return tracker, extrinsics
    accepted = tracker.valid and tracker.t_estimate == frame.t_capture
    workpiece = PosedSurface(GridSurface(model.grid), tracker.X_WO) if accepted else None
    arm = reference_surface(reference, frame.reference_poses)
    return tracker, refine_extrinsics(extrinsics, refine, frame.t_capture, frame.camera_points_C, arm, workpiece)
