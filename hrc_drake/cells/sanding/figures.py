"""Paper-style figures of the three sanding experiments (000_a0458bdf489b65e5.txt §5.3).

  approach_figures     Figs. 5a, 5b, 6, 7, 8   (first experiment)
  boundary_figures     Figs. 10, 11, 12, 13, 14 (second experiment; Fig. 13 with the
                       superellipsoid boundary mesh of 000 Eq 13)
  manual_auto_figures  Fig. 15-like timeline (mode, stage, point, d) and the tool path with the
                       automatic points (third experiment)

Each is `(signals, cfg, fig_dir) -> list[Path]` and reads only the logged signals (keys of
shared/spec/outputs.md) and the cell config. Matplotlib's Agg canvas is used directly (no pyplot
global state, no display; hrc_drake/experiments/figure_style.py). Orientation angles α, β, γ are
the controller's parametrization R_WT = R_WN Rx(α) Ry(β) Rz(γ), recovered from the logged Drake
RollPitchYaw `tool_rpy_W` with the cell's R_WN (config `robot.R_WN_rpy` if present, else Rx(π),
the project default). The boundary of Figs. 13 / 15 is hrc_drake.control.superellipsoid's
superellipsoid_mesh (the grid of the Meshcat overlay's mesh, coarser).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hrc_drake.control.orientation import angles_from_rotation, rot_x
from hrc_drake.control.superellipsoid import superellipsoid_mesh
from hrc_drake.cells.sanding.checks import (
    rpy_to_rotation,
    tool_in_workpiece,
    workpiece_pose_at,
)
from hrc_drake.experiments.figure_style import (label_time_axes, new_figure, new_figure_3d,
                                                save_figure)

#: Joint colours of the paper's Fig. 8: blue, brown, yellow, magenta, green, cyan.
JOINT_COLORS = ["#0072BD", "#A2142F", "#EDB120", "#C000C0", "#77AC30", "#4DBEEE"]
DARK_BLUE = "#00307A"
LIGHT_CYAN = "#33CCEE"
#: Grid of the boundary mesh drawn in Figs. 13 / 15 (rows, columns of superellipsoid_mesh).
MESH_LAT, MESH_LON = 23, 47


def _s(signals: dict[str, np.ndarray], key: str) -> np.ndarray:
    return np.asarray(signals[key if "/" in key else "robot/" + key], dtype=float)


def _has(signals: dict[str, np.ndarray], key: str) -> bool:
    return (key if "/" in key else "robot/" + key) in signals


def _R_WN(cfg: Any) -> np.ndarray:
    rpy = getattr(getattr(cfg, "robot", None), "R_WN_rpy", None)
    if rpy is None:
        rpy = getattr(cfg, "R_WN_rpy", None)
    if rpy is None:
        return rot_x(np.pi)
    return rpy_to_rotation(np.asarray(rpy, dtype=float))[0]


def controller_angles(signals: dict[str, np.ndarray], cfg: Any) -> np.ndarray:
    """(N, 3) α, β, γ of the logged tool orientation in the controller parametrization."""
    R_WN = _R_WN(cfg)
    R = rpy_to_rotation(_s(signals, "tool_rpy_W"))
    ang = np.array([angles_from_rotation(R_WN.T @ Rk) for Rk in R])
    ang[:, 2] = np.unwrap(ang[:, 2])
    return ang


def _C3(cfg: Any) -> np.ndarray:
    c = np.asarray(cfg.level3.C3, dtype=float)
    if c.ndim == 0:
        return np.full(6, float(c))
    return c if c.ndim == 1 else np.diag(c)


def _tool_v_W(signals: dict[str, np.ndarray]) -> np.ndarray:
    R = rpy_to_rotation(_s(signals, "tool_rpy_W"))
    return np.einsum("nij,nj->ni", R, _s(signals, "tool_twist_T")[:, :3])


def _plot_joint_rows(ax: np.ndarray, t: np.ndarray, rows: list[tuple[np.ndarray, str]]) -> None:
    for a, (data, label) in zip(ax[:, 0], rows):
        data = np.atleast_2d(data.T).T
        for j in range(data.shape[1]):
            a.plot(t, data[:, j], color=JOINT_COLORS[j % len(JOINT_COLORS)], lw=0.8)
        a.set_ylabel(label, fontsize=8)
    label_time_axes(ax[:, 0], alpha=0.3)


def _boundary(cfg: Any) -> tuple:
    """(center, W, H, M, m) of the Level 1 boundary superellipsoid (000 Eq 13)."""
    l1 = cfg.level1
    return (np.asarray(l1.center, dtype=float), l1.W, l1.H, l1.M, l1.m)


def _distance_row(a: Any, t: np.ndarray, d: np.ndarray, cfg: Any, lw: float) -> None:
    """The distance d (mm) on axes `a`, with the approach threshold ε_d."""
    a.plot(t, d * 1e3, color=DARK_BLUE, lw=lw)
    a.axhline(cfg.level1.eps_d * 1e3, color="tab:red", ls="--", lw=0.8, label="ε_d")
    a.set_ylabel("d [mm]")
    a.legend(fontsize=8)


def _flag_row(a: Any, t: np.ndarray, flag: np.ndarray, label: str) -> None:
    """A 0/1 signal as a step plot on axes `a`."""
    a.step(t, flag, where="post", color=DARK_BLUE)
    a.set_ylabel(label)
    a.set_ylim(-0.1, 1.1)


def control_signals_figure(signals: dict[str, np.ndarray], fig_dir: Path, name: str,
                           title: str) -> Path:
    """Figs. 8 / 14: q̈_c of each level, q̈_c, q̇_c, q_c (one colour per joint)."""
    t = _s(signals, "time")
    levels = sorted(k for k in signals if k.startswith("robot/qdd_level"))
    rows = [(_s(signals, k), f"$\\ddot q_c$ level {k[-1]}\n[rad/s²]") for k in levels]
    rows += [(_s(signals, "qdd_cmd"), "$\\ddot q_c$ [rad/s²]"),
             (_s(signals, "qd_cmd"), "$\\dot q_c$ [rad/s]"), (_s(signals, "q_cmd"), "$q_c$ [rad]")]
    fig, ax = new_figure(len(rows), 1, (8.0, 1.6 * len(rows) + 0.8))
    _plot_joint_rows(ax, t, rows)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, Path(fig_dir, name))


def orientation_figure(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path, name: str,
                       title: str) -> Path:
    """Figs. 6 / 11: α, β (actual thick, reference thin) and γ."""
    t = _s(signals, "time")
    ang = np.degrees(controller_angles(signals, cfg))
    fig, ax = new_figure(3, 1, (8.0, 6.5))
    if _has(signals, "o_ref"):
        o_ref = np.degrees(_s(signals, "o_ref"))
        for i in range(2):
            ax[i, 0].plot(t, o_ref[:, i], color=LIGHT_CYAN, lw=0.8, label="reference (vision)")
    for i, lab in enumerate(["α (roll)", "β (pitch)", "γ (yaw)"]):
        ax[i, 0].plot(t, ang[:, i], color=DARK_BLUE, lw=1.6, label="actual")
        ax[i, 0].set_ylabel(f"{lab} [deg]", fontsize=9)
        ax[i, 0].ticklabel_format(axis="y", useOffset=False)
    ax[0, 0].legend(fontsize=8, loc="best")
    label_time_axes(ax[:, 0], alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, Path(fig_dir, name))


def trajectory_figure(points: np.ndarray, fig_dir: Path, name: str, title: str,
                      frame: str = "world", boundary: tuple | None = None,
                      targets: np.ndarray | None = None) -> Path:
    """Figs. 7 / 13: 3-D tool path (triangle = start, circle = end), optional boundary mesh."""
    fig, ax = new_figure_3d((7.0, 6.5))
    P = np.asarray(points, dtype=float)
    ok = np.all(np.isfinite(P), axis=1)
    P = P[ok]
    if boundary is not None:
        # Rows from the -z pole up, so that the surface's normals point outwards (its shading).
        X, Y, Z = (g[::-1] for g in superellipsoid_mesh(*boundary, n_lat=MESH_LAT, n_lon=MESH_LON,
                                                        closed=True))
        ax.plot_surface(X, Y, Z, color="#FF69B4", alpha=0.12, linewidth=0.2,
                        edgecolor="#D04090")
    if len(P):
        ax.plot(P[:, 0], P[:, 1], P[:, 2], color=DARK_BLUE, lw=1.0)
        ax.scatter(*P[0], marker="^", s=60, color="k", label="start")
        ax.scatter(*P[-1], marker="o", s=60, color="tab:red", label="end")
    if targets is not None and len(targets):
        T = np.asarray(targets, dtype=float)
        ax.scatter(T[:, 0], T[:, 1], T[:, 2], marker="x", s=60, color="tab:green",
                   label="automatic points")
    ax.set_xlabel(f"x [m] ({frame})")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    if len(P) and boundary is None:
        span = np.ptp(P, axis=0).max()
        mid = 0.5 * (P.max(axis=0) + P.min(axis=0))
        half = max(0.5 * span, 0.02)
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(title, fontsize=10)
    return save_figure(fig, Path(fig_dir, name))


# --------------------------------------------------------------------------------------------

def approach_figures(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path) -> list[Path]:
    """Figs. 5a, 5b, 6, 7, 8 of the approach experiment."""
    t = _s(signals, "time")
    out: list[Path] = []
    C3 = _C3(cfg)
    F = _s(signals, "F_guide")
    v = _s(signals, "tool_twist_T")
    d = _s(signals, "d")
    # Fig. 5a.
    fig, ax = new_figure(3, 1, (8.0, 7.0))
    ax[0, 0].plot(t, -F[:, 2], color=DARK_BLUE, lw=1.2, label="−F_z [N]")
    ax[0, 0].plot(t, -C3[2] * v[:, 2], color=LIGHT_CYAN, lw=1.0, label="−C3,z v_n,z [N]")
    ax[0, 0].set_ylabel("force [N]")
    ax[0, 0].legend(fontsize=8)
    _distance_row(ax[1, 0], t, d, cfg, lw=1.2)
    _flag_row(ax[2, 0], t, _s(signals, "approach_active"), "approach active")
    label_time_axes(ax[:, 0], alpha=0.3)
    fig.suptitle("Approach constraint (000 Fig. 5a)", fontsize=10)
    out.append(save_figure(fig, Path(fig_dir, "fig5a_approach.png")))
    # Fig. 5b: ḋ vs d and the boundary ḋ = −(d − ε_d)/K_d1 of Eq 10.
    n_W = _s(signals, "n_W")
    d_dot = -np.einsum("ni,ni->n", n_W, _tool_v_W(signals))
    fig, ax = new_figure(1, 1, (7.0, 5.0), sharex=False)
    a = ax[0, 0]
    a.plot(d * 1e3, d_dot * 1e3, color=DARK_BLUE, lw=0.6, label="$\\dot d(d)$")
    dd = np.linspace(min(float(np.nanmin(d)), cfg.level1.eps_d), float(np.nanmax(d)), 200)
    a.plot(dd * 1e3, -(dd - cfg.level1.eps_d) / cfg.level1.K_d1 * 1e3, color="tab:red", lw=2.5,
           label="$\\dot d = -(d - \\epsilon_d)/K_{d1}$")
    a.set_xlabel("d [mm]")
    a.set_ylabel("$\\dot d$ [mm/s]")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    a.set_title("Distance reduction rate vs distance (000 Fig. 5b)", fontsize=10)
    out.append(save_figure(fig, Path(fig_dir, "fig5b_approach_phase.png")))
    out.append(orientation_figure(signals, cfg, fig_dir, "fig6_orientation.png",
                                  "Tool orientation angles, first experiment (000 Fig. 6)"))
    out.append(trajectory_figure(_s(signals, "tool_p_W"), fig_dir, "fig7_trajectory.png",
                                 "Tool trajectory, first experiment (000 Fig. 7)"))
    out.append(control_signals_figure(signals, fig_dir, "fig8_control.png",
                                      "Control signals, first experiment (000 Fig. 8)"))
    return out


def _mark_time(axes: np.ndarray, t_mark: float | None, label: str = "relocation") -> None:
    if t_mark is None:
        return
    for a in axes[:, 0]:
        a.axvline(t_mark, color="tab:gray", ls=":", lw=1.0)
    axes[0, 0].annotate(label, (t_mark, 1.0), xycoords=("data", "axes fraction"),
                        fontsize=7, color="tab:gray", ha="left", va="top")


def boundary_figures(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path,
                     relocation_time: float | None = None) -> list[Path]:
    """Figs. 10-14 of the boundary experiment (`relocation_time`, if given, is marked)."""
    t = _s(signals, "time")
    out: list[Path] = []
    # Fig. 10.
    fig, ax = new_figure(2, 1, (8.0, 5.5))
    ax[0, 0].plot(t, _s(signals, "boundary_phi"), color=DARK_BLUE, lw=1.0, label="φ_b")
    ax[0, 0].plot(t, _s(signals, "boundary_sigma"), color=LIGHT_CYAN, lw=1.0, label="σ_b")
    ax[0, 0].axhline(0.0, color="k", lw=0.6)
    ax[0, 0].legend(fontsize=8)
    ax[0, 0].set_ylabel("constraint functions")
    _flag_row(ax[1, 0], t, _s(signals, "boundary_active"), "boundary active")
    label_time_axes(ax[:, 0], alpha=0.3)
    _mark_time(ax, relocation_time)
    fig.suptitle("Boundary constraint (000 Fig. 10)", fontsize=10)
    out.append(save_figure(fig, Path(fig_dir, "fig10_boundary.png")))
    out.append(orientation_figure(signals, cfg, fig_dir, "fig11_orientation.png",
                                  "Tool orientation angles, second experiment (000 Fig. 11)"))
    # Fig. 12: tool guidance, C3 v vs F in the tool frame (x, y, z, angular z).
    C3 = _C3(cfg)
    F = _s(signals, "F_guide")
    v = _s(signals, "tool_twist_T")
    fig, ax = new_figure(4, 1, (8.0, 8.0))
    for a, (i, lab, unit) in zip(ax[:, 0], [(0, "x", "N"), (1, "y", "N"), (2, "z", "N"),
                                            (5, "angular z", "N·m")]):
        a.plot(t, F[:, i], color=DARK_BLUE, lw=1.0, label="operator")
        a.plot(t, C3[i] * v[:, i], color=LIGHT_CYAN, lw=1.0, label="C3 × tool velocity")
        a.set_ylabel(f"{lab} [{unit}]", fontsize=9)
    ax[0, 0].legend(fontsize=8)
    label_time_axes(ax[:, 0], alpha=0.3)
    _mark_time(ax, relocation_time)
    fig.suptitle("Tool guidance, tool frame (000 Fig. 12)", fontsize=10)
    out.append(save_figure(fig, Path(fig_dir, "fig12_guidance.png")))
    # Fig. 13: path in the boundary (workpiece) frame with the superellipsoid.
    out.append(trajectory_figure(_s(signals, "tool_p_boundary"), fig_dir, "fig13_trajectory.png",
                                 "Tool path and allowed region, workpiece frame (000 Fig. 13)",
                                 frame="workpiece O", boundary=_boundary(cfg)))
    out.append(control_signals_figure(signals, fig_dir, "fig14_control.png",
                                      "Control signals, second experiment (000 Fig. 14)"))
    return out


def manual_auto_figures(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path,
                        relocation_time: float | None = None) -> list[Path]:
    """Fig. 15-like timeline and the tool path with the automatic points (third experiment).

    The relocation is shaded from the logged workpiece motion; `relocation_time`, if given,
    is marked as well."""
    t = _s(signals, "time")
    out: list[Path] = []
    fig, ax = new_figure(4, 1, (8.0, 7.5))
    ax[0, 0].step(t, _s(signals, "mode"), where="post", color=DARK_BLUE)
    ax[0, 0].set_yticks([0, 1], ["automatic", "manual"])
    ax[0, 0].set_ylabel("mode")
    ax[1, 0].step(t, _s(signals, "auto_stage"), where="post", color=DARK_BLUE)
    ax[1, 0].set_yticks([1, 2, 3, 4])
    ax[1, 0].set_ylabel("stage")
    if _has(signals, "auto_point"):
        ax[2, 0].step(t, _s(signals, "auto_point"), where="post", color=DARK_BLUE)
        npts = np.asarray(cfg.automatic.points, dtype=float).reshape(-1, 3).shape[0]
        ax[2, 0].set_yticks(list(range(npts)))
    ax[2, 0].set_ylabel("point")
    _distance_row(ax[3, 0], t, _s(signals, "d"), cfg, lw=1.0)
    if _has(signals, "workpiece/X_true"):
        Xw = _s(signals, "workpiece/X_true")
        moving = np.linalg.norm(np.diff(Xw, axis=0), axis=1) > 1e-6
        tw = _s(signals, "workpiece/time")[1:]
        if moving.any():
            for a in ax[:, 0]:
                a.axvspan(tw[moving][0], tw[moving][-1], color="0.85", zorder=0)
    label_time_axes(ax[:, 0], alpha=0.3)
    _mark_time(ax, relocation_time)
    fig.suptitle("Manual / automatic operation (000 Fig. 15 timeline; grey: relocation)",
                 fontsize=10)
    out.append(save_figure(fig, Path(fig_dir, "fig15_timeline.png")))
    if _has(signals, "tool_p_boundary"):
        P = _s(signals, "tool_p_boundary")
    else:
        p_WO, R_WO = workpiece_pose_at(signals, t)
        P = tool_in_workpiece(_s(signals, "tool_p_W"), p_WO, R_WO)
    out.append(trajectory_figure(P, fig_dir, "fig15_trajectory.png",
                                 "Tool path, workpiece frame, with the automatic points",
                                 frame="workpiece O", boundary=_boundary(cfg),
                                 targets=np.asarray(cfg.automatic.points, dtype=float)))
    return out


__all__ = ["approach_figures", "boundary_figures", "manual_auto_figures",
           "superellipsoid_mesh", "controller_angles"]
