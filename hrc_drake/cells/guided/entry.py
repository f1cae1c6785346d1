"""The guided-treatment cell (001_920554ab7f6b80e6.txt §7) in the registry of cells: its
experiments (hrc_drake/cells/guided/experiments.py) and its picture (diagrams/guided_cell.svg)."""

from __future__ import annotations

from pydrake.systems.framework import Diagram

from hrc_drake.cells.guided.benchmarks import cases
from hrc_drake.cells.guided.cell import build_guided_cell
from hrc_drake.cells.guided.physics_floor import build_guided_physics_floor
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.experiments.cell_entry import CellEntry


def default_diagram() -> Diagram:
    """The cell with its YAML defaults (diagrams/guided_cell.svg)."""
    from hrc_drake.config import load_config
    from hrc_drake.paths import diagram_config

    return build_guided_cell(load_config(GuidedCellConfig, diagram_config("guided_cell"))).diagram


def _experiments() -> list:
    from hrc_drake.cells.guided.chattering import GuidedChattering
    from hrc_drake.cells.guided.experiments import GuidedTreatment

    return [GuidedTreatment(), GuidedChattering()]


CELL = CellEntry(name="guided_cell", experiments=_experiments, diagram=default_diagram, bench_cases=cases,
                 physics_floor=build_guided_physics_floor, floor_experiment="guided-treatment",
                 floor_overrides=())
