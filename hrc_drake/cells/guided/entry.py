"""The guided-treatment cell (001_920554ab7f6b80e6.txt §7) in the registry of cells. Its
experiments (guided-treatment, guided-chattering) are not built yet: the cell is registered for its
diagram picture (diagrams/guided_cell.svg)."""

from __future__ import annotations

from pydrake.systems.framework import Diagram

from hrc_drake.cells.guided.cell import build_guided_cell
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.experiments.cell_entry import CellEntry


def default_diagram() -> Diagram:
    """The cell with its YAML defaults (diagrams/guided_cell.svg)."""
    from hrc_drake.config import load_config
    from hrc_drake.paths import diagram_config

    return build_guided_cell(load_config(GuidedCellConfig, diagram_config("guided_cell"))).diagram


CELL = CellEntry(name="guided_cell", experiments=lambda: [], diagram=default_diagram)
