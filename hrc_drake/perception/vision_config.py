"""Typed configuration of the camera network and the workpiece pose estimator (000 §1.3.2,
§2.1, §5.1: three Kinect RGB-D cameras, eye-to-hand, ICP against the known workpiece model).

The paper gives the sensor type and count and the resulting accuracy ("maximum workpiece position
error ... around 1 mm", §5.1) but no placement, rates or algorithm settings; every value below is
chosen here and says so. Loadable with pydrake.common.yaml.yaml_load_typed (a `vision:` section
of a cell's YAML); `validate()` raises ConfigError("vision.key: message").
"""


import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hrc_drake.config import ConfigError, require_choice
from hrc_drake.vision.depth_noise import DepthNoiseConfig
from hrc_drake.vision.extrinsic_refinement import ExtrinsicRefinementConfig


@dataclass
class CameraConfig:
    """One eye-to-hand camera: world position and the point its optical axis looks at (m)."""

    name: str = "camera"
    position: list[float] = field(default_factory=lambda: [2.0, 0.0, 1.5])
    target: list[float] = field(default_factory=lambda: [0.75, 0.0, 0.25])


@dataclass
class CameraRingConfig:
    """Cameras on a horizontal ring around `center`, `height` above it, looking at it.

    Used when `VisionConfig.cameras` is empty. Default (chosen; 000 Fig. 3 shows three cameras
    around the door): centred on the door panel of the sanding cell (stand at x = 0.75 m, skin
    crown 0.28 m above the floor), 1.4 m out, 1.1 m up (≈1.8 m range, well inside the 0.5-4.5 m of a
    Kinect v2), one camera facing the robot across the workpiece (azimuth 0° = +x of the centre)
    and one on each side (±100°), so that the robot arm or the operator never hides the panel
    from all three at once.
    """

    center: list[float] = field(default_factory=lambda: [0.75, 0.0, 0.25])
    radius: float = 1.4
    height: float = 1.1
    azimuths_deg: list[float] = field(default_factory=lambda: [0.0, 100.0, -100.0])


@dataclass
class DepthCameraConfig:
    """Depth camera model: Kinect v2 depth stream (512 × 424 px, f = 365.5 px → 70.0° × 60.2°
    field of view, 0.5-4.5 m), rendered at full resolution.

    pixel_stride: the cloud uses every n-th pixel in u and v. Default 2 (chosen from the
    measurements in hrc_drake/benchmarks/vision.py): at ~1.8 m a Kinect pixel covers ~5 mm, so
    stride 2 still puts about one pixel in each 1 cm voxel of the merged cloud; it is 4× cheaper
    and its pose error was lower than stride 1 (0.08 vs 0.32 mm mean on the door panel), since
    the voxel centroids of several pixels straddling the panel's rim corners lie inside the
    solid and bias the fit."""

    width: int = 512
    height: int = 424
    fx: float = 365.5
    fy: float = 365.5
    z_min: float = 0.5
    z_max: float = 4.5
    pixel_stride: int = 2


@dataclass
class CalibrationErrorConfig:
    """How far the cell's belief of every camera's pose is from where it is mounted, before any
    calibration: the true pose X_WC ⊕ error (Gaussian per axis, seeded; default 0 here, 0.1° and
    2 mm in the sanding cell). Without a calibration (CameraCalibrationConfig.mode = "none") the
    network back-projects with that belief, which moves the estimate by about as much."""

    position_std: float = 0.0
    rotation_std_deg: float = 0.0
    seed: int = 0


#: The values of CameraCalibrationConfig.mode.
CALIBRATION_MODES: tuple[str, ...] = ("none", "robot", "file")


@dataclass
class CameraCalibrationConfig:
    """How the cell gets its camera extrinsics before work starts
    (hrc_drake/perception/camera_calibration.py).

    mode: "none": the believed poses are the true ones moved by calibration_error (a cell that
        trusts its mounting); "robot": the arm moves through `poses` joint configurations
        (chosen among `candidates` drawn around the cell's start configuration, each joint
        within ±`spread` rad and its limits, every part of the arm at least `clearance` m from
        the rest of the cell, greedily for the information they give every camera), each
        camera's depth images are registered against the arm's geometry at its known joint
        state and against the workpiece standing in the cell (its pose a joint unknown), and
        all cameras are solved together (hrc_drake/vision/extrinsic_calibration.py);
        "file": the extrinsics written by `hrc-drake calibrate` (YAML, `file`).
    max_points: points per camera and pose used by the solve (evenly strided).
    seed: the candidates' draw and the depth noise of the calibration images.
    refine: the online refinement during the run.
    """

    mode: str = "none"
    file: str = ""
    poses: int = 8
    candidates: int = 24
    spread: float = 0.6
    clearance: float = 0.08
    max_points: int = 1500
    seed: int = 0
    refine: ExtrinsicRefinementConfig = field(default_factory=ExtrinsicRefinementConfig)


