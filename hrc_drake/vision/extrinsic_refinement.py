"""Online refinement of the camera extrinsics during a run, and what it does with a camera that
is bumped on its mount (pure numpy / open3d; VisionConfig.calibration.refine).

After the calibration before work (hrc_drake/perception/camera_calibration.py) a real cell's
cameras still drift and get knocked. The cameras are refined one at a time, in turn, so that each
is refined every `period` seconds of capture time: for the frame just registered, the camera's
own points (camera frame, at most max_points) are registered against the known geometry it sees:
the workpiece at the pose just estimated and the arm at the joint state of the capture
(hrc_drake/vision/extrinsic_calibration.py, one camera: a 1.5 cm gate for a trusted camera,
3 cm then 1 cm for one being re-estimated). The result X_new moves the camera's points by e
(rms, m) from where the current belief X puts them; the decisions compare it with the other
cameras' last e. Then, per camera status:

- trusted (its points make the workpiece estimate): if its e > bump_threshold while every
  other trusted camera's e is below half of it (the others agree with each other and the
  estimate; with fewer than three trusted cameras nothing is attributed), it counts; after
  bump_frames of its refinements in a row it is "recalibrating": out of the estimate, its
  belief set to X_new. When its e and every other trusted camera's are ≤ bump_threshold (a
  quiet refinement), its belief moves `gain` of the way to X_new (slowly: one frame's result is
  mostly noise); otherwise it stays.
- recalibrating: its belief is set to X_new at every refinement (the estimate now comes from
  the other cameras, so the reference is unbiased); after bump_frames refinements in a row
  with e < settle_threshold it is trusted again; if that takes longer than drop_after seconds
  it is dropped.
- dropped: never used again in this run (reported).
A camera whose belief would move more than max_correction or max_rotation_deg from its belief at
the start is dropped at once (knocked off its mount, not bumped). A camera with fewer than
min_inliers inliers or a smallest normalised information eigenvalue below min_eigenvalue is
not refined that time (its status and timers go on), unless it gave LOST_POINTS_FACTOR ·
min_inliers points or more and still could not be registered: then it counts as disagreeing
without bound ("lost": flagged as a bumped one is and, never settling, dropped after
drop_after).

`ExtrinsicsState` is immutable; `refine_extrinsics` returns a new one. (No `from __future__
import annotations` here: ExtrinsicRefinementConfig is loaded from YAML by
pydrake.common.yaml.yaml_load_typed, which needs its field types evaluated.)
"""

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from hrc_drake.vision.extrinsic_calibration import MeshSurface, point_displacement, pose_difference
from hrc_drake.vision.icp import IcpStage, so3_exp

#: Camera status values (the "camera_status" signal).
CAMERA_TRUSTED, CAMERA_RECALIBRATING, CAMERA_DROPPED = 0, 1, 2
STATUS_NAMES = {CAMERA_TRUSTED: "trusted", CAMERA_RECALIBRATING: "recalibrating", CAMERA_DROPPED: "dropped"}

#: Stages of one refinement (gate, Tukey width, iterations).
REFINE_STAGES: tuple[IcpStage, ...] = (IcpStage(0.03, 0.02, 2), IcpStage(0.01, 0.006, 2))
#: Stages of a trusted camera's refinement: its belief is within millimetres, one Gauss-Newton
#: iteration measures it (a bumped camera's large correction, or no fit at all, shows in it too;
#: the slow gain averages the rest).
REFINE_STAGES_TRUSTED: tuple[IcpStage, ...] = (IcpStage(0.015, 0.008, 1),)

#: A camera with at least this many times min_inliers points that cannot be registered on the
#: known geometry is "lost" (e = inf): knocked so far that what it sees does not match.
LOST_POINTS_FACTOR = 3

#: Capture instants within this of a refinement instant count as due (s).
_T_EPS = 1e-9


