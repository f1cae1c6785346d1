"""The one registry of cells: experiments, benchmarks and diagram pictures all come from it.

Adding a cell: a folder hrc_drake/cells/<cell>/ with an `entry.py` defining `CELL` (a CellEntry),
and one line in CELL_MODULES. A cell whose module fails to import is an error naming it.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

from hrc_drake.experiments.base import Experiment
from hrc_drake.experiments.cell_entry import CellEntry

#: cell name -> module defining CELL, in `hrc-drake list` order.
CELL_MODULES: dict[str, str] = {
    "dc_motor": "hrc_drake.cells.dc_motor.entry",
    "sanding_cell": "hrc_drake.cells.sanding.entry",
    "guided_cell": "hrc_drake.cells.guided.entry",
    "bimanual_cell": "hrc_drake.cells.bimanual.entry",
}


class CellImportError(RuntimeError):
    """A registered cell's module could not be imported or defines no CellEntry."""


def _load(name: str, module: str) -> CellEntry:
    try:
        mod = importlib.import_module(module)
    except Exception as e:  # every failure names the cell
        raise CellImportError(f"cell {name!r}: importing {module} failed: {type(e).__name__}: {e}") from e
    entry = getattr(mod, "CELL", None)
    if not isinstance(entry, CellEntry) or entry.name != name:
        raise CellImportError(f"cell {name!r}: {module} must define CELL = CellEntry(name={name!r}, ...)")
    return entry


@lru_cache(maxsize=None)
def cells() -> dict[str, CellEntry]:
    """Every registered cell, imported (CellImportError names the first that fails)."""
    return {name: _load(name, module) for name, module in CELL_MODULES.items()}


@lru_cache(maxsize=None)
def experiments() -> dict[str, Experiment]:
    """Every experiment of every cell, by name (a name used twice is an error)."""
    out: dict[str, Experiment] = {}
    for cell in cells().values():
        for exp in cell.experiments():
            if exp.name in out:
                raise CellImportError(f"experiment {exp.name!r} defined twice (cell {cell.name!r})")
            out[exp.name] = exp
    return out
