"""Figures of the bimanual experiments, drawn like 003_add137451ab957de.txt Figs. 5-29: the WR
boundary constraint and its activation (Fig. 5), the board centre's path in the superellipsoid
(Fig. 6), the WR angles against their limits (Figs. 7-8), the STR boundary constraint (Figs. 9,
14), the brush path in the board's region (Figs. 10, 15, 19, 22), the treatment sensor (Figs.
12, 17, 21), the tool's roll and pitch (Fig. 18) and each level's contribution (Figs. 28-29)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hrc_drake.cells.bimanual.checks import (reference_boundary_sigma, str_boundary_band, tool_in_board_true,
                                             wr_boundary_band, wr_boundary_frame)
from hrc_drake.cells.bimanual.scene import BOARD_SIZE
from hrc_drake.control.superellipse import modified_superellipse_outline
from hrc_drake.control.superellipsoid import superellipsoid_mesh
from hrc_drake.experiments.figure_style import label_time_axes, new_figure, new_figure_3d, save_figure


def _boundary_constraint_figure(t: np.ndarray, sigma: np.ndarray, phi: np.ndarray, active: np.ndarray,
                                band: float, who: str, level: str, path: Path, extra=None) -> Path:
    """σ_who (thick), φ_who (thin), the limit and Eq 62's band above; the activation of `level`
    below (003 Figs. 5, 9, 14). `extra(ax)` may add curves to the upper axes."""
    fig, ax = new_figure(2, 1, size=(9.0, 5.5))
    ax = ax[:, 0]
    ax[0].plot(t, np.ravel(phi), lw=0.5, color="tab:cyan", label=f"phi_{who}")
    ax[0].plot(t, np.ravel(sigma), lw=1.4, color="navy", label=f"sigma_{who}")
    if extra is not None:
        extra(ax[0])
    ax[0].axhline(0.0, color="k", ls="--", lw=0.8, label="limit")
    ax[0].axhline(band, color="k", ls=":", lw=0.8, label="Eq 62 band")
    ax[0].set_ylim(-1.1, 1.5)
    ax[1].step(t, np.ravel(active), where="post", lw=0.8, label=f"{level} active")
    ax[1].set_ylim(-0.1, 1.1)
    for a in ax:
        a.legend(loc="upper right", fontsize=7)
    label_time_axes(ax, alpha=0.3)
    return save_figure(fig, path)


def wr_boundary_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Fig. 5: σ_w1, φ_w1 and σ_w1 of the reference; WR Level 1's activation."""
    ref = reference_boundary_sigma(signals, cfg)
    return [_boundary_constraint_figure(
        signals["wr/time"], signals["wr/sigma1"], signals["wr/phi1"], signals["wr/active1"], wr_boundary_band(cfg),
        "w1", "WR Level 1", Path(fig_dir) / "wr_boundary.png",
        extra=lambda a: a.plot(signals["wr/time"], ref, lw=0.6, color="tab:red", alpha=0.6,
                               label="sigma_w1 of the reference"))]


def wr_path_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Fig. 6: the board centre (thick) and its reference (thin) in the boundary frame, with the
    superellipsoid (3-D and top view)."""
    c, R = wr_boundary_frame(cfg)
    p = (signals["wr/p"][:, :3] - c) @ R
    r = (signals["wr/p_ref"][:, :3] - c) @ R
    l1 = cfg.wr.level1
    X, Y, Z = superellipsoid_mesh(np.zeros(3), l1.W, l1.H, l1.M, l1.m, n_lat=24, n_lon=48, closed=True)
    fig, ax = new_figure_3d()
    ax.plot_wireframe(X, Y, Z, color="pink", lw=0.4)
    ax.plot(*r.T, color="tab:red", lw=0.6, label="reference")
    ax.plot(*p.T, color="navy", lw=1.6, label="workpiece centre")
    ax.set_xlabel("x_b [m]"), ax.set_ylabel("y_b [m]"), ax.set_zlabel("z_b [m]")
    ax.legend(fontsize=7)
    out = [save_figure(fig, Path(fig_dir) / "wr_path_3d.png")]
    fig2, ax2 = new_figure(1, 1, size=(6.0, 6.0), sharex=False)
    a = ax2[0, 0]
    a.plot(X[12], Y[12], color="pink", lw=1.5, label="boundary (z_b = 0)")     # the equator row
    a.plot(r[:, 0], r[:, 1], color="tab:red", lw=0.6, label="reference")
    a.plot(p[:, 0], p[:, 1], color="navy", lw=1.6, label="workpiece centre")
    a.set_aspect("equal"), a.set_xlabel("x_b [m]"), a.set_ylabel("y_b [m]"), a.legend(fontsize=7), a.grid(alpha=0.3)
    out.append(save_figure(fig2, Path(fig_dir) / "wr_path_top.png"))
    return out


def wr_angles_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Figs. 7-8: α, β, γ of the board (thick) and their references (thin) with the limits."""
    t = signals["wr/time"]
    lim = cfg.wr.level2.angle_max_deg
    fig, ax = new_figure(3, 1, size=(9.0, 7.5))
    ax = ax[:, 0]
    for i, name in enumerate(("roll alpha", "pitch beta", "yaw gamma")):
        ax[i].plot(t, np.degrees(signals["wr/p_ref"][:, 3 + i]), color="tab:red", lw=0.6, label="reference")
        ax[i].plot(t, np.degrees(signals["wr/p"][:, 3 + i]), color="navy", lw=1.4, label="board")
        for s in (1, -1):
            ax[i].axhline(s * lim[i], color="k", ls="--", lw=0.8)
        ax[i].set_ylabel(f"{name} [deg]")
        ax[i].legend(loc="upper right", fontsize=7)
    label_time_axes(ax, alpha=0.3)
    return [save_figure(fig, Path(fig_dir) / "wr_angles.png")]


