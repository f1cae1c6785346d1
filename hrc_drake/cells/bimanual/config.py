"""Typed parameters of the bimanual cell (003_add137451ab957de.txt §6); defaults = §6.2.

Loaded from diagrams/bimanual_cell.yaml with pydrake.common.yaml.yaml_load_typed (unknown keys
rejected). Names follow the paper's symbols (subscript w: workpiece robot, s: surface treatment
robot); every value 003 does not give is marked "not in 003".
(No `from __future__ import annotations`: yaml_load_typed reads the annotations as types.)
"""

import math
from dataclasses import dataclass, field

import numpy as np

from hrc_drake.cells.common.arm_config import ArmConfig
from hrc_drake.config import ConfigError, require_choice, require_nonnegative, require_positive, require_vector
from hrc_drake.control.one_side import ACTIVATIONS
from hrc_drake.control.switching import SwitchingConfig
from hrc_drake.levels.force_derivative import WINDOWS
from hrc_drake.systems.operator.teleop_reference import TeleopScriptConfig
from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensorConfig
from hrc_drake.systems.sensors.sensor_fault import SensorFaultConfig

WR_JOINTS = 7
STR_JOINTS = 6
#: the least horizontal distance between the two robots' base axes (m), so that their bases do not
#: overlap: the KR6's base box reaches 0.25 m from its axis, the iiwa's base cylinder 0.14 m
#: (the collision geometry of models/kr6_r900_sixx, models/iiwa14_r820)
MIN_BASE_DISTANCE = 0.4


@dataclass
class WRLevel1Config:
    """WR boundary (003 §4.5.1 Eqs 30-35, §6.2): the adapter-face centre inside the superellipsoid
    of half-axes W, H, M (m), exponent m, centred and oriented at the initial pose."""

    K_w1: float = 1.0           # s
    u_w1_plus: float = 4.0      # 1/s² (φ_w1 is dimensionless)
    W: float = 0.06
    H: float = 0.06
    M: float = 0.06
    m: float = 4.0
    activation: str = "predictive"   # "paper" = Eq 35 as written; "predictive": hrc_drake/control/one_side.py


@dataclass
class WRLevel2Config:
    """WR orientation limits (003 §4.5.2 Eqs 36-42, §6.2): |angle − initial| ≤ angle_max."""

    K_w2: list[float] = field(default_factory=lambda: [0.5, 0.5, 2.0])   # s
    W_w2: list[float] = field(default_factory=lambda: [1.0, 1.0, 1.0])
    u_w2_plus: float = 1.0                                               # rad/s²
    angle_max_deg: list[float] = field(default_factory=lambda: [15.0, 15.0, 15.0])
    activation: str = "predictive"


@dataclass
class WRLevel3Config:
    """WR teleoperation (003 §4.5.3 Eq 43, §6.2). max_ref_speed (m/s), max_ref_rate (rad/s): the
    reference limiter (not in 003)."""

    K_w3v: float = 1.5          # 1/s
    K_w3p: float = 1.0          # 1/s²
    u_w3_plus: float = 0.001
    max_ref_speed: float = 0.5
    max_ref_rate: float = 1.0


@dataclass
class WRLevel4Config:
    """WR home configuration (003 §4.5.4 Eq 44, §6.2); q_w0 = the initial configuration."""

    K_w4v: float = 0.8          # 1/s
    K_w4p: float = 0.5          # 1/s²


@dataclass
class STRLevel1Config:
    """STR boundary on the board (003 §4.6.1 Eqs 45-50, §6.2): the modified superellipse of
    half-sides W (x), H (y) m, exponent m, centred on the board's treated face (the board's
    28 x 38 cm less the brush radius: 0.14 − 0.07 = W, 0.19 − 0.07 = H)."""

    K_s1: float = 0.6           # s
    u_s1_plus: float = 6.0      # 1/s²
    W: float = 0.07
    H: float = 0.12
    m: float = 4.0
    activation: str = "predictive"


