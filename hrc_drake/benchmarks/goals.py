"""The performance goals `hrc-drake bench` checks, each a ratio or a limit measured inside the one
bench run (the machines are shared and noisy: an absolute number is only a sanity check), with
its verdict. The limits are constants, fixed before any run (here, or in the module named):

1. compiled control math of each priority controller (sanding 3 levels, guided 4, WR 4, STR 3):
   <= 15 µs per tick (000 §4.1, 001 §6, 003 §5: 12-15 µs of compiled C) and >= 3x faster than
   Drake's DoDifferentialInverseKinematics on the same robot (hrc_drake/benchmarks/compiled.py
   GOAL_US, GOAL_SPEEDUP);
2. the same tick as the Drake systems (kinematics, levels, solver, integrator) <= 2x the
   compiled math;
3. each cell's whole diagram without vision >= 0.8x the simulated s per wall s of its physics
   floor (hrc_drake/benchmarks/physics_floor.py FLOOR_RATIO_GOAL);
4. every camera update within the 33 ms frame at p99, the pose error within its goal
   (hrc_drake/benchmarks/vision.py GOALS);
5. scaling: tick against levels and joints, vision against cameras and points (a table and a
   figure; the verdict says where the growth is not linear);
6. the test suite (`make test`) under 6 minutes: read from runs/test-suite.json, which the last
   whole-suite run wrote (tests/conftest.py); "not measured" without it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

from hrc_drake.benchmarks.compiled import GOAL_SPEEDUP

#: Goal 2: the Drake systems tick over the compiled math.
SYSTEMS_OVER_COMPILED_MAX = 2.0
#: Goal 6: `make test` wall time on this machine (s).
SUITE_SECONDS_MAX = 360.0

#: Goal 2's pairs: controller -> the bench case name (a substring) of its Drake systems tick.
DRAKE_TICK_CASES = {
    "sanding": "sanding tick, Drake systems (kinematics+proximity+3 levels+solver+integrator; level1.activation=paper)",
    "guided": "guided tick, Drake systems",
    "wr": "WR tick, Drake systems",
    "str": "STR tick, Drake systems",
}


def _median(results: Sequence[dict], name_part: str) -> float | None:
    for r in results:
        if name_part in r["name"]:
            return float(r["median_us"])
    return None


def systems_rows(results: Sequence[dict], compiled: Sequence[dict]) -> list[dict]:
    """Goal 2: one row per controller with both timings in `results`."""
    rows = []
    for c in compiled:
        drake = _median(results, DRAKE_TICK_CASES.get(c["controller"], "\0"))
        if drake is None or not c.get("compiled_us"):
            continue
        ratio = drake / c["compiled_us"]
        rows.append({"controller": c["controller"], "drake_systems_us": drake, "compiled_us": c["compiled_us"],
                     "ratio": ratio, "goal": SYSTEMS_OVER_COMPILED_MAX,
                     "verdict": "pass" if ratio <= SYSTEMS_OVER_COMPILED_MAX else "fail"})
    return rows


def suite_row(root: Path) -> dict:
    """Goal 6 from runs/test-suite.json under `root` (the checkout)."""
    path = root / "runs" / "test-suite.json"
    if not path.is_file():
        return {"wall_seconds": None, "goal": SUITE_SECONDS_MAX, "verdict": "not measured",
                "source": str(path)}
    rec = json.loads(path.read_text())
    wall = float(rec["wall_seconds"])
    ok = wall <= SUITE_SECONDS_MAX and rec.get("exit_status", 1) == 0
    return {"wall_seconds": wall, "goal": SUITE_SECONDS_MAX, "workers": rec.get("workers"),
            "outcomes": rec.get("outcomes"), "exit_status": rec.get("exit_status"),
            "verdict": "pass" if ok else "fail", "source": str(path)}


def print_goals(goals: dict, stream) -> None:
    """The goal table: one line per measured item, its value, its limit and the verdict."""
    print("\nperformance goals (limits fixed before the run)", file=stream)
    for c in goals.get("compiled", []):
        if c["verdict"] == "missing":
            print(f"  1 compiled {c['controller']:<8} not timed in this run (--only)", file=stream)
            continue
        print(f"  1 compiled {c['controller']:<8} {c['compiled_us']:8.2f} µs per tick (numpy {c['reference_us']:.1f}, "
              f"DoDiffIK {c['diff_ik_us']:.1f}: {c['speedup_vs_diff_ik']:.1f}x)   goal <= {c['goal_us']:g} µs and "
              f">= {GOAL_SPEEDUP:g}x DoDiffIK   {c['verdict'].upper()}", file=stream)
    for s in goals.get("systems", []):
        print(f"  2 drake systems {s['controller']:<8} {s['drake_systems_us']:8.1f} µs = {s['ratio']:.1f}x compiled   "
              f"goal <= {s['goal']:g}x   {s['verdict'].upper()}", file=stream)
    for f in goals.get("physics_floor", []):
        print(f"  3 physics floor {f['cell']:<14} whole {f['whole_rate']:.2f} / floor {f['floor_rate']:.2f} sim s per wall s"
              f" = {f['ratio']:.2f}   goal >= {f['goal']:g}   {f['verdict'].upper()}", file=stream)
    v = goals.get("vision")
    if v:
        print(f"  4 vision camera update p99 {v['p99_ms']:.1f} ms (limit {v['limit_ms']:g} ms), pose error max "
              f"{v.get('pos_mm_max', float('nan')):.2f} mm ({v.get('accuracy_verdict', '?')})   {v['verdict'].upper()}",
              file=stream)
    for s in goals.get("scaling", []):
        verdict = str(s["verdict"]).replace("\n", "\n      ")
        print(f"  5 scaling {s['what']}:\n      {verdict}", file=stream)
    t = goals.get("suite")
    if t:
        wall = "not measured" if t["wall_seconds"] is None else f"{t['wall_seconds']:.0f} s"
        print(f"  6 test suite (make test) {wall}   goal <= {t['goal']:g} s   {t['verdict'].upper()}", file=stream)
