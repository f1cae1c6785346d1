"""Figures of the guided-treatment experiment, drawn like 001_920554ab7f6b80e6.txt Figs. 6-8:
the constraint functions and Level 2's activation over time (Fig. 6), the tool path (Fig. 7)
and the per-level contributions to q̈_c (Fig. 8)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.patches import Rectangle

from hrc_drake.cells.guided.checks import force_band, held_stiffness, plate_frame_path
from hrc_drake.cells.guided.operator_scripts import TreatmentTimeline
from hrc_drake.experiments.figure_style import label_time_axes, new_figure, new_figure_3d, save_figure


def _phases(ax, cfg: Any) -> None:
    tl = TreatmentTimeline(cfg)
    for seg in (tl.table, tl.held):
        ax.axvspan(seg.t_attach, seg.t_detach, color="tab:green", alpha=0.08, lw=0)
    if cfg.plate.lift_time >= 0:
        ax.axvspan(tl.lift_start, tl.held_from, color="tab:orange", alpha=0.12, lw=0)


def constraints_figure(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path) -> list[Path]:
    """Fig. 6: σ1 (F_z − F_z,ref, F_α, F_β) with Eq 24's band, F_l with F_l,0, φ2, Level 2 active."""
    t = signals["robot/time"]
    fig, ax = new_figure(6, 1, size=(9.0, 11.0))
    ax = ax[:, 0]
    band, band_held = force_band(cfg), force_band(cfg, held_stiffness(cfg))
    ax[0].plot(t, signals["robot/sigma1"][:, 0], lw=0.6, label="sigma1,z = F_t,z - F_z,ref")
    for b, ls, lab in ((band, "--", "Eq 24 band, on the table"), (band_held, ":", "Eq 24 band, held")):
        ax[0].axhline(b, color="k", ls=ls, lw=0.8, label=lab)
        ax[0].axhline(-b, color="k", ls=ls, lw=0.8)
    ax[0].set_ylabel("N")
    ax[1].plot(t, signals["robot/sigma1"][:, 1], lw=0.6, label="sigma1,alpha = F_t,alpha")
    ax[1].plot(t, signals["robot/sigma1"][:, 2], lw=0.6, label="sigma1,beta = F_t,beta")
    ax[1].set_ylabel("N m")
    ax[2].plot(t, signals["robot/phi1"][:, 0], lw=0.5, label="phi1,z")
    ax[2].set_ylabel("N")
    F_l = np.hypot(signals["robot/F_level2"][:, 0], signals["robot/F_level2"][:, 1])
    ax[3].plot(t, F_l, lw=0.6, label="F_l (what Level 2 reads)")
    ax[3].axhline(cfg.level2.F_l0, color="k", ls="--", lw=0.8, label="F_l,0")
    ax[3].set_ylabel("N")
    ax[4].plot(t, signals["robot/phi2"], lw=0.6, label="phi2")
    ax[4].axhline(0.0, color="k", lw=0.5)
    ax[4].set_ylabel("N")
    ax[5].step(t, signals["robot/active2"], where="post", lw=0.8, label="Level 2 active")
    ax[5].set_ylim(-0.1, 1.1)
    for a in ax:
        _phases(a, cfg)
        a.legend(loc="upper right", fontsize=7)
    ax[0].set_title("guided-treatment: constraints (001 Fig. 6); green: operator guiding, orange: plate lifted")
    label_time_axes(ax, alpha=0.3)
    return [save_figure(fig, fig_dir / "constraints.png")]


def path_figure(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path) -> list[Path]:
    """Fig. 7: the tool path in the world (3-D) and on the plate (its frame O)."""
    p = signals["robot/tool_p_W"]
    fig, ax = new_figure_3d()
    ax.plot(p[:, 0], p[:, 1], p[:, 2], lw=0.8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("tool path in the world (001 Fig. 7)")
    out = [save_figure(fig, fig_dir / "tool_path_3d.png")]
    p_O = plate_frame_path(signals)
    tl = TreatmentTimeline(cfg)
    t = signals["robot/time"]
    fig, axs = new_figure(1, 1, size=(8.0, 4.5), sharex=False)
    a = axs[0, 0]
    for name, seg in (("on the table", tl.table), ("held", tl.held)):
        m = (t >= seg.t_attach) & (t < seg.t_detach + 3.0)
        a.plot(1e3 * p_O[m, 0], 1e3 * p_O[m, 1], lw=0.8, label=f"guided, plate {name}")
    a.add_patch(Rectangle((-95, -47.5), 190, 95, fill=False, color="k", lw=1.0, label="plate 190 x 95 mm"))
    a.set_aspect("equal")
    a.set_xlabel("plate x [mm]")
    a.set_ylabel("plate y [mm]")
    a.legend(fontsize=7)
    a.set_title("tool centre on the plate (its frame O)")
    out.append(save_figure(fig, fig_dir / "tool_path_plate.png"))
    return out


def levels_figure(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path) -> list[Path]:
    """Fig. 8: each level's contribution to q̈_c (norm over the joints) and q̇."""
    t = signals["robot/time"]
    fig, ax = new_figure(5, 1, size=(9.0, 9.0))
    ax = ax[:, 0]
    names = ("Level 1 treatment force", "Level 2 guidance", "Level 3 speed reduction", "Level 4 home")
    for i, name in enumerate(names):
        ax[i].plot(t, signals[f"robot/qdd_level{i + 1}"], lw=0.4)
        ax[i].set_ylabel("rad/s^2")
        ax[i].set_title(name, fontsize=8)
    ax[4].plot(t, signals["robot/qd"], lw=0.5)
    ax[4].set_ylabel("qd [rad/s]")
    for a in ax:
        _phases(a, cfg)
    label_time_axes(ax, alpha=0.3)
    return [save_figure(fig, fig_dir / "level_contributions.png")]
