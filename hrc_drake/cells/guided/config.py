"""Typed parameters of the guided-treatment cell (001_920554ab7f6b80e6.txt §7); defaults = §7.2.

Loaded from diagrams/guided_cell.yaml with pydrake.common.yaml.yaml_load_typed (unknown keys
rejected). Names follow the paper's symbols; every value 001 does not give is marked "not in 001".
(No `from __future__ import annotations`: yaml_load_typed reads the annotations as types.)
"""

import math
from dataclasses import dataclass, field

import numpy as np

from hrc_drake.cells.common.arm_config import ArmConfig
from hrc_drake.config import ConfigError, require_choice, require_nonnegative, require_positive, require_vector
from hrc_drake.control.switching import SwitchingConfig
from hrc_drake.levels.force_derivative import WINDOWS
from hrc_drake.systems.operator.hand_model import HandParameters
from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensorConfig
from hrc_drake.systems.sensors.sensor_fault import SensorFaultConfig

#: 001 §7.2 vi: the home configuration q_0 (deg)
Q0_DEG = [1.04, -36.41, -1.39, 95.24, 2.08, 30.19, 188.29]
NUM_JOINTS = 7
#: the integral gains of the Sawyer's PI joint velocity loop (N m/rad) = 2π·10 Hz × kd
KP_SAWYER = [25133.0, 25133.0, 12566.0, 12566.0, 3142.0, 3142.0, 1257.0]


@dataclass
class Level1Config:
    """Treatment force and orthogonality, 001 §4.4 Eqs 29-34, §7.2 iii."""

    F_z_ref: float = -10.0                                        # N (a push, hrc_drake/levels/treatment_force.py)
    u1_plus: float = 0.06
    W1_bar: list[float] = field(default_factory=lambda: [0.75, 12.0, 12.0])   # z, α, β
    K_1: list[float] = field(default_factory=lambda: [0.15, 0.15, 0.15])      # s
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)      # 001 §7.4; sign = Eq 33
    #: the switching reads φ_1,i / phi_scale_i (N, N m, N m; not in 001): one width or one set of
    #: super-twisting gains for rows of different units; no effect on sign
    phi_scale: list[float] = field(default_factory=lambda: [1.0, 1.0, 1.0])
    #: 001 §7.4's extra one-side row sqrt(F_t,x² + F_t,y²) − F_xy_max <= 0 (N; <= 0: no row)
    F_xy_max: float = 0.0
    W1_xy_bar: float = 0.1       # not in 001 (§7.4: "details omitted for brevity")
    #: contact loss (not in 001; hrc_drake/levels/treatment_force.py): once the tool has pushed
    #: with |F_z,ref|/2, a push below this fraction of |F_z,ref| stops the tool's turning about its
    #: x, y axes and brings it back along its axis at reapproach_speed (m/s) until it pushes with
    #: |F_z,ref|/2 again. 0: 001's Level 1 as written (no rule).
    contact_lost_fraction: float = 0.2
    reapproach_speed: float = 0.01
    #: Ḟ_t over this many ticks (hrc_drake/levels/force_derivative.py): 1 = Table line 4,
    #: (F − F_prev)/T_s; 2 (default, not in 001) = (F − F_prev2)/(2 T_s), which the sign law's
    #: two-tick chattering cannot blind to the mean of σ_1
    derivative_ticks: int = 2
    #: the force row on the tool point's acceleration with its J̇ q̇ term (000 Eq 3; not in 001,
    #: which leaves that term to the switching: hrc_drake/levels/treatment_force.py); false = Eq 33
    compensate_bias: bool = True


@dataclass
class PathConfig:
    """001 §7.4: Levels 2 and 3 replaced by a reference-tracking level on a circular path
    (hrc_drake/levels/path_tracking.py) when enabled; none of the values is in 001. The circle
    (radius m, period s) starts at the tool's position at q0 (its centre radius to the −x side)
    at t_start, its angular rate ramping up over ramp s; PD gains kp (1/s²), kd (1/s). A bump
    (a rigid spherical cap of bump_height m and bump_radius m sphere radius, on the plate, fixed)
    sits on the circle at the angle bump_angle (rad) when bump_height > 0."""

    enabled: bool = False
    radius: float = 0.025
    period: float = 6.0
    t_start: float = 1.5
    ramp: float = 1.0
    kp: float = 25.0
    kd: float = 10.0
    bump_height: float = 0.0
    bump_radius: float = 0.02
    bump_angle: float = 3.141592653589793

    def validate(self, prefix: str = "path") -> None:
        for key in ("radius", "period", "ramp", "bump_radius"):
            require_positive(f"{prefix}.{key}", getattr(self, key))
        for key in ("t_start", "kp", "kd", "bump_height"):
            require_nonnegative(f"{prefix}.{key}", getattr(self, key))
        if self.bump_height >= self.bump_radius:
            raise ConfigError(f"{prefix}.bump_height: must be < bump_radius (got {self.bump_height})")
        if not math.isfinite(self.bump_angle):
            raise ConfigError(f"{prefix}.bump_angle: must be finite (got {self.bump_angle})")


