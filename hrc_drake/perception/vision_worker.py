"""VisionPipeline: the camera network and the pose estimator computed in a worker process
(VisionConfig.pipeline = "process"; 000 §1.3.2: the workpiece location "updated in real-time").

Why: with the cameras in the diagram ("inline"), every camera frame costs the simulation thread
the rendering of three depth images (software OpenGL here), the cloud and the ICP, ~35-45 ms per
33 ms frame on top of the cell itself, so a vision-on run cannot be real time on one core. A
real cell has this pipeline on another computer; here it runs in another process, on the
machine's other core, with exactly the same numbers as "inline".

Timing (the same as "inline", see hrc_drake/perception/workpiece_pose_estimator.py): at the camera
instant t_k the VisionPipeline
  1. takes the result of the request made at t_(k−1) (frame k−1: its cloud and the tracker state
     after registering it), waiting for the worker if it is not ready;
  2. reads the world poses of the frames that carry perception geometry (the SceneGraph's
     QueryObject at t_k) and sends the request for frame k: those poses, t_k, the tracker
     state, and t_(k+1) (the instant at which the estimate will be used, for the retry timing).
The worker renders frame k with its own SceneGraph holding copies of the perception geometry
and the inline pipeline's RgbdSensors + CameraNetwork (camera_network.add_camera_network; its
`capture` applies faults, noise, crop, merge and voxel) and runs the tracker step (hrc_drake.vision.tracker.tracker_step), while the
simulation advances from t_k to t_(k+1). So the estimate in effect after t_(k+1) comes from the
image of t_k, as inline. The worker is stateless: the tracker state lives in this system's
context and travels with the request; a request the worker no longer has (e.g. a copied
context) is recomputed, so the result never depends on wall-clock timing.

The worker is `python -m hrc_drake.perception.vision_worker`, one per Python process, shared by the
VisionPipelines of that process, started on first use, talking pickles over its stdin/stdout. It
uses one OpenGL (llvmpipe) thread and one OpenMP thread so that it stays on one core.

Outputs: those of WorkpiecePoseEstimator ("X_WO", "pose", "fitness", "inlier_rmse", "valid",
"age", "stale", "usable", "diagnostics") and of CameraNetwork ("cloud": the last frame's
PointCloudFrame, without its points unless return_points; "num_points", "camera_ok",
"wall_ms" = worker render / render+cloud wall ms, then its render / render+cloud CPU ms), plus
"wait_ms" (1): wall time the simulation waited for the worker at the last camera instant.
Input: "query" (the SceneGraph's QueryObject).
"""

from __future__ import annotations

import atexit
import itertools
import os
import pickle
import subprocess
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.geometry import (FramePoseVector, GeometryFrame, GeometryInstance, MakeRenderEngineVtk,
                              PerceptionProperties, QueryObject, RenderEngineVtkParams, RenderLabel, Role,
                              SceneGraph)
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.perception.camera_network import (CameraSpec, add_camera_network, declare_cloud_outputs,
                                              model_params, tracker_params)
from hrc_drake.perception.vision_config import VisionConfig
from hrc_drake.perception.workpiece_pose_estimator import EstimateOutputs
from hrc_drake.vision.cloud import PointCloudFrame
from hrc_drake.vision.tracker import TrackerState, tracker_step
from hrc_drake.vision.workpiece_model import cached_model


# ------------------------------------------------------------------------------ descriptions
@dataclass
class RenderGeometry:
    """A perception geometry: frame index (-1 = world, anchored), pose in that frame, shape."""

    name: str
    frame: int
    X_FG: np.ndarray
    shape: object
    label: int = 1


@dataclass
class PipelineSpec:
    """Everything the worker needs for one VisionPipeline (constant)."""

    frames: list[str]
    geometries: list[RenderGeometry]
    cfg: VisionConfig
    cameras: list[CameraSpec]
    vertices: np.ndarray
    triangles: np.ndarray
    view_points_O: np.ndarray
    return_points: bool = False


@dataclass
class FrameRequest:
    """One camera frame: world poses of the spec's frames at t_capture, the tracker state to
    continue from and the instant the result will be used (t_now)."""

    key: tuple
    frame: int
    t_capture: float
    X_WF: np.ndarray
    prior: TrackerState
    t_now: float


@dataclass
class FrameResult:
    cloud: PointCloudFrame
    state: TrackerState