@dataclass
class ExtrinsicRefinementConfig:
    """Online refinement of the camera extrinsics during a run (this module; the `refine` section
    of VisionConfig.calibration, hrc_drake/perception/vision_config.py; `enabled` switches it on):
    every `period` seconds each camera's points of the last registered frame are registered
    against the arm at its joint state and the workpiece at its estimate;
    a trusted camera moves `gain` of the way to the result (slow: the correction of one frame is
    mostly noise), a camera whose result moves its points by more than `bump_threshold` (rms,
    m) on `bump_frames` refinements in a row is taken out of the workpiece estimate and
    re-estimated at full gain until its correction stays below `settle_threshold` on
    `bump_frames` refinements; a camera not settled within `drop_after` seconds, or asked to
    move more than `max_correction` (m) or `max_rotation_deg`, is dropped for the rest of the
    run. A refinement uses at most `max_points` points per camera and needs `min_inliers`
    inliers and a smallest normalised information eigenvalue >= `min_eigenvalue`, else that
    camera is not refined that time. All values chosen (nothing in 000)."""

    enabled: bool = False
    period: float = 0.2
    gain: float = 0.1
    bump_threshold: float = 0.002
    settle_threshold: float = 0.0005
    bump_frames: int = 2
    drop_after: float = 5.0
    max_correction: float = 0.1
    max_rotation_deg: float = 5.0
    max_points: int = 1000
    min_inliers: int = 200
    min_eigenvalue: float = 1e-4


@dataclass(frozen=True)
class ReferenceMesh:
    """Known geometry that moves with frame `frame` (index into the reference poses): its
    triangles in that frame."""

    frame: int
    vertices_F: np.ndarray
    triangles: np.ndarray


#: Points farther than this outside every part's bounding box are not matched to the arm (m):
#: beyond the largest gate of REFINE_STAGES.
BOX_MARGIN = 0.04


class BoxedMeshSurface(MeshSurface):
    """A MeshSurface of several parts that answers exact closest points only for the query points
    inside one of the parts' bounding boxes grown by `margin` (the others: no match). Most of a
    camera's points are on the workpiece, far from the arm: this skips their ray-casting queries."""

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, boxes: np.ndarray, margin: float) -> None:
        super().__init__(vertices, triangles)
        self._lo = boxes[:, 0] - margin
        self._hi = boxes[:, 1] + margin

    def closest(self, points: np.ndarray):
        p = np.asarray(points, float)
        near = np.any(np.all((p[:, None, :] >= self._lo[None]) & (p[:, None, :] <= self._hi[None]), axis=2), axis=1)
        c = p.copy()
        n = np.zeros_like(p)
        ok = np.zeros(len(p), bool)
        if near.any():
            c[near], n[near], ok[near] = super().closest(p[near])
        return c, n, ok


def reference_surface(meshes: list[ReferenceMesh], X_WF: np.ndarray, margin: float = BOX_MARGIN
                      ) -> MeshSurface | None:
    """The known geometry at poses X_WF (R, 4, 4) as one world surface (None without meshes),
    matching only points within `margin` of a part's bounding box."""
    if not meshes or len(X_WF) == 0:
        return None
    vs, ts, boxes, n = [], [], [], 0
    for m in meshes:
        X = X_WF[m.frame]
        v = m.vertices_F @ X[:3, :3].T + X[:3, 3]
        vs.append(v)
        ts.append(m.triangles + n)
        boxes.append([v.min(axis=0), v.max(axis=0)])
        n += len(v)
    return BoxedMeshSurface(np.vstack(vs), np.vstack(ts), np.array(boxes), margin)


@dataclass(frozen=True)
class WorkpieceReference:
    """The workpiece as a refinement reference: its model's closest-point grid (in its frame O,
    hrc_drake/vision/workpiece_model.py) at the estimated pose X_WO."""

    grid: object
    X_WO: np.ndarray


