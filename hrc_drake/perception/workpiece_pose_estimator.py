"""WorkpiecePoseEstimator: camera-network cloud -> workpiece pose X_WO by ICP (000 §2.1, §5.1).

000 §2.1: "this research uses the Iterative Closest Point method to obtain the pose of the
workpiece", matching "the point cloud acquired by the camera with the virtual model of the
workpiece"; §1.3.2: no previous phase (scan) is required and the location is updated in real
time so the workpiece can be moved; §5.1: maximum position error around 1 mm.

The estimator runs a periodic unrestricted update at the camera rate with the same phase as the
CameraNetwork. Both update at t_k from the state before t_k, so at t_k the estimator registers the
frame captured at t_(k−1): its output lags the images by one camera frame, like a real pipeline
that processes a frame while the next one is being exposed. The registration logic (warm-started
point-to-plane ICP, FPFH + RANSAC global registration at start-up and when tracking is lost) is in
hrc_drake/vision/tracker.py; all of its memory is this system's abstract state.

Outputs (all from state, except age / stale / usable / X_WO-with-extrapolation, which also read
the context time):
  "X_WO"        abstract RigidTransform: the held estimate (before the first acquisition: the
                nominal pose given at construction, flagged by valid = 0, stale = 1).
  "pose"        (6) [x y z roll pitch yaw] of X_WO (Drake RollPitchYaw), for logging.
  "fitness"     (1) inlier fraction of the last registration tried.
  "inlier_rmse" (1) rms point-to-plane residual of its inliers, m (0 if none).
  "valid"       (1) 1 when the last processed frame was registered and accepted.
  "age"         (1) t − capture time of the image behind the held estimate, s (before any
                estimate: t, the time without one).
  "stale"       (1) 1 when there is no estimate or age > stale_time: the cell should decelerate
                to a stop.
  "usable"      (1) 1 − stale (what a controller's "vision_valid" input wants).
  "diagnostics" (len(DIAGNOSTICS)) see DIAGNOSTICS.

`PoseErrorMonitor` compares an X_WO port with a plant body's true pose (for logs and checks; the
estimator itself never sees the ground truth).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem

from hrc_drake.systems.signals.pose_vector import pose_vector
from hrc_drake.vision.cloud import PointCloudFrame
from hrc_drake.vision.extrinsic_refinement import (ExtrinsicsState, ExtrinsicRefinementConfig, ReferenceMesh,
                                                   extrinsic_errors,
                                                   initial_extrinsics, register_and_refine)
from hrc_drake.vision.tracker import TrackerParams, TrackerState, extrapolate, tracker_step
from hrc_drake.vision.workpiece_model import WorkpieceModel

DIAGNOSTICS = ("mode", "failures", "num_inliers", "iterations", "num_global", "eig_min", "condition",
               "update_wall_ms", "frame", "t_estimate", "num_points", "update_cpu_ms")
"""diagnostics vector: mode (0 no data, 1 tracked, 2 global registration, 3 failed), consecutive
failures, inliers, ICP iterations, global registrations so far, smallest normalised eigenvalue
of the point-to-plane information matrix and its condition number (hrc_drake.vision.icp
.conditioning), wall time of the last update (ms, diagnostic only), index of the last processed
frame, capture time of the held estimate, points in the last processed cloud, process CPU time
of the last update (ms)."""
#: Index of each name in the "diagnostics" output.
DIAGNOSTIC_INDEX = {name: i for i, name in enumerate(DIAGNOSTICS)}


class EstimateOutputs(LeafSystem):
    """Base of the systems that hold a TrackerState (WorkpiecePoseEstimator here, and
    hrc_drake.perception.vision_worker.VisionPipeline): declares the estimate outputs of the module
    docstring from `self._st(context)`. Subclasses set _params, _stale_time, _extrapolate and
    call `_declare_estimate_outputs()` after declaring their state."""

    _params: TrackerParams
    _stale_time: float
    _extrapolate: bool

    def _st(self, context) -> TrackerState:  # pragma: no cover - overridden
        raise NotImplementedError

    def _declare_estimate_outputs(self) -> None:
        st = {self.all_state_ticket()}
        st_t = {self.all_state_ticket(), self.time_ticket()}
        self.DeclareAbstractOutputPort("X_WO", lambda: AbstractValue.Make(RigidTransform()), self._calc_X,
                                       prerequisites_of_calc=st_t)
        self.DeclareVectorOutputPort("pose", 6, self._calc_pose, prerequisites_of_calc=st_t)
        self.DeclareVectorOutputPort("fitness", 1, lambda c, o: o.SetAtIndex(0, self._st(c).fitness),
                                     prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("inlier_rmse", 1, self._calc_rmse, prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("valid", 1, lambda c, o: o.SetAtIndex(0, float(self._st(c).valid)),
                                     prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("age", 1, lambda c, o: o.SetAtIndex(0, self._age(c)), prerequisites_of_calc=st_t)
        self.DeclareVectorOutputPort("stale", 1, lambda c, o: o.SetAtIndex(0, float(self._stale(c))),
                                     prerequisites_of_calc=st_t)
        self.DeclareVectorOutputPort("usable", 1, lambda c, o: o.SetAtIndex(0, 1.0 - float(self._stale(c))),
                                     prerequisites_of_calc=st_t)
        self.DeclareVectorOutputPort("diagnostics", len(DIAGNOSTICS), self._calc_diag, prerequisites_of_calc=st)

    def tracker_state(self, context) -> TrackerState:
        """The tracker state in this system's context (for tests and diagnostics)."""
        return self._st(context)

    def _age(self, context) -> float:
        s = self._st(context)
        t = context.get_time()
        return t - s.t_estimate if s.has_estimate else t

    def _stale(self, context) -> bool:
        s = self._st(context)
        return (not s.has_estimate) or self._age(context) > self._stale_time

    def _X(self, context) -> np.ndarray:
        s = self._st(context)
        vel = s.velocity if (self._extrapolate and s.has_estimate) else None
        if vel is None:
            return s.X_WO
        dt = min(context.get_time() - s.t_estimate, self._stale_time)
        return extrapolate(s.X_WO, vel[0], vel[1], dt)

    def _calc_X(self, context, output) -> None:
        output.set_value(_rigid_transform(self._X(context)))

    def _calc_pose(self, context, output: BasicVector) -> None:
        output.SetFromVector(pose_vector(_rigid_transform(self._X(context))))

    def _calc_rmse(self, context, output: BasicVector) -> None:
        r = self._st(context).inlier_rmse
        output.SetAtIndex(0, r if np.isfinite(r) else 0.0)

    def _calc_diag(self, context, output: BasicVector) -> None:
        output.SetFromVector(diagnostics_vector(self._st(context)))


