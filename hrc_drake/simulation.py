"""Running a Simulator in chunks with progress reports."""

from __future__ import annotations

import time
from typing import Callable

from pydrake.systems.analysis import Simulator


def advance_with_progress(simulator: Simulator, duration: float,
                          progress: Callable[[float], None] | None = None,
                          chunks: int = 10) -> float:
    """Advances `simulator` by `duration` seconds in `chunks` steps, calling progress(t) after each.

    Returns the wall-clock seconds spent.
    """
    context = simulator.get_context()
    t0 = context.get_time()
    start = time.perf_counter()
    for k in range(1, chunks + 1):
        simulator.AdvanceTo(t0 + duration * k / chunks)
        if progress is not None:
            progress(context.get_time())
    return time.perf_counter() - start
