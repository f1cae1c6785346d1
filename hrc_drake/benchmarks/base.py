"""A benchmark case: a named callable timed per call by `hrc-drake bench`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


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
