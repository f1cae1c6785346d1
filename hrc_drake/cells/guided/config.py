"""Typed parameters of the guided-treatment cell (001_920554ab7f6b80e6.txt §7); defaults = §7.2.

Loaded from diagrams/guided_cell.yaml with pydrake.common.yaml.yaml_load_typed (unknown keys
rejected). Names follow the paper's symbols; every value 001 does not give is marked "not in 001".
(No `from __future__ import annotations`: yaml_load_typed reads the annotations as types.)
"""

import math
from dataclasses import dataclass, field

import numpy as np

from hrc_drake.cells.common.arm_config import ArmConfig
from hrc_drake.config import ConfigError, require_nonnegative, require_positive, require_vector
from hrc_drake.control.switching import SwitchingConfig
from hrc_drake.systems.operator.hand_model import HandParameters
from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensorConfig

#: 001 §7.2 vi: the home configuration q_0 (deg)
Q0_DEG = [1.04, -36.41, -1.39, 95.24, 2.08, 30.19, 188.29]
NUM_JOINTS = 7


@dataclass
class Level1Config:
    """Treatment force and orthogonality, 001 §4.4 Eqs 29-34, §7.2 iii."""

    F_z_ref: float = -10.0                                        # N (a push, hrc_drake/levels/treatment_force.py)
    u1_plus: float = 0.06
    W1_bar: list[float] = field(default_factory=lambda: [0.75, 12.0, 12.0])   # z, α, β
    K_1: list[float] = field(default_factory=lambda: [0.15, 0.15, 0.15])      # s
    switching: SwitchingConfig = field(default_factory=SwitchingConfig)      # 001 §7.4; sign = Eq 33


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
    kp unused (velocity commands)."""
    return ArmConfig(q0=list(np.radians(Q0_DEG)), kp=[0.0] * NUM_JOINTS,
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
        require_positive("sv_threshold", self.sv_threshold)
