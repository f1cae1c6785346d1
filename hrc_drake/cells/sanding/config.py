"""Typed parameters of the sanding cell (000_a0458bdf489b65e5.txt); defaults = the paper's §5.2.

Loaded from diagrams/sanding_cell.yaml with pydrake.common.yaml.yaml_load_typed (unknown keys
rejected). Every value that 000 does not give is marked "not in 000" with the reason for the
choice. Frames: W = world (robot base on the floor, z up); O = workpiece frame of the door panel
(hrc_drake/workpieces/door_panel.py: origin at the skin crown, z = outward skin normal, x along the
door length, y towards the window); the boundary superellipsoid is expressed in O (000 fn. 3).
"""


import math
from dataclasses import dataclass, field

import numpy as np

from hrc_drake.control.one_side import ACTIVATIONS
from hrc_drake.cells.common.arm_config import ArmConfig
from hrc_drake.config import (ConfigError, require_choice, require_finite, require_nonnegative, require_positive,
                              require_vector)
from hrc_drake.control.superellipsoid import superellipsoid_sigma
from hrc_drake.control.switching import SwitchingConfig
from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensorConfig
from hrc_drake.systems.operator.hand_model import HandParameters, OperatorConfig, OperatorScript
from hrc_drake.cells.sanding.pose_sources import POSE_SOURCES
from hrc_drake.perception.vision_config import CAMERA_FAULT_KINDS, CameraFaultConfig
from hrc_drake.perception.vision_config import VisionConfig as CameraVisionConfig
from hrc_drake.systems.references.workpiece_stand import RelocationScript


@dataclass
class Level1Config:
    """Approach and boundary constraints, 000 §3.2, Eqs 10-18; §5.2 ii)."""

    eps_d: float = 0.002     # m
    K_d1: float = 2.5        # s
    K_b1: float = 1.6        # s
    u1_plus: float = 0.65
    m: float = 4.0
    W: float = 0.2           # m, semi-axis along O x (Eq 13 makes W, H, M half-lengths)
    H: float = 0.25          # m, semi-axis along O y
    M: float = 0.35          # m, semi-axis along O z
    #: Centre of the superellipsoid in O (m). Not in 000: chosen so that the allowed region covers
    #: a reachable 0.4 x 0.5 m patch of the skin below the window (it contains the crease line at
    #: y = -0.08 but neither the window opening, y >= 0.14, nor the handle pocket at x = 0.28),
    #: from 0.30 m below the crown (under the skin everywhere in the patch, so only the approach
    #: constraint acts near the surface) to 0.40 m above it.
    center: list[float] = field(default_factory=lambda: [-0.15, -0.12, 0.05])
    #: How the one-side rows of Eq 17 switch on (hrc_drake/control/one_side.py):
    #: "predictive" (default, not in 000): a row is active when the constraint would be violated
    #: at the next tick under the command of all levels, and then holds φ at 0; "paper": 000
    #: Eq 17 exactly, a row is active when φ > 0 at the current tick, with b = −u1⁺.
    activation: str = "predictive"
    #: Switching of the one-side rows (001_920554ab7f6b80e6.txt §7.4; not in 000): "sign" = pos
    #: of 000 Eq 17 (the paper's law); a chattering-free variant replaces pos(φ) (made one-side,
    #: hrc_drake/levels/approach_and_boundary.py).
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)
    #: Take ḋ and σ̇_b relative to the moving workpiece (not in 000, whose Eqs 11 and 14 assume it
    #: still; hrc_drake/systems/signals/pose_velocity.py): the workpiece's velocity is the
    #: backward difference of the pose the controller reads, clipped to these limits (a person or
    #: the stand moving a door; a re-acquired estimate jumps faster). false: 000 Eqs 11, 14.
    moving_workpiece: bool = True
    workpiece_speed_max: float = 0.15      # m/s, of the workpiece origin
    workpiece_turn_rate_max: float = 0.5   # rad/s
    #: predictive only: a violated row (φ > 0) is brought back at least as fast as a tool
    #: acceleration of this much (m/s²) reduces it, not only at 000's u1⁺ (not in 000: a door that
    #: speeds up under a held tool violates the row faster than u1⁺ removes it;
    #: hrc_drake/levels/approach_and_boundary.py next_tick_rows). 0: u1⁺ alone.
    follow_acceleration: float = 1.0


