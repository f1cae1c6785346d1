"""The sanding cell (000_a0458bdf489b65e5.txt) in the registry of cells."""

from __future__ import annotations

from pydrake.systems.framework import Diagram

from hrc_drake.cells.sanding.benchmarks import cases
from hrc_drake.cells.sanding.cell import build_sanding_cell
from hrc_drake.cells.sanding.physics_floor import build_sanding_physics_floor
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.cells.sanding.experiments import SandingApproach, SandingBoundary, SandingManualAuto
from hrc_drake.cells.sanding.camera_bump import SandingCameraBump
from hrc_drake.cells.sanding.random_push import SandingRandomPush
from hrc_drake.experiments.cell_entry import CellEntry


def default_diagram() -> Diagram:
    """The cell with its YAML defaults (diagrams/sanding_cell.svg)."""
    from hrc_drake.config import load_config
    from hrc_drake.paths import diagram_config

    return build_sanding_cell(load_config(SandingCellConfig, diagram_config("sanding_cell"))).diagram


CELL = CellEntry(name="sanding_cell",
                 experiments=lambda: [SandingApproach(), SandingBoundary(), SandingManualAuto(), SandingRandomPush(),
                                      SandingCameraBump()],
                 diagram=default_diagram, bench_cases=cases,
                 physics_floor=build_sanding_physics_floor, floor_experiment="sanding-boundary",
                 floor_overrides=("vision.mode=ground_truth",))
