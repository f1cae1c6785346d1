"""Runs a named experiment and writes the files of the output contract (shared/spec/outputs.md).

Exit codes: 0 = finished and every check passed; 1 = a check failed, or the simulation failed
(files still written: the signals logged until then, a summary saying why); 2 = bad usage or
invalid configuration (nothing simulated); 130 = interrupted by Ctrl-C during the simulation
(the signals so far and a summary that says so are written).
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence, TextIO

import numpy as np

from hrc_drake.config import ConfigError, apply_overrides, config_to_dict
from hrc_drake.experiments.base import Check, Experiment, RunContext
from hrc_drake.outputs import write_signals, write_summary

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_USAGE = 2
#: Ctrl-C: the run wrote what it simulated (128 + SIGINT, as a shell reports it)
EXIT_INTERRUPTED = 130


class UsageError(Exception):
    """Bad command-line usage; the runner exits 2 without simulating."""


@dataclass
class RunOutcome:
    exit_code: int
    out_dir: Path
    summary: dict[str, Any]
    checks: list[Check]
    #: the logged signals and the resolved configuration of the run (for callers that evaluate
    #: more than the checks, e.g. a campaign's invariants, hrc_drake/sweep/invariants.py)
    signals: dict[str, np.ndarray] | None = None
    config: Any = None


def _experiments() -> dict[str, Experiment]:
    from hrc_drake.experiments.registry import experiments

    return experiments()


def get_experiment(name: str) -> Experiment:
    exps = _experiments()
    if name not in exps:
        raise UsageError(f"unknown experiment {name!r}; valid names: {', '.join(exps)}")
    return exps[name]


def resolve_config(exp: Experiment, overrides: Sequence[str] = (), base: Any = None) -> Any:
    """The experiment's configuration with overrides, validated (ConfigError if invalid).
    base: exp.default_config() already loaded (copied here, never changed), for callers that
    resolve many configurations (a campaign's draws)."""
    import copy

    cfg = apply_overrides(exp.default_config() if base is None else copy.deepcopy(base), overrides)
    keys = {item.split("=", 1)[0].strip() for item in overrides}
    cfg = exp.derive(cfg, lambda key: any(key == k or key.startswith(k + ".") for k in keys))
    cfg.validate()
    return cfg


def prepare_out_dir(out_dir: Path) -> Path:
    """Creates `out_dir` (and figures/) or raises UsageError if it cannot be written."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "figures").mkdir(exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {out_dir}: cannot create the output folder ({e.strerror})") from e
    if not os.access(out_dir, os.W_OK) or not os.access(out_dir / "figures", os.W_OK):
        raise UsageError(f"--out {out_dir}: the output folder is not writable")
    return out_dir


def _progress_printer(name: str, duration: float, stream: TextIO):
    start = time.perf_counter()

    def progress(t: float) -> None:
        wall = time.perf_counter() - start
        stream.write(f"[{name}] t = {t:7.2f} / {duration:.2f} s ({100 * t / duration:5.1f} %), wall {wall:6.1f} s\n")
        stream.flush()

    return progress


def _non_finite_report(signals: dict[str, np.ndarray]) -> list[str]:
    return [k for k, v in signals.items() if not np.all(np.isfinite(v))]


def run_experiment(name: str, out_dir: Path, duration: float | None = None,
                   overrides: Sequence[str] = (), seed: int = 0, figures: bool = True,
                   replay: bool = True, stream: TextIO = sys.stderr, live_meshcat: bool = False,
                   realtime_rate: float = 0.0, teleop: str | None = None,
                   interactive: bool = False) -> RunOutcome:
    """Runs experiment `name`; raises UsageError / ConfigError before simulating on bad input.
    teleop: live teleoperation from the browser ("gamepad" | "keys"; needs live_meshcat and an
    experiment that takes it, Experiment.teleop_modes). interactive: the operator is the person
    at the page (needs live_meshcat and Experiment.interactive): real time (realtime_rate 1
    unless given), paused and stopped from the page, duration Experiment.interactive_duration
    unless given, checked by the experiment's FREE_CHECKS."""
    exp = get_experiment(name)
    if interactive:
        if not exp.interactive:
            usable = [n for n, e in _experiments().items() if e.interactive]
            raise UsageError(f"--interactive: {name} cannot be guided from the page; these can: "
                             + ", ".join(usable))
        if not live_meshcat:
            raise UsageError("--interactive: needs --meshcat (the page the operator guides the robot from)")
        if teleop is None and exp.teleop_modes:     # keys by default: every browser has them
            teleop = "keys" if "keys" in exp.teleop_modes else exp.teleop_modes[0]
    if teleop is not None:
        if teleop not in exp.teleop_modes:
            raise UsageError(f"--teleop: {name} takes " + (f"one of {', '.join(exp.teleop_modes)}"
                                                           if exp.teleop_modes else "no live teleoperation")
                             + f" (got {teleop!r})")
        if not live_meshcat:
            raise UsageError("--teleop: needs --meshcat (the page the operator drives the robots from)")
    cfg = resolve_config(exp, overrides)
    if duration is None:
        duration = exp.interactive_duration if interactive else exp.duration_for(cfg)
    if not (np.isfinite(duration) and duration > 0):
        raise UsageError(f"--duration: must be > 0 (got {duration})")
    if not (np.isfinite(realtime_rate) and realtime_rate >= 0):
        raise UsageError(f"--realtime-rate: must be >= 0 (got {realtime_rate})")
    out_dir = prepare_out_dir(Path(out_dir))

    ctx = RunContext(config=cfg, duration=float(duration), seed=int(seed), out_dir=out_dir,
                     replay=replay and exp.has_scene,
                     progress=_progress_printer(name, float(duration), stream),
                     live_meshcat=live_meshcat and exp.has_scene, realtime_rate=realtime_rate, teleop=teleop,
                     interactive=interactive)
    wall0 = time.perf_counter()
    result = exp.run(ctx)
    wall = time.perf_counter() - wall0

    write_signals(out_dir / "signals.npz", result.signals)
    if result.simulated_seconds is not None:
        duration = float(result.simulated_seconds)
    checks = exp.free_checks(result.signals, cfg) if interactive else exp.checks(result.signals, cfg)
    non_finite = _non_finite_report(result.signals)
    checks.append(Check("signals_finite", float(len(non_finite)), "== 0", not non_finite,
                        "every logged signal is finite" + (f" (non-finite: {', '.join(non_finite)})" if non_finite else "")))
    if result.stopped is not None:
        checks.append(Check("run_completed", float(duration), f"== {float(ctx.duration):g} s simulated", False,
                            f"the run ended early: {result.stopped}"))
    fig_paths: list[Path] = []
    if figures:
        try:
            fig_paths = (exp.free_figures if interactive else exp.figures)(result.signals, cfg, out_dir / "figures")
        except Exception as e:  # noqa: BLE001 - a shortened run may lack what a figure shows
            if result.stopped is None:
                raise
            result.notes.append(f"figures not drawn from the shortened run: {type(e).__name__}: {e}")
    replay_path = None
    if result.replay_html is not None:
        replay_path = out_dir / "replay.html"
        replay_path.write_text(result.replay_html)

    summary = {
        "experiment": exp.name,
        "paper": exp.paper,
        "figure": exp.figure,
        "description": exp.summary,
        "parameters": config_to_dict(cfg),
        "overrides": list(overrides),
        "seed": seed,
        "interactive": bool(interactive),
        "stopped": result.stopped,
        "interrupted": bool(result.interrupted),
        "requested_seconds": float(ctx.duration),
        "simulated_seconds": float(duration),
        "wall_seconds": wall,
        "realtime_factor": float(duration) / wall if wall > 0 else float("inf"),
        "metrics": result.metrics,
        "notes": result.notes,
        "checks": [c.__dict__ for c in checks],
        "passed": all(c.passed for c in checks),
        "files": {
            "signals": "signals.npz",
            "figures": [str(p.relative_to(out_dir)) for p in fig_paths],
            "replay": "replay.html" if replay_path else None,
        },
    }
    write_summary(out_dir / "summary.json", summary)
    code = EXIT_INTERRUPTED if result.interrupted else (EXIT_OK if summary["passed"] else EXIT_CHECK_FAILED)
    return RunOutcome(exit_code=code, out_dir=out_dir, summary=summary, checks=checks,
                      signals=result.signals, config=cfg)


__all__ = ["ConfigError", "UsageError", "RunOutcome", "run_experiment", "get_experiment",
           "resolve_config", "EXIT_OK", "EXIT_CHECK_FAILED", "EXIT_USAGE", "EXIT_INTERRUPTED"]