@dataclass
class Level2Config:
    """Guidance, 001 §4.5 Eqs 35-39, §7.2 iv. W2_bar: not in 001 (1)."""

    F_l0: float = 3.0        # N
    u2_plus: float = 0.2
    K_2: float = 0.075       # s
    W2_bar: float = 1.0
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)      # 001 §7.4; pos = Eq 38
    #: what Level 2 reads: "guide" (the guide sensor, 001 §4.5; it also carries the treatment
    #: contact, friction included) or "guide_minus_treatment" (not in 001: the guide wrench minus
    #: the treatment wrench, i.e. what acts on the handle: the operator's hand and the handle's weight)
    force: str = "guide"
    #: Ḟ_g over this many ticks: 1 = Table line 5; 2 (default, not in 001) as Level 1's
    derivative_ticks: int = 2


@dataclass
class Level3Config:
    """Speed reduction, 001 §4.6 Eq 40, §7.2 v."""

    K_3v: float = 0.01       # 1/s
    u3_plus: float = 1.1
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)      # 001 §7.4; sign = Eq 40


@dataclass
class Level4Config:
    """Home configuration, 001 §4.7 Eq 41, §7.2 vi."""

    K_4v: float = 4.5        # 1/s
    K_4p: float = 0.75       # 1/s²
    q0_deg: list[float] = field(default_factory=lambda: list(Q0_DEG))


@dataclass
class ContactConfig:
    """The tool-plate contact (not in 001): the tool face's hydroelastic modulus (Pa) and the
    compliant head's spring (N/m) that carries the tool (models/tools/guided_tool.sdf). With the
    plate on the table they give K_t,s,z = 1/(1/K_face + 1/head_stiffness) ≈ 2.97e3 N/m and
    K_t,s,α = 3.4 N m/rad (hrc_drake/cells/guided/scene.py contact_stiffness), the stiffnesses of
    001 Eq 34 that set the chattering band of Eq 24, T_s u1⁺ W̄1 K_t,s."""

    face_modulus: float = 1.0e5
    head_stiffness: float = 3300.0

    def stiffness(self) -> tuple[float, float]:
        """(K_t,s,z N/m, K_t,s,α N m/rad) with the plate on the table."""
        from hrc_drake.cells.guided.scene import contact_stiffness

        return contact_stiffness(self.face_modulus, self.head_stiffness)


#: (lower, upper) of the plate support's joints x, y, z (m), yaw, pitch, roll (rad): the limits of
#: models/workpieces/plate_support.sdf; plate.held_q must be within them.
SUPPORT_Q_LIMITS = ([-0.30, -0.30, -0.05, -1.0, -0.6, -0.6], [0.30, 0.30, 0.30, 1.0, 0.6, 0.6])


@dataclass
class PlateConfig:
    """The plate and who holds it (001 §7.3; none of the values is in 001).

    On the table the plate's support is rigid (joints locked). From lift_time on (< 0: never) it
    is held above the table by someone: the support's joints are unlocked and PD-driven (held_kp,
    held_kd per joint x y z yaw pitch roll: N/m, N m/rad; N s/m, N m s/rad) towards held_q (m, rad
    from the resting pose), reached by a minimum-jerk move over lift_duration (s).
    """

    lift_time: float = -1.0
    lift_duration: float = 4.0
    held_q: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.06, 0.0, math.radians(4.0),
                                                         math.radians(10.0)])
    held_kp: list[float] = field(default_factory=lambda: [1500.0, 1500.0, 1500.0, 20.0, 20.0, 20.0])
    held_kd: list[float] = field(default_factory=lambda: [40.0, 40.0, 40.0, 0.1, 0.1, 0.1])

    def validate(self, prefix: str = "plate") -> None:
        if not math.isfinite(self.lift_time):
            raise ConfigError(f"{prefix}.lift_time: must be finite (got {self.lift_time})")
        require_positive(f"{prefix}.lift_duration", self.lift_duration)
        q = require_vector(f"{prefix}.held_q", self.held_q, 6)
        lower, upper = np.asarray(SUPPORT_Q_LIMITS, float)
        if np.any(q < lower) or np.any(q > upper):
            raise ConfigError(f"{prefix}.held_q: must be within the support's joint ranges "
                              f"[{', '.join(f'{a:g}..{b:g}' for a, b in zip(lower, upper))}] (got {self.held_q})")
        for key in ("held_kp", "held_kd"):
            v = require_vector(f"{prefix}.{key}", getattr(self, key), 6)
            if np.any(v < 0):
                raise ConfigError(f"{prefix}.{key}: must be >= 0 (got {list(v)})")
        if min(self.held_kp[:3]) <= 0:
            raise ConfigError(f"{prefix}.held_kp: the x, y, z stiffnesses must be > 0 (got {self.held_kp})")