def perception_geometries(scene_graph: SceneGraph) -> tuple[list, list[RenderGeometry]]:
    """(frame ids, RenderGeometry list) of every perception geometry registered in `scene_graph`
    (frame index -1 for geometry on the world frame)."""
    insp = scene_graph.model_inspector()
    world = scene_graph.world_frame_id()
    frame_ids: list = []
    out: list[RenderGeometry] = []
    for gid in insp.GetAllGeometryIds(Role.kPerception):
        fid = insp.GetFrameId(gid)
        if fid == world:
            fi = -1
        else:
            if fid not in frame_ids:
                frame_ids.append(fid)
            fi = frame_ids.index(fid)
        props = insp.GetPerceptionProperties(gid)
        label = 1
        if props.HasProperty("label", "id"):
            label = int(props.GetProperty("label", "id"))
        out.append(RenderGeometry(insp.GetName(gid), fi, insp.GetPoseInFrame(gid).GetAsMatrix4(),
                                  insp.GetShape(gid), label))
    return frame_ids, out


# ------------------------------------------------------------------------------ the work
class FramePipeline:
    """Renders, builds the cloud and registers one frame (in the worker, or in-process)."""

    def __init__(self, spec: PipelineSpec) -> None:
        self.spec = spec
        cfg = spec.cfg
        b = DiagramBuilder()
        sg = b.AddSystem(SceneGraph())
        src = sg.RegisterSource("vision_worker")
        sg.AddRenderer(cfg.renderer, MakeRenderEngineVtk(RenderEngineVtkParams()))
        self._frames = [sg.RegisterFrame(src, GeometryFrame(n)) for n in spec.frames]
        for g in spec.geometries:
            inst = GeometryInstance(RigidTransform(g.X_FG), g.shape, g.name)
            gid = (sg.RegisterAnchoredGeometry(src, inst) if g.frame < 0
                   else sg.RegisterGeometry(src, self._frames[g.frame], inst))
            props = PerceptionProperties()
            props.AddProperty("label", "id", RenderLabel(int(g.label)))
            sg.AssignRole(src, gid, props)
        # The same RgbdSensors + CameraNetwork as the inline pipeline (camera_network.add_camera_network).
        self._net, _ = add_camera_network(b, sg, cfg)
        self._pose_port = b.ExportInput(sg.get_source_pose_port(src), "poses")
        self._diagram = b.Build()
        self._ctx = self._diagram.CreateDefaultContext()
        self._net_ctx = self._net.GetMyContextFromRoot(self._ctx)
        self.model = cached_model(spec.vertices, spec.triangles, spec.view_points_O, model_params(cfg))
        self.params = tracker_params(cfg)

    def capture(self, t: float, X_WF: np.ndarray) -> PointCloudFrame:
        """The CameraNetwork's frame (render + cloud) with the spec's frames at poses X_WF, time t."""
        fpv = FramePoseVector()
        for fid, X in zip(self._frames, X_WF):
            fpv.set_value(fid, RigidTransform(X))
        self._diagram.get_input_port(self._pose_port).FixValue(self._ctx, fpv)
        self._ctx.SetTime(t)
        return self._net.capture(self._net_ctx)

    def process(self, req: FrameRequest) -> FrameResult:
        frame = self.capture(req.t_capture, req.X_WF)
        state = tracker_step(self.model, self.params, req.prior, frame, req.t_now)
        if not self.spec.return_points:
            frame = replace(frame, points=np.zeros((0, 3)))
        return FrameResult(frame, state)


