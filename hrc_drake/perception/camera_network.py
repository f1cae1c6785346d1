"""CameraNetwork: three eye-to-hand RGB-D cameras -> one merged world point cloud (000 §1.3.2,
§2.1, §5.1), and `add_camera_network`, which adds it with its RgbdSensors to a diagram.

000 uses "a network of three 3D sensors (Kinect cameras) with eye-to-hand configuration"
(§2.1); the redundancy means that "when the robot or human operator occlude the field of view of
a camera, the remaining cameras are able to properly locate the workpiece" (§1.3.2).

Each camera is a Drake `RgbdSensor` rendering the SceneGraph's perception geometry with the VTK
render engine (headless, no display needed). The sensors render only when their depth port is
evaluated, and only `CameraNetwork` evaluates them, in its periodic unrestricted update at the
camera rate (30 Hz): the images are never rendered at the plant or controller rate. On each
update the network, for every camera not blocked by an injected fault: reads the depth image,
back-projects it with the camera's calibrated pose, crops to the work volume, applies the depth
noise model (hrc_drake/vision/depth_noise.py), and then merges all cameras and voxel-downsamples
(hrc_drake/vision/cloud.py). The resulting `PointCloudFrame` is the system's abstract state; the
"cloud" output returns it.

`add_vision` (hrc_drake/perception/add_vision.py) wires either this network + RgbdSensors +
WorkpiecePoseEstimator in the diagram (VisionConfig.pipeline = "inline"), or one VisionPipeline
that does the same rendering, cloud and registration in a worker process (pipeline = "process",
hrc_drake/perception/vision_worker.py).

Ports of CameraNetwork: inputs "depth_<camera name>" (ImageDepth32F, one per camera); outputs
"cloud" (abstract PointCloudFrame), "num_points" (1 + K: merged points, then per camera before
downsampling), "camera_ok" (K: 1 while the camera delivers points), "wall_ms" (4: render and total update
wall time, then render and total process CPU time, ms; diagnostic only).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.geometry import (ClippingRange, DepthRange, DepthRenderCamera, MakeRenderEngineVtk, QueryObject,
                              RenderCameraCore, RenderEngineVtkParams, SceneGraph)
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageDepth32F, RgbdSensor

from hrc_drake.vision.depth_noise import DepthNoiseConfig
from hrc_drake.perception.vision_config import CameraFaultConfig, VisionConfig
from hrc_drake.vision.cloud import CameraProjector, PointCloudFrame, merge_cloud
from hrc_drake.vision.extrinsic_refinement import ExtrinsicRefinementConfig, ExtrinsicsState, initial_extrinsics
from hrc_drake.vision.icp import IcpStage, so3_exp
from hrc_drake.vision.pinhole import PinholeIntrinsics, look_at
from hrc_drake.vision.tracker import TrackerParams
from hrc_drake.vision.global_registration import GlobalParams
from hrc_drake.vision.workpiece_model import ModelParams


@dataclass(frozen=True)
class CameraSpec:
    """A camera of the network: name, true pose X_WC (where the sensor renders from) and the
    calibrated pose used to back-project its images (differs by the calibration error)."""

    name: str
    X_WC: np.ndarray
    X_WC_calibrated: np.ndarray


class CameraNetwork(LeafSystem):
    """See module docstring.

    Args:
        cameras: the cameras (order = port order = camera index of the noise seeds).
        intr: depth intrinsics and range.
        noise: depth noise model (seeded per camera and frame).
        work_volume: (lo, hi) crop box in world, m.
        voxel: merged-cloud voxel, m.
        period: camera period, s; offset: phase of the updates, s.
        stride: pixel stride of the back-projection.
        faults: blocked / masked camera intervals.
    """

    def __init__(self, cameras: list[CameraSpec], intr: PinholeIntrinsics, noise: DepthNoiseConfig,
                 work_volume: tuple[np.ndarray, np.ndarray], voxel: float, period: float,
                 stride: int = 1, faults: list[CameraFaultConfig] = (), offset: float = 0.0,
                 refine_points: int = 0, reference_frame_ids: list | None = None,
                 extrinsics_input: bool = False) -> None:
        super().__init__()
        self._cams = list(cameras)
        self._intr = intr
        self._noise = noise
        self._lo = np.asarray(work_volume[0], float)
        self._hi = np.asarray(work_volume[1], float)
        self._voxel = float(voxel)
        self._period = float(period)
        self._stride = int(stride)
        self._faults = list(faults)
        self._masks = {}
        # Constants of the configuration (pixel rays in world, work-box pixels), not state.
        self._projectors = [CameraProjector(intr, c.X_WC_calibrated, self._lo, self._hi, stride) for c in self._cams]
        self._refine_points = int(refine_points)
        self._ports = [self.DeclareAbstractInputPort(f"depth_{c.name}", Value(ImageDepth32F(intr.width, intr.height)))
                       for c in self._cams]
        self._reference_frame_ids = list(reference_frame_ids or [])
        self._query = (self.DeclareAbstractInputPort("query", AbstractValue.Make(QueryObject()))
                       if reference_frame_ids is not None else None)
        self._extrinsics = (self.DeclareAbstractInputPort("extrinsics", AbstractValue.Make(
            initial_extrinsics([c.X_WC_calibrated for c in self._cams]))) if extrinsics_input else None)
        self._state_index = self.DeclareAbstractState(Value(PointCloudFrame(
            camera_points=[0] * len(self._cams), camera_ok=[False] * len(self._cams),
            camera_positions=np.array([c.X_WC_calibrated[:3, 3] for c in self._cams]))))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, float(offset), self._update)
        declare_cloud_outputs(self, self._st, lambda c: self._st(c).num_points, len(self._cams))

    @property
    def cameras(self) -> list[CameraSpec]:
        return list(self._cams)

    def _correction(self, i: int, X_WC: np.ndarray) -> np.ndarray | None:
        """The rigid change from camera i's projector pose (its believed pose at the start) to
        the belief X_WC, applied to its back-projected points (None: no change). The crop to the
        work volume stays the one of the start belief (a box boundary in free space moved by the
        correction, a few millimetres at most); the points themselves are exactly X_WC's."""
        X0 = self._cams[i].X_WC_calibrated
        if X_WC is X0 or np.array_equal(X_WC, X0):
            return None
        return X_WC @ np.linalg.inv(X0)

    def capture(self, context, extrinsics: ExtrinsicsState | None = None,
                reference_poses: np.ndarray | None = None) -> PointCloudFrame:
        """The frame the periodic update would store at the context's time (renders now).
        extrinsics: the believed camera poses and which cameras are kept out of the merge
        (default: the "extrinsics" input if declared, else the specs' believed poses);
        reference_poses: the known moving frames' poses (default: from the "query" input if
        declared)."""
        if extrinsics is None and self._extrinsics is not None:
            extrinsics = self._extrinsics.Eval(context)
        if reference_poses is None and self._query is not None:
            query = self._query.Eval(context)
            reference_poses = np.array([query.GetPoseInWorld(f).GetAsMatrix4()
                                        for f in self._reference_frame_ids]).reshape(-1, 4, 4)
        t = context.get_time()
        t0, c0 = time.perf_counter(), time.process_time()
        frame = int(round(t / self._period))
        images = []
        for i, port in enumerate(self._ports):
            blocked, mask = self._fault_state(i, t)
            if blocked:
                images.append((None, None))
                continue
            img = port.Eval(context)  # renders now (only at the camera rate)
            images.append((np.asarray(img.data).reshape(img.height(), img.width()), mask))
        t1, c1 = time.perf_counter(), time.process_time()
        X_bel = (list(extrinsics.X_WC) if extrinsics is not None else [c.X_WC_calibrated for c in self._cams])
        corrections = [self._correction(i, X) for i, X in enumerate(X_bel)]
        excluded = extrinsics.excluded() if extrinsics is not None else None
        own: list = []
        if self._refine_points > 0:
            P, counts, ok, own = merge_cloud(images, self._projectors, self._noise, frame, self._voxel, excluded,
                                             self._refine_points, corrections)
        else:
            P, counts, ok = merge_cloud(images, self._projectors, self._noise, frame, self._voxel, excluded,
                                        corrections=corrections)
        ref = np.zeros((0, 4, 4)) if reference_poses is None else np.asarray(reference_poses, float)
        return PointCloudFrame(points=P, t_capture=t, camera_points=counts, camera_ok=ok,
                               camera_positions=np.array([X[:3, 3] for X in X_bel]),
                               frame=frame, wall_time=time.perf_counter() - t0, render_wall_time=t1 - t0,
                               cpu_time=time.process_time() - c0, render_cpu_time=c1 - c0,
                               camera_points_C=own, reference_poses=ref)

    def set_frame(self, context, frame: PointCloudFrame) -> None:
        context.get_mutable_abstract_state(self._state_index).set_value(frame)

    def depth_input_port(self, i: int):
        return self._ports[i]

    def _st(self, context) -> PointCloudFrame:
        return context.get_abstract_state(self._state_index).get_value()

    def _fault_state(self, i: int, t: float) -> tuple[bool, np.ndarray | None]:
        """(blocked, mask) of camera i at time t."""
        return fault_state(self._faults, self._cams[i].name, t, self._intr, self._masks)

    def _update(self, context, state) -> None:
        state.get_mutable_abstract_state(self._state_index).set_value(self.capture(context))


