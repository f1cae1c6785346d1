"""Figure of Level 1's two constraints against their fixed limits (docs/constraints.md).

Three panels over time, one line per run (e.g. one per level1.activation):
  σ_b (000 Eq 13) of the tool with the band T_s u1⁺ (001 Eq 24) and 0 (000 Fig. 10: σ_b < 0);
  the tool's distance outside the boundary region (mm) with the checks' limit (OUTSIDE_MAX);
  the true distance of the tool's rigid tip to the door (mm) with ε_d and 0 (000 §1.3.3), and the
  sanding disc's contact force when it is logged.
Reads only logged signals (shared/spec/outputs.md) and the cell config.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hrc_drake.cells.sanding.checks import OUTSIDE_MAX, outside_region
from hrc_drake.experiments.figure_style import label_time_axes, new_figure, save_figure

COLORS = {"predictive": "#0072BD", "paper": "#D95319"}
#: Largest σ_b and distance outside (mm) drawn; a run that goes further is annotated instead.
SIGMA_SHOWN = 0.5
OUTSIDE_SHOWN_MM = 30.0


def constraints_figure(runs: Mapping[str, dict[str, np.ndarray]], cfg: Any, path: Path,
                       title: str = "") -> Path:
    """Writes the figure for `runs` (label -> signals) to `path` and returns it."""
    fig, ax = new_figure(3, 1, (9.0, 8.0), squeeze=True)
    band = cfg.T_s * cfg.level1.u1_plus
    eps_mm = 1e3 * cfg.level1.eps_d
    pad_ax = None
    for label, s in runs.items():
        t = s["robot/time"]
        c = COLORS.get(label)
        ax[0].plot(t, s["robot/boundary_sigma"], color=c, lw=0.9, label=label)
        out = s["robot/outside_region"] if "robot/outside_region" in s else outside_region(s, cfg)
        ax[1].plot(t, 1e3 * out, color=c, lw=0.9, label=label)
        d = s["robot/d_true"] if "robot/d_true" in s else s["robot/d"]
        ax[2].plot(t, 1e3 * d, color=c, lw=0.9, label=f"{label}: d (rigid tip)")
        if "robot/pad_contact_force" in s:
            if pad_ax is None:
                pad_ax = ax[2].twinx()
                pad_ax.set_ylabel("disc contact force (N)")
            pad_ax.plot(t, s["robot/pad_contact_force"], color=c, lw=0.6, ls=":",
                        label=f"{label}: disc force")
    ax[0].axhline(band, color="k", ls="--", lw=0.8, label=f"T_s u1+ = {band:.4g}")
    ax[0].axhline(0.0, color="0.5", lw=0.6)
    ax[0].set_ylabel("σ_b")
    lo = min(float(np.nanmin(s["robot/boundary_sigma"])) for s in runs.values())
    hi = max(float(np.nanmax(s["robot/boundary_sigma"])) for s in runs.values())
    top = min(max(hi, 10 * band), SIGMA_SHOWN)       # a run-away is drawn off scale, with its max
    ax[0].set_ylim(max(lo, -1.05) - 0.05, top + 0.05 * (top - max(lo, -1.05)))
    ax[1].axhline(1e3 * OUTSIDE_MAX, color="k", ls="--", lw=0.8, label=f"limit {1e3 * OUTSIDE_MAX:g} mm")
    ax[1].set_ylabel("outside the region (mm)")
    out_max = 0.0
    for label, s in runs.items():
        out = s["robot/outside_region"] if "robot/outside_region" in s else outside_region(s, cfg)
        out_max = max(out_max, float(np.nanmax(out)))
        s_max = float(np.nanmax(s["robot/boundary_sigma"]))
        if s_max > top or 1e3 * float(np.nanmax(out)) > OUTSIDE_SHOWN_MM:
            ax[1].annotate(f"{label}: max {s_max:.3g} in σ_b, {1e3 * float(np.nanmax(out)):.0f} mm outside "
                           "(off scale)", xy=(0.01, 0.85), xycoords="axes fraction", fontsize=8,
                           color=COLORS.get(label))
    ax[1].set_ylim(-0.1, min(max(1e3 * out_max, 2e3 * OUTSIDE_MAX), OUTSIDE_SHOWN_MM) * 1.05)
    ax[2].axhline(eps_mm, color="k", ls="--", lw=0.8, label=f"ε_d = {eps_mm:g} mm")
    ax[2].axhline(0.0, color="r", lw=0.8, label="surface")
    ax[2].set_ylabel("distance to the door (mm)")
    dmax = max(float(np.nanmax(1e3 * (s["robot/d_true"] if "robot/d_true" in s else s["robot/d"])))
               for s in runs.values())
    ax[2].set_ylim(-2.0, min(dmax, 40.0) + 2.0)
    label_time_axes(ax, "t (s)", lw=0.3)
    for a in ax:
        a.legend(loc="upper right", fontsize=7)
    if title:
        ax[0].set_title(title, fontsize=10)
    return save_figure(fig, path)