@dataclass
class Level2Config:
    """Orientation control, 000 §3.3, Eq 19; §5.2 iii)."""

    K_p2: float = 1.5
    K_d2: float = 1.8
    u2_plus: float = 0.01
    #: Switching of Eq 19 (001_920554ab7f6b80e6.txt §7.4; not in 000): "sign" = Eq 19.
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)


@dataclass
class Level3Config:
    """Modes of operation, 000 §3.4, Eqs 20-23; §5.2 iv). M3 = 10 I, C3 = 70 I (scalars here)."""

    M3: float = 10.0
    C3: float = 70.0
    F_th: float = 1.0
    u3m_plus: float = 0.01
    u3a_plus: float = 0.01
    K_p3: float = 2.0
    K_d3: float = 4.2
    #: Switching of Eqs 22 and 23 (001_920554ab7f6b80e6.txt §7.4; not in 000): "sign" = the
    #: paper's laws.
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)


@dataclass
class AutomaticConfig:
    """Automatic operation, 000 §3.4.2. None of these values is given by 000.

    enabled: false = experiments 1-2 ("only the manual operation was considered", §5.3): in
        automatic mode the position reference is the tool position latched when the mode starts.
    points: pre-established surface points in O (m). Default: the two points of experiment 3
        ("two pre-established points ... were cyclically used"), on the skin inside the boundary,
        one on each side of the crease line.
    normals: outward normals in O, one per point; empty = computed from the panel mesh.
    approach_distance: stage-1 point at this distance from the surface point (m).
    fast_speed, slow_speed: peak speeds of stage 1 and of stages 2/4 (m/s).
    dwell_time: stage 3 duration (s).
    reach_distance: stages 2-3 wait, after their motion, until the tool point (the rigid tip) is
        within this distance of the surface point before the dwell starts (m; 0 = time based,
        as before; must exceed level1.eps_d, where Level 1 stops the tool). Default 5 mm: the
        disc (protruding 10 mm, models/tools/sanding_tool.sdf) is then pressed >= 5 mm.
    reach_timeout: the longest such wait (s); then the dwell starts anyway.
    """

    enabled: bool = True
    points: list[list[float]] = field(default_factory=lambda: [[-0.22, -0.02, -0.00616],
                                                               [-0.08, -0.22, -0.03104]])
    normals: list[list[float]] = field(default_factory=list)
    approach_distance: float = 0.08
    fast_speed: float = 0.10
    slow_speed: float = 0.02
    dwell_time: float = 5.0
    reach_distance: float = 0.005
    reach_timeout: float = 10.0


@dataclass
class SolverConfig:
    sv_threshold: float = 1e-6   # 000 §2.3 "a threshold can be used"; value not in 000


def kr6_arm() -> ArmConfig:
    """The KR6 R900 sixx on the floor at the world origin (000 §5.1) and its joint servo.

    q0: tool point at W (0.60, 0, 0.52), tool z down, 0.25 m above the panel skin.
    kp, kd: not in 000: the stiffness of an industrial position servo (2e5 N m/rad on the main
        axes, 1e4-2e4 on the wrist; a 50 N push on the tool deflects it by ~0.1 mm), critically
        damped about the diagonal joint inertia at the working configuration. Every joint's
        bandwidth is then far above the SMC frequency f_SMC = 1/(2 T_s) = 50 Hz, as 000 §4.2
        (1st guideline) requires; SAP integrates the PD implicitly, so the stiff wrist gains are
        stable at plant_dt.
    qdd_max 50 rad/s², hold_decel 5 rad/s²: not in 000.
    R_WN = Rx(π) (tool z down).
    """
    return ArmConfig(q0=[0.0, -1.1709, 1.5903, 0.0, 1.1513, 3.1416],
                     kp=[2.0e5, 2.0e5, 1.0e5, 2.0e4, 2.0e4, 1.0e4],
                     kd=[1.4e3, 1.9e3, 5.7e2, 42.0, 30.0, 4.2],
                     qdd_max=50.0, hold_decel=5.0, R_WN_rpy=[math.pi, 0.0, 0.0])


