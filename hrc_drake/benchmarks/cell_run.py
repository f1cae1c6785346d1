"""CellRun: the bench case of a whole cell: built on its first call (a warm-up call of `hrc-drake
bench`, not timed), then simulated `seconds` per call from its initial state (the Simulator's
construction and initialization and the collection of the signals included)."""

from __future__ import annotations

from typing import Callable


class CellRun:
    """Callable bench body: simulate_cell(build(), seconds); `last` keeps the last outcome."""

    def __init__(self, build: Callable[[], object], seconds: float) -> None:
        self.build, self.seconds = build, float(seconds)
        self.cell = None
        self.last = None

    def __call__(self):
        from hrc_drake.cells.common.runtime import simulate_cell

        if self.cell is None:
            self.cell = self.build()
        self.last = simulate_cell(self.cell, self.seconds)
        return self.last
