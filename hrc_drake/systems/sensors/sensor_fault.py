"""A configurable fault on a sensor signal: a dropout (NaN) or a stale, frozen reading.

001_920554ab7f6b80e6.txt §7.1 reads both F/T sensors (guide and treatment) over UDP through a ROS
driver (netft_rdt_driver); its controller takes F_t, F_g once per T_s = 20 ms (§7.2 ii, Algorithm
line 1). Two ways such a reading fails are modelled here, on any vector signal:

    "nan":    the reading is lost and reported as such: out = NaN (every entry);
    "frozen": the stream stalls and the driver keeps publishing its last reading: out = the last
              value sampled before t_start, bit-identical (a finite, plausible, wrong force).

The fault is active for t_start <= t < t_end (t_end < 0: until the end of the run); outside that
window out = in (direct feedthrough, unchanged bits). The project's rule for sensor readings is
that non-finite or stale readings are detected, reported in the signals and handled by holding the
robot (hrc_drake/levels/hold.py): "nan" exercises the levels' hold on non-finite wrenches directly,
"frozen" exercises the detection of stale readings (stale_reading_guard.py).

Sampling (discrete, periodic at `period`, offset 0): at every tick outside the window the input is
stored (state = last good value); inside the window the state is left as it is. The state starts
as NaN (no reading yet), so a "frozen" fault that begins before the first sample outputs NaN.
Within one tick Drake computes every discrete update from the same pre-update context, so a
consumer sampling "out" at a tick (e.g. a controller or a StaleReadingGuard at the same period)
sees, at the first tick of a "frozen" window, exactly the value it sampled at the tick before.

Window edges are compared with a tolerance of 1e-6 period: a tick time k·period that floating
point puts one rounding step beside t_start or t_end (35 × 0.02 = 0.7000000000000001) counts as
on it, so the fault starts and ends on the tick the configuration names.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the config dataclass's
# annotations as types.
import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiagramBuilder,
    DiscreteValues,
    LeafSystem,
    OutputPort,
)

from hrc_drake.config import ConfigError, require_choice, require_nonnegative

#: The fault kinds of SensorFaultConfig.kind.
SENSOR_FAULT_KINDS = ("none", "nan", "frozen")

#: Window-edge tolerance, as a fraction of the sample period (see the module docstring).
_EDGE_TOLERANCE = 1e-6


@dataclass
class SensorFaultConfig:
    """A fault on one sensor signal (see the module docstring). Default: no fault.

    kind: "none" | "nan" | "frozen".
    t_start: start of the fault (s), >= 0.
    t_end: end of the fault (s, exclusive), > t_start; < 0 = until the end of the run.
    """

    kind: str = "none"
    t_start: float = 0.0    # s
    t_end: float = -1.0     # s; < 0: until the end of the run

    def validate(self, prefix: str) -> None:
        """Raises ConfigError("<prefix>.<key>: …") for the first invalid value."""
        require_choice(f"{prefix}.kind", self.kind, SENSOR_FAULT_KINDS)
        require_nonnegative(f"{prefix}.t_start", self.t_start)
        t_end = self.t_end
        if not (isinstance(t_end, (int, float)) and math.isfinite(t_end)):
            raise ConfigError(f"{prefix}.t_end: must be finite (got {t_end})")
        if t_end >= 0.0 and not t_end > self.t_start:
            raise ConfigError(f"{prefix}.t_end: must be > t_start = {self.t_start}, or < 0 for "
                              f"until the end of the run (got {t_end})")


class SensorFault(LeafSystem):
    """Passes a vector signal through, or replaces it by NaN or by its last sample in a window.

    Input port:  "in" (size).
    Output port: "out" (size): "in" outside [t_start, t_end); inside it NaN ("nan") or the last
                 value sampled before t_start ("frozen"); always "in" for kind "none".
    Discrete state (size): the last value sampled outside the window (NaN before the first).
    """

    def __init__(self, size: int, config: SensorFaultConfig, period: float) -> None:
        """
        Args:
            size: length of the signal, >= 1.
            config: the fault; validated (ConfigError naming "config.<key>").
            period: sample period (s), > 0; the period of the consumer (e.g. the controller's
                T_s) makes the frozen value the consumer's last fresh sample.
        """
        super().__init__()
        if int(size) != size or size < 1:
            raise ValueError(f"size must be a positive integer, got {size}")
        if not (period > 0.0 and math.isfinite(period)):
            raise ValueError(f"period must be > 0, got {period}")
        config.validate("config")
        self._size = int(size)
        self._kind = config.kind
        tol = _EDGE_TOLERANCE * float(period)
        self._t_on = float(config.t_start) - tol
        self._t_off = math.inf if config.t_end < 0.0 else float(config.t_end) - tol
        self._nan = np.full(self._size, np.nan)
        self._in = self.DeclareVectorInputPort("in", self._size)
        self._last = self.DeclareDiscreteState(BasicVector(np.full(self._size, np.nan)))
        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, self._sample)
        self.DeclareVectorOutputPort("out", self._size, self._calc_out)

    def active(self, t: float) -> bool:
        """True when the fault replaces the signal at time t (s)."""
        return self._kind != "none" and self._t_on <= t < self._t_off

    def _sample(self, context: Context, discrete_state: DiscreteValues) -> None:
        if self.active(context.get_time()):
            return  # the state keeps the last good value
        discrete_state.get_mutable_vector(self._last).SetFromVector(self._in.Eval(context))

    def _calc_out(self, context: Context, output: BasicVector) -> None:
        if not self.active(context.get_time()):
            output.SetFromVector(self._in.Eval(context))
        elif self._kind == "nan":
            output.SetFromVector(self._nan)
        else:  # "frozen"
            output.SetFromVector(context.get_discrete_state(self._last).get_value())


def add_sensor_fault(builder: DiagramBuilder, name: str, source_port: OutputPort,
                     config: SensorFaultConfig, period: float) -> OutputPort:
    """`source_port` with the fault `config` applied: `source_port` itself for kind "none" (no
    system added), else the "out" port of a SensorFault named `name`, added to `builder` and fed
    from `source_port`."""
    if config.kind == "none":
        config.validate("config")
        return source_port
    fault = builder.AddNamedSystem(name, SensorFault(source_port.size(), config, period))
    builder.Connect(source_port, fault.get_input_port())
    return fault.get_output_port()