def str_boundary_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Figs. 9, 14: σ_s1, φ_s1; STR Level 1's activation."""
    return [_boundary_constraint_figure(
        signals["str/time"], signals["str/sigma1"], signals["str/phi1"], signals["str/active1"],
        str_boundary_band(cfg), "s1", "STR Level 1", Path(fig_dir) / "str_boundary.png")]


def str_region_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Figs. 10, 15, 19, 22: the brush centre (thick) and its reference (thin) in the board frame,
    the modified superellipse (003 Eq 28) and the board's edge."""
    l1 = cfg.str.level1
    outline = np.vstack([(o := modified_superellipse_outline(l1.W, l1.H, l1.m)), o[:1]])
    hx, hy = BOARD_SIZE[0] / 2, BOARD_SIZE[1] / 2
    fig, ax = new_figure(1, 1, size=(5.5, 7.0), sharex=False)
    a = ax[0, 0]
    a.plot(outline[:, 0], outline[:, 1], color="pink", lw=2.0, label="allowed region (Eq 28)")
    a.plot([-hx, hx, hx, -hx, -hx], [-hy, -hy, hy, hy, -hy], color="0.5", lw=1.0, label="board")
    a.plot(signals["str/p_sb_ref"][:, 0], signals["str/p_sb_ref"][:, 1], color="tab:red", lw=0.6, label="reference")
    a.plot(signals["str/p_sb"][:, 0], signals["str/p_sb"][:, 1], color="navy", lw=1.4, label="brush centre (as read)")
    p = tool_in_board_true(signals)
    a.plot(p[:, 0], p[:, 1], color="tab:green", lw=0.6, ls=":", label="brush centre (true board)")
    a.set_aspect("equal"), a.set_xlabel("x_sb [m]"), a.set_ylabel("y_sb [m]"), a.grid(alpha=0.3)
    a.legend(fontsize=7, loc="upper right")
    return [save_figure(fig, Path(fig_dir) / "str_region.png")]


def str_force_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Figs. 12, 17, 21: F_z, F_α, F_β of the treatment sensor with their references."""
    t, F = signals["str/time"], signals["str/F"]
    fig, ax = new_figure(3, 1, size=(9.0, 7.5))
    ax = ax[:, 0]
    for i, (k, name, ref, unit) in enumerate(((2, "F_z", cfg.str.level2.F_z_ref, "N"), (3, "F_alpha", 0.0, "N m"),
                                              (4, "F_beta", 0.0, "N m"))):
        ax[i].plot(t, F[:, k], lw=0.7, color="navy", label=name)
        ax[i].axhline(ref, color="k", ls="--", lw=0.8, label="reference")
        ax[i].set_ylabel(f"{name} [{unit}]")
        ax[i].legend(loc="upper right", fontsize=7)
    label_time_axes(ax, alpha=0.3)
    return [save_figure(fig, Path(fig_dir) / "str_force.png")]


def str_tool_angles_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Fig. 18: roll and pitch of the STR tool (controller parametrization about Rx(π))."""
    t = signals["str/time"]
    fig, ax = new_figure(2, 1, size=(9.0, 5.0))
    ax = ax[:, 0]
    for i, name in enumerate(("roll", "pitch")):
        ax[i].plot(t, np.degrees(signals["str/pose"][:, 3 + i]), lw=0.8, color="navy")
        ax[i].set_ylabel(f"{name} [deg]")
    label_time_axes(ax, alpha=0.3)
    return [save_figure(fig, Path(fig_dir) / "str_tool_angles.png")]


def levels_figure(signals: dict, cfg: Any, fig_dir: Path) -> list[Path]:
    """Figs. 28-29: each level's contribution ‖q̈_c,i − q̈_c,i−1‖ for both arms."""
    fig, ax = new_figure(2, 1, size=(9.0, 6.0), sharex=True)
    ax = ax[:, 0]
    for a, (g, n) in zip(ax, (("wr", 4), ("str", 3))):
        t = signals[f"{g}/time"]
        for i in range(1, n + 1):
            a.plot(t, np.linalg.norm(signals[f"{g}/qdd_level{i}"], axis=1), lw=0.6, label=f"{g.upper()} Level {i}")
        a.set_ylabel("|qdd_level| [rad/s^2]")
        a.set_yscale("symlog", linthresh=1e-3)
        a.legend(loc="upper right", fontsize=7)
    label_time_axes(ax, alpha=0.3)
    return [save_figure(fig, Path(fig_dir) / "level_contributions.png")]