@dataclass
class WorkpieceConfig:
    """Door panel placement. Not in 000 (a car door on a stand, Fig. 3).

    stand_xyz_yaw: pose of the stand's floor frame S in W [x y z yaw] (m, rad).
    X_mount_O_xyz_rpy: pose of the panel frame O on the stand's mount frame.
    stand_kp, stand_kd: PD gains of the stand joints x, y, z (N/m, N s/m) and yaw (N m/rad,
        N m s/rad): stiff enough that the hand and the pad do not move the panel noticeably.
    proximity_normal: "smooth" or "geometric" (hrc_drake/systems/sensors/surface_proximity.py).
    """

    stand_xyz_yaw: list[float] = field(default_factory=lambda: [0.75, 0.0, 0.0, 0.0])
    X_mount_O_xyz_rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.08, 0.0, 0.0, 0.0])
    stand_kp: list[float] = field(default_factory=lambda: [2.0e5, 2.0e5, 2.0e5, 2.0e4])
    stand_kd: list[float] = field(default_factory=lambda: [4.0e3, 4.0e3, 4.0e3, 4.0e2])
    proximity_normal: str = "smooth"

    def validate(self, prefix: str = "workpiece") -> None:
        """Raises ConfigError("<prefix>.<key>: ...") for the first invalid value (also called
        before the start pose is derived from the placement, SandingExperiment.derive)."""
        require_vector(f"{prefix}.stand_xyz_yaw", self.stand_xyz_yaw, 4)
        require_vector(f"{prefix}.X_mount_O_xyz_rpy", self.X_mount_O_xyz_rpy, 6)
        for k in ("stand_kp", "stand_kd"):
            v = require_vector(f"{prefix}.{k}", getattr(self, k), 4)
            if np.any(v < 0):
                raise ConfigError(f"{prefix}.{k}: gains must be >= 0 (got {getattr(self, k)})")
        if self.proximity_normal not in ("smooth", "geometric"):
            raise ConfigError(f"{prefix}.proximity_normal: must be 'smooth' or 'geometric' "
                              f"(got {self.proximity_normal!r})")


@dataclass
class OperatorHandConfig:
    """What the cameras see of the operator (vision.mode = cameras; nothing in 000): while a hand
    segment of the operator script holds the tool, a hand (box) on the tool's grip and a forearm
    (capsule) towards where the operator stands, in the perception role only, so that the
    operator occludes the panel as the robot arm does (000 §1.3.2). Sizes of an adult hand and
    forearm (m); forearm_direction_W: from the grip towards the elbow, in world (default: the
    operator stands on the −y side of the panel, elbow raised)."""

    enabled: bool = True
    hand_size: list[float] = field(default_factory=lambda: [0.10, 0.09, 0.045])
    forearm_radius: float = 0.04
    forearm_length: float = 0.28
    forearm_direction_W: list[float] = field(default_factory=lambda: [0.0, -0.8, 0.6])


def sanding_cameras() -> CameraVisionConfig:
    """The camera network of the sanding cell: hrc_drake/perception/vision_config.py defaults, except
    - ring.azimuths_deg = [0, 135, -135] (not in 000; 000 Fig. 3 shows three cameras around the
      door): one camera facing the robot across the door, two in the corners behind the robot
      at ±135°. Measured in the cell (hrc_drake/benchmarks/vision.py): with ±100° the side table
      hides most of the door from the +100° camera (2000 points against 5500-7700) and, with the
      +x camera blocked, sliding along the door length is barely observable (smallest normalised
      information eigenvalue 0.003, 1-σ 0.43 mm); with ±135° every camera sees 5500-8400 points
      and the eigenvalue stays >= 0.034 with any one camera blocked (1-σ <= 0.11 mm);
    - pipeline = "process": rendering, cloud and ICP on the machine's second core
      (hrc_drake/perception/vision_worker.py), same numbers as "inline";
    - depth images rendered at 256 × 212 px (f = 182.75 px: the Kinect v2 field of view, its
      depth pixels binned 2 × 2) with pixel_stride 1: the same rays, hence the same cloud
      density (~12 500 merged points), as 512 × 424 with stride 2, but 4× fewer pixels to
      rasterise: the three renders take ~17 instead of ~28 ms (software OpenGL, one thread);
      static error max 0.22 mm against 0.20 mm;
    - proxy_segments 16 (robot and tool silhouettes within 2.3 mm; ~2 ms less) and
      workpiece_render_triangles 3000 (the rendered panel deviates from the full mesh by 0.08 mm
      on average, 0.35 mm at most, far below the 2-3 mm depth noise; ~2 ms less);
    - extrapolate = true: X_WO is the last estimate moved to the current time with the track's
      velocity (latency compensation). During the boundary experiment's relocation (7.8 cm and
      0.15 rad in 5 s) the held estimate lags the door by up to 2.0 mm, the extrapolated one by
      0.43 mm at most; static error max 0.32 mm instead of 0.22 mm;
    - cameras mounted as a real cell mounts them: the cell's belief of every camera's pose is
      off by calibration_error (0.1° and 2 mm per axis, seeded; 000 §5.1 does not say how its
      Kinects were calibrated), and the calibration with the robot runs before the experiment
      (calibration.mode = "robot", hrc_drake/perception/camera_calibration.py), with the online
      refinement during it (calibration.refine.enabled) that re-estimates a bumped camera.
      Without the calibration that error puts the estimate ~5 mm off (sanding-approach, seed 4:
      5.2-5.6 mm); with it, 0.2-0.5 mm."""
    c = CameraVisionConfig(pipeline="process", extrapolate=True, proxy_segments=16,
                           workpiece_render_triangles=3000)
    c.calibration_error.rotation_std_deg, c.calibration_error.position_std = 0.1, 0.002
    c.calibration.mode = "robot"
    c.calibration.refine.enabled = True
    c.ring.azimuths_deg = [0.0, 135.0, -135.0]
    c.depth_camera.width, c.depth_camera.height = 256, 212
    c.depth_camera.fx = c.depth_camera.fy = 182.75
    c.depth_camera.pixel_stride = 1
    return c