def register_camera(points_C: np.ndarray, X_WC: np.ndarray, stages: tuple[IcpStage, ...],
                    workpiece: WorkpieceReference | None, arm: MeshSurface | None
                    ) -> tuple[np.ndarray, int, float]:
    """One camera's points registered on the workpiece and the arm (point-to-plane,
    Gauss-Newton, Tukey weights, coarse to fine), solved in the workpiece frame so that the
    workpiece's rows are the compiled ones of the tracker (hrc_drake/vision/kernels.py
    gauss_newton_system; the arm's few rows in numpy). Returns (the camera's new pose, and of the
    last system solved: its inliers and the smallest eigenvalue of its normalised information,
    rotation scaled by the points' rms lever arm, divided by the inliers)."""
    from hrc_drake.vision import kernels as KN
    from hrc_drake.vision.icp import _gauss_newton_update, _grid_args, tukey_weights

    X_WO = workpiece.X_WO if workpiece is not None else np.eye(4)
    T_OW = np.linalg.inv(X_WO)
    A = T_OW @ X_WC                                    # camera frame -> O at the current belief
    q = np.ascontiguousarray(points_C @ A[:3, :3].T + A[:3, 3])
    g = q.mean(axis=0) if len(q) else np.zeros(3)
    T = np.eye(4)                                      # the increment found, in O
    gk = _grid_args(workpiece.grid) if workpiece is not None else None
    R_OW = T_OW[:3, :3]

    def system(st: IcpStage) -> tuple[np.ndarray, np.ndarray, int]:
        H = np.zeros((6, 6))
        b = np.zeros(6)
        n_in = 0
        if gk is not None:
            Hd, bd = np.zeros((6, 6)), np.zeros(6)
            n_in += KN.gauss_newton_system(q, np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]),
                                           *gk, np.ascontiguousarray(g), st.gate * st.gate, st.kernel, Hd, bd)
            H += Hd
            b += bd
        if arm is not None:
            qq = q @ T[:3, :3].T + T[:3, 3]
            pw = qq @ X_WO[:3, :3].T + X_WO[:3, 3]
            c, n, ok = arm.closest(pw)
            d = pw - c
            r = np.einsum("ij,ij->i", d, n)
            w = tukey_weights(r, st.kernel) * (ok & (np.einsum("ij,ij->i", d, d) <= st.gate ** 2))
            sel = w > 0
            if sel.any():
                nO = n[sel] @ R_OW.T
                J = np.hstack([np.cross(qq[sel] - g, nO), nO])
                Jw = J * w[sel, None]
                H += Jw.T @ J
                b -= Jw.T @ r[sel]
                n_in += int(sel.sum())
        return H, b, n_in

    n_in, H = 0, np.zeros((6, 6))
    for st in stages:
        for _ in range(st.iterations):
            H, b, n_in = system(st)
            if n_in < 6:
                break
            T, done = _gauss_newton_update(T, H, b, g, 1e-7)
            if done:
                break
    # (inliers and information of the last system solved: one pass fewer than evaluating again)
    L = float(np.sqrt(np.mean(np.sum((q - g) ** 2, axis=1)))) if len(q) else 1.0
    S = np.diag([L, L, L, 1.0, 1.0, 1.0])
    eig = float(np.linalg.eigvalsh(S @ H @ S / max(n_in, 1))[0]) if n_in else 0.0
    return X_WO @ T @ A, int(n_in), eig


@dataclass(frozen=True)
class ExtrinsicsState:
    """The cell's belief of its camera poses and the status of each camera.

    X_WC: belief per camera (4×4). X_start: belief at the start of the run. status:
    CAMERA_* per camera. count: refinements in a row towards the next status change. since:
    time the status was entered (s). correction: e of the camera's last refinement (m; nan
    before any). t_last: capture time of the last refinement (-inf: none). refinements: count.
    events: ((t, camera, status), ...) of every status change. wall_time: wall seconds the
    refinement with the last frame took (0 when that frame refined nothing; diagnostic only)."""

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


def refinement_due(state: ExtrinsicsState, params: ExtrinsicRefinementConfig, t_capture: float) -> bool:
    """The cameras are refined one at a time, in turn, so that each is refined every `period`."""
    return t_capture - state.t_last >= params.period / max(state.num_cameras, 1) - _T_EPS


def _towards(X: np.ndarray, Y: np.ndarray, gain: float) -> np.ndarray:
    """The pose `gain` of the way from X to Y (rotation along the geodesic, translation linear)."""
    from hrc_drake.vision.tracker import so3_log

    if gain >= 1.0:
        return np.array(Y, float)
    Z = np.eye(4)
    Z[:3, :3] = so3_exp(gain * so3_log(Y[:3, :3] @ X[:3, :3].T)) @ X[:3, :3]
    Z[:3, 3] = X[:3, 3] + gain * (Y[:3, 3] - X[:3, 3])
    return Z


