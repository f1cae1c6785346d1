"""TeleopReference: the operator's scripted teleoperation reference of 003_add137451ab957de.txt
§6.3 (GetUserReferenceWR / GetUserReferenceSTR, Tables 1-2 line 2).

003 teleoperates both arms with an Xbox controller; for the experiments the reference comes from
a script, the same for every run:

    p_ref(t) = p_0 + Σ_legs minimum-jerk(t) Δ_leg + Σ_sinusoids A_j sin(2π (t − t_j)/T_j)

(waypoints [t, Δ...] relative to p_0, joined by minimum-jerk legs — a person moving a stick
from one point to the next —, plus sinusoids switched on over [t_start, t_end)). Scripted faults
for tests and robustness runs: NaN over [nan_from, nan_to), and a step `jump` added from
jump_time on (a glitch of the link); the levels must not follow either (hrc_drake/levels/
pose_teleoperation.py, surface_teleoperation.py).
"""


# No `from __future__ import annotations`: yaml_load_typed reads the config dataclasses'
# annotations as types.
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from hrc_drake.config import ConfigError, require_finite, require_nonnegative, require_positive, require_vector
from hrc_drake.control.min_jerk import min_jerk


@dataclass
class SinusoidConfig:
    """A_j sin(2π (t − t_start)/period) on [t_start, t_end) (t_end < 0: to the end)."""

    amplitude: list[float] = field(default_factory=list)
    period: float = 1.0
    t_start: float = 0.0
    t_end: float = -1.0


@dataclass
class TeleopScriptConfig:
    """A scripted reference (module docstring). waypoints: [t, Δ_1 … Δ_m] rows, t increasing
    (s; Δ in m / rad from the start pose); the reference stays at Δ = 0 before the first."""

    waypoints: list[list[float]] = field(default_factory=list)
    sinusoids: list[SinusoidConfig] = field(default_factory=list)
    nan_from: float = -1.0
    nan_to: float = -1.0
    jump_time: float = -1.0
    jump: list[float] = field(default_factory=list)

    def validate(self, prefix: str, m: int) -> None:
        t_prev = -math.inf
        for i, row in enumerate(self.waypoints):
            v = require_vector(f"{prefix}.waypoints[{i}]", row, m + 1)
            if v[0] < 0 or v[0] <= t_prev:
                raise ConfigError(f"{prefix}.waypoints[{i}]: times must be >= 0 and increasing (got {v[0]})")
            t_prev = v[0]
        for i, s in enumerate(self.sinusoids):
            require_vector(f"{prefix}.sinusoids[{i}].amplitude", s.amplitude, m)
            require_positive(f"{prefix}.sinusoids[{i}].period", s.period)
            require_nonnegative(f"{prefix}.sinusoids[{i}].t_start", s.t_start)
            require_finite(f"{prefix}.sinusoids[{i}].t_end", s.t_end)         # < 0: to the end
        for key in ("nan_from", "nan_to", "jump_time"):     # s; < 0 = off
            require_finite(f"{prefix}.{key}", getattr(self, key))
        if self.jump:
            require_vector(f"{prefix}.jump", self.jump, m)


class TeleopReference(LeafSystem):
    """Output "p_ref" (m): p_0 + the script at the context time t, on the clock t / time_scale
    (0.5: the script twice as fast: every time, period and fault window halved, amplitudes
    kept; for shortened runs)."""

    def __init__(self, p0: np.ndarray, script: TeleopScriptConfig, time_scale: float = 1.0) -> None:
        super().__init__()
        if not (math.isfinite(time_scale) and time_scale > 0):
            raise ValueError(f"time_scale must be > 0 (got {time_scale})")
        self._scale = float(time_scale)
        self._p0 = np.asarray(p0, float).reshape(-1)
        m = self._p0.size
        script.validate("script", m)
        self._wp = [np.asarray(r, float) for r in script.waypoints]
        self._sin = [(np.asarray(s.amplitude, float), float(s.period), float(s.t_start), float(s.t_end))
                     for s in script.sinusoids]
        self._script = script
        self._jump = np.asarray(script.jump, float) if script.jump else np.zeros(m)
        self.DeclareVectorOutputPort("p_ref", m, self._calc)

    def value(self, t: float) -> np.ndarray:
        """The reference at time t (s)."""
        s = self._script
        t = t / self._scale
        if s.nan_from >= 0 and s.nan_from <= t < (s.nan_to if s.nan_to >= 0 else math.inf):
            return np.full_like(self._p0, np.nan)
        d = np.zeros_like(self._p0)
        prev_t, prev_d = 0.0, np.zeros_like(self._p0)
        for row in self._wp:
            t1, d1 = row[0], row[1:]
            if t >= t1:
                prev_t, prev_d = t1, d1
                continue
            if t > prev_t:
                u, _ = min_jerk((t - prev_t) / (t1 - prev_t))
                d = prev_d + u * (d1 - prev_d)
            else:
                d = prev_d
            break
        else:
            d = prev_d
        for A, T, t0, t_end in self._sin:
            if t >= t0 and (t_end < 0 or t < t_end):
                d = d + A * math.sin(2 * math.pi * (t - t0) / T)
        if s.jump_time >= 0 and t >= s.jump_time:
            d = d + self._jump
        return self._p0 + d

    def _calc(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector(self.value(context.get_time()))