@dataclass
class STRLevel2Config:
    """STR force and torques (003 §4.6.2 Eqs 51-57, §6.2): F_z,ref = 20 N (a push, the wrench the
    brush exerts on the board in the tool frame, z into the board)."""

    F_z_ref: float = 20.0                                                # N
    K_s2: list[float] = field(default_factory=lambda: [1.5, 2.0, 2.0])   # s
    W_s2_bar: list[float] = field(default_factory=lambda: [0.4, 0.6, 0.6])
    u_s2_plus: float = 1.0
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)   # 001 §7.4; sign = Eq 56
    #: the switching reads φ_s2,i / phi_scale_i (N, N m, N m; not in 003): one width or one set of
    #: super-twisting gains for rows of different units; no effect on sign
    phi_scale: list[float] = field(default_factory=lambda: [1.0, 1.0, 1.0])
    #: Ḟ over this many ticks (hrc_drake/levels/force_derivative.py): 1 = 003 Table 2 line 8,
    #: (F − F_prev)/T_s; 2 (not in 003) = (F − F_prev2)/(2 T_s)
    derivative_ticks: int = 1


@dataclass
class STRLevel3Config:
    """STR teleoperation in the board frame (003 §4.6.3 Eqs 58-61, §6.2). max_ref_speed (m/s):
    the reference limiter (not in 003)."""

    K_s3v: float = 1.8          # 1/s
    K_s3p: float = 1.3          # 1/s²
    u_s3_plus: float = 0.01
    max_ref_speed: float = 0.3


def wr_arm() -> ArmConfig:
    """The iiwa's position servo (003 Table 1 line 27: q_wc to the joint controllers). q0: the IK
    guess of the start configuration (board at scene.board_center_W, solved at build time); kp,
    kd: not in 003 (a stiff position servo)."""
    return ArmConfig(q0=[-0.76, 1.39, -1.56, 1.55, -1.39, 1.55, -0.79],
                     kp=[2.0e4, 2.0e4, 1.0e4, 1.0e4, 5.0e3, 3.0e3, 2.0e3],
                     kd=[4.0e2, 4.0e2, 2.0e2, 2.0e2, 60.0, 40.0, 20.0], qdd_max=50.0, hold_decel=5.0,
                     R_WN_rpy=[0.0, 0.0, 0.0])


def str_arm() -> ArmConfig:
    """The KR6's position servo (003 Table 2 line 28; the sanding cell's gains). q0: the IK guess
    of the start configuration (brush on the board centre, solved at build time)."""
    return ArmConfig(q0=[0.0, -1.16, 1.43, 0.0, 1.31, 3.14],
                     kp=[2.0e5, 2.0e5, 1.0e5, 2.0e4, 2.0e4, 1.0e4],
                     kd=[1.4e3, 1.9e3, 5.7e2, 42.0, 30.0, 4.2], qdd_max=50.0, hold_decel=5.0,
                     R_WN_rpy=[math.pi, 0.0, 0.0])


def str_sensor() -> ForceTorqueSensorConfig:
    """The Axia80 treatment sensor (003 §5: filtered by its electronics; values not in 003): 1 kHz,
    a 50 Hz first-order filter, the brush's weight and inertia compensated."""
    return ForceTorqueSensorConfig(sensor_period=0.001, cutoff_hz=50.0, compensate_inertia=True,
                                   compensate_weight=True)


@dataclass
class WRConfig:
    """The workpiece robot (iiwa 14 R820 + board) and its controller at 1/T_w = 200 Hz."""

    T_w: float = 0.005
    level1: WRLevel1Config = field(default_factory=WRLevel1Config)
    level2: WRLevel2Config = field(default_factory=WRLevel2Config)
    level3: WRLevel3Config = field(default_factory=WRLevel3Config)
    level4: WRLevel4Config = field(default_factory=WRLevel4Config)
    arm: ArmConfig = field(default_factory=wr_arm)
    teleop: TeleopScriptConfig = field(default_factory=TeleopScriptConfig)


