"""Detects a stale sensor reading (a value repeated bit for bit) and turns it into NaN.

The project's rule for sensor readings: non-finite or stale readings are detected, reported in the
signals and handled by holding the robot. The levels already hold on a non-finite wrench
(hrc_drake/levels/hold.py); a stale one is finite and plausible, so without this guard they would
act on it. In 001_920554ab7f6b80e6.txt the F/T readings come over UDP through a ROS driver (§7.1)
once per T_s = 20 ms (§7.2 ii); when the stream stalls the driver keeps publishing its last
reading. A stale F_t gives Ḟ_t = 0 in Algorithm lines 4-5 and a constant sign(φ_1) in Eq 33, so
Level 1 keeps commanding the same correction while the real force runs away.

A real F/T reading always carries noise or motion in its low bits, so a reading that is exactly
(bit-identically) equal to the previous sample means a stale driver. Discrete, periodic at
`period` (offset 0); state: the previous sample s_prev and its repeat count r_prev. The decision
for a sample s taken now (the input at the time of evaluation):

    r     = r_prev + 1   if s ≡ s_prev bit for bit (and s is finite), else 0;
    stale = r > max_repeats;
    out   = NaN (every entry) if stale, else s;         "stale" = 1.0 if stale, else 0.0.

The periodic update stores (s, min(r, max_repeats + 1)). The outputs are computed with the same
decision from the input and the stored state, so at a tick (where Drake evaluates every discrete
update from the same pre-update context) a consumer sampling "out" sees exactly the decision the
guard records at that tick: a constant input passes for samples 0 .. max_repeats and is NaN from
sample max_repeats + 1 on; the first sample that differs is passed again (recovery without delay).
A non-finite sample is never counted as a repeat: it reaches "out" as it is (the levels hold on
it) with "stale" = 0, a dropout rather than a stale reading.

max_repeats must cover legitimate repeats: a sensor sampled more slowly than `period` repeats each
reading (period_sensor / period − 1) times, and a simulated sensor without noise whose reading
settles to a floating-point fixed point (e.g. a robot at rest) repeats exactly too.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiagramBuilder,
    DiscreteValues,
    LeafSystem,
    OutputPort,
)


class StaleReadingGuard(LeafSystem):
    """NaN in place of a reading that has repeated bit for bit more than `max_repeats` times.

    Input port:   "in" (size).
    Output ports: "out" (size): "in" while fresh, NaN (every entry) while stale;
                  "stale" (1): 1.0 while stale, else 0.0.
    Discrete state (size + 2): [previous sample (size), its repeat count, 1 once a sample exists].
    """

    def __init__(self, size: int, period: float, max_repeats: int) -> None:
        """
        Args:
            size: length of the reading, >= 1.
            period: sample period (s), > 0; the consumer's period (e.g. the controller's T_s).
            max_repeats: how many consecutive bit-identical repeats are still fresh, >= 0; the
                detection delay of a stalled stream is max_repeats · period.
        """
        super().__init__()
        if int(size) != size or size < 1:
            raise ValueError(f"size must be a positive integer, got {size}")
        if not (period > 0.0 and math.isfinite(period)):
            raise ValueError(f"period must be > 0, got {period}")
        if int(max_repeats) != max_repeats or max_repeats < 0:
            raise ValueError(f"max_repeats must be an integer >= 0, got {max_repeats}")
        self._size = int(size)
        self._max = int(max_repeats)
        self._nan = np.full(self._size, np.nan)
        self._in = self.DeclareVectorInputPort("in", self._size)
        x0 = np.zeros(self._size + 2)
        x0[: self._size] = np.nan
        self._x = self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, self._update)
        self.DeclareVectorOutputPort("out", self._size, self._calc_out)
        self.DeclareVectorOutputPort("stale", 1, self._calc_stale)

    @property
    def max_repeats(self) -> int:
        """Consecutive bit-identical repeats still treated as fresh."""
        return self._max

    def _decide(self, context: Context) -> tuple[np.ndarray, int]:
        """(sample now, its repeat count) from the input and the stored previous sample."""
        s = np.array(self._in.Eval(context), dtype=float, copy=True)
        x = context.get_discrete_state(self._x).get_value()
        n = self._size
        prev = np.ascontiguousarray(x[:n])
        if x[n + 1] > 0.5 and np.isfinite(s).all() and s.tobytes() == prev.tobytes():
            return s, int(x[n]) + 1
        return s, 0

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        s, r = self._decide(context)
        x = np.empty(self._size + 2)
        x[: self._size] = s
        x[self._size] = min(r, self._max + 1)
        x[self._size + 1] = 1.0
        discrete_state.get_mutable_vector(self._x).SetFromVector(x)

    def _calc_out(self, context: Context, output: BasicVector) -> None:
        s, r = self._decide(context)
        output.SetFromVector(self._nan if r > self._max else s)

    def _calc_stale(self, context: Context, output: BasicVector) -> None:
        _, r = self._decide(context)
        output.SetFromVector([1.0 if r > self._max else 0.0])


def add_stale_guard(builder: DiagramBuilder, name: str, port: OutputPort, period: float,
                    max_repeats: int) -> tuple[OutputPort, OutputPort]:
    """A StaleReadingGuard named `name` on `port`, added to `builder`; returns its ("out",
    "stale") output ports."""
    guard = builder.AddNamedSystem(name, StaleReadingGuard(port.size(), period, max_repeats))
    builder.Connect(port, guard.get_input_port())
    return guard.GetOutputPort("out"), guard.GetOutputPort("stale")
