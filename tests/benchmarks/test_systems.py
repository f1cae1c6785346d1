"""The bench cases of the generic controller systems (hrc_drake/benchmarks/systems.py) run."""

from __future__ import annotations

from hrc_drake.benchmarks.systems import cases


def test_bench_cases_run():
    cs = cases(quick=True)
    names = [c.name for c in cs]
    assert len(set(names)) == len(names) and any("tick" in n for n in names)
    for c in cs:
        c.fn()
