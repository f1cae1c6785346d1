"""The camera network's figure of a sanding run (vision.mode = "cameras"): the cameras' believed
poses against the truth over time (how far each misplaces the workpiece, its status, the online
refinement's corrections) and the workpiece pose error the controller saw (signals of
hrc_drake/cells/sanding/camera_pose_source.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hrc_drake.cells.sanding.camera_checks import BUMP_RECOVERY_TIME, POSE_ERROR_MAX, _bumps, _camera_names
from hrc_drake.experiments.figure_style import label_time_axes, new_figure, save_figure


def extrinsics_figure(signals: dict[str, np.ndarray], cfg, path: Path, title: str) -> list[Path]:
    """Three panels over time: per camera the believed pose's misplacement of the workpiece
    (mm) with its status (shaded while recalibrating, dropped marked), the refinement's
    corrections (mm), and the estimate's position error (mm) with the 1 mm limit and the bump
    windows. [] without the signals."""
    if "vision/extrinsic_error_at_workpiece" not in signals or len(signals["vision/time"]) < 2:
        return []
    tv = signals["vision/time"]
    err = 1e3 * signals["vision/extrinsic_error_at_workpiece"]
    corr = 1e3 * signals["vision/camera_correction"]
    status = signals["vision/camera_status"]
    names = _camera_names(cfg)
    fig, axes = new_figure(3, 1, size=(9.0, 7.0))
    ax = axes[:, 0]
    for k, name in enumerate(names[:err.shape[1]]):
        line, = ax[0].plot(tv, err[:, k], label=name)
        re = status[:, k] >= 1
        if re.any():
            ax[0].fill_between(tv, 0, err[:, k], where=re, color=line.get_color(), alpha=0.25)
        ax[1].plot(tv, corr[:, k], label=name, lw=0.8)
    ax[0].axhline(1e3 * POSE_ERROR_MAX, color="k", ls="--", lw=0.8)
    ax[0].set_ylabel("belief misplaces\nworkpiece [mm]")
    ax[0].legend(fontsize=8, loc="upper right", title="shaded: recalibrating", title_fontsize=7)
    ax[1].set_ylabel("refinement\ncorrection [mm]")
    ax[1].set_yscale("symlog", linthresh=1.0)
    tw = signals["workpiece/time"]
    pe = 1e3 * signals["workpiece/pose_error"][:, 0]
    usable = signals["workpiece/est_valid"] > 0.5
    ax[2].plot(tw, np.where(usable, pe, np.nan), color="#333", lw=0.8)
    ax[2].axhline(1e3 * POSE_ERROR_MAX, color="r", ls="--", lw=0.8, label="1 mm (000 §5.1)")
    for _, tb in _bumps(cfg):
        for a in ax:
            a.axvspan(tb, tb + BUMP_RECOVERY_TIME, color="orange", alpha=0.12)
    ax[2].set_ylabel("estimate position\nerror [mm]")
    ax[2].legend(fontsize=8, loc="upper right")
    label_time_axes(ax)
    fig.suptitle(title, fontsize=10)
    return [save_figure(fig, path)]