#: The kinds of CameraFaultConfig.
CAMERA_FAULT_KINDS: tuple[str, ...] = ("block", "mask", "worker_kill", "bump")


@dataclass
class CameraFaultConfig:
    """Fault injection: during [t_start, t_end) camera `camera` (a name, or "all") is
    kind="block": fully blocked (no depth at all, e.g. covered), or
    kind="mask": the image region `region` = [u0, v0, u1, v1] (fractions of width/height) gives
    no depth (a partial occlusion), or
    kind="worker_kill" (pipeline = "process" only): the vision worker process is killed with
    SIGKILL once, at the first camera instant t >= t_start at which a worker serves the pipeline
    (t_end, camera and region are not used: the worker renders every camera). The pipeline
    handles it as any death of its worker (hrc_drake/perception/vision_worker.py): no estimate
    until a new worker has been started, so the estimate goes stale and the robot holds, or
    kind="bump": at t_start the camera (a name, or "all") is knocked on its mount: its true pose
    turns by `rotation_deg` (a rotation vector in the camera frame, degrees) and shifts by
    `translation` (camera frame, m) for the rest of the run (t_end not used); the cell's belief
    of its pose does not change (only the online refinement can notice it)."""

    camera: str = "all"
    t_start: float = 0.0
    t_end: float = 0.0
    kind: str = "block"
    region: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0, 1.0])
    rotation_deg: list[float] = field(default_factory=lambda: [0.5, 0.0, 0.0])
    translation: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class RegistrationConfig:
    """Registration settings (all chosen).

    voxel: scene voxel after merging (m). grid_spacing / grid_margin: closest-point grid of the
    model. global_voxel: FPFH/RANSAC voxel. ICP: a coarse then a fine stage, each a correspondence
    gate (m), a Tukey kernel width on the point-to-plane residual (m) and an iteration cap;
    a stage stops when the pose increment is below `tolerance` (m and rad).
    Acceptance (hrc_drake/vision/tracker.py): fitness_min (inlier fraction of the points near
    the model), rmse_max (m), inliers >= max(min_inliers, min_coverage · visible model area /
    voxel²), smallest normalised information eigenvalue >= min_eigenvalue. min_points: fewer points in a frame = no data. lost_after: consecutive failed
    frames before global registration; global_retry_period (s); ransac_iterations, ransac_trials.
    predict: constant-velocity warm start; velocity_window: estimates (frames) spanned by the
    velocity used for it and for `extrapolate` (4: a 0.1 s baseline). ransac_trials: at most this many RANSAC runs per
    global registration; it stops at the first two that agree (see global_registration.py).
    prior_rotation_max_deg: global registration discards candidates turned farther than this
    (deg) from the workpiece's nominal placement (before the first estimate) or from the last
    estimate (after a loss), and runs up to 3 x ransac_trials to find others; none left: no
    estimate (the robot holds). 180: no prior. The door panel has a near-symmetric fit turned by
    π that RANSAC can agree on (global_registration.py).
    method: the tracking ICP. "fast" (default): the point-to-plane ICP of hrc_drake/vision/icp.py
    on the model's closest-point grid; "open3d": open3d's registration_icp (point-to-plane,
    TukeyLoss, the same stages) against the model cloud, then the same acceptance. Measured on the
    door panel (12 300-12 500 scene points, quiet 2-core machine, hrc_drake/benchmarks/vision.py):
    same accuracy (0.09-0.10 mm from 4 mm / 0.3° off), "fast" 7-12 ms per update against
    34-50 ms for "open3d", which rebuilds the k-d tree of the 32 000-point model cloud (~12 ms)
    inside every registration_icp call (a pre-built target does not avoid it) and exceeds the
    33 ms camera period on its own.
    """

    voxel: float = 0.01
    grid_spacing: float = 0.005
    grid_margin: float = 0.03
    global_voxel: float = 0.02
    coarse_gate: float = 0.03
    coarse_kernel: float = 0.02
    coarse_iterations: int = 3
    fine_gate: float = 0.015
    fine_kernel: float = 0.008
    fine_iterations: int = 8
    tolerance: float = 1e-5
    fitness_min: float = 0.5
    rmse_max: float = 0.006
    min_inliers: int = 300
    min_coverage: float = 0.15
    min_eigenvalue: float = 0.002
    min_points: int = 100
    lost_after: int = 3
    global_retry_period: float = 0.5
    ransac_iterations: int = 60000
    ransac_trials: int = 4
    prior_rotation_max_deg: float = 45.0
    predict: bool = True
    velocity_window: int = 4
    seed: int = 0
    method: str = "fast"


