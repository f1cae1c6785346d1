"""`hrc-drake compare-activation NAME`: one sanding experiment with both activation laws of Level 1.

Runs NAME twice, with level1.activation = predictive (the default, docs/constraints.md) and = paper
(000 Eq 17 as written), each into its own folder with the full outputs, then draws both on one
figure (constraints_both_modes.png: σ_b, distance outside the region, distance to the door) and
writes comparison.json with each run's worst values and failed checks.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Sequence, TextIO

from hrc_drake.control.one_side import ACTIVATIONS
from hrc_drake.experiments.runner import (EXIT_CHECK_FAILED, EXIT_OK, RunOutcome, UsageError,
                                          get_experiment, resolve_config, run_experiment)
from hrc_drake.outputs import read_signals

#: Metrics of each run set side by side (summary.json metrics of the sanding experiments).
COMPARED = ("min_distance_true_m", "outside_region_max_m", "boundary_sigma_max", "approach_phi_max")


def compare_activations(name: str, out_dir: Path, duration: float | None = None,
                        overrides: Sequence[str] = (), seed: int = 0, replay: bool = False,
                        stream: TextIO = sys.stderr) -> tuple[int, dict]:
    """Runs both modes and returns (exit code of the default-mode run, comparison dict)."""
    exp = get_experiment(name)
    if any(o.split("=", 1)[0].strip() == "level1.activation" for o in overrides):
        raise UsageError("--set level1.activation: compare-activation sets it itself")
    cfg = resolve_config(exp, overrides)        # bad input exits 2 before anything is simulated
    if not hasattr(cfg, "level1") or not hasattr(cfg.level1, "activation"):
        raise UsageError(f"{name}: has no level1.activation (a sanding experiment is needed)")
    out_dir = Path(out_dir)
    outcomes: dict[str, RunOutcome] = {}
    for mode in ACTIVATIONS:
        outcomes[mode] = run_experiment(name, out_dir / mode, duration=duration,
                                        overrides=[*overrides, f"level1.activation={mode}"],
                                        seed=seed, figures=True, replay=replay, stream=stream)
    from hrc_drake.cells.sanding.constraint_figures import constraints_figure

    runs = {mode: read_signals(o.out_dir / "signals.npz") for mode, o in outcomes.items()}
    fig = constraints_figure(runs, cfg, out_dir / "constraints_both_modes.png",
                             f"{name}: level1.activation = predictive (default) and paper (000 Eq 17)")
    comparison = {
        "experiment": name,
        "overrides": list(overrides),
        "figure": fig.name,
        "runs": {mode: {"folder": mode, "passed": o.summary["passed"],
                        "failed_checks": [c.name for c in o.checks if not c.passed],
                        "metrics": {k: o.summary["metrics"].get(k) for k in COMPARED}}
                 for mode, o in outcomes.items()},
    }
    (out_dir / "comparison.json").write_text(json.dumps(comparison, indent=2))
    code = EXIT_OK if outcomes[ACTIVATIONS[0]].summary["passed"] else EXIT_CHECK_FAILED
    return code, comparison
