"""The physics-floor goal of `hrc-drake bench`: for each cell, the whole diagram without vision
against its physics floor (hrc_drake/cells/common/physics_floor.py: the same plant, scene and
contact, the arms replaying the joint commands the controllers gave in that run, by C++
trajectory sources instead of the controllers), both in simulated seconds per wall second over
the same simulated time, in one bench run. Goal: whole / floor >= 0.8 (the physics is
the only real cost)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

#: whole / floor must be at least this (issue "Performance", goal 3)
FLOOR_RATIO_GOAL = 0.8
#: simulated seconds of each of the two runs
FLOOR_SECONDS = {"quick": 1.0, "full": 4.0}


def _run(cell, seconds: float):
    """(simulated s per wall s, signals) of `seconds` of `cell` from its initial state."""
    from hrc_drake.cells.common.runtime import simulate_cell

    t0 = time.perf_counter()
    out = simulate_cell(cell, seconds)
    wall = out.wall_seconds if out.wall_seconds > 0 else time.perf_counter() - t0
    return out.duration / wall, out.signals


def floor_rows(quick: bool, only: tuple[str, ...] = ()) -> list[dict]:
    """One row per cell with a floor: {"cell", "experiment", "overrides", "simulated_seconds",
    "whole_rate", "floor_rate", "ratio", "goal", "verdict"} (rates in simulated s per wall s)."""
    from hrc_drake.experiments.base import RunContext
    from hrc_drake.experiments.registry import cells
    from hrc_drake.experiments.runner import get_experiment, resolve_config

    seconds = FLOOR_SECONDS["quick" if quick else "full"]
    rows = []
    for entry in cells().values():
        if entry.physics_floor is None or not entry.floor_experiment:
            continue
        if only and not any(o in entry.name or o in entry.floor_experiment for o in only):
            continue
        exp = get_experiment(entry.floor_experiment)
        cfg = resolve_config(exp, list(entry.floor_overrides))
        with tempfile.TemporaryDirectory() as tmp:
            cell = exp.build(RunContext(config=cfg, duration=seconds, seed=0, out_dir=Path(tmp), replay=False))
            whole, signals = _run(cell, seconds)
            floor, _ = _run(entry.physics_floor(cfg, cell, signals), seconds)
        ratio = whole / floor
        rows.append({"cell": entry.name, "experiment": entry.floor_experiment,
                     "overrides": list(entry.floor_overrides), "simulated_seconds": seconds,
                     "whole_rate": whole, "floor_rate": floor, "ratio": ratio, "goal": FLOOR_RATIO_GOAL,
                     "verdict": "pass" if ratio >= FLOOR_RATIO_GOAL else "fail"})
    return rows