def diagnostics_vector(s: TrackerState) -> np.ndarray:
    """The "diagnostics" output (DIAGNOSTICS order) of a tracker state."""
    cond = s.condition if np.isfinite(s.condition) else 0.0
    t_est = s.t_estimate if np.isfinite(s.t_estimate) else -1.0
    return np.array([s.mode, s.failures, s.num_inliers, s.iterations, s.num_global, s.eig_min, cond,
                     1e3 * s.wall_time, s.frame, t_est, s.num_points, 1e3 * s.cpu_time], float)


class WorkpiecePoseEstimator(EstimateOutputs):
    """See module docstring.

    Args:
        model: registration model of the workpiece (hrc_drake.vision.workpiece_model).
        params: tracker settings.
        period: update period = camera period (s); offset: phase (s), same as the cameras.
        stale_time: age beyond which "stale" = 1 (s).
        X_WO_default: output before the first acquisition (not used as an ICP prior).
        extrapolate: output X_WO moved to the current time with the track's velocity
            (hrc_drake.vision.tracker.track_velocity; capped at stale_time of extrapolation).
    """

    def __init__(self, model: WorkpieceModel, params: TrackerParams, period: float, stale_time: float,
                 X_WO_default: RigidTransform | None = None, extrapolate: bool = False,
                 offset: float = 0.0, X_WC: list[np.ndarray] | None = None, refine: ExtrinsicRefinementConfig | None = None,
                 reference: list[ReferenceMesh] = ()) -> None:
        super().__init__()
        self._refine = refine
        self._reference = list(reference)
        self._model = model
        self._params = params
        self._period = float(period)
        self._stale_time = float(stale_time)
        self._extrapolate = bool(extrapolate)
        X0 = (X_WO_default or RigidTransform()).GetAsMatrix4()
        self._cloud = self.DeclareAbstractInputPort("cloud", Value(PointCloudFrame()))
        self._state_index = self.DeclareAbstractState(Value(TrackerState(X_WO=X0)))
        self._ext_index = self.DeclareAbstractState(Value(initial_extrinsics(list(X_WC or []))))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, float(offset), self._update)
        self._declare_estimate_outputs()
        self.DeclareAbstractOutputPort("extrinsics", lambda: AbstractValue.Make(initial_extrinsics([])),
                                       lambda c, o: o.set_value(self._ext(c)),
                                       prerequisites_of_calc={self.all_state_ticket()})

    @property
    def model(self) -> WorkpieceModel:
        return self._model

    def _st(self, context) -> TrackerState:
        return context.get_abstract_state(self._state_index).get_value()

    def _ext(self, context) -> ExtrinsicsState:
        return context.get_abstract_state(self._ext_index).get_value()

    def _update(self, context, state) -> None:
        frame: PointCloudFrame = self._cloud.Eval(context)
        s, e = self._st(context), self._ext(context)
        new, new_e = register_and_refine(self._model, self._params, self._refine, self._reference, s, e, frame,
                                         context.get_time())
        if new is not s:
            state.get_mutable_abstract_state(self._state_index).set_value(new)
        if new_e is not e:
            state.get_mutable_abstract_state(self._ext_index).set_value(new_e)

    def acquire(self, context, frame: PointCloudFrame) -> None:
        """Registers `frame` now (e.g. captured at the initial time) and stores the result: the
        estimate exists from the context's time on (hrc_drake.perception.add_vision.add_vision
        "initialize")."""
        new = tracker_step(self._model, self._params, self._st(context), frame, context.get_time())
        context.get_mutable_abstract_state(self._state_index).set_value(new)


