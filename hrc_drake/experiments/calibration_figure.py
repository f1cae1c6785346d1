"""The figure of a camera calibration (`hrc-drake calibrate`): per camera the believed-minus-true
position and rotation before and after, and the rms residual with its 1-σ
(hrc_drake/perception/camera_calibration.py CalibrationReport)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hrc_drake.experiments.figure_style import new_figure, save_figure
from hrc_drake.perception.camera_calibration import CalibrationReport


def calibration_figure(report: CalibrationReport, path: Path, title: str) -> Path:
    """Per camera: believed-minus-true position and rotation error before and after the
    calibration, and the rms residual with its 1-σ uncertainty (mm, degrees)."""
    names = [c.name for c in report.cameras]
    x = np.arange(len(names))
    fig, axes = new_figure(1, 3, size=(11.0, 3.4), sharex=False)
    ax = axes[0]
    for a, key, unit, scale in ((ax[0], "position", "mm", 1e3), (ax[1], "rotation", "deg", math.degrees(1.0))):
        before = [scale * getattr(c, f"error_before_{key}") for c in report.cameras]
        after = [scale * getattr(c, f"error_{key}") for c in report.cameras]
        a.bar(x - 0.2, before, 0.4, label="before (believed)", color="#c44")
        a.bar(x + 0.2, after, 0.4, label="after calibration", color="#37a")
        a.set_xticks(x, names)
        a.set_ylabel(f"{key} error [{unit}]")
        a.legend(fontsize=8)
    ax[2].bar(x, [1e3 * c.rmse for c in report.cameras], 0.5, color="#777",
              yerr=[1e3 * c.sigma_position for c in report.cameras])
    ax[2].set_xticks(x, names)
    ax[2].set_ylabel("rms residual [mm] (bar: 1-σ position)")
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