@dataclass
class STRConfig:
    """The surface treatment robot (KR6 + Axia80 + brush) and its controller at 1/T_s = 75 Hz."""

    T_s: float = 1.0 / 75.0
    level1: STRLevel1Config = field(default_factory=STRLevel1Config)
    level2: STRLevel2Config = field(default_factory=STRLevel2Config)
    level3: STRLevel3Config = field(default_factory=STRLevel3Config)
    arm: ArmConfig = field(default_factory=str_arm)
    sensor: ForceTorqueSensorConfig = field(default_factory=str_sensor)
    teleop: TeleopScriptConfig = field(default_factory=TeleopScriptConfig)
    #: the brush starts this far above the board (m; not in 003): Level 2 makes the contact
    start_gap: float = 0.002


@dataclass
class BimanualSceneConfig:
    """Poses and compliances of the scene (hrc_drake/cells/bimanual/scene.py; not in 003)."""

    board_center_W: list[float] = field(default_factory=lambda: [0.62, 0.0, 0.60])
    board_yaw: float = 0.0
    wr_base_xyz_yaw: list[float] = field(default_factory=lambda: [1.2, 0.0, 0.0, math.pi])
    brush_stiffness: float = 2000.0
    board_force_stiffness: float = 2.0e4
    board_torque_stiffness: list[float] = field(default_factory=lambda: [150.0, 150.0, 300.0])


@dataclass
class BimanualFaultsConfig:
    """A scripted fault of the treatment sensor (tests and robustness runs; none by default) and
    the stale-reading guard (ticks of bit-identical readings before the sensor counts as lost)."""

    treatment_sensor: SensorFaultConfig = field(default_factory=SensorFaultConfig)
    stale_repeats: int = 1


