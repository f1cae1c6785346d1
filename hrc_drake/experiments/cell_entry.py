"""CellEntry: what a cell gives the rest of the application (hrc_drake/experiments/registry.py).

Each cell folder hrc_drake/cells/<cell>/ has a module `entry.py` with `CELL = CellEntry(...)`:
its experiments, the function that builds its diagram with the defaults (for the picture
diagrams/<cell>.svg) and its benchmark cases.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from pydrake.systems.framework import Diagram

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.experiments.base import Experiment


@dataclass(frozen=True)
class CellEntry:
    """One cell.

    Attributes:
        name: the cell's name: its folder, its configuration diagrams/<name>.yaml and its
            picture diagrams/<name>.svg.
        experiments: the cell's named experiments, in `hrc-drake list` order.
        diagram: builds the cell's diagram from its YAML defaults (no scripts, no Meshcat).
        bench_cases: the cell's benchmark cases, `bench_cases(quick)`.
        physics_floor: builds the cell's physics floor, `physics_floor(cfg, cell)`: the plant and
            scene of `cell` (built from `cfg`) with constant joint commands instead of the
            controllers (hrc_drake/cells/common/physics_floor.py); None: the cell has no plant.
        floor_experiment: the experiment `hrc-drake bench` runs beside the floor, with
            `floor_overrides` (e.g. the ground-truth workpiece pose instead of the cameras: the
            goal compares the diagram without vision).
    """

    name: str
    experiments: Callable[[], list[Experiment]]
    diagram: Callable[[], Diagram]
    bench_cases: Callable[[bool], list[BenchCase]] = field(default=lambda quick: [])
    physics_floor: Callable[[Any, Any], Any] | None = None
    floor_experiment: str = ""
    floor_overrides: tuple[str, ...] = ()
