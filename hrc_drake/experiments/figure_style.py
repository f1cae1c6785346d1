"""Matplotlib scaffolding shared by the experiments' figure modules (hrc_drake/cells/*/figures,
constraint_figures, the DC motor experiment): figures drawn on Matplotlib's Agg canvas directly
(no pyplot global state, no display), saved as PNG at one resolution, and the labelling of a
column of time-series axes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: Resolution of every saved figure (dots per inch).
DPI = 110
#: Label of a time axis.
TIME_LABEL = "time [s]"


def new_figure(rows: int = 1, cols: int = 1, size: tuple[float, float] = (8.0, 6.0),
               sharex: bool = True, squeeze: bool = False) -> tuple[Figure, Any]:
    """A figure of size `size` (inches) on an Agg canvas with a rows × cols grid of axes:
    (figure, axes), the axes as a 2-D array (or as Matplotlib's `subplots` squeezes it)."""
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, sharex=sharex, squeeze=squeeze)


def new_figure_3d(size: tuple[float, float] = (7.0, 6.5)) -> tuple[Figure, Any]:
    """A figure on an Agg canvas with one 3-D axes: (figure, axes)."""
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the "3d" projection)

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(projection="3d")


def save_figure(fig: Figure, path: str | Path, dpi: int = DPI) -> Path:
    """Lays the figure out tightly and writes it to `path` (PNG; folders created); returns it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    return path


def label_time_axes(axes: Iterable[Any], xlabel: str = TIME_LABEL, **grid: Any) -> None:
    """A column of time-series axes (top to bottom): the time label on the bottom one and, when
    `grid` keywords are given (e.g. alpha=0.3), the grid drawn with them on every one."""
    axes = list(np.ravel(np.asarray(axes, dtype=object)))
    if grid:
        for a in axes:
            a.grid(**grid)
    axes[-1].set_xlabel(xlabel)