@dataclass
class BimanualCellConfig:
    """The bimanual cell of 003 §6.1: the WR holds the board, the STR brushes it."""

    plant_dt: float = 0.001     # s, not in 003
    wr: WRConfig = field(default_factory=WRConfig)
    str: STRConfig = field(default_factory=STRConfig)
    scene: BimanualSceneConfig = field(default_factory=BimanualSceneConfig)
    faults: BimanualFaultsConfig = field(default_factory=BimanualFaultsConfig)
    sv_threshold: float = 1e-6  # not in 003 ("a tolerance", §5)
    #: both teleoperation scripts run on the clock t / script_time_scale (0.5: twice as fast,
    #: the experiment half as long; shortened runs)
    script_time_scale: float = 1.0

    def validate(self) -> None:
        """Raises ConfigError("dotted.key: message") for the first invalid value."""
        require_positive("plant_dt", self.plant_dt)
        w, s = self.wr, self.str
        require_positive("wr.T_w", w.T_w)
        require_positive("str.T_s", s.T_s)
        for key, T in (("wr.T_w", w.T_w), ("str.T_s", s.T_s)):
            if self.plant_dt > T + 1e-12:
                raise ConfigError(f"plant_dt: must be <= {key} (got {self.plant_dt} > {T})")
        l1 = w.level1
        for k in ("K_w1", "u_w1_plus", "W", "H", "M"):
            require_positive(f"wr.level1.{k}", getattr(l1, k))
        if not (math.isfinite(l1.m) and l1.m > 1):
            raise ConfigError(f"wr.level1.m: must be > 1 (got {l1.m})")
        for prefix, lv in (("wr.level1", w.level1), ("wr.level2", w.level2), ("str.level1", s.level1)):
            require_choice(f"{prefix}.activation", lv.activation, ACTIVATIONS)
        l2 = w.level2
        for k in ("K_w2", "W_w2"):
            if np.any(require_vector(f"wr.level2.{k}", getattr(l2, k), 3) < 0):
                raise ConfigError(f"wr.level2.{k}: must be >= 0 (got {getattr(l2, k)})")
        require_positive("wr.level2.u_w2_plus", l2.u_w2_plus)
        a = require_vector("wr.level2.angle_max_deg", l2.angle_max_deg, 3)
        if np.any(a <= 0) or np.any(a >= 90):
            raise ConfigError(f"wr.level2.angle_max_deg: must be in (0, 90) deg (got {l2.angle_max_deg})")
        l3 = w.level3
        for k in ("K_w3v", "max_ref_speed", "max_ref_rate"):
            require_positive(f"wr.level3.{k}", getattr(l3, k))
        for k in ("K_w3p", "u_w3_plus"):
            require_nonnegative(f"wr.level3.{k}", getattr(l3, k))
        require_nonnegative("wr.level4.K_w4v", w.level4.K_w4v)
        require_nonnegative("wr.level4.K_w4p", w.level4.K_w4p)
        w.arm.validate("wr.arm", WR_JOINTS)
        w.teleop.validate("wr.teleop", 6)
        sl1 = s.level1
        for k in ("K_s1", "u_s1_plus", "W", "H"):
            require_positive(f"str.level1.{k}", getattr(sl1, k))
        if not (math.isfinite(sl1.m) and sl1.m > 1):
            raise ConfigError(f"str.level1.m: must be > 1 (got {sl1.m})")
        sl2 = s.level2
        if not (math.isfinite(sl2.F_z_ref) and sl2.F_z_ref > 0):
            raise ConfigError(f"str.level2.F_z_ref: must be > 0 N, a push (got {sl2.F_z_ref})")
        for k in ("K_s2", "W_s2_bar"):
            if np.any(require_vector(f"str.level2.{k}", getattr(sl2, k), 3) < 0):
                raise ConfigError(f"str.level2.{k}: must be >= 0 (got {getattr(sl2, k)})")
        require_positive("str.level2.u_s2_plus", sl2.u_s2_plus)
        if np.any(require_vector("str.level2.phi_scale", sl2.phi_scale, 3) <= 0):
            raise ConfigError(f"str.level2.phi_scale: must be > 0 (got {sl2.phi_scale})")
        require_choice("str.level2.derivative_ticks", sl2.derivative_ticks, WINDOWS)
        try:
            sl2.switching.validate("str.level2.switching")
        except ValueError as e:
            raise ConfigError(str(e)) from e
        sl3 = s.level3
        for k in ("K_s3v", "max_ref_speed"):
            require_positive(f"str.level3.{k}", getattr(sl3, k))
        for k in ("K_s3p", "u_s3_plus"):
            require_nonnegative(f"str.level3.{k}", getattr(sl3, k))
        s.arm.validate("str.arm", STR_JOINTS)
        s.sensor.validate("str.sensor")
        s.teleop.validate("str.teleop", 2)
        require_nonnegative("str.start_gap", s.start_gap)
        sc = self.scene
        require_vector("scene.board_center_W", sc.board_center_W, 3)
        base = require_vector("scene.wr_base_xyz_yaw", sc.wr_base_xyz_yaw, 4)
        if math.hypot(base[0], base[1]) < MIN_BASE_DISTANCE:
            raise ConfigError(f"scene.wr_base_xyz_yaw: the WR base must stand at least {MIN_BASE_DISTANCE} m "
                              f"(horizontally) from the STR base at the origin (got {sc.wr_base_xyz_yaw})")
        if not math.isfinite(sc.board_yaw):
            raise ConfigError(f"scene.board_yaw: must be finite (got {sc.board_yaw})")
        require_positive("scene.brush_stiffness", sc.brush_stiffness)
        require_positive("scene.board_force_stiffness", sc.board_force_stiffness)
        if np.any(require_vector("scene.board_torque_stiffness", sc.board_torque_stiffness, 3) <= 0):
            raise ConfigError(f"scene.board_torque_stiffness: must be > 0 (got {sc.board_torque_stiffness})")
        self.faults.treatment_sensor.validate("faults.treatment_sensor")
        r = self.faults.stale_repeats
        if isinstance(r, bool) or not isinstance(r, int) or r < 1:
            raise ConfigError(f"faults.stale_repeats: must be an integer >= 1 (got {r!r})")
        require_positive("sv_threshold", self.sv_threshold)
        require_positive("script_time_scale", self.script_time_scale)