#: The valid VisionConfig.renderer names: the project renders depth images with Drake's VTK
#: engine only, registered under this name.
RENDERERS: tuple[str, ...] = ("vtk_vision",)


@dataclass
class VisionConfig:
    """Camera network + workpiece pose estimator.

    rate_hz: camera frame rate (Kinect v2: 30 Hz); the estimator runs at the same rate on the
        previous frame, so its output lags the images by one frame (as a real pipeline).
    cameras: explicit cameras; empty = `ring` layout.
    renderer: name of the SceneGraph render engine the cameras use, one of RENDERERS: the VTK
        engine that the camera network (or, with pipeline = "process", the vision worker) adds
        to the SceneGraph under this name if missing (hrc_drake/perception/camera_network.py).
    work_volume_center / half_extent: the crop box in world (empty centre = ring centre).
        Default: z from 0.05 to 0.55 m (above the floor and the stand's rails, below the table
        top) and ±1.0 m around the stand in x, y (the panel relocated by ±0.3 m and ±0.8 rad of
        yaw stays inside).
    stale_time: the estimate is "stale" when its image is older than this (s): the cell
        decelerates to a stop (chosen: 0.2 s = 6 frames).
    extrapolate: output X_WO extrapolated to the current time with the estimated velocity
        (latency compensation); off by default (the held estimate is what was measured).
    perception_proxies: render the plant's spheres, capsules, cylinders with `proxy_segments`
        facets in the perception role (hrc_drake/perception/perception_proxies.py): 5× cheaper
        depth images of a capsule robot, silhouettes within 0.5 mm; contact and Meshcat untouched.
    workpiece_render_triangles: the cameras render the workpiece's own perception mesh decimated
        to this many triangles (0 = as is). The door panel (27 000 triangles) at 5000 deviates by
        ≤ 0.11 mm (mean 0.04 mm) from the full mesh, far below the depth noise, and renders ~5 ms
        faster per camera; the estimator still registers against the full mesh.
    calibration: how the believed camera poses are obtained before the run (none: the true
        poses moved by calibration_error; robot: the calibration with the arm; file: a file of
        `hrc-drake calibrate`) and refined during it (CameraCalibrationConfig).
    nominal_pose: [x y z roll pitch yaw] of the workpiece used only to choose the model's
        visible faces and as the X_WO output before the first acquisition; empty = the
        workpiece body's pose in the plant's default context.
    pipeline: where rendering, cloud building and ICP run. "inline": RgbdSensors + CameraNetwork
        + WorkpiecePoseEstimator in the diagram (one thread). "process": one VisionPipeline
        system; at each camera instant it sends the poses of the perception geometry to a
        worker process that renders, builds the cloud and registers it while the simulation
        runs on, and takes the result at the next camera instant (the same one-frame delay and
        the same numbers as "inline", computed on the other core; hrc_drake/systems/
        vision_worker.py).
    """

    rate_hz: float = 30.0
    cameras: list[CameraConfig] = field(default_factory=list)
    ring: CameraRingConfig = field(default_factory=CameraRingConfig)
    depth_camera: DepthCameraConfig = field(default_factory=DepthCameraConfig)
    renderer: str = "vtk_vision"
    noise: DepthNoiseConfig = field(default_factory=DepthNoiseConfig)
    calibration_error: CalibrationErrorConfig = field(default_factory=CalibrationErrorConfig)
    calibration: CameraCalibrationConfig = field(default_factory=CameraCalibrationConfig)
    work_volume_center: list[float] = field(default_factory=lambda: [0.75, 0.0, 0.30])
    work_volume_half_extent: list[float] = field(default_factory=lambda: [1.0, 1.0, 0.25])
    registration: RegistrationConfig = field(default_factory=RegistrationConfig)
    stale_time: float = 0.2
    extrapolate: bool = False
    nominal_pose: list[float] = field(default_factory=list)
    faults: list[CameraFaultConfig] = field(default_factory=list)
    perception_proxies: bool = True
    proxy_segments: int = 32
    workpiece_render_triangles: int = 5000
    pipeline: str = "inline"

    # ------------------------------------------------------------------ derived
    @property
    def period(self) -> float:
        return 1.0 / self.rate_hz

    def camera_list(self) -> list[CameraConfig]:
        """The cameras (explicit, or generated on the ring as cam0, cam1, ...)."""
        if self.cameras:
            return list(self.cameras)
        c = np.asarray(self.ring.center, float)
        out = []
        for i, a in enumerate(np.deg2rad(np.asarray(self.ring.azimuths_deg, float))):
            p = c + np.array([self.ring.radius * math.cos(a), self.ring.radius * math.sin(a), self.ring.height])
            out.append(CameraConfig(name=f"cam{i}", position=p.tolist(), target=c.tolist()))
        return out

    def work_volume(self) -> tuple[np.ndarray, np.ndarray]:
        c = np.asarray(self.work_volume_center or self.ring.center, float)
        h = np.asarray(self.work_volume_half_extent, float)
        return c - h, c + h

    # --------------------------------------------------------------- validation
    def validate_rate(self, prefix: str = "vision") -> None:
        """Raises ConfigError("<prefix>.rate_hz: ...") unless the rate is in (0, 1000] Hz: to be
        called before `period` is used."""
        if not (math.isfinite(self.rate_hz) and 0.0 < self.rate_hz <= 1000.0):
            raise ConfigError(f"{prefix}.rate_hz: must be in (0, 1000] Hz (got {self.rate_hz})")

    def validate(self, prefix: str = "vision") -> None:
        """Raises ConfigError("<prefix>.<key>: ...") for the first invalid value. The rate and
        the ring are checked before anything is derived from them (period, camera_list)."""
        def finite_vec(name: str, v, n: int) -> None:
            if len(v) != n or not np.all(np.isfinite(np.asarray(v, float))):
                raise ConfigError(f"{prefix}.{name}: expected {n} finite numbers (got {v})")

        def positive(name: str, v) -> None:
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{prefix}.{name}: must be finite and > 0 (got {v})")

        def nonnegative(name: str, v) -> None:
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"{prefix}.{name}: must be finite and >= 0 (got {v})")

        def integer_at_least(name: str, v, lim: int) -> None:
            if isinstance(v, bool) or not isinstance(v, int) or v < lim:
                raise ConfigError(f"{prefix}.{name}: an integer >= {lim} (got {v!r})")

        def seed(name: str, v) -> None:
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ConfigError(f"{prefix}.{name}: a random seed, an integer >= 0 (got {v!r})")

        self.validate_rate(prefix)
        require_choice(f"{prefix}.renderer", self.renderer, RENDERERS)
        if not self.cameras:
            finite_vec("ring.center", self.ring.center, 3)
            positive("ring.radius", self.ring.radius)
            if not math.isfinite(self.ring.height):
                raise ConfigError(f"{prefix}.ring.height: must be finite (got {self.ring.height})")
            if not np.all(np.isfinite(np.asarray(self.ring.azimuths_deg, float))):
                raise ConfigError(f"{prefix}.ring.azimuths_deg: must be finite (got {self.ring.azimuths_deg})")
        cams = self.camera_list()
        if not cams:
            raise ConfigError(f"{prefix}.cameras: at least one camera (cameras or ring.azimuths_deg)")
        names = [c.name for c in cams]
        if len(set(names)) != len(names) or "all" in names:
            raise ConfigError(f"{prefix}.cameras: names must be unique and not 'all' (got {names})")
        for i, c in enumerate(cams):
            finite_vec(f"cameras[{i}].position", c.position, 3)
            finite_vec(f"cameras[{i}].target", c.target, 3)
            d = np.asarray(c.target, float) - np.asarray(c.position, float)
            if np.linalg.norm(d) < 1e-6:
                raise ConfigError(f"{prefix}.cameras[{i}]: target equals position")
            if np.linalg.norm(np.cross(d / np.linalg.norm(d), [0, 0, 1])) < 1e-3:
                raise ConfigError(f"{prefix}.cameras[{i}] ({c.name}): optical axis vertical; tilt it slightly")
        dc = self.depth_camera
        for name in ("width", "height"):
            if getattr(dc, name) < 8:
                raise ConfigError(f"{prefix}.depth_camera.{name}: at least 8 px (got {getattr(dc, name)})")
        positive("depth_camera.fx", dc.fx)
        positive("depth_camera.fy", dc.fy)
        positive("depth_camera.z_min", dc.z_min)
        if not (math.isfinite(dc.z_max) and dc.z_max > dc.z_min):
            raise ConfigError(f"{prefix}.depth_camera.z_max: must be finite and > z_min = {dc.z_min} m "
                              f"(got {dc.z_max})")
        if dc.pixel_stride < 1:
            raise ConfigError(f"{prefix}.depth_camera.pixel_stride: must be >= 1 (got {dc.pixel_stride})")
        self.noise.validate(f"{prefix}.noise")
        ce = self.calibration_error
        nonnegative("calibration_error.position_std", ce.position_std)
        nonnegative("calibration_error.rotation_std_deg", ce.rotation_std_deg)
        seed("calibration_error.seed", ce.seed)
        cal = self.calibration
        if cal.mode not in CALIBRATION_MODES:
            raise ConfigError(f"{prefix}.calibration.mode: one of {', '.join(CALIBRATION_MODES)} (got {cal.mode!r})")
        if cal.mode == "file" and not cal.file:
            raise ConfigError(f"{prefix}.calibration.file: mode 'file' needs the extrinsics file "
                              f"(written by hrc-drake calibrate)")
        if cal.file and cal.mode != "file":
            raise ConfigError(f"{prefix}.calibration.file: given, but calibration.mode is {cal.mode!r}: set "
                              f"calibration.mode=file to use it")
        if cal.mode == "file" and not Path(cal.file).is_file():
            raise ConfigError(f"{prefix}.calibration.file: no such file {cal.file!r} (write one with "
                              f"hrc-drake calibrate)")
        for name, lim in (("poses", 2), ("candidates", 2), ("max_points", 100)):
            integer_at_least(f"calibration.{name}", getattr(cal, name), lim)
        if cal.candidates < cal.poses:
            raise ConfigError(f"{prefix}.calibration.candidates: at least calibration.poses = {cal.poses} "
                              f"(got {cal.candidates})")
        positive("calibration.spread", cal.spread)
        if not (math.isfinite(cal.spread) and cal.spread <= math.pi):
            raise ConfigError(f"{prefix}.calibration.spread: at most pi rad (got {cal.spread})")
        positive("calibration.clearance", cal.clearance)
        seed("calibration.seed", cal.seed)
        rf = cal.refine
        for name in ("period", "bump_threshold", "settle_threshold", "drop_after", "max_correction",
                     "max_rotation_deg"):
            positive(f"calibration.refine.{name}", getattr(rf, name))
        if not (math.isfinite(rf.gain) and 0.0 < rf.gain <= 1.0):
            raise ConfigError(f"{prefix}.calibration.refine.gain: in (0, 1] (got {rf.gain})")
        if rf.settle_threshold >= rf.bump_threshold:
            raise ConfigError(f"{prefix}.calibration.refine.settle_threshold: must be < bump_threshold = "
                              f"{rf.bump_threshold} m (got {rf.settle_threshold})")
        for name, lim in (("bump_frames", 1), ("max_points", 50), ("min_inliers", 10)):
            integer_at_least(f"calibration.refine.{name}", getattr(rf, name), lim)
        if not (math.isfinite(rf.min_eigenvalue) and 0.0 <= rf.min_eigenvalue <= 1.0):
            raise ConfigError(f"{prefix}.calibration.refine.min_eigenvalue: in [0, 1] (got {rf.min_eigenvalue})")
        if self.work_volume_center:
            finite_vec("work_volume_center", self.work_volume_center, 3)
        finite_vec("work_volume_half_extent", self.work_volume_half_extent, 3)
        if min(self.work_volume_half_extent) <= 0:
            raise ConfigError(f"{prefix}.work_volume_half_extent: must be > 0 (got {self.work_volume_half_extent})")
        r = self.registration
        for name in ("voxel", "grid_spacing", "grid_margin", "global_voxel", "coarse_gate", "coarse_kernel",
                     "fine_gate", "fine_kernel", "rmse_max", "tolerance"):
            v = getattr(r, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{prefix}.registration.{name}: must be > 0 (got {v})")
        if r.fine_gate > r.grid_margin or r.coarse_gate > r.grid_margin:
            raise ConfigError(f"{prefix}.registration.coarse_gate/fine_gate: must not exceed grid_margin "
                              f"({r.grid_margin}); the grid has no correspondences beyond it")
        for name in ("fitness_min", "min_coverage", "min_eigenvalue"):
            if not (0.0 <= getattr(r, name) <= 1.0):
                raise ConfigError(f"{prefix}.registration.{name}: in [0, 1] (got {getattr(r, name)})")
        for name in ("coarse_iterations", "fine_iterations", "min_inliers", "min_points", "lost_after",
                     "ransac_iterations", "ransac_trials", "velocity_window"):
            lim = {"coarse_iterations": 0, "velocity_window": 2}.get(name, 1)
            if getattr(r, name) < lim:
                raise ConfigError(f"{prefix}.registration.{name}: must be >= {lim} (got {getattr(r, name)})")
        nonnegative("registration.global_retry_period", r.global_retry_period)
        if not (math.isfinite(r.prior_rotation_max_deg) and 0.0 < r.prior_rotation_max_deg <= 180.0):
            raise ConfigError(f"{prefix}.registration.prior_rotation_max_deg: in (0, 180] (got {r.prior_rotation_max_deg})")
        seed("registration.seed", r.seed)
        if not (math.isfinite(self.stale_time) and self.stale_time >= self.period):
            raise ConfigError(f"{prefix}.stale_time: must be finite and >= one camera period "
                              f"({self.period:.4f} s; got {self.stale_time})")
        if self.nominal_pose:
            finite_vec("nominal_pose", self.nominal_pose, 6)
        if self.workpiece_render_triangles < 0:
            raise ConfigError(f"{prefix}.workpiece_render_triangles: >= 0 (got {self.workpiece_render_triangles})")
        if self.pipeline not in ("inline", "process"):
            raise ConfigError(f"{prefix}.pipeline: 'inline' or 'process' (got {self.pipeline!r})")
        if r.method not in ("fast", "open3d"):
            raise ConfigError(f"{prefix}.registration.method: 'fast' or 'open3d' (got {r.method!r})")
        if self.proxy_segments < 8:
            raise ConfigError(f"{prefix}.proxy_segments: at least 8 (got {self.proxy_segments})")
        for i, f in enumerate(self.faults):
            if f.camera != "all" and f.camera not in names:
                raise ConfigError(f"{prefix}.faults[{i}].camera: unknown camera {f.camera!r} (cameras: {names})")
            if f.kind not in CAMERA_FAULT_KINDS:
                raise ConfigError(f"{prefix}.faults[{i}].kind: one of {', '.join(CAMERA_FAULT_KINDS)} "
                                  f"(got {f.kind!r})")
            if f.kind == "worker_kill":
                if not math.isfinite(f.t_start):
                    raise ConfigError(f"{prefix}.faults[{i}].t_start: must be finite (got {f.t_start})")
                if self.pipeline != "process":
                    raise ConfigError(f"{prefix}.faults[{i}].kind: 'worker_kill' needs pipeline = 'process' "
                                      f"(got {self.pipeline!r}: there is no worker process)")
                continue
            if f.kind == "bump":
                if not math.isfinite(f.t_start):
                    raise ConfigError(f"{prefix}.faults[{i}].t_start: must be finite (got {f.t_start})")
                finite_vec(f"faults[{i}].rotation_deg", f.rotation_deg, 3)
                finite_vec(f"faults[{i}].translation", f.translation, 3)
                continue
            if not (math.isfinite(f.t_start) and f.t_end >= f.t_start):
                raise ConfigError(f"{prefix}.faults[{i}]: need finite t_start <= t_end")
            if f.kind == "mask":
                r = list(f.region)
                if len(r) != 4 or not (0 <= r[0] < r[2] <= 1 and 0 <= r[1] < r[3] <= 1):
                    raise ConfigError(f"{prefix}.faults[{i}].region: [u0, v0, u1, v1] with 0 <= u0 < u1 <= 1, "
                                      f"0 <= v0 < v1 <= 1 (got {f.region})")
