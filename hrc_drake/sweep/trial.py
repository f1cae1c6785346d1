"""One trial of a campaign: draw its configuration from its seed, run it, monitor its invariants.

run_trial is what a Dask worker executes (hrc_drake/sweep/campaign.py) and what `hrc-drake run
NAME --trial SEED` prints: the same draw (hrc_drake/sweep/spec.py SweepSpec.draw), the same run
(hrc_drake/experiments/runner.py run_experiment with the trial's seed, so the sensor noise is
drawn from it too) and the same monitors (hrc_drake/sweep/invariants.py). A trial that raises is
a row with its error; it never stops the campaign.
"""

from __future__ import annotations

import io
import json
import os
import socket
import shutil
import time
import traceback
from pathlib import Path
from typing import Any, Sequence

from hrc_drake.sweep.invariants import evaluate
from hrc_drake.sweep.spec import SweepSpec, TrialDraw, load_spec


def trial_overrides(draw: TrialDraw, extra: Sequence[str]) -> list[str]:
    """The trial's --set list: the draw (parameters, faults, the file's `set`), then the
    campaign's own --set (which therefore wins)."""
    return list(draw.overrides) + list(extra)


def effective_values(values: dict[str, Any], extra: Sequence[str]) -> dict[str, Any]:
    """The drawn values as the trial ran them: a drawn parameter that the campaign's own --set
    also sets takes the --set value (it is applied after the draw)."""
    import yaml

    out = dict(values)
    for item in extra:
        key, sep, text = item.partition("=")
        if sep and key.strip() in out:
            out[key.strip()] = yaml.safe_load(text)
    return out


def flat_values(values: dict[str, Any]) -> dict[str, Any]:
    """The drawn values as CSV cells (a list as JSON text)."""
    return {f"param:{k}": (json.dumps(v) if isinstance(v, list) else v) for k, v in values.items()}


def run_trial(experiment: str, seed: int, duration: float | None = None, extra_set: Sequence[str] = (),
              out_root: Path | None = None, keep: str = "failed", spec_file: str | None = None) -> dict[str, Any]:
    """Runs trial `seed` of `experiment`'s campaign; returns its row (campaign.py COLUMNS order
    is set there). keep: "failed" (default: the outputs of a trial that violates an invariant or
    crashes stay in out_root/trials/<seed>), "all" or "none"."""
    from hrc_drake.experiments.runner import run_experiment

    wall0 = time.perf_counter()
    row: dict[str, Any] = {"seed": int(seed), "status": "ok", "passed": False, "error": "",
                           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    spec: SweepSpec | None = None
    try:
        spec = load_spec(experiment, Path(spec_file) if spec_file else None)
        draw = spec.draw(seed)
        row.update(flat_values(effective_values(draw.values, extra_set)))
        row["faults"] = json.dumps([{k: f[k] for k in ("kind", "t_start", "t_end") if k in f}
                                    | ({"camera": f["camera"]} if "camera" in f else {})
                                    for f in draw.faults])
        row["n_faults"] = len(draw.faults)
        dur = float(duration) if duration is not None else spec.duration
        out_dir = (Path(out_root) if out_root is not None else Path("runs") / "sweep" / experiment) / "trials" / str(seed)
        outcome = run_experiment(experiment, out_dir, duration=dur, overrides=trial_overrides(draw, extra_set),
                                 seed=int(seed), figures=False, replay=False, stream=io.StringIO())
        stopped = outcome.summary.get("stopped")
        if stopped:   # the simulation failed part-way (its signals so far are in out_dir)
            raise RuntimeError(f"the simulation {stopped}")
        results = evaluate(spec.invariants, outcome.signals, outcome.config, draw.faults, outcome.checks)
        row["sim_s"] = float(outcome.summary["simulated_seconds"])
        for r in results:
            row[f"{r.name}"] = r.value
            row[f"{r.name}:pass"] = bool(r.passed)
            row[f"{r.name}:limit"] = r.limit
        row["passed"] = all(r.passed for r in results)
        row["violations"] = ";".join(r.name for r in results if not r.passed)
        row["details"] = json.dumps({r.name: r.detail for r in results if not r.passed})
        if keep == "none" or (keep == "failed" and row["passed"]):
            shutil.rmtree(out_dir, ignore_errors=True)
        row["run_dir"] = str(out_dir) if out_dir.exists() else ""
    except Exception as e:  # noqa: BLE001 - a crashed trial is a row, the campaign goes on
        row["status"] = "crashed"
        row["error"] = f"{type(e).__name__}: {e}".replace("\n", " ")[:2000]
        row["traceback"] = traceback.format_exc()[-4000:]
    row["wall_s"] = time.perf_counter() - wall0
    return row