@dataclass
class GuidedOperatorConfig:
    """The scripted operator of the guided experiments (hrc_drake/cells/guided/operator_scripts.py;
    none of it is in 001): the hand grabs the handle at t_attach (s) with the plate on the table
    and strokes through table_strokes (xy displacements from the grab point, m), lets go; once the
    plate is held (plate.lift_time + lift_duration + regrab_delay) it strokes through
    held_strokes. Peak hand speed speed_scale × 0.1 m/s."""

    t_attach: float = 2.0
    speed_scale: float = 1.0
    regrab_delay: float = 1.5
    table_strokes: list[list[float]] = field(default_factory=lambda: [
        [0.05, 0.0], [0.05, 0.02], [-0.05, 0.02], [-0.05, -0.015], [0.05, -0.015], [0.0, 0.0]])
    held_strokes: list[list[float]] = field(default_factory=lambda: [
        [0.04, 0.0], [0.04, 0.015], [-0.04, 0.015], [-0.04, -0.01], [0.0, 0.0]])

    def validate(self, prefix: str = "operator") -> None:
        require_nonnegative(f"{prefix}.t_attach", self.t_attach)
        require_positive(f"{prefix}.speed_scale", self.speed_scale)
        require_nonnegative(f"{prefix}.regrab_delay", self.regrab_delay)
        for key in ("table_strokes", "held_strokes"):
            strokes = getattr(self, key)
            if not strokes:
                raise ConfigError(f"{prefix}.{key}: needs at least one [x, y] point")
            for i, xy in enumerate(strokes):
                v = require_vector(f"{prefix}.{key}[{i}]", xy, 2)
                if np.any(np.abs(v) > 0.5):
                    raise ConfigError(f"{prefix}.{key}[{i}]: a stroke point farther than 0.5 m (got {xy})")


@dataclass
class FaultsConfig:
    """Scripted sensor faults (tests and robustness runs; none by default) and the stale-reading
    guard on both sensors: a reading bit-identical for more than stale_repeats controller ticks
    is treated as lost (NaN: the levels that read it hold, hrc_drake/levels/hold.py)."""

    treatment_sensor: SensorFaultConfig = field(default_factory=SensorFaultConfig)
    guide_sensor: SensorFaultConfig = field(default_factory=SensorFaultConfig)
    stale_repeats: int = 1

    def validate(self, prefix: str = "faults") -> None:
        self.treatment_sensor.validate(f"{prefix}.treatment_sensor")
        self.guide_sensor.validate(f"{prefix}.guide_sensor")
        if isinstance(self.stale_repeats, bool) or not isinstance(self.stale_repeats, int) or self.stale_repeats < 1:
            raise ConfigError(f"{prefix}.stale_repeats: must be an integer >= 1 (got {self.stale_repeats!r})")


def guided_sensor() -> ForceTorqueSensorConfig:
    """A Nano25 of 001 §7.1: first-order low-pass at 73 Hz in the electronics (§7.2 i); sampled at
    1 kHz (not in 001); no noise or bias; weight not compensated (the reading carries the weight
    of what hangs below the sensor, as the paper's guide sensor does, §7.3)."""
    return ForceTorqueSensorConfig(sensor_period=0.001, cutoff_hz=73.0, compensate_inertia=False,
                                   compensate_weight=False)


def sawyer_arm() -> ArmConfig:
    """The Sawyer and its joint velocity loop (001 Table line 24: q̇_c to the joint controllers).
    q0 = the home configuration of §7.2 vi; kd: velocity gains of the joint servo (N m s/rad; not
    in 001, a stiff industrial velocity loop, bandwidth far above f_SM = 1/(2 T_s) = 25 Hz);
    kp: the loop's integral gain (N m/rad; not in 001), kp = 2π·10 Hz·kd, so that a hand or
    contact force does not back-drive the arm (a pure velocity loop, kp = 0, yields to a steady
    3 N at the tool as a damper: the tool then drifts and follows the hand without Level 2)."""
    return ArmConfig(q0=list(np.radians(Q0_DEG)), kp=KP_SAWYER,
                     kd=[400.0, 400.0, 200.0, 200.0, 50.0, 50.0, 20.0], qdd_max=50.0, hold_decel=5.0,
                     R_WN_rpy=[math.pi, 0.0, 0.0])


