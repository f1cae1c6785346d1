"""A benchmark case: a named callable timed per call by `hrc-drake bench`."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass
class BenchCase:
    """One micro-benchmark.

    Attributes:
        name: what is timed, e.g. "task_priority 4 levels 7-DoF".
        fn: the call to time; its return value is ignored.
        calls: how many calls to time (the runner reports median and p95 per call, µs).
        group: table section the case is printed in.
    """

    name: str
    fn: Callable[[], object]
    calls: int = 2000
    group: str = "control"


def per_call_us(fn: Callable[[], object], calls: int) -> np.ndarray:
    """Wall time of each of `calls` calls of `fn` (µs), after up to 20 warm-up calls."""
    for _ in range(min(20, calls)):
        fn()
    samples = np.empty(calls)
    clock = time.perf_counter
    for k in range(calls):
        t0 = clock()
        fn()
        samples[k] = clock() - t0
    return samples * 1e6
