"""A campaign's summary.json and its violations figure (hrc_drake/sweep/campaign.py).

summary.json (shared/spec/outputs.md): `violations: {invariant: count}`, `trials` (requested),
`finished`, `crashed`, `worst: {invariant: [seeds]}` (the trials farthest on the wrong side of, or
closest to, the invariant's limit, worst first), the crashed seeds with their errors, the wall
time of this process (`wall_seconds`) and of every process of the campaign (`wall_seconds_total`,
with --resume), and the command that re-runs a trial.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from hrc_drake.sweep.spec import SweepSpec

#: how many seeds `worst` lists per invariant
WORST_SEEDS = 5


def _float(x: Any) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def _passed(x: Any) -> bool:
    return str(x) == "True"


def _badness_sign(limit_text: str) -> float:
    """+1 when a larger value is worse ("<= 1 mm", "== 0"), -1 when a smaller one is ("> 0 m")."""
    t = limit_text.strip()
    return -1.0 if t.startswith(">") else 1.0


def summarize(spec: SweepSpec, opts, rows: list[dict[str, str]], wall: float, workers: int,
              interrupted: str | None) -> dict[str, Any]:
    ran = [r for r in rows if r.get("status") == "ok"]
    crashed = [r for r in rows if r.get("status") != "ok"]
    violations, worst = {}, {}
    for name in spec.invariants:
        violations[name] = sum(not _passed(r.get(f"{name}:pass")) for r in ran)
        vals = [(r, _float(r.get(name))) for r in ran]
        vals = [(r, v) for r, v in vals if not math.isnan(v) or not _passed(r.get(f"{name}:pass"))]
        limits = [r.get(f"{name}:limit", "") for r in ran if r.get(f"{name}:limit")]
        sign = _badness_sign(limits[0]) if limits else 1.0
        failed = [(r, v) for r, v in vals if not _passed(r.get(f"{name}:pass"))]
        rest = [(r, v) for r, v in vals if _passed(r.get(f"{name}:pass"))]
        key = (lambda rv: -math.inf if math.isnan(rv[1]) else -sign * rv[1])   # worst first
        ordered = sorted(failed, key=key) + sorted(rest, key=key)
        worst[name] = [int(r["seed"]) for r, _ in ordered[:WORST_SEEDS]]
    trial_walls = [_float(r.get("wall_s")) for r in ran]
    trial_walls = [w for w in trial_walls if not math.isnan(w)]
    per_trial = float(np.mean(trial_walls)) if trial_walls else float("nan")
    return {
        "experiment": spec.experiment,
        "spec": str(spec.path),
        "set": list(opts.extra_set),
        "trials": opts.trials,
        "finished": len(rows),
        "crashed": len(crashed),
        "passed": sum(_passed(r.get("passed")) for r in ran),
        "violations": violations,
        "worst": worst,
        "crashed_seeds": {str(r["seed"]): r.get("error", "") for r in crashed},
        "interrupted": interrupted,
        "wall_seconds": wall,
        "workers": workers,
        "trial_wall_seconds_mean": per_trial,
        "trial_duration_s": opts.duration if opts.duration is not None else spec.duration,
        "parameters_that_matter": dict(sorted(figure_parameters(spec, rows)[1].items(), key=lambda kv: -kv[1])),
        "rerun": f"hrc-drake run {spec.experiment} --trial SEED"
                 + "".join(f" --set {s}" for s in opts.extra_set),
    }


def separation(values: list[float], violated: list[bool]) -> float:
    """How well one drawn parameter separates the violating trials from the others: |AUC - 0.5|
    of the rank statistic (Mann-Whitney U / n_bad n_good), 0 = no relation, 0.5 = every violating
    trial above (or below) every other."""
    v = np.asarray(values, float)
    bad = np.asarray(violated, bool)
    ok = np.isfinite(v)
    v, bad = v[ok], bad[ok]
    nb, ng = int(bad.sum()), int((~bad).sum())
    if nb == 0 or ng == 0:
        return 0.0
    order = np.argsort(v, kind="mergesort")
    ranks = np.empty(len(v))
    ranks[order] = np.arange(1, len(v) + 1)
    u = ranks[bad].sum() - nb * (nb + 1) / 2.0
    return float(abs(u / (nb * ng) - 0.5))


def figure_parameters(spec: SweepSpec, rows: list[dict[str, str]]) -> tuple[tuple[str, str] | None, dict[str, float]]:
    """The two scalar drawn parameters that matter most (the largest `separation` between the
    trials that violated an invariant and those that did not), with every parameter's score;
    the sweep file's `figure` when no trial violated one."""
    ran = [r for r in rows if r.get("status") == "ok"]
    violated = [not _passed(r.get("passed")) for r in ran]
    scores = {}
    for key, dist in spec.parameters.items():
        if key in spec._sizes or dist.kind == "choice":
            continue
        scores[key] = separation([_float(r.get(f"param:{key}")) for r in ran], violated)
    ranked = sorted(scores, key=lambda k: -scores[k])
    if any(violated) and len(ranked) >= 2 and scores[ranked[0]] > 0:
        return (ranked[0], ranked[1]), scores
    return spec.figure, scores


def violations_figure(spec: SweepSpec, rows: list[dict[str, str]], path: Path) -> Path | None:
    """Every trial over the two parameters that matter most (figure_parameters; passed, violated,
    crashed), and the violation count of each invariant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not rows:
        return None
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.2, 1]})
    axes, scores = figure_parameters(spec, rows)
    if axes:
        kx, ky = axes
        groups = (("passed", "tab:green", "o", lambda r: r.get("status") == "ok" and _passed(r.get("passed"))),
                  ("violated an invariant", "tab:red", "x",
                   lambda r: r.get("status") == "ok" and not _passed(r.get("passed"))),
                  ("crashed", "black", "s", lambda r: r.get("status") != "ok"))
        for label, color, marker, sel in groups:
            pts = [(_float(r.get(f"param:{kx}")), _float(r.get(f"param:{ky}"))) for r in rows if sel(r)]
            if pts:
                x, y = zip(*pts)
                ax.scatter(x, y, c=color, marker=marker, s=28, label=f"{label} ({len(pts)})")
        ax.set_xlabel(f"{kx} (separation {scores.get(kx, 0):.2f})")
        ax.set_ylabel(f"{ky} (separation {scores.get(ky, 0):.2f})")
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
    else:
        ax.axis("off")
    ran = [r for r in rows if r.get("status") == "ok"]
    names = list(spec.invariants)
    counts = [sum(not _passed(r.get(f"{n}:pass")) for r in ran) for n in names]
    bx.barh(range(len(names)), counts, color=["tab:red" if c else "tab:green" for c in counts])
    bx.set_yticks(range(len(names)), names, fontsize=8)
    bx.invert_yaxis()
    bx.set_xlabel(f"trials violating (of {len(ran)} run)")
    for i, c in enumerate(counts):
        bx.text(c, i, f" {c}", va="center", fontsize=8)
    bx.set_xlim(0, max(1, max(counts) * 1.2 if counts else 1))
    fig.suptitle(f"hrc-drake sweep {spec.experiment}: {len(rows)} trials", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
