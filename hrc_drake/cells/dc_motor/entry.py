"""The DC-motor cell (001_920554ab7f6b80e6.txt §5) in the registry of cells."""

from __future__ import annotations

from pydrake.systems.framework import Diagram

from hrc_drake.cells.dc_motor.benchmarks import cases
from hrc_drake.cells.dc_motor.cell import build_dc_motor_cell
from hrc_drake.cells.dc_motor.config import DcMotorConfig
from hrc_drake.cells.dc_motor.experiments import DcMotorSmc
from hrc_drake.experiments.cell_entry import CellEntry


def default_diagram() -> Diagram:
    """The cell with its defaults (diagrams/dc_motor.svg)."""
    from hrc_drake.config import load_config
    from hrc_drake.paths import diagram_config

    return build_dc_motor_cell(load_config(DcMotorConfig, diagram_config("dc_motor"))).diagram


CELL = CellEntry(name="dc_motor", experiments=lambda: [DcMotorSmc()], diagram=default_diagram,
                 bench_cases=cases)