@dataclass
class GuidedCellConfig:
    """The guided-treatment cell: Sawyer + guide sensor + handle + treatment sensor + tool, a plate
    on a table or held above it (001 §7.1)."""

    T_s: float = 0.02            # s, 001 §7.2 ii
    plant_dt: float = 0.001      # s, not in 001
    level1: Level1Config = field(default_factory=Level1Config)
    level2: Level2Config = field(default_factory=Level2Config)
    level3: Level3Config = field(default_factory=Level3Config)
    level4: Level4Config = field(default_factory=Level4Config)
    robot: ArmConfig = field(default_factory=sawyer_arm)
    guide_sensor: ForceTorqueSensorConfig = field(default_factory=guided_sensor)
    treatment_sensor: ForceTorqueSensorConfig = field(default_factory=guided_sensor)
    hand: HandParameters = field(default_factory=HandParameters)
    contact: ContactConfig = field(default_factory=ContactConfig)
    plate: PlateConfig = field(default_factory=PlateConfig)
    operator: GuidedOperatorConfig = field(default_factory=GuidedOperatorConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)
    path: PathConfig = field(default_factory=PathConfig)
    sv_threshold: float = 1e-6   # not in 001 ("a tolerance", §6)

    def q0(self) -> np.ndarray:
        """Level 4's home configuration (rad)."""
        return np.radians(np.asarray(self.level4.q0_deg, float))

    def validate(self) -> None:
        """Raises ConfigError("dotted.key: message") for the first invalid value."""
        require_positive("T_s", self.T_s)
        require_positive("plant_dt", self.plant_dt)
        if self.plant_dt > self.T_s + 1e-12:
            raise ConfigError(f"plant_dt: must be <= T_s (got {self.plant_dt} > {self.T_s})")
        l1, l2, l3, l4 = self.level1, self.level2, self.level3, self.level4
        if not math.isfinite(l1.F_z_ref):
            raise ConfigError(f"level1.F_z_ref: must be finite (got {l1.F_z_ref})")
        require_positive("level1.u1_plus", l1.u1_plus)
        for key in ("W1_bar", "K_1"):
            if np.any(require_vector(f"level1.{key}", getattr(l1, key), 3) < 0):
                raise ConfigError(f"level1.{key}: must be >= 0 (got {getattr(l1, key)})")
        require_nonnegative("level2.F_l0", l2.F_l0)
        for key in ("u2_plus", "K_2", "W2_bar"):
            require_nonnegative(f"level2.{key}", getattr(l2, key))
        if l2.force not in ("guide", "guide_minus_treatment"):
            raise ConfigError(f"level2.force: 'guide' or 'guide_minus_treatment' (got {l2.force!r})")
        require_nonnegative("level3.K_3v", l3.K_3v)
        require_nonnegative("level3.u3_plus", l3.u3_plus)
        require_nonnegative("level4.K_4v", l4.K_4v)
        require_nonnegative("level4.K_4p", l4.K_4p)
        require_vector("level4.q0_deg", l4.q0_deg, NUM_JOINTS)
        for key in ("level1", "level2", "level3"):
            try:
                getattr(self, key).switching.validate(f"{key}.switching")
            except ValueError as e:
                raise ConfigError(str(e)) from e
        self.robot.validate("robot", NUM_JOINTS)
        self.guide_sensor.validate("guide_sensor")
        self.treatment_sensor.validate("treatment_sensor")
        self.hand.validate("hand")
        require_positive("contact.face_modulus", self.contact.face_modulus)
        require_positive("contact.head_stiffness", self.contact.head_stiffness)
        self.plate.validate("plate")
        self.operator.validate("operator")
        self.faults.validate("faults")
        self.path.validate("path")
        if not math.isfinite(l1.F_xy_max):
            raise ConfigError(f"level1.F_xy_max: must be finite (got {l1.F_xy_max})")
        require_nonnegative("level1.W1_xy_bar", l1.W1_xy_bar)
        if not (math.isfinite(l1.contact_lost_fraction) and 0.0 <= l1.contact_lost_fraction < 0.5):
            raise ConfigError(f"level1.contact_lost_fraction: in [0, 0.5) (got {l1.contact_lost_fraction})")
        require_positive("level1.reapproach_speed", l1.reapproach_speed)
        if not isinstance(l1.compensate_bias, bool):
            raise ConfigError(f"level1.compensate_bias: must be true or false (got {l1.compensate_bias!r})")
        for key, lv in (("level1", l1), ("level2", self.level2)):
            require_choice(f"{key}.derivative_ticks", lv.derivative_ticks, WINDOWS)
        if np.any(require_vector("level1.phi_scale", l1.phi_scale, 3) <= 0):
            raise ConfigError(f"level1.phi_scale: must be > 0 (got {l1.phi_scale})")
        require_positive("sv_threshold", self.sv_threshold)