@dataclass
class VisionConfig:
    """Where X_WO comes from (hrc_drake/cells/sanding/cell.py POSE_SOURCES).

    mode: "ground_truth": the panel body pose from the plant; "cameras": the camera network of
        000 §1.3.2, §2.1, §5.1 (three Kinect-like RGB-D cameras, eye-to-hand, ICP against the
        panel model; hrc_drake/cells/sanding/camera_pose_source.py). The dataclass default is the ground
        truth (fast, exact: unit tests of the controller); diagrams/sanding_cell.yaml selects
        the cameras for the experiments.
    cameras: the camera network and estimator (hrc_drake/perception/vision_config.py).
    stale_stop_time: seconds without a usable estimate (all cameras blocked, registration
        rejected) after which the estimate is stale and Level 1 outputs its holding equation
        (the tool decelerates to a stop and waits until the estimate is usable again). It is the
        estimator's stale_time (vision.cameras.stale_time is replaced by it). Not in 000;
        chosen 0.2 s = 6 camera frames.
    operator_hand: the operator's hand and forearm as seen by the cameras.
    pose_smoothing: time constant (s) of each of the two first-order filters between the pose
        source and the controllers (hrc_drake/systems/signals/pose_smoother.py; 0 = none). Not in 000:
        the camera estimate changes in 30 Hz steps whose backward differences would jerk the
        tool; 0.05 s lags a moving door by 0.1 s.
    pose_lead_baseline: the filters are fed the pose moved ahead by their own ramp lag along its
        velocity over this baseline (s), so that a moving door is not held 0.1 s behind (5 mm at
        5 cm/s, a position error of every constraint); 0 = no lead (the lag stays). Not in 000.
        0.1 s = 3 camera frames (pose_smoother.py).
    """

    mode: str = "ground_truth"
    cameras: CameraVisionConfig = field(default_factory=sanding_cameras)
    stale_stop_time: float = 0.2
    operator_hand: OperatorHandConfig = field(default_factory=OperatorHandConfig)
    pose_smoothing: float = 0.05
    pose_lead_baseline: float = 0.1


@dataclass
class FaultsConfig:
    """Fault injection (project robustness tests; nothing in 000).

    force_nan: [[t_start, t_end], ...] intervals where the guidance sensor outputs NaN.
    force_freeze: intervals where it freezes (detected by the stale-reading guard, stale_repeats).
    cameras: camera faults (vision.mode = cameras): {camera: cam0 | cam1 | cam2 | all,
        t_start, t_end, kind: block | mask | worker_kill | bump, region: [u0, v0, u1, v1],
        rotation_deg, translation} (CameraFaultConfig; worker_kill: the vision worker process
        is killed at t_start, vision.cameras.pipeline = process; bump: the camera is knocked
        on its mount at t_start, turned by rotation_deg and shifted by translation in its own
        frame);
        added to vision.cameras.faults.
    """

    force_nan: list[list[float]] = field(default_factory=list)
    force_freeze: list[list[float]] = field(default_factory=list)
    cameras: list[CameraFaultConfig] = field(default_factory=list)
    #: the guidance reading's stale-reading guard (hrc_drake/systems/sensors/stale_reading_guard.py,
    #: as the guided and bimanual cells' sensors): a reading bit-identical for more than
    #: stale_repeats controller ticks is lost (NaN: Level 3 holds). The sensor samples twice per
    #: tick (5 ms, T_s = 10 ms), so a live reading never repeats; a frozen one does.
    stale_repeats: int = 1