def _rigid_transform(X: np.ndarray) -> RigidTransform:
    """RigidTransform of a 4×4 whose rotation is orthonormal up to round-off (re-orthonormalised
    only when it is not within 1e-14)."""
    R = X[:3, :3]
    if np.abs(R @ R.T - np.eye(3)).max() > 1e-14 or np.linalg.det(R) < 0:
        R = _orthonormal(R)
    return RigidTransform(RotationMatrix(R), X[:3, 3])


def _orthonormal(R: np.ndarray) -> np.ndarray:
    """Nearest rotation matrix (SVD), so round-off never trips RotationMatrix's check."""
    U, _, Vt = np.linalg.svd(R)
    Q = U @ Vt
    if np.linalg.det(Q) < 0:
        U[:, -1] *= -1
        Q = U @ Vt
    return Q


class PoseErrorMonitor(LeafSystem):
    """Estimate vs truth: inputs "X_WO" (abstract RigidTransform), "body_poses" (the plant's
    body poses output); outputs "error" (5: |Δp| m, rotation angle rad, Δx, Δy, Δz in world of
    p_est − p_true) and "X_true" (6: xyz + Drake rpy of the true pose)."""

    def __init__(self, body_index) -> None:
        super().__init__()
        self._body_index = body_index
        self._X = self.DeclareAbstractInputPort("X_WO", AbstractValue.Make(RigidTransform()))
        self._poses = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareVectorOutputPort("error", 5, self._calc_error)
        self.DeclareVectorOutputPort("X_true", 6, self._calc_true)

    def _true(self, context) -> RigidTransform:
        return self._poses.Eval(context)[int(self._body_index)]

    def _calc_error(self, context, output: BasicVector) -> None:
        Xe: RigidTransform = self._X.Eval(context)
        Xt = self._true(context)
        dp = Xe.translation() - Xt.translation()
        ang = Xe.rotation().multiply(Xt.rotation().inverse()).ToAngleAxis().angle()
        output.SetFromVector(np.concatenate([[np.linalg.norm(dp), ang], dp]))

    def _calc_true(self, context, output: BasicVector) -> None:
        output.SetFromVector(pose_vector(self._true(context)))


#: The blocks of ExtrinsicErrorMonitor's "error" output, K values each, in this order.
EXTRINSIC_ERROR_BLOCKS = ("extrinsic_error", "extrinsic_error_rot", "camera_status", "camera_correction",
                          "extrinsic_error_at_workpiece")


class ExtrinsicErrorMonitor(LeafSystem):
    """Belief vs truth of the camera poses, for logs and checks (the cell never sees it): input
    "extrinsics" (abstract ExtrinsicsState); output "error" (5K, EXTRINSIC_ERROR_BLOCKS: per
    camera the position error m, the rotation error rad, the status
    (hrc_drake/vision/extrinsic_refinement.py CAMERA_*), the last refinement's correction e (m,
    0 before any) and the error at the workpiece: how far the belief puts the point p_W seen by
    the camera from where it is, |X_bel X_true⁻¹ p_W − p_W| (m), p_W = `p_W` (the workpiece's
    nominal origin)). True poses at the context time from `true_poses(t)` (the mounting moved by
    bump faults). Output "refine_ms" (1): wall time of the refinement run with the last frame (0
    when none ran; a diagnostic of this machine)."""

    def __init__(self, num_cameras: int, true_poses, p_W: np.ndarray) -> None:
        super().__init__()
        self._k = int(num_cameras)
        self._true = true_poses
        self._p = np.asarray(p_W, float)
        self._in = self.DeclareAbstractInputPort("extrinsics", AbstractValue.Make(initial_extrinsics([])))
        self.DeclareVectorOutputPort("error", 5 * self._k, self._calc)
        self.DeclareVectorOutputPort("refine_ms", 1, lambda c, o: o.SetAtIndex(
            0, 1e3 * self._in.Eval(c).wall_time))

    def _calc(self, context, output: BasicVector) -> None:
        e: ExtrinsicsState = self._in.Eval(context)
        if e.num_cameras != self._k:
            output.SetFromVector(np.zeros(5 * self._k))
            return
        X_true = self._true(context.get_time())
        dp, dr = extrinsic_errors(e, X_true)
        corr = np.nan_to_num(np.asarray(e.correction, float), nan=0.0)
        at_wp = []
        for Xb, Xt in zip(e.X_WC, X_true):
            q = Xb @ np.linalg.solve(Xt, np.r_[self._p, 1.0])
            at_wp.append(float(np.linalg.norm(q[:3] - self._p)))
        output.SetFromVector(np.concatenate([dp, dr, np.asarray(e.status, float), corr, at_wp]))
