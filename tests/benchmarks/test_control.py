"""The control bench cases (hrc_drake/benchmarks/control.py) run and solve the stacks they claim to."""

from __future__ import annotations

import numpy as np

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.benchmarks.control import cases
from hrc_drake.control.task_priority import TaskPriorityResult


def test_control_bench_cases_run():
    cs = cases(quick=True)
    assert len(cs) >= 20 and all(isinstance(c, BenchCase) for c in cs)
    names = [c.name for c in cs]
    assert len(set(names)) == len(names)
    assert any("2+2+6" in n and "6-DoF" in n for n in names)
    assert any("3+1+6+7" in n and "7-DoF" in n for n in names)
    for c in cs:
        out = c.fn()
        if isinstance(out, TaskPriorityResult):
            assert np.all(np.isfinite(out.qdd)) and sum(out.ranks) > 0
