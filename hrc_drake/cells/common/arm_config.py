"""ArmConfig: an arm of a cell and its joint-level loop (every paper's d_c, 000 §3.1).

The values are the cell's (diagrams/<cell>.yaml); a cell gives its arm's defaults with a
default_factory (e.g. the KR6 of the sanding cell, hrc_drake/cells/sanding/config.py).
"""


# No `from __future__ import annotations`: yaml_load_typed reads the config dataclass's
# annotations as types.
import math
from dataclasses import dataclass, field

import numpy as np

from hrc_drake.config import ConfigError, require_finite, require_positive, require_vector


@dataclass
class ArmConfig:
    """An arm's start configuration and joint servo.

    q0: initial joint values (rad, the manufacturer's axis angles), used when
        start_tool_position_W is empty; the IK's initial guess otherwise.
    start_tool_position_W: if given, q0 is solved by IK so that the tool point is there and the
        tool z axis lies along the workpiece normal (hrc_drake/cells/common/start_configuration.py).
    kp, kd: per-joint PD gains of the implicit joint servo (N m/rad, N m s/rad).
    qdd_max: bound on |q̈_c| in the command integrator (rad/s², ≤ 0 = none).
    hold_decel: deceleration of a hold (rad/s²).
    R_WN_rpy: the cell's orientation reference R_WN as roll-pitch-yaw (rad).
    """

    q0: list[float] = field(default_factory=list)
    start_tool_position_W: list[float] = field(default_factory=list)
    kp: list[float] = field(default_factory=list)
    kd: list[float] = field(default_factory=list)
    qdd_max: float = 0.0
    hold_decel: float = 5.0
    R_WN_rpy: list[float] = field(default_factory=lambda: [math.pi, 0.0, 0.0])

    def validate(self, prefix: str, n: int) -> None:
        """Raises ConfigError("<prefix>.<key>: …") for the first invalid value (n joints)."""
        require_vector(f"{prefix}.q0", self.q0, n)
        if self.start_tool_position_W:
            require_vector(f"{prefix}.start_tool_position_W", self.start_tool_position_W, 3)
        for k in ("kp", "kd"):
            if np.any(require_vector(f"{prefix}.{k}", getattr(self, k), n) < 0):
                raise ConfigError(f"{prefix}.{k}: gains must be >= 0 (got {getattr(self, k)})")
        require_finite(f"{prefix}.qdd_max", self.qdd_max)
        require_positive(f"{prefix}.hold_decel", self.hold_decel)
        require_vector(f"{prefix}.R_WN_rpy", self.R_WN_rpy, 3)