def declare_cloud_outputs(system: LeafSystem, cloud_of: Callable[[Any], PointCloudFrame],
                          num_points_of: Callable[[Any], int], k: int) -> None:
    """The cloud output ports of a camera network with k cameras, from its abstract state:
    "cloud" (abstract PointCloudFrame), "num_points" (1 + k: merged, then per camera), "camera_ok"
    (k) and "wall_ms" (4: render wall, render + cloud wall, then the same in CPU time, ms).
    `cloud_of(context)` gives the frame, `num_points_of(context)` the merged count."""
    st = {system.all_state_ticket()}
    system.DeclareAbstractOutputPort("cloud", lambda: AbstractValue.Make(PointCloudFrame()),
                                     lambda c, o: o.set_value(cloud_of(c)), prerequisites_of_calc=st)
    system.DeclareVectorOutputPort("num_points", 1 + k, lambda c, o: o.SetFromVector(
        np.r_[num_points_of(c), cloud_of(c).camera_points].astype(float)), prerequisites_of_calc=st)
    system.DeclareVectorOutputPort("camera_ok", k, lambda c, o: o.SetFromVector(
        np.asarray(cloud_of(c).camera_ok, float)), prerequisites_of_calc=st)

    def wall_ms(c, o) -> None:
        f = cloud_of(c)
        o.SetFromVector(1e3 * np.array([f.render_wall_time, f.wall_time, f.render_cpu_time, f.cpu_time]))

    system.DeclareVectorOutputPort("wall_ms", 4, wall_ms, prerequisites_of_calc=st)


