"""HoldMonitor: one "hold" flag for a whole priority controller.

000_a0458bdf489b65e5.txt has no such flag; the project's robustness rule asks for one: a level that
outputs its holding equation (hrc_drake/levels/hold.py) or a command integrator that received a
non-finite command makes the robot hold, and whatever schedules the robot's motion (e.g. the
automatic cycle) must know it and pause.
"""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector, Context, LeafSystem


class HoldMonitor(LeafSystem):
    """Inputs "hold_0" .. "hold_{k-1}" (1 each; unconnected ones are ignored).
    Output "hold" (1): 1.0 when any input is > 0.5 or non-finite, else 0.0."""

    def __init__(self, k: int) -> None:
        super().__init__()
        if k <= 0:
            raise ValueError(f"k must be positive, got {k}")
        self._holds = [self.DeclareVectorInputPort(f"hold_{i}", 1) for i in range(k)]
        self.DeclareVectorOutputPort("hold", 1, self._calc_hold)

    def _calc_hold(self, context: Context, out: BasicVector) -> None:
        vals = [float(p.Eval(context)[0]) for p in self._holds if p.HasValue(context)]
        out.SetFromVector([1.0 if any((not math.isfinite(v)) or v > 0.5 for v in vals) else 0.0])
