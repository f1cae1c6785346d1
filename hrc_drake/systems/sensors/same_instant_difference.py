"""The difference of two wrench readings, taken only from readings of the same instant.

The guided cell's Level 2 reads the handle's own wrench, the guide reading minus the treatment
reading (level2.force = guide_minus_treatment, hrc_drake/cells/guided/cell.py): the guide sensor
of 001_920554ab7f6b80e6.txt §7.1 sits above the handle and also carries the tool's contact
wrench, which the treatment sensor measures below it. The two cancel only when both readings are
of the same instant. A stalled stream repeats its last reading bit for bit; the stale-reading
guard (stale_reading_guard.py) lets `max_repeats` such repeats through before it calls the
reading lost, because a noise-free reading of a robot at rest repeats legitimately. On a tick
where one reading repeats and the other is new, their difference is the change of the contact
wrench over a tick, not the hand: with the treatment's lateral force chattering by ±3 N from tick
to tick, a treatment reading that stalled just before the hand took the handle gave Level 2 a
7 N "operator" force and one tick of guidance with nobody at the handle (campaign seed 98).

Discrete, periodic at `period` (offset 0); state: the previous samples a_prev, b_prev, the
previous output y_prev and a flag that a sample exists. For the samples a, b taken now:

    y = y_prev      if a sample exists, a and b are finite, and a ≡ a_prev or b ≡ b_prev (bit for bit);
    y = a − b       otherwise (a non-finite entry passes as NaN: the level holds on it).

When both readings repeat, a − b equals the last difference anyway; when one repeats, the last
same-instant difference is held for that tick. The hold lasts at most the guard's `max_repeats`
ticks: after them the repeated reading is NaN. As with the guard, the output is computed from the
inputs and the stored state with the same decision the update stores, so a consumer sampling it
at a tick sees what is recorded at that tick.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem


class SameInstantDifference(LeafSystem):
    """y = a − b, holding the last y on a tick where exactly one of a, b repeats bit for bit.

    Input ports:  "a", "b" (size each).
    Output port:  "a_minus_b" (size).
    Discrete state (3 size + 1): [a_prev, b_prev, y_prev, 1 once a sample exists].
    """

    def __init__(self, size: int, period: float) -> None:
        """
        Args:
            size: length of each reading, >= 1 (6 for a wrench).
            period: sample period (s), > 0: the consumer's period (the controller's T_s).
        """
        super().__init__()
        if int(size) != size or size < 1:
            raise ValueError(f"size must be a positive integer, got {size}")
        if not (period > 0.0 and math.isfinite(period)):
            raise ValueError(f"period must be > 0, got {period}")
        self._n = n = int(size)
        self._a = self.DeclareVectorInputPort("a", n)
        self._b = self.DeclareVectorInputPort("b", n)
        x0 = np.zeros(3 * n + 1)
        x0[: 3 * n] = np.nan
        self._x = self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, self._update)
        self.DeclareVectorOutputPort("a_minus_b", n, self._calc_out)

    def _decide(self, context: Context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(a, b, y) now from the inputs and the stored samples (module docstring)."""
        n = self._n
        a = np.array(self._a.Eval(context), dtype=float, copy=True)
        b = np.array(self._b.Eval(context), dtype=float, copy=True)
        x = context.get_discrete_state(self._x).get_value()
        if x[3 * n] > 0.5 and np.isfinite(a).all() and np.isfinite(b).all():
            same_a = a.tobytes() == np.ascontiguousarray(x[:n]).tobytes()
            same_b = b.tobytes() == np.ascontiguousarray(x[n:2 * n]).tobytes()
            if same_a or same_b:
                held = np.array(x[2 * n:3 * n], copy=True)
                if np.isfinite(held).all():
                    return a, b, held
        return a, b, a - b

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        a, b, y = self._decide(context)
        discrete_state.get_mutable_vector(self._x).SetFromVector(np.concatenate([a, b, y, [1.0]]))

    def _calc_out(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._decide(context)[2])
