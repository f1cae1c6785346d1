"""Fixtures shared by several test folders.

The controller period of 000 (T_S) and the two tick helpers of the discrete-time levels and the
automatic cycle (tests/levels, tests/systems/references), and the automatic cycle's points and
parameters (tests/systems/references/test_automatic_cycle.py, tests/levels/test_closed_loop.py).
Each is a fixture of the same name.
"""

from __future__ import annotations

import pytest

#: The controller period of 000 (s).
T_S = 0.01
#: The automatic cycle's points (workpiece frame) and parameters.
POINTS = [[0.0, 0.0, 0.0], [0.1, 0.05, 0.0]]
CYCLE = dict(approach_distance=0.05, fast_speed=0.1, slow_speed=0.02, dwell_time=0.5, T_s=T_S)


def reach_tick(sim, k):
    """Brings the simulator to tick t_k = k T_s with the discrete updates of t_k still pending
    (outputs then show what the controller computes at t_k from the inputs fixed now)."""
    if k == 0:
        sim.Initialize()
    else:
        sim.AdvanceTo(k * T_S)


def run_tick_updates(sim, k):
    """Runs the pending discrete updates of t_k with the inputs fixed now (Drake handles the
    events due at the current time when asked to advance to it)."""
    sim.AdvanceTo(k * T_S)


@pytest.fixture(scope="session", name="T_S")
def t_s_fixture():
    return T_S


@pytest.fixture(scope="session", name="POINTS")
def points_fixture():
    return POINTS


@pytest.fixture(scope="session", name="CYCLE")
def cycle_fixture():
    return CYCLE


@pytest.fixture(scope="session", name="reach_tick")
def reach_tick_fixture():
    return reach_tick


@pytest.fixture(scope="session", name="run_tick_updates")
def run_tick_updates_fixture():
    return run_tick_updates


# --- the suite's wall time, for `hrc-drake bench` (goal "test suite": `make test` under 6 min)
_SUITE_T0: list[float] = []


def pytest_sessionstart(session):
    import time

    _SUITE_T0.append(time.perf_counter())


def pytest_sessionfinish(session, exitstatus):
    """The controller process (not an xdist worker) writes runs/test-suite.json: wall seconds of
    the whole session, the numbers of tests and workers, the exit status."""
    import json
    import os
    import time
    from pathlib import Path

    if hasattr(session.config, "workerinput") or not _SUITE_T0:
        return
    whole = session.config.args_source == pytest.Config.ArgsSource.TESTPATHS   # no paths given
    if not whole or session.config.option.keyword or session.config.option.markexpr:
        return  # only whole-suite runs are the suite's time (not a file or a -k / -m selection)
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    stats = {k: len(v) for k, v in (reporter.stats.items() if reporter else []) if k in ("passed", "failed", "skipped", "error")}
    record = {"wall_seconds": time.perf_counter() - _SUITE_T0[0], "exit_status": int(exitstatus),
              "workers": getattr(session.config.option, "numprocesses", None) or 0,
              "selected": session.testscollected, "outcomes": stats,
              "args": list(session.config.invocation_params.args), "finished_at": time.time(),
              "cpu_count": os.cpu_count()}
    out = Path(session.config.rootpath) / "runs" / "test-suite.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=2) + "\n")
