"""The bimanual cell (003_add137451ab957de.txt §6) in the registry of cells: its seven
experiments (hrc_drake/cells/bimanual/experiments.py) and its picture (diagrams/bimanual_cell.svg)."""

from __future__ import annotations

from pydrake.systems.framework import Diagram

from hrc_drake.cells.bimanual.benchmarks import cases
from hrc_drake.cells.bimanual.cell import build_bimanual_cell
from hrc_drake.cells.bimanual.physics_floor import build_bimanual_physics_floor
from hrc_drake.cells.bimanual.config import BimanualCellConfig
from hrc_drake.experiments.cell_entry import CellEntry


def default_diagram() -> Diagram:
    """The cell with its YAML defaults (diagrams/bimanual_cell.svg)."""
    from hrc_drake.config import load_config
    from hrc_drake.paths import diagram_config

    return build_bimanual_cell(load_config(BimanualCellConfig, diagram_config("bimanual_cell"))).diagram


def _experiments() -> list:
    from hrc_drake.cells.bimanual.experiments import experiments

    return experiments()


CELL = CellEntry(name="bimanual_cell", experiments=_experiments, diagram=default_diagram, bench_cases=cases,
                 physics_floor=build_bimanual_physics_floor, floor_experiment="bimanual-teleop",
                 floor_overrides=())
