"""`hrc-drake bench`: per-call timings of the control laws and systems, and realtime factors.

Prints a table, writes JSON and a figure next to it. The papers report 12-15 µs per full control
iteration in compiled C (000 §4.1, 001 §6); the table puts the project's numbers beside that.
The sanding cell's vision report (hrc_drake/benchmarks/vision.py `report`: pose error with a still
and a moving panel, wall time per camera update, simulated s per wall s with vision on and off,
against the goals of 000 §5.1) is printed after it and drawn in a second figure.
"""

from __future__ import annotations

import json
import platform
import sys
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np

from hrc_drake.benchmarks import compiled as compiled_cases
from hrc_drake.benchmarks import control as control_cases
from hrc_drake.benchmarks import systems as systems_cases
from hrc_drake.benchmarks import vision as vision_cases
from hrc_drake.benchmarks.base import BenchCase, per_call_us
from hrc_drake.experiments.registry import cells

PAPER_TICK_US = 15.0  # 000 §4.1 ("around 0.015 milliseconds"), 001 §6 ("around 15 microseconds")

# Short runs used to measure each experiment's simulated seconds per wall second.
EXPERIMENT_BENCH_SECONDS = {"quick": 2.0, "full": 6.0}


def time_case(case: BenchCase, quick: bool) -> dict:
    """Median and p95 of the per-call wall time of `case.fn`, in µs."""
    calls = max(20, case.calls // 10) if quick else case.calls
    us = per_call_us(case.fn, calls)
    return {"group": case.group, "name": case.name, "calls": calls,
            "median_us": float(np.median(us)), "p95_us": float(np.percentile(us, 95)),
            "vs_paper_tick": float(np.median(us) / PAPER_TICK_US)}


def collect_cases(quick: bool, only: Sequence[str] = ()) -> list[BenchCase]:
    """The generic cases (control laws, systems, vision), then every registered cell's."""
    cases: list[BenchCase] = []
    for generic in (control_cases, compiled_cases, systems_cases, vision_cases):
        cases.extend(generic.cases(quick))
    for cell in cells().values():
        cases.extend(cell.bench_cases(quick))
    if only:
        cases = [c for c in cases if any(o in c.group or o in c.name for o in only)]
    return cases


def bench_experiments(quick: bool, only: Sequence[str] = ()) -> list[dict]:
    """Runs every experiment for a short time (no figures, no replay) and reports realtime factors."""
    from hrc_drake.experiments.registry import experiments
    from hrc_drake.experiments.runner import run_experiment

    rows = []
    seconds = EXPERIMENT_BENCH_SECONDS["quick" if quick else "full"]
    for name, exp in experiments().items():
        if only and not any(o in name or o == "experiments" for o in only):
            continue
        duration = min(seconds, exp.default_duration)
        with tempfile.TemporaryDirectory() as tmp:
            devnull = open("/dev/null", "w")
            outcome = run_experiment(name, Path(tmp), duration=duration, figures=False, replay=False,
                                     stream=devnull)
            devnull.close()
        s = outcome.summary
        sim_wall = s["metrics"].get("sim_wall_seconds", s["wall_seconds"])
        rows.append({"experiment": name, "simulated_seconds": s["simulated_seconds"],
                     "wall_seconds": sim_wall,
                     "realtime_factor": s["simulated_seconds"] / sim_wall if sim_wall > 0 else float("inf"),
                     "run_wall_seconds": s["wall_seconds"]})
    return rows


def _figure(results: list[dict], experiments: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13, max(3.0, 0.32 * max(len(results), len(experiments)) + 1.5)),
                             gridspec_kw={"width_ratios": [2, 1]})
    ax = axes[0]
    if results:
        names = [f"{r['group']}: {r['name']}" for r in results]
        y = np.arange(len(results))
        ax.barh(y, [r["median_us"] for r in results], color="tab:blue", label="median")
        ax.scatter([r["p95_us"] for r in results], y, color="k", marker="|", s=80, label="p95")
        ax.axvline(PAPER_TICK_US, color="tab:red", ls="--", label="paper: 15 µs per tick (compiled C)")
        ax.set_yticks(y, names, fontsize=7)
        ax.set_xscale("log")
        ax.invert_yaxis()
        ax.set_xlabel("µs per call")
        ax.legend(fontsize=7, loc="lower right")
    ax.set_title("per-call timings")
    ax = axes[1]
    if experiments:
        y = np.arange(len(experiments))
        ax.barh(y, [e["realtime_factor"] for e in experiments], color="tab:green")
        ax.axvline(1.0, color="tab:red", ls="--", label="real time")
        ax.set_yticks(y, [e["experiment"] for e in experiments], fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("simulated s per wall s")
        ax.legend(fontsize=7)
    ax.set_title("experiments")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _vision_figure(rows: dict, path: Path) -> None:
    """Pose error (still / moving panel), wall time per camera update and realtime factors per sanding
    experiment, each against its goal."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from hrc_drake.benchmarks.vision import GOALS, SUMMARY_KEY

    names = [n for n in rows if n != SUMMARY_KEY]
    y = np.arange(len(names))
    fig, axes = plt.subplots(1, 4, figsize=(16, 2.4 + 0.9 * len(names)), sharey=True)
    panels = [("pos_mm", "pose error, position (mm)", GOALS["pos_mm"]),
              ("rot_deg", "pose error, rotation (deg)", GOALS["rot_deg"])]
    for ax, (key, title, goal) in zip(axes[:2], panels):
        for k, (label, color) in enumerate((("static", "tab:blue"), ("moving", "tab:orange"))):
            med, p95, mx = np.array([rows[n][label][key] for n in names]).T
            yy = y + (k - 0.5) * 0.35
            ax.barh(yy, p95, height=0.33, color=color, alpha=0.5, label=f"{label} panel: p95 (bar)")
            ax.scatter(med, yy, color=color, marker="o", s=18, label=f"{label}: median")
            ax.scatter(mx, yy, color=color, marker="x", s=28, label=f"{label}: max")
        ax.axvline(goal, color="tab:red", ls="--", label=f"goal {goal:g}")
        ax.set_title(title, fontsize=9)
    below = dict(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2, frameon=False)
    axes[0].legend(**below)
    ax = axes[2]
    for k, (key, color) in enumerate((("render_cloud", "tab:green"), ("icp", "tab:purple"), ("total", "tab:gray"))):
        med, p95, mx = np.array([rows[n]["update_ms"][key] for n in names]).T
        yy = y + (k - 1) * 0.27
        ax.barh(yy, p95, height=0.25, color=color, alpha=0.6, label=f"{key.replace('_', ' + ')}: p95")
        ax.scatter(med, yy, color=color, marker="o", s=14)
        ax.scatter(mx, yy, color=color, marker="x", s=22)
    ax.axvline(GOALS["update_ms"], color="tab:red", ls="--", label=f"one Kinect frame {GOALS['update_ms']:g} ms")
    ax.set_title("wall ms per camera update (o median, x max)", fontsize=9)
    ax.legend(**below)
    ax = axes[3]
    for k, (key, label, color) in enumerate((("realtime_factor_vision_on", "vision on", "tab:blue"),
                                             ("realtime_factor_vision_moving", "vision on, moving", "tab:orange"),
                                             ("realtime_factor_vision_off", "vision off", "tab:gray"))):
        ax.barh(y + (k - 1) * 0.27, [rows[n][key] for n in names], height=0.25, color=color, label=label)
    ax.axvline(GOALS["realtime_factor"], color="tab:red", ls="--", label="real time")
    ax.set_title("simulated s per wall s", fontsize=9)
    ax.legend(**below)
    axes[0].set_yticks(y, names, fontsize=8)
    axes[0].invert_yaxis()
    fig.suptitle("sanding cell, camera network + ICP (000 §5.1: about 1 mm)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def measure_goals(quick: bool, only: Sequence[str], results: list[dict], vision: dict | None, stream) -> dict:
    """The performance goals (hrc_drake/benchmarks/goals.py) from this run's timings, plus the
    physics floors and the scaling runs they need; printed as a table with verdicts."""
    from hrc_drake.benchmarks import goals as goal_defs
    from hrc_drake.benchmarks.physics_floor import floor_rows

    out: dict = {}
    out["compiled"] = compiled_cases.goal_rows(results)
    out["systems"] = goal_defs.systems_rows(results, out["compiled"])
    if _wants(only, "floor", "physics", "experiments"):
        out["physics_floor"] = floor_rows(quick)
    from hrc_drake.benchmarks.vision import SUMMARY_KEY

    if vision and SUMMARY_KEY in vision:
        out["vision"] = vision[SUMMARY_KEY]   # the worst sanding experiment
    scaling = []
    if _wants(only, "scaling", "compiled"):
        tick = compiled_cases.tick_scaling(quick)
        out["tick_scaling"] = tick
        scaling.append({"what": "task-priority solve vs levels (1-8) and joints (6, 7, 14)",
                        "verdict": compiled_cases.scaling_verdict(tick)})
    if _wants(only, "scaling", "vision"):
        from hrc_drake.benchmarks.vision import scaling_verdict, vision_scaling

        vis = vision_scaling(quick)
        out["vision_scaling"] = vis
        scaling.append({"what": "camera update vs cameras (1-6) and points", "verdict": scaling_verdict(vis)})
    out["scaling"] = scaling
    out["suite"] = goal_defs.suite_row(Path.cwd())
    goal_defs.print_goals(out, stream)
    return out


def _wants(only: Sequence[str], *keys: str) -> bool:
    return not only or any(o == k or k in o for o in only for k in keys)


def run_bench(quick: bool = False, out: Path = Path("runs/bench/bench.json"),
              only: Sequence[str] = (), stream=sys.stdout) -> dict:
    """Runs the benchmark, prints the tables, writes `out` (JSON), `out` with .png (timings figure) and,
    with the vision report, `out` with _vision.png."""
    results = []
    for case in collect_cases(quick, only):
        results.append(time_case(case, quick))
    experiments = bench_experiments(quick, only) if (not only or any(
        o == "experiments" or "-" in o for o in only)) else []

    w = max([len(f"{r['group']}: {r['name']}") for r in results] + [20])
    print(f"{'case':<{w}} {'median µs':>10} {'p95 µs':>10} {'× paper 15 µs':>14}", file=stream)
    group = None
    for r in results:
        if r["group"] != group:
            group = r["group"]
        print(f"{r['group'] + ': ' + r['name']:<{w}} {r['median_us']:10.1f} {r['p95_us']:10.1f} "
              f"{r['vs_paper_tick']:14.1f}", file=stream)
    if experiments:
        print(f"\n{'experiment':<24} {'sim s':>7} {'wall s':>8} {'sim s / wall s':>15} {'run wall s':>11}",
              file=stream)
        for e in experiments:
            print(f"{e['experiment']:<24} {e['simulated_seconds']:7.2f} {e['wall_seconds']:8.2f} "
                  f"{e['realtime_factor']:15.2f} {e['run_wall_seconds']:11.2f}", file=stream)
        print("(wall s: the simulation loop; run wall s: with building the diagram and writing outputs)",
              file=stream)
    vision = None
    if _wants(only, "vision", "sanding"):
        from hrc_drake.benchmarks.vision import report as vision_report

        print("", file=stream)
        vision = vision_report(quick, stream)
    goals = measure_goals(quick, only, results, vision, stream)
    report = {"quick": quick, "python": platform.python_version(), "machine": platform.machine(),
              "processor": platform.processor(), "paper_tick_us": PAPER_TICK_US,
              "cases": results, "experiments": experiments, "vision_sanding": vision, "goals": goals}
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + "\n")
    fig_path = out.with_suffix(".png")
    _figure(results, experiments, fig_path)
    written = [str(out), str(fig_path)]
    if vision:
        vision_fig = out.with_name(out.stem + "_vision.png")
        _vision_figure(vision, vision_fig)
        written.append(str(vision_fig))
    print(f"\nwrote {', '.join(written)}", file=stream)
    return report