def fault_state(faults: list[CameraFaultConfig], name: str, t: float, intr: PinholeIntrinsics,
                cache: dict | None = None) -> tuple[bool, np.ndarray | None]:
    """(blocked, mask of pixels without depth or None) of camera `name` at time t. `cache` keeps
    the masks (constants of the configuration) between calls. Faults of other kinds (worker_kill,
    hrc_drake/perception/vision_worker.py) do not change the images."""
    blocked = False
    mask = None
    cache = {} if cache is None else cache
    for f in faults:
        if f.kind not in ("block", "mask"):
            continue
        if (f.camera == "all" or f.camera == name) and f.t_start <= t < f.t_end:
            if f.kind == "block":
                blocked = True
            else:
                key = tuple(f.region)
                m = cache.get(key)
                if m is None:
                    m = np.zeros((intr.height, intr.width), bool)
                    u0, v0, u1, v1 = f.region
                    m[int(v0 * intr.height):int(np.ceil(v1 * intr.height)),
                      int(u0 * intr.width):int(np.ceil(u1 * intr.width))] = True
                    cache[key] = m
                mask = m if mask is None else (mask | m)
    return blocked, mask


# --------------------------------------------------------------------------- wiring
def camera_specs(cfg: VisionConfig, believed: dict[str, np.ndarray] | None = None) -> list[CameraSpec]:
    """True and believed ("calibrated") poses of the configured cameras. The true pose is the
    configured one (where the camera is mounted and renders from); the believed pose is the
    true one moved by the seeded calibration_error (what the cell knows before any
    calibration), or, for the cameras in `believed` (name -> 4×4 X_WC, e.g. the result of
    hrc_drake/perception/camera_calibration.py), that pose."""
    rng = np.random.default_rng(cfg.calibration_error.seed)
    out = []
    for c in cfg.camera_list():
        X = look_at(c.position, c.target)
        Xc = X.copy()
        ce = cfg.calibration_error
        if ce.position_std > 0 or ce.rotation_std_deg > 0:
            dR = so3_exp(np.deg2rad(ce.rotation_std_deg) * rng.standard_normal(3))
            Xc[:3, :3] = dR @ X[:3, :3]
            Xc[:3, 3] = X[:3, 3] + ce.position_std * rng.standard_normal(3)
        if believed is not None and c.name in believed:
            Xc = np.array(believed[c.name], float)
        out.append(CameraSpec(c.name, X, Xc))
    return out


def true_camera_poses(specs: list[CameraSpec], faults: list[CameraFaultConfig], t: float) -> list[np.ndarray]:
    """Every camera's true pose at time t: its mounting (spec.X_WC) turned and shifted by the
    "bump" faults that have happened by t (in the order given; rotation vector and shift in the
    camera frame)."""
    out = []
    for c in specs:
        X = np.array(c.X_WC, float)
        for f in faults:
            if f.kind == "bump" and (f.camera == "all" or f.camera == c.name) and t >= f.t_start - 1e-9:
                D = np.eye(4)
                D[:3, :3] = so3_exp(np.deg2rad(np.asarray(f.rotation_deg, float)))
                D[:3, 3] = np.asarray(f.translation, float)
                X = X @ D
        out.append(X)
    return out