@dataclass
class VisualizationConfig:
    """Meshcat overlays update period (s, >= T_s) and recording frame rate (fps)."""

    overlay_period: float = 0.05
    recording_fps: float = 20.0


@dataclass
class SandingCellConfig:
    """The sanding cell of 000 (KR6, guidance sensor, sander, car-door panel on a stand)."""

    T_s: float = 0.01          # s, 000 §5.2 i)
    #: s, not in 000: the MultibodyPlant step (SAP). 2 ms: SAP integrates the joint PD and the
    #: hydroelastic pad contact implicitly, and the three sanding experiments give the same
    #: checks and metrics as at 1 ms (boundary σ_b max 0.0501 against 0.0491, approach rest
    #: distance 3.59 against 3.60 mm, manual-auto point distance 9.2 against 8.0 mm, joint tracking
    #: error max 0.3 mrad both) at 1.3-1.5x the speed, which puts the vision-on experiments above
    #: real time on a 2-core machine (README, "Vision").
    plant_dt: float = 0.002
    level1: Level1Config = field(default_factory=Level1Config)
    level2: Level2Config = field(default_factory=Level2Config)
    level3: Level3Config = field(default_factory=Level3Config)
    automatic: AutomaticConfig = field(default_factory=AutomaticConfig)
    solver: SolverConfig = field(default_factory=SolverConfig)
    robot: ArmConfig = field(default_factory=kr6_arm)
    guidance_sensor: ForceTorqueSensorConfig = field(default_factory=ForceTorqueSensorConfig)
    workpiece: WorkpieceConfig = field(default_factory=WorkpieceConfig)
    hand: HandParameters = field(default_factory=HandParameters)
    #: The scripted operator of the experiments (placed weight, push and speed scales).
    operator: OperatorConfig = field(default_factory=OperatorConfig)
    vision: VisionConfig = field(default_factory=VisionConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)
    visualization: VisualizationConfig = field(default_factory=VisualizationConfig)

    def validate(self) -> None:
        """Raises ConfigError("dotted.key: message") for the first invalid value."""
        require_positive("T_s", self.T_s)
        require_positive("plant_dt", self.plant_dt)
        if self.plant_dt > self.T_s + 1e-12:
            raise ConfigError(f"plant_dt: must be <= T_s (got {self.plant_dt} > {self.T_s})")
        ratio = self.T_s / self.plant_dt
        if abs(ratio - round(ratio)) > 1e-6:
            raise ConfigError(f"T_s: must be a multiple of plant_dt (got {self.T_s} / {self.plant_dt})")

        l1 = self.level1
        require_positive("level1.eps_d", l1.eps_d)
        for k in ("K_d1", "K_b1", "u1_plus"):
            require_nonnegative(f"level1.{k}", getattr(l1, k))
        for k in ("W", "H", "M"):
            require_positive(f"level1.{k}", getattr(l1, k))
        require_finite("level1.m", l1.m)
        if not l1.m > 1.0:
            raise ConfigError(f"level1.m: must be > 1 (got {l1.m})")
        require_vector("level1.center", l1.center, 3)
        if not isinstance(l1.moving_workpiece, bool):
            raise ConfigError(f"level1.moving_workpiece: must be true or false (got {l1.moving_workpiece!r})")
        require_positive("level1.workpiece_speed_max", l1.workpiece_speed_max)
        require_positive("level1.workpiece_turn_rate_max", l1.workpiece_turn_rate_max)
        require_nonnegative("level1.follow_acceleration", l1.follow_acceleration)
        require_choice("level1.activation", l1.activation, ACTIVATIONS)

        l2 = self.level2
        for k in ("K_p2", "K_d2", "u2_plus"):
            require_nonnegative(f"level2.{k}", getattr(l2, k))
        if l2.K_d2 == 0.0 and l2.K_p2 != 0.0:
            raise ConfigError("level2.K_d2: must be > 0 when K_p2 > 0 (Eq 19 divides by it)")

        l3 = self.level3
        require_positive("level3.M3", l3.M3)
        for k in ("C3", "F_th", "u3m_plus", "u3a_plus", "K_p3", "K_d3"):
            require_nonnegative(f"level3.{k}", getattr(l3, k))
        if l3.K_d3 == 0.0 and l3.K_p3 != 0.0:
            raise ConfigError("level3.K_d3: must be > 0 when K_p3 > 0 (Eq 23 divides by it)")
        for key in ("level1", "level2", "level3"):
            try:
                getattr(self, key).switching.validate(f"{key}.switching")
            except ValueError as e:
                raise ConfigError(str(e)) from e

        a = self.automatic
        require_nonnegative("automatic.approach_distance", a.approach_distance)
        require_positive("automatic.fast_speed", a.fast_speed)
        require_positive("automatic.slow_speed", a.slow_speed)
        require_nonnegative("automatic.dwell_time", a.dwell_time)
        require_nonnegative("automatic.reach_distance", a.reach_distance)
        require_nonnegative("automatic.reach_timeout", a.reach_timeout)
        if 0.0 < a.reach_distance <= l1.eps_d:
            raise ConfigError(f"automatic.reach_distance: must exceed level1.eps_d = {l1.eps_d} "
                              f"(Level 1 stops the tool there; got {a.reach_distance}; 0 = time based)")
        if a.enabled and not a.points:
            raise ConfigError("automatic.points: at least one point is needed when automatic.enabled")
        for i, p in enumerate(a.points):
            require_vector(f"automatic.points[{i}]", p, 3)
        if a.normals and len(a.normals) != len(a.points):
            raise ConfigError(f"automatic.normals: need one normal per point ({len(a.points)}), "
                              f"got {len(a.normals)}")
        for i, nrm in enumerate(a.normals):
            v = require_vector(f"automatic.normals[{i}]", nrm, 3)
            if np.linalg.norm(v) < 1e-9:
                raise ConfigError(f"automatic.normals[{i}]: must be non-zero")
        for i, p in enumerate(a.points):
            # Every automatic point and its approach point must be inside the allowed region,
            # otherwise Level 1 (higher priority) would make the cycle unreachable.
            nrm = np.asarray(a.normals[i], float) if a.normals else np.array([0.0, 0.0, 1.0])
            nrm = nrm / np.linalg.norm(nrm)
            for what, q in (("", np.asarray(p, float)),
                            (" (its approach point)", np.asarray(p, float) + a.approach_distance * nrm)):
                s = superellipsoid_sigma(q, l1.center, l1.W, l1.H, l1.M, l1.m)
                if s >= 0.0:
                    raise ConfigError(
                        f"automatic.points[{i}]: {list(map(float, p))}{what} is outside the boundary "
                        f"superellipsoid of level1 (level1.center, W, H, M, m; sigma_b = {s:.3f} >= 0)")

        self.solver.sv_threshold = float(self.solver.sv_threshold)
        require_positive("solver.sv_threshold", self.solver.sv_threshold)

        self.robot.validate("robot", 6)
        self.guidance_sensor.validate("guidance_sensor")

        self.workpiece.validate("workpiece")

        self.hand.validate("hand")
        self.operator.validate("operator")

        require_choice("vision.mode", self.vision.mode, VISION_MODES)
        require_positive("vision.stale_stop_time", self.vision.stale_stop_time)
        require_nonnegative("vision.pose_smoothing", self.vision.pose_smoothing)
        require_nonnegative("vision.pose_lead_baseline", self.vision.pose_lead_baseline)
        # vision.cameras.stale_time is replaced by vision.stale_stop_time in this cell (camera_config)
        require_positive("vision.cameras.stale_time", self.vision.cameras.stale_time)
        self.vision.cameras.validate_rate("vision.cameras")
        if self.vision.stale_stop_time < self.vision.cameras.period:
            raise ConfigError(f"vision.stale_stop_time: must be >= one camera period "
                              f"({self.vision.cameras.period:.4f} s; got {self.vision.stale_stop_time})")
        # The camera network in either mode (its faults.cameras are checked below).
        import dataclasses

        dataclasses.replace(self.vision.cameras, stale_time=self.vision.stale_stop_time).validate("vision.cameras")
        ring = self.vision.cameras.ring
        for i, c in enumerate(self.vision.cameras.camera_list()):
            if c.position[2] > 0.0:          # the cell's floor is z = 0
                continue
            if self.vision.cameras.cameras:
                raise ConfigError(f"vision.cameras.cameras[{i}].position: camera {c.name} must be above the "
                                  f"floor, z > 0 m (got {c.position})")
            raise ConfigError(f"vision.cameras.ring.height: the ring cameras must be above the floor, "
                              f"vision.cameras.ring.center z + height > 0 m (got center {ring.center}, "
                              f"height {ring.height})")
        oh = self.vision.operator_hand
        hs = require_vector("vision.operator_hand.hand_size", oh.hand_size, 3)
        if np.any(hs <= 0):
            raise ConfigError(f"vision.operator_hand.hand_size: must be > 0 (got {oh.hand_size})")
        require_positive("vision.operator_hand.forearm_radius", oh.forearm_radius)
        require_positive("vision.operator_hand.forearm_length", oh.forearm_length)
        if np.linalg.norm(require_vector("vision.operator_hand.forearm_direction_W", oh.forearm_direction_W, 3)) < 1e-9:
            raise ConfigError("vision.operator_hand.forearm_direction_W: must be non-zero")

        r = self.faults.stale_repeats
        if isinstance(r, bool) or not isinstance(r, int) or r < 1:
            raise ConfigError(f"faults.stale_repeats: must be an integer >= 1 (got {r!r})")
        for key in ("force_nan", "force_freeze"):
            for i, iv in enumerate(getattr(self.faults, key)):
                v = require_vector(f"faults.{key}[{i}]", iv, 2)
                if not v[1] >= v[0]:
                    raise ConfigError(f"faults.{key}[{i}]: need t_start <= t_end (got {iv})")

        if self.faults.cameras:
            names = [c.name for c in self.vision.cameras.camera_list()] + ["all"]
            for i, f in enumerate(self.faults.cameras):
                if f.camera not in names:
                    raise ConfigError(f"faults.cameras[{i}].camera: unknown camera {f.camera!r} "
                                      f"(cameras: {', '.join(names)})")
                if f.kind not in CAMERA_FAULT_KINDS:
                    raise ConfigError(f"faults.cameras[{i}].kind: one of {', '.join(CAMERA_FAULT_KINDS)} "
                                      f"(got {f.kind!r})")
                if f.kind in ("worker_kill", "bump"):      # once, at t_start: t_end is not used
                    if not math.isfinite(f.t_start):
                        raise ConfigError(f"faults.cameras[{i}].t_start: must be finite (got {f.t_start})")
                elif not (math.isfinite(f.t_start) and math.isfinite(f.t_end) and f.t_end >= f.t_start):
                    raise ConfigError(f"faults.cameras[{i}]: need finite t_start <= t_end "
                                      f"(got {f.t_start}, {f.t_end})")

        vz = self.visualization
        require_positive("visualization.overlay_period", vz.overlay_period)
        if vz.overlay_period < self.T_s - 1e-12:
            raise ConfigError(f"visualization.overlay_period: must be >= T_s (got {vz.overlay_period})")
        require_positive("visualization.recording_fps", vz.recording_fps)


    def camera_config(self) -> CameraVisionConfig:
        """The camera network / estimator configuration the cell uses: vision.cameras with
        stale_time = vision.stale_stop_time and the faults of vision.cameras.faults +
        faults.cameras."""
        import dataclasses

        c = self.vision.cameras
        return dataclasses.replace(c, stale_time=self.vision.stale_stop_time,
                                   faults=list(c.faults) + list(self.faults.cameras))


#: The valid vision.mode values: the cell's pose sources (hrc_drake/cells/sanding/pose_sources.py).
VISION_MODES: tuple[str, ...] = tuple(POSE_SOURCES)


__all__ = [
    "SandingCellConfig", "Level1Config", "Level2Config", "Level3Config", "AutomaticConfig",
    "SolverConfig", "ArmConfig", "ForceTorqueSensorConfig", "WorkpieceConfig", "VisionConfig",
    "FaultsConfig", "VisualizationConfig", "OperatorHandConfig", "CameraVisionConfig",
    "CameraFaultConfig", "HandParameters", "OperatorConfig", "OperatorScript", "RelocationScript",
    "VISION_MODES", "kr6_arm",
]
