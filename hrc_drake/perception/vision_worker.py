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
uses one OpenGL (llvmpipe) thread and one OpenMP thread so that it stays on one core. A worker
process that dies (killed, crashed) is a fault of the camera pipeline, as blocked cameras are,
not an error of the run: the estimate goes stale, the worker is restarted, the run goes on
(VisionPipeline; kill it on purpose with the camera fault kind "worker_kill").

Outputs: those of WorkpiecePoseEstimator ("X_WO", "pose", "fitness", "inlier_rmse", "valid",
"age", "stale", "usable", "diagnostics") and of CameraNetwork ("cloud": the last frame's
PointCloudFrame, without its points unless return_points; "num_points", "camera_ok",
"wall_ms" = worker render / render+cloud wall ms, then its render / render+cloud CPU ms), plus
"wait_ms" (1): wall time the simulation waited for the worker at the last camera instant, and
"worker" (4: restarts, died, exit code, down; see VisionPipeline).
Input: "query" (the SceneGraph's QueryObject).
"""

from __future__ import annotations

import atexit
import itertools
import math
import os
import pickle
import queue
import signal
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
                                                 model_params, refine_params, tracker_params, true_camera_poses)
from hrc_drake.perception.vision_config import VisionConfig
from hrc_drake.perception.workpiece_pose_estimator import EstimateOutputs
from hrc_drake.systems.release_diagram import release_diagram
from hrc_drake.vision.cloud import PointCloudFrame
from hrc_drake.vision.extrinsic_refinement import (ExtrinsicsState, ReferenceMesh, initial_extrinsics,
                                                   register_and_refine)
from hrc_drake.vision.tracker import TrackerState, lose_track, tracker_step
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
    """Everything the worker needs for one VisionPipeline (constant). reference_frames: indices
    into `frames` of the known moving frames (the arm) whose meshes `reference` the online
    refinement of the extrinsics registers against (ReferenceMesh.frame indexes
    reference_frames)."""

    frames: list[str]
    geometries: list[RenderGeometry]
    cfg: VisionConfig
    cameras: list[CameraSpec]
    vertices: np.ndarray
    triangles: np.ndarray
    view_points_O: np.ndarray
    return_points: bool = False
    reference_frames: list[int] = field(default_factory=list)
    reference: list[ReferenceMesh] = field(default_factory=list)


@dataclass
class FrameRequest:
    """One camera frame: world poses of the spec's frames at t_capture, the tracker state to
    continue from and the instant the result will be used (t_now); capture_extrinsics: the
    believed camera poses the images are back-projected with (and the cameras kept out of the
    merge), extrinsics: the refinement's state to continue from, refine: whether this frame
    may refine it (not the start-up acquisition)."""

    key: tuple
    frame: int
    t_capture: float
    X_WF: np.ndarray
    prior: TrackerState
    t_now: float
    capture_extrinsics: ExtrinsicsState | None = None
    extrinsics: ExtrinsicsState | None = None
    refine: bool = True


@dataclass
class FrameResult:
    cloud: PointCloudFrame
    state: TrackerState
    extrinsics: ExtrinsicsState | None = None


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
        self._net, self._sensors = add_camera_network(b, sg, cfg, specs=spec.cameras)
        self._pose_port = b.ExportInput(sg.get_source_pose_port(src), "poses")
        self._diagram = b.Build()
        self._ctx = self._diagram.CreateDefaultContext()
        self._net_ctx = self._net.GetMyContextFromRoot(self._ctx)
        self.model = cached_model(spec.vertices, spec.triangles, spec.view_points_O, model_params(cfg))
        self.params = tracker_params(cfg)
        self.refine = refine_params(cfg)
        self._sensor_poses = [c.X_WC for c in spec.cameras]

    def close(self) -> None:
        """Frees the pipeline's render diagram (hrc_drake/systems/release_diagram.py); the
        pipeline cannot render afterwards."""
        release_diagram(self._diagram)

    def _place_sensors(self, t: float) -> None:
        """Moves the RgbdSensors to the cameras' true poses at t (bump faults)."""
        poses = true_camera_poses(self.spec.cameras, self.spec.cfg.faults, t)
        for i, (sensor, X) in enumerate(zip(self._sensors, poses)):
            if not np.array_equal(X, self._sensor_poses[i]):
                sensor.SetX_PB(sensor.GetMyMutableContextFromRoot(self._ctx), RigidTransform(X))
                self._sensor_poses[i] = X

    def _set_scene(self, t: float, X_WF: np.ndarray) -> None:
        """The spec's frames at poses X_WF, time t, the sensors at their true poses then."""
        fpv = FramePoseVector()
        for fid, X in zip(self._frames, X_WF):
            fpv.set_value(fid, RigidTransform(X))
        self._diagram.get_input_port(self._pose_port).FixValue(self._ctx, fpv)
        self._ctx.SetTime(t)
        self._place_sensors(t)

    def capture(self, t: float, X_WF: np.ndarray, extrinsics: ExtrinsicsState | None = None) -> PointCloudFrame:
        """The CameraNetwork's frame (render + cloud) with the spec's frames at poses X_WF, time t,
        back-projected with `extrinsics` (default: the specs' believed poses)."""
        self._set_scene(t, X_WF)
        ref = np.asarray(X_WF)[self.spec.reference_frames] if self.spec.reference_frames else None
        return self._net.capture(self._net_ctx, extrinsics, ref)

    def depth_images(self, t: float, X_WF: np.ndarray) -> list[np.ndarray]:
        """Every camera's depth image (H, W) float32 with the spec's frames at poses X_WF
        (rendered from the cameras' true poses; no fault, no noise)."""
        self._set_scene(t, X_WF)
        out = []
        for i in range(len(self.spec.cameras)):
            img = self._net.depth_input_port(i).Eval(self._net_ctx)
            out.append(np.array(img.data, np.float32).reshape(img.height(), img.width()))
        return out

    def process(self, req: FrameRequest) -> FrameResult:
        frame = self.capture(req.t_capture, req.X_WF, req.capture_extrinsics)
        state, ext = register_and_refine(self.model, self.params, self.refine, self.spec.reference, req.prior,
                                         req.extrinsics, frame, req.t_now, req.refine)
        frame = replace(frame, camera_points_C=[], reference_poses=np.zeros((0, 4, 4)))
        if not self.spec.return_points:
            frame = replace(frame, points=np.zeros((0, 3)))
        return FrameResult(frame, state, ext)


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
                    pipelines.pop(next(iter(pipelines))).close()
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


#: Wall seconds between the checks that the worker process still runs while a reply is awaited.
POLL_INTERVAL = 0.05

#: Wall seconds without any reply after which a running worker counts as hung: it is killed and
#: handled as one that died (a frame takes ~35 ms, building a scene ~1-2 s).
REPLY_TIMEOUT = 60.0

#: Wall seconds to wait for an exited (or killed) worker process to be reaped.
REAP_TIMEOUT = 5.0


class WorkerDied(RuntimeError):
    """The worker process that was to answer has exited. code: its exit code (negative: killed by
    that signal, -9 = SIGKILL), None if unknown."""

    def __init__(self, code: int | None) -> None:
        super().__init__(f"the vision worker process exited (code {code})")
        self.code = code


class _Worker:
    """One worker process: its pipes, a thread that writes the messages queued by `send` (a scene
    is larger than a pipe's buffer, and a process that is still starting reads nothing, so the
    simulation never waits on a write), a thread that reads its replies into a queue (so a wait
    for a reply can check the process every POLL_INTERVAL instead of blocking on the pipe), what
    has been sent to it and the replies not asked for yet. generation: its number in this
    client."""

    def __init__(self, generation: int, command: list[str]) -> None:
        env = dict(os.environ, LP_NUM_THREADS="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
                   MKL_NUM_THREADS="1")
        self.generation = generation
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
        self.replies: queue.Queue = queue.Queue()
        self._outbox: queue.Queue = queue.Queue()
        self.inited: set[str] = set()
        self.sent: set = set()
        self.results: dict = {}
        threading.Thread(target=self._read, name=f"vision-worker-{generation}-read", daemon=True).start()
        threading.Thread(target=self._write, name=f"vision-worker-{generation}-write", daemon=True).start()

    def _read(self) -> None:
        stream = self.proc.stdout
        while True:
            try:
                msg = pickle.load(stream)
            except Exception:     # end of file (the process exited) or a broken stream
                self.replies.put(None)
                return
            self.replies.put(msg)

    def _write(self) -> None:
        stream = self.proc.stdin
        while (msg := self._outbox.get()) is not None:
            try:
                pickle.dump(msg, stream, protocol=pickle.HIGHEST_PROTOCOL)
                stream.flush()
            except (OSError, ValueError):    # the process no longer reads: it has exited
                break
        try:
            stream.close()
        except (OSError, ValueError):
            pass

    def running(self) -> bool:
        return self.proc.poll() is None

    def send(self, msg) -> None:
        """Queues one message for the process (never blocks; lost if the process has exited)."""
        self._outbox.put(msg)

    def finish(self) -> None:
        """No more messages: the writer closes the process's input after the queued ones."""
        self._outbox.put(None)

    def reap(self) -> int | None:
        """Waits (at most ~2 REAP_TIMEOUT) until the process is gone, killing it if it still runs
        after REAP_TIMEOUT; returns its exit code (None if unknown)."""
        code = None
        for _ in range(2):
            try:
                code = self.proc.wait(timeout=REAP_TIMEOUT)
                break
            except subprocess.TimeoutExpired:
                self.proc.kill()
        self.finish()
        return code


class WorkerClient:
    """The worker process of this Python process (started on first use). The systems keep their
    PipelineSpec; the client sends it to the worker before the first frame of that scene (again
    to a new worker or when the worker has evicted it).

    Death of the worker: every request is answered by the worker of a generation (0, 1, ...;
    `submit` returns it). `result` and `check` raise WorkerDied once that worker has exited or
    been replaced, found by polling the process (no reply is taken from a worker found exited,
    even if it is already in the pipe, so a kill at a camera instant loses the frame in flight
    whatever the wall-clock timing) or by the end of its output; a wait never blocks on a dead
    process. Only `init` starts a new worker in place of one that exited; the systems decide when
    (VisionPipeline: the restart of its fault handling).

    command: the worker's command line (default: this interpreter running this module).
    """

    def __init__(self, command: list[str] | None = None) -> None:
        self._command = list(command) if command else [sys.executable, "-m", "hrc_drake.perception.vision_worker"]
        self._worker: _Worker | None = None
        self._generations = itertools.count()
        self._codes: dict[int, int | None] = {}    # exit codes of the workers that have exited
        self._lock = threading.Lock()

    @property
    def pid(self) -> int | None:
        """Process id of the current worker (None before the first use)."""
        return None if self._worker is None else self._worker.proc.pid

    @property
    def generation(self) -> int:
        """Generation of the current worker (-1 before the first use)."""
        return -1 if self._worker is None else self._worker.generation

    def _current(self) -> _Worker:
        """The current worker, started if there is none yet (first use, or after `close`)."""
        if self._worker is None:
            self._worker = _Worker(next(self._generations), self._command)
        return self._worker

    def _died(self, w: _Worker) -> WorkerDied:
        """Records that w has exited (reaping it) and returns the exception that says so."""
        if w.generation not in self._codes:
            self._codes[w.generation] = w.reap()
        return WorkerDied(self._codes[w.generation])

    def _serving(self, generation: int | None) -> _Worker:
        """The worker of `generation` (None: the current one, started if there is none) if it
        still runs; raises WorkerDied otherwise."""
        w = self._current() if generation is None else self._worker
        if w is None or (generation is not None and w.generation != generation):
            raise WorkerDied(self._codes.get(generation))
        if not w.running():
            raise self._died(w)
        return w

    def _send_scene(self, w: _Worker, sid: str, spec: PipelineSpec) -> None:
        if sid not in w.inited:
            w.send(("init", sid, spec))
            w.inited.add(sid)

    def _submit(self, w: _Worker, sid: str, spec: PipelineSpec, req: FrameRequest) -> None:
        self._send_scene(w, sid, spec)
        w.send(("frame", sid, req))
        w.sent.add(req.key)

    def init(self, sid: str, spec: PipelineSpec) -> int:
        """A running worker building the scene `sid` now (it takes ~1-2 s), ahead of its first
        frame: the current worker, or a new process if that one has exited. Returns its
        generation."""
        with self._lock:
            w = self._worker
            if w is not None and not w.running():
                self._died(w)
                self._worker = None
            w = self._current()
            self._send_scene(w, sid, spec)
            return w.generation

    def submit(self, sid: str, spec: PipelineSpec, req: FrameRequest) -> int:
        """Sends `req` to the current worker; returns its generation (a request sent to a worker
        that has exited is lost: `result` raises WorkerDied)."""
        with self._lock:
            w = self._current()
            self._submit(w, sid, spec, req)
            return w.generation

    def check(self, generation: int) -> None:
        """Raises WorkerDied if the worker of `generation` has exited or been replaced."""
        with self._lock:
            self._serving(generation)

    def result(self, sid: str, spec: PipelineSpec, req: FrameRequest, generation: int | None = None) -> FrameResult:
        """The result of `req`, submitted to the worker of `generation` (None: the current worker;
        sent again if that worker does not have it, e.g. for a copied context); raises
        WorkerDied if that worker has exited or exits meanwhile, or gives no reply for
        REPLY_TIMEOUT."""
        with self._lock:
            w = self._serving(generation)
            if req.key not in w.sent and req.key not in w.results:
                self._submit(w, sid, spec, req)
            last = time.monotonic()
            while req.key not in w.results:
                try:
                    msg = w.replies.get(timeout=POLL_INTERVAL)
                except queue.Empty:
                    if not w.running():
                        raise self._died(w) from None
                    if time.monotonic() - last > REPLY_TIMEOUT:
                        w.proc.kill()
                        raise self._died(w) from None
                    continue
                if msg is None:              # its output ended: it has exited
                    raise self._died(w)
                last = time.monotonic()
                kind, key, payload = msg
                if kind == "missing":        # the worker evicted that scene
                    w.inited.discard(key[0])
                    w.sent.discard(key)
                    if key == req.key:
                        self._submit(w, sid, spec, req)
                    continue                 # another system's request is resubmitted when asked for
                w.results[key] = (kind, payload)
            w.sent.discard(req.key)
            kind, payload = w.results.pop(req.key)
        if kind == "error":
            raise RuntimeError(f"vision worker failed on frame {req.frame}:\n{payload}")
        return payload

    def kill(self) -> int | None:
        """Kills the current worker process with SIGKILL and waits until it is gone (fault
        injection, CameraFaultConfig kind "worker_kill"); returns its pid, None if none ran."""
        with self._lock:
            w = self._worker
            if w is None or not w.running():
                return None
            w.proc.send_signal(signal.SIGKILL)
            self._died(w)
            return w.proc.pid

    def close(self) -> None:
        w, self._worker = self._worker, None
        if w is not None and w.running():
            w.send(("close",))
            w.finish()
            try:
                w.proc.wait(timeout=REAP_TIMEOUT)
            except subprocess.TimeoutExpired:
                w.proc.kill()


_CLIENT: WorkerClient | None = None


def worker_client() -> WorkerClient:
    global _CLIENT
    if _CLIENT is None:
        _CLIENT = WorkerClient()
        atexit.register(_CLIENT.close)
    return _CLIENT


# ------------------------------------------------------------------------------ the system
#: Restarts of the vision worker process in one run (one VisionPipeline context) at most. A
#: worker that dies after that is not replaced: the estimate stays stale for the rest of the run
#: and the robot keeps holding (a worker that keeps dying is a fault to repair, not to retry).
MAX_WORKER_RESTARTS = 3

#: Simulated seconds from finding the worker dead to the first frame sent to its replacement:
#: what the vision computer takes to start the worker again (interpreter, imports and the scene:
#: measured 1.9-2.4 s wall on this project's 2-core machine, see VisionPipeline). Fixed in
#: simulated time, so that a run with a worker fault gives the same numbers on any machine: the
#: new process starts at once (wall clock) and the simulation waits for it only if it is not
#: ready when its first frame is due.
WORKER_RESTART_TIME = 2.0

#: Camera instants within this of a fault's t_start count as at or after it (s).
_T_EPS = 1e-9


@dataclass
class PipelineState:
    """Abstract state of VisionPipeline.

    generation: the worker generation (WorkerClient) the pending request went to / that serves
    the pipeline (-1 before the first request). restarts: worker restarts so far. resume_at:
    while not None no frame is sent: the worker is being restarted and frames resume at the
    first camera instant >= resume_at (inf: not restarted, MAX_WORKER_RESTARTS reached).
    died / exit_code: the worker was found dead in this update, and its exit code. down: this
    update received no frame because of a dead worker. kills: indices (in the config's faults)
    of the worker_kill faults applied so far. extrinsics: the believed camera poses after the
    last frame taken (hrc_drake/vision/extrinsic_refinement.py); a request captures with the
    state before that frame was taken (the one-frame delay of the in-diagram network, which
    reads the estimator's state from before its update).
    """

    tracker: TrackerState = field(default_factory=TrackerState)
    cloud: PointCloudFrame = field(default_factory=PointCloudFrame)
    pending: FrameRequest | None = None
    wait_time: float = 0.0
    generation: int = -1
    restarts: int = 0
    resume_at: float | None = None
    died: bool = False
    exit_code: int = 0
    down: bool = False
    kills: tuple[int, ...] = ()
    extrinsics: ExtrinsicsState | None = None

    def __deepcopy__(self, memo) -> "PipelineState":
        # Values are never modified in place (each update stores a new PipelineState), so the
        # copies Drake makes of the abstract state (twice per update) can share them.
        return self


_KEYS = itertools.count()


class VisionPipeline(EstimateOutputs):
    """See module docstring.

    A dead worker is a fault of the camera pipeline, handled as all cameras blocked are: at the
    camera instant at which it is found dead (the process polled, or its output ended, while
    taking the previous frame's result) that frame and every frame until the restart are lost,
    so no new estimate arrives, "age" grows and "stale" / "usable" report the estimate unusable
    after stale_time (the cell's Level 1 then holds the robot); the track is marked lost
    (hrc_drake.vision.tracker.lose_track); a new worker process is started at once with the same
    scene (WorkerClient.init, as at construction) and frames are sent to it again from
    WORKER_RESTART_TIME later on; its first frame is re-acquired by global registration, as the
    first frame at start-up. At most MAX_WORKER_RESTARTS restarts; a later death leaves the
    estimate stale for the rest of the run. A dead worker never raises; a failure inside the
    worker (an error reply) still does. Output "worker" (4): restarts so far, died (1 in the
    update that found the worker dead), its exit code there (0 elsewhere; -9 = SIGKILL), down (1
    in the updates that received no frame because of it).

    Measured (sanding cell, sanding-approach, this project's 2-core machine): a kill is found
    and the new process started within 0.15 s wall; the new process has its scene built 1.9-2.4 s
    (wall) after its start on a quiet machine (up to ~5 s on a loaded one). Its first
    frame then takes 0.4-0.7 s to render (the first render) and 1.0-1.5 s of global registration,
    as the start-up acquisition does, which the simulation waits for (1.5-3.5 s wall). In
    simulated time: frames resume WORKER_RESTART_TIME = 2 s after the worker was found dead and
    the estimate is usable again one camera period and at most one controller tick later, 2.04 s
    after (tests/perception/test_vision_worker_restart.py: stale for 1.90 s, 0.44-2.34 s).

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
        self._kill_faults = [(i, f.t_start) for i, f in enumerate(cfg.faults) if f.kind == "worker_kill"]
        self._sid = f"{os.getpid()}-{id(self)}-{next(_KEYS)}"
        self._client = worker_client()
        self._client.init(self._sid, spec)
        X0 = (X_WO_default or RigidTransform()).GetAsMatrix4()
        self._k = len(spec.cameras)
        self._query = self.DeclareAbstractInputPort("query", AbstractValue.Make(QueryObject()))
        self._state_index = self.DeclareAbstractState(Value(PipelineState(
            tracker=TrackerState(X_WO=X0), cloud=self._no_cloud(),
            extrinsics=initial_extrinsics([c.X_WC_calibrated for c in spec.cameras]))))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._update)
        self._declare_estimate_outputs()
        # The cloud carries no points (the worker strips them): the merged count is the tracker's.
        declare_cloud_outputs(self, lambda c: self._ps(c).cloud, lambda c: self._ps(c).tracker.num_points, self._k)
        self.DeclareVectorOutputPort("wait_ms", 1, lambda c, o: o.SetAtIndex(0, 1e3 * self._ps(c).wait_time),
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareVectorOutputPort("worker", 4, self._calc_worker, prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareAbstractOutputPort("extrinsics", lambda: AbstractValue.Make(initial_extrinsics([])),
                                       lambda c, o: o.set_value(self._ps(c).extrinsics),
                                       prerequisites_of_calc={self.all_state_ticket()})

    # -------------------------------------------------------------- state helpers
    def _ps(self, context) -> PipelineState:
        return context.get_abstract_state(self._state_index).get_value()

    def _st(self, context) -> TrackerState:
        return self._ps(context).tracker

    def _no_cloud(self) -> PointCloudFrame:
        """The cloud output while no frame arrives: no points, no camera delivering."""
        return PointCloudFrame(camera_points=[0] * self._k, camera_ok=[False] * self._k)

    def _calc_worker(self, context, output) -> None:
        ps = self._ps(context)
        output.SetFromVector([ps.restarts, float(ps.died), ps.exit_code, float(ps.down)])

    # -------------------------------------------------------------- event
    def _request(self, context, tracker: TrackerState, t_now: float, capture: ExtrinsicsState | None = None,
                 extrinsics: ExtrinsicsState | None = None, refine: bool = True) -> FrameRequest:
        """The request for the frame at the context's time (capture / extrinsics: default the
        extrinsics state in the context)."""
        t = context.get_time()
        if capture is None or extrinsics is None:
            ext = self._ps(context).extrinsics
            capture = ext if capture is None else capture
            extrinsics = ext if extrinsics is None else extrinsics
        query: QueryObject = self._query.Eval(context)
        X_WF = np.array([query.GetPoseInWorld(f).GetAsMatrix4() for f in self._frame_ids]).reshape(-1, 4, 4)
        k = int(round(t / self._period))
        return FrameRequest(key=(self._sid, next(_KEYS)), frame=k, t_capture=t, X_WF=X_WF, prior=tracker,
                            t_now=t_now, capture_extrinsics=capture, extrinsics=extrinsics, refine=refine)

    def _inject_kills(self, ps: PipelineState, t: float) -> tuple[int, ...]:
        """Applies the worker_kill faults due at t (each once, while a worker serves the pipeline);
        returns the indices of the faults applied so far."""
        if ps.resume_at is not None:
            return ps.kills
        due = tuple(i for i, t_start in self._kill_faults if i not in ps.kills and t >= t_start - _T_EPS)
        if due:
            self._client.kill()
        return ps.kills + due

    def _take(self, ps: PipelineState) -> tuple[FrameResult | None, float, int | None]:
        """(result of the pending request or None, wall seconds waited for it, exit code if the
        serving worker was found dead: -1 stands for an unknown code)."""
        t0 = time.perf_counter()
        try:
            if ps.pending is not None:
                res = self._client.result(self._sid, self._spec, ps.pending, ps.generation)
                return res, time.perf_counter() - t0, None
            if ps.generation >= 0:
                self._client.check(ps.generation)
        except WorkerDied as e:
            return None, time.perf_counter() - t0, (-1 if e.code is None else int(e.code))
        return None, 0.0, None

    def _restart(self, restarts: int, t: float) -> tuple[int, float, int]:
        """(restarts, resume_at, generation) after finding the worker dead at t: a new worker
        building the scene now and frames from t + WORKER_RESTART_TIME on, or, past
        MAX_WORKER_RESTARTS, none."""
        if restarts >= MAX_WORKER_RESTARTS:
            return restarts, math.inf, -1
        return restarts + 1, t + WORKER_RESTART_TIME, self._client.init(self._sid, self._spec)

    def _update(self, context, state) -> None:
        ps = self._ps(context)
        t = context.get_time()
        kills = self._inject_kills(ps, t)
        tracker, cloud, wait, code = ps.tracker, ps.cloud, 0.0, None
        capture, extrinsics = ps.extrinsics, ps.extrinsics
        restarts, resume_at, generation = ps.restarts, ps.resume_at, ps.generation
        down = resume_at is not None
        if not down:
            res, wait, code = self._take(ps)
            if res is not None:
                tracker, cloud = res.state, res.cloud
                extrinsics = res.extrinsics if res.extrinsics is not None else extrinsics
        if code is not None:            # the worker is dead: its frames are lost until the restart
            tracker, cloud, down = lose_track(tracker, self._params), self._no_cloud(), True
            restarts, resume_at, generation = self._restart(restarts, t)
        if resume_at is not None and t >= resume_at - _T_EPS:
            resume_at = None
        k = int(round(t / self._period))
        req = None
        if resume_at is None and k != tracker.frame:   # (frame k already registered by `acquire`: nothing new to send)
            req = self._request(context, tracker, (k + 1) * self._period, capture, extrinsics)
            generation = self._client.submit(self._sid, self._spec, req)
        state.get_mutable_abstract_state(self._state_index).set_value(PipelineState(
            tracker=tracker, cloud=cloud, pending=req, wait_time=wait, generation=generation, restarts=restarts,
            resume_at=resume_at, died=code is not None, exit_code=0 if code is None else code, down=down,
            kills=kills, extrinsics=extrinsics))

    def acquire(self, context) -> None:
        """Captures and registers a frame at the context's time now (waiting for the worker) and
        stores the result (hrc_drake.perception.add_vision.add_vision "initialize"). If the
        worker has died, nothing is acquired; the update at this instant finds it dead."""
        ps = self._ps(context)
        req = self._request(context, ps.tracker, context.get_time(), ps.extrinsics, ps.extrinsics, refine=False)
        generation = self._client.submit(self._sid, self._spec, req)
        try:
            res = self._client.result(self._sid, self._spec, req, generation)
        except WorkerDied:
            new = replace(ps, pending=None, generation=generation)
        else:
            new = replace(ps, tracker=res.state, cloud=res.cloud, pending=None, wait_time=0.0, generation=generation)
        context.get_mutable_abstract_state(self._state_index).set_value(new)


if __name__ == "__main__":
    # Run the worker from the imported module, so that the pickled classes are
    # hrc_drake.perception.vision_worker.* on both sides (not __main__.*).
    from hrc_drake.perception import vision_worker as _module

    raise SystemExit(_module.worker_main())