# ------------------------------------------------------------------------------ worker process
def worker_main() -> int:
    """`python -m hrc_drake.perception.vision_worker`: serve requests on stdin/stdout (pickles)."""
    proto_in = os.fdopen(os.dup(0), "rb")
    proto_out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # anything else printed goes to stderr, never into the protocol
    sys.stdout = sys.stderr
    pipelines: dict[str, FramePipeline] = {}
    errors: dict[str, str] = {}
    while True:
        try:
            msg = pickle.load(proto_in)
        except EOFError:
            return 0
        kind = msg[0]
        if kind == "close":
            return 0
        if kind == "init":
            _, sid, spec = msg
            try:
                pipelines[sid] = FramePipeline(spec)
                while len(pipelines) > 4:
                    pipelines.pop(next(iter(pipelines)))
            except Exception:  # reported with the first request of this scene
                errors[sid] = traceback.format_exc()
            continue
        if kind == "frame":
            _, sid, req = msg
            try:
                if sid in errors:
                    raise RuntimeError(f"vision worker could not build the scene:\n{errors[sid]}")
                if sid not in pipelines:   # evicted (more than 4 scenes): the client sends it again
                    reply = ("missing", req.key, None)
                else:
                    pipelines[sid] = pipelines.pop(sid)    # most recently used last
                    reply = ("result", req.key, pipelines[sid].process(req))
            except Exception:
                reply = ("error", req.key, traceback.format_exc())
            pickle.dump(reply, proto_out, protocol=pickle.HIGHEST_PROTOCOL)
            proto_out.flush()