def refine_params(cfg: VisionConfig) -> ExtrinsicRefinementConfig | None:
    """The online refinement's settings, None when it is off."""
    return cfg.calibration.refine if cfg.calibration.refine.enabled else None


def intrinsics(cfg: VisionConfig) -> PinholeIntrinsics:
    d = cfg.depth_camera
    return PinholeIntrinsics(width=d.width, height=d.height, fx=d.fx, fy=d.fy, cx=d.width / 2.0,
                             cy=d.height / 2.0, z_min=d.z_min, z_max=d.z_max)


def tracker_params(cfg: VisionConfig) -> TrackerParams:
    r = cfg.registration
    stages = tuple(s for s in (IcpStage(r.coarse_gate, r.coarse_kernel, r.coarse_iterations),
                               IcpStage(r.fine_gate, r.fine_kernel, r.fine_iterations)) if s.iterations > 0)
    refine = (IcpStage(r.coarse_gate, r.coarse_kernel, 10), IcpStage(r.fine_gate, r.fine_kernel, 15))
    return TrackerParams(stages=stages, tolerance=r.tolerance, fitness_min=r.fitness_min, rmse_max=r.rmse_max,
                         min_inliers=r.min_inliers, min_coverage=r.min_coverage,
                         min_eigenvalue=r.min_eigenvalue, scene_voxel=r.voxel, min_points=r.min_points,
                         lost_after=r.lost_after,
                         global_retry_period=r.global_retry_period, predict=r.predict,
                         velocity_window=r.velocity_window,
                         global_params=GlobalParams(ransac_iterations=r.ransac_iterations, trials=r.ransac_trials,
                                                    refine_stages=refine,
                                                    prior_rotation_max_deg=r.prior_rotation_max_deg),
                         seed=r.seed, method=r.method)


def model_params(cfg: VisionConfig) -> ModelParams:
    r = cfg.registration
    return ModelParams(grid_spacing=r.grid_spacing, grid_margin=r.grid_margin, global_voxel=r.global_voxel)


def depth_render_camera(cfg: VisionConfig) -> DepthRenderCamera:
    """The DepthRenderCamera of every camera (intrinsics, range, cfg.renderer)."""
    intr = intrinsics(cfg)
    info = CameraInfo(intr.width, intr.height, intr.fx, intr.fy, intr.cx, intr.cy)
    near = min(0.1, 0.5 * intr.z_min)
    core = RenderCameraCore(cfg.renderer, info, ClippingRange(near, intr.z_max + 0.5), RigidTransform())
    return DepthRenderCamera(core, DepthRange(intr.z_min, intr.z_max))


def add_camera_network(builder: DiagramBuilder, scene_graph: SceneGraph, cfg: VisionConfig,
                       name: str = "camera_network", specs: list[CameraSpec] | None = None,
                       reference_frame_ids: list | None = None, extrinsics_input: bool = False
                       ) -> tuple[CameraNetwork, list[RgbdSensor]]:
    """Adds the VTK renderer (if missing), one RgbdSensor per camera (at its true pose) and the
    CameraNetwork (back-projecting with the believed poses); specs: the cameras (default
    camera_specs(cfg)). With the online refinement on (cfg.calibration.refine) the network keeps
    each camera's own points for it; reference_frame_ids (the known moving frames: their poses
    are read from a "query" input, connected here) and extrinsics_input (an "extrinsics" input,
    for the caller to connect) are for an in-diagram refinement."""
    if not scene_graph.HasRenderer(cfg.renderer):
        scene_graph.AddRenderer(cfg.renderer, MakeRenderEngineVtk(RenderEngineVtkParams()))
    intr = intrinsics(cfg)
    depth_camera = depth_render_camera(cfg)
    specs = camera_specs(cfg) if specs is None else specs
    sensors = []
    for spec in specs:
        s = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), RigidTransform(spec.X_WC), depth_camera,
                                         show_window=False))
        s.set_name(f"rgbd_{spec.name}")
        builder.Connect(scene_graph.get_query_output_port(), s.query_object_input_port())
        sensors.append(s)
    rp = refine_params(cfg)
    net = builder.AddSystem(CameraNetwork(specs, intr, cfg.noise, cfg.work_volume(), cfg.registration.voxel,
                                          cfg.period, cfg.depth_camera.pixel_stride, cfg.faults,
                                          refine_points=rp.max_points if rp else 0,
                                          reference_frame_ids=reference_frame_ids,
                                          extrinsics_input=extrinsics_input))
    net.set_name(name)
    if reference_frame_ids is not None:
        builder.Connect(scene_graph.get_query_output_port(), net.GetInputPort("query"))
    for i, s in enumerate(sensors):
        builder.Connect(s.depth_image_32F_output_port(), net.depth_input_port(i))
    return net, sensors
