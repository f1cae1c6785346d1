"""The figure of docs/two_tick_cycle.md from two guided-treatment runs:

    hrc-drake run guided-treatment --out runs/gt2 --no-replay
    hrc-drake run guided-treatment --out runs/gt1 --no-replay \
        --set level1.derivative_ticks=1 --set level2.derivative_ticks=1
    python docs/figures/two_tick_cycle.py runs/gt1 runs/gt2 docs/two_tick_cycle.png
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from hrc_drake.cells.guided.checks import axis_angle_deg
from hrc_drake.experiments.figure_style import new_figure, save_figure

F_Z_REF = -10.0   # N, diagrams/guided_cell.yaml level1.F_z_ref
ZOOM = (20.0, 20.6)  # s: a window of the held phase, the tool guided


def main(one_tick: Path, two_ticks: Path, out: Path) -> None:
    runs = {"one tick (001 Table lines 4-5)": dict(np.load(one_tick / "signals.npz")),
            "two ticks (default)": dict(np.load(two_ticks / "signals.npz"))}
    fig, ax = new_figure(3, 1, (9, 8), sharex=False, squeeze=True)
    for (label, s), color in zip(runs.items(), ("tab:red", "tab:blue")):
        t = s["robot/time"]
        ax[0].plot(t, s["robot/F_treat"][:, 2] - F_Z_REF, color=color, lw=0.6, label=label)
        ax[1].plot(t, axis_angle_deg(s), color=color, lw=0.8, label=label)
        m = (t >= ZOOM[0]) & (t <= ZOOM[1])
        ax[2].step(t[m], s["robot/phi1"][m, 0], where="post", color=color, lw=0.8, label=f"φ1,z, {label}")
        ax[2].plot(t[m], s["robot/sigma1"][m, 0], color=color, lw=1.8, ls=":",
                   label=f"σ1,z = F_z − F_z,ref, {label}")
    ax[0].axhspan(-2.67, 2.67, color="0.9", label="Eq 24 band ±2.67 N")
    ax[0].set_ylabel("F_z − F_z,ref [N]")
    ax[1].axhline(2.0, color="k", ls="--", lw=0.8, label="2° limit")
    ax[1].set_ylabel("tool axis to plate normal [deg]")
    ax[2].set_ylabel("φ1,z, σ1,z [N]")
    ax[2].set_xlabel("time [s]")
    ax[0].set_xlabel("time [s]")
    ax[1].set_xlabel("time [s]")
    for a in ax:
        a.legend(loc="upper right", fontsize=7)
    fig.suptitle("guided-treatment: the sign law's two-tick cycle with a one-tick and a two-tick force difference")
    save_figure(fig, out)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3]))