class WorkerClient:
    """The worker process of this Python process (started on first use). The systems keep their
    PipelineSpec; the client sends it to the worker before the first frame of that scene (again
    after a restart or when the worker has evicted it)."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen | None = None
        self._results: dict = {}
        self._sent: set = set()
        self._inited: set[str] = set()
        self._lock = threading.Lock()

    def _start(self) -> None:
        env = dict(os.environ, LP_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
                   MKL_NUM_THREADS="1")
        self._proc = subprocess.Popen([sys.executable, "-m", "hrc_drake.perception.vision_worker"],
                                      stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
        self._results.clear()
        self._sent.clear()
        self._inited.clear()

    def _alive(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def _send(self, msg) -> None:
        pickle.dump(msg, self._proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
        self._proc.stdin.flush()

    def _ensure(self, sid: str, spec: PipelineSpec) -> None:
        if not self._alive():
            self._start()
        if sid not in self._inited:
            self._send(("init", sid, spec))
            self._inited.add(sid)

    def init(self, sid: str, spec: PipelineSpec) -> None:
        """Starts building the scene in the worker now (it takes ~1-2 s), ahead of the first frame."""
        with self._lock:
            self._ensure(sid, spec)

    def _submit_locked(self, sid: str, spec: PipelineSpec, req: FrameRequest) -> None:
        self._ensure(sid, spec)
        self._send(("frame", sid, req))
        self._sent.add(req.key)

    def submit(self, sid: str, spec: PipelineSpec, req: FrameRequest) -> None:
        with self._lock:
            self._submit_locked(sid, spec, req)

    def result(self, sid: str, spec: PipelineSpec, req: FrameRequest) -> FrameResult:
        """The result of `req` (submitted now if the worker does not have it)."""
        with self._lock:
            if req.key not in self._sent and req.key not in self._results:
                self._submit_locked(sid, spec, req)
            while req.key not in self._results:
                try:
                    kind, key, payload = pickle.load(self._proc.stdout)
                except EOFError:
                    code = self._proc.wait()
                    self._proc = None
                    raise RuntimeError(f"the vision worker process exited (code {code}); see its stderr above")
                if kind == "missing":        # the worker evicted that scene
                    self._inited.discard(key[0])
                    self._sent.discard(key)
                    if key == req.key:
                        self._submit_locked(sid, spec, req)
                    continue                 # another system's request is resubmitted when asked for
                self._results[key] = (kind, payload)
            self._sent.discard(req.key)
            kind, payload = self._results.pop(req.key)
        if kind == "error":
            raise RuntimeError(f"vision worker failed on frame {req.frame}:\n{payload}")
        return payload

    def close(self) -> None:
        if self._alive():
            try:
                self._send(("close",))
                self._proc.wait(timeout=5)
            except Exception:
                self._proc.kill()
        self._proc = None


_CLIENT: WorkerClient | None = None


def worker_client() -> WorkerClient:
    global _CLIENT
    if _CLIENT is None:
        _CLIENT = WorkerClient()
        atexit.register(_CLIENT.close)
    return _CLIENT


# ------------------------------------------------------------------------------ the system
@dataclass
class PipelineState:
    """Abstract state of VisionPipeline."""

    tracker: TrackerState = field(default_factory=TrackerState)
    cloud: PointCloudFrame = field(default_factory=PointCloudFrame)
    pending: FrameRequest | None = None
    wait_time: float = 0.0

    def __deepcopy__(self, memo) -> "PipelineState":
        # Values are never modified in place (each update stores a new PipelineState), so the
        # copies Drake makes of the abstract state (twice per update) can share them.
        return self


_KEYS = itertools.count()


class VisionPipeline(EstimateOutputs):
    """See module docstring.

    Args:
        spec: the scene and settings (perception_geometries + the vision config).
        frame_ids: SceneGraph frame ids of spec.frames (in the simulated scene graph).
        stale_time, extrapolate: as WorkpiecePoseEstimator; X_WO_default: output before the
            first acquisition.
    """

    def __init__(self, spec: PipelineSpec, frame_ids: list, X_WO_default: RigidTransform | None = None) -> None:
        super().__init__()
        cfg = spec.cfg
        self._spec = spec
        self._frame_ids = list(frame_ids)
        self._params = tracker_params(cfg)
        self._period = float(cfg.period)
        self._stale_time = float(cfg.stale_time)
        self._extrapolate = bool(cfg.extrapolate)
        self._sid = f"{os.getpid()}-{id(self)}-{next(_KEYS)}"
        self._client = worker_client()
        self._client.init(self._sid, spec)
        X0 = (X_WO_default or RigidTransform()).GetAsMatrix4()
        k = len(spec.cameras)
        self._query = self.DeclareAbstractInputPort("query", AbstractValue.Make(QueryObject()))
        self._state_index = self.DeclareAbstractState(Value(PipelineState(
            tracker=TrackerState(X_WO=X0), cloud=PointCloudFrame(camera_points=[0] * k, camera_ok=[False] * k))))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._update)
        self._declare_estimate_outputs()
        # The cloud carries no points (the worker strips them): the merged count is the tracker's.
        declare_cloud_outputs(self, lambda c: self._ps(c).cloud, lambda c: self._ps(c).tracker.num_points, k)
        self.DeclareVectorOutputPort("wait_ms", 1, lambda c, o: o.SetAtIndex(0, 1e3 * self._ps(c).wait_time),
                                     prerequisites_of_calc={self.all_state_ticket()})

    # -------------------------------------------------------------- state helpers
    def _ps(self, context) -> PipelineState:
        return context.get_abstract_state(self._state_index).get_value()

    def _st(self, context) -> TrackerState:
        return self._ps(context).tracker

    # -------------------------------------------------------------- event
    def _request(self, context, tracker: TrackerState, t_now: float) -> FrameRequest:
        t = context.get_time()
        query: QueryObject = self._query.Eval(context)
        X_WF = np.array([query.GetPoseInWorld(f).GetAsMatrix4() for f in self._frame_ids]).reshape(-1, 4, 4)
        k = int(round(t / self._period))
        return FrameRequest(key=(self._sid, next(_KEYS)), frame=k, t_capture=t, X_WF=X_WF, prior=tracker,
                            t_now=t_now)

    def _update(self, context, state) -> None:
        ps = self._ps(context)
        tracker, cloud, wait = ps.tracker, ps.cloud, 0.0
        if ps.pending is not None:
            t0 = time.perf_counter()
            res = self._client.result(self._sid, self._spec, ps.pending)
            wait = time.perf_counter() - t0
            tracker, cloud = res.state, res.cloud
        t = context.get_time()
        k = int(round(t / self._period))
        req = None
        if k != tracker.frame:   # (frame k already registered by `acquire`: nothing new to send)
            req = self._request(context, tracker, (k + 1) * self._period)
            self._client.submit(self._sid, self._spec, req)
        state.get_mutable_abstract_state(self._state_index).set_value(
            PipelineState(tracker=tracker, cloud=cloud, pending=req, wait_time=wait))

    def acquire(self, context) -> None:
        """Captures and registers a frame at the context's time now (waiting for the worker) and
        stores the result (hrc_drake.perception.add_vision.add_vision "initialize")."""
        ps = self._ps(context)
        req = self._request(context, ps.tracker, context.get_time())
        res = self._client.result(self._sid, self._spec, req)
        context.get_mutable_abstract_state(self._state_index).set_value(
            PipelineState(tracker=res.state, cloud=res.cloud, pending=None, wait_time=0.0))


if __name__ == "__main__":
    # Run the worker from the imported module, so that the pickled classes are
    # hrc_drake.perception.vision_worker.* on both sides (not __main__.*).
    from hrc_drake.perception import vision_worker as _module

    raise SystemExit(_module.worker_main())
