"""Renders every cell's Drake diagram to diagrams/<cell>.svg (`make diagrams`).

Uses `Diagram.GetGraphvizString` and Graphviz's `dot` (Debian package graphviz).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path
from typing import Callable

from pydrake.systems.framework import Diagram

from hrc_drake.paths import DIAGRAMS_DIR


def _dc_motor() -> Diagram:
    from hrc_drake.cells.dc_motor.cell import build_dc_motor_cell
    from hrc_drake.cells.dc_motor.config import DcMotorConfig

    return build_dc_motor_cell(DcMotorConfig()).diagram


def _sanding() -> Diagram:
    from hrc_drake.cells.sanding.cell import build_sanding_cell
    from hrc_drake.cells.sanding.config import SandingCellConfig
    from hrc_drake.config import load_config
    from hrc_drake.paths import diagram_config

    cfg = load_config(SandingCellConfig, diagram_config("sanding_cell"))
    return build_sanding_cell(cfg).diagram


CELL_DIAGRAMS: dict[str, Callable[[], Diagram]] = {"dc_motor": _dc_motor, "sanding_cell": _sanding}


def graphviz_source(cell: str, max_depth: int = 1) -> str:
    """The Graphviz text of a cell's diagram (top level and one level of sub-diagrams)."""
    return CELL_DIAGRAMS[cell]().GetGraphvizString(max_depth=max_depth)


def render(cell: str, out_dir: Path = DIAGRAMS_DIR) -> Path:
    """Writes out_dir/<cell>.svg; raises RuntimeError when Graphviz is missing."""
    dot = shutil.which("dot")
    if dot is None:
        raise RuntimeError("Graphviz `dot` not found (Debian package graphviz; `make install` installs it)")
    out = out_dir / f"{cell}.svg"
    subprocess.run([dot, "-Tsvg", "-o", str(out)], input=graphviz_source(cell).encode(), check=True)
    return out


def main() -> int:
    for cell in CELL_DIAGRAMS:
        try:
            path = render(cell)
        except ModuleNotFoundError as e:
            print(f"[diagrams] {cell}: skipped ({e})", file=sys.stderr)
            continue
        print(f"[diagrams] wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