def refine_extrinsics(state: ExtrinsicsState, params: ExtrinsicRefinementConfig, t: float, points_C: list[np.ndarray],
                      arm=None, workpiece=None, cameras: list[int] | None = None) -> ExtrinsicsState:
    """One refinement at capture time t (module docstring) of the cameras in `cameras` (default:
    all; the others' last corrections take part in the decisions). points_C: per camera, its
    points in the camera frame (empty: nothing seen); arm: world Surface of the known moving
    geometry (or None); workpiece: WorkpieceReference at its estimate (or None: not registered
    this frame)."""
    t0 = time.perf_counter()
    K = state.num_cameras
    which = list(range(K)) if cameras is None else [k for k in cameras if 0 <= k < K]
    X = list(state.X_WC)
    status, count, since, corr = list(state.status), list(state.count), list(state.since), list(state.correction)
    events = list(state.events)
    X_new: list[np.ndarray | None] = [None] * K
    measured: list[int] = []
    if arm is not None or workpiece is not None:
        for k in which:
            p = points_C[k] if k < len(points_C) else np.zeros((0, 3))
            if status[k] == CAMERA_DROPPED or len(p) < params.min_inliers:
                continue
            if len(p) > params.max_points:
                p = p[::int(math.ceil(len(p) / params.max_points))]
            stages = REFINE_STAGES_TRUSTED if status[k] == CAMERA_TRUSTED else REFINE_STAGES
            X_k, inliers, eig = register_camera(p, X[k], stages, workpiece, arm)
            if inliers < params.min_inliers or eig < params.min_eigenvalue:
                if len(p) >= LOST_POINTS_FACTOR * params.min_inliers:
                    corr[k] = float("inf")          # plenty of points, not registrable on the known geometry
                    measured.append(k)
                continue
            X_new[k] = X_k
            corr[k] = point_displacement(X[k], X_k, p)
            measured.append(k)

    def set_status(k: int, s: int) -> None:
        status[k], count[k], since[k] = s, 0, t
        events.append((float(t), k, s))

    e = corr
    for k in measured:
        if status[k] == CAMERA_TRUSTED:
            others = [e[j] for j in range(K) if j != k and status[j] == CAMERA_TRUSTED and not math.isnan(e[j])]
            if e[k] > params.bump_threshold:
                if len(others) >= 2 and max(others) < 0.5 * e[k]:
                    count[k] += 1
                    if count[k] >= params.bump_frames:
                        set_status(k, CAMERA_RECALIBRATING)
                        if X_new[k] is not None:
                            X[k] = X_new[k]
                else:
                    count[k] = 0
            else:
                count[k] = 0
                if all(x <= params.bump_threshold for x in others):     # a quiet refinement
                    X[k] = _towards(X[k], X_new[k], params.gain)
        elif status[k] == CAMERA_RECALIBRATING and X_new[k] is not None and since[k] < t:
            X[k] = X_new[k]                                  # (not at the refinement that flagged it)
            count[k] = count[k] + 1 if e[k] < params.settle_threshold else 0
            if count[k] >= params.bump_frames:
                set_status(k, CAMERA_TRUSTED)
    for k in range(K):
        if status[k] == CAMERA_RECALIBRATING and t - since[k] > params.drop_after:
            set_status(k, CAMERA_DROPPED)
        if status[k] != CAMERA_DROPPED:
            dp, dr = pose_difference(X[k], state.X_start[k])
            if dp > params.max_correction or dr > math.radians(params.max_rotation_deg):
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


def register_and_refine(model, tracker_params, refine: ExtrinsicRefinementConfig | None, reference: list[ReferenceMesh],
                        tracker_prior, extrinsics: ExtrinsicsState | None, frame, t_now: float,
                        allow_refine: bool = True):
    """One camera frame: the workpiece tracker step (hrc_drake/vision/tracker.py tracker_step)
    and, when due, the refinement of the extrinsics with this frame (its per-camera points, the
    arm at frame.reference_poses, the workpiece at the pose just estimated if this frame was
    accepted; not for a frame the tracker had already processed). Returns (tracker state,
    extrinsics state). The in-diagram estimator and the
    vision worker both call this, so both give the same numbers."""
    from hrc_drake.vision.tracker import tracker_step

    tracker = tracker_step(model, tracker_params, tracker_prior, frame, t_now)
    if (tracker is tracker_prior or refine is None or extrinsics is None or not allow_refine or not frame.camera_points_C
            or not refinement_due(extrinsics, refine, frame.t_capture)):
        if extrinsics is not None and extrinsics.wall_time != 0.0 and tracker is not tracker_prior:
            extrinsics = replace(extrinsics, wall_time=0.0)     # no refinement with this frame
        return tracker, extrinsics
    accepted = tracker.valid and tracker.t_estimate == frame.t_capture
    workpiece = WorkpieceReference(model.grid, tracker.X_WO) if accepted else None
    arm = reference_surface(reference, frame.reference_poses)
    k = extrinsics.refinements % max(extrinsics.num_cameras, 1)
    return tracker, refine_extrinsics(extrinsics, refine, frame.t_capture, frame.camera_points_C, arm, workpiece,
                                      cameras=[k])
