"""Renders every cell's Drake diagram to diagrams/<cell>.svg and docs/dataflow.dot to
docs/dataflow.svg (`make diagrams`).

Uses `Diagram.GetGraphvizString` and Graphviz's `dot` (Debian package graphviz).
"""

from __future__ import annotations

import html
import re
import shutil
import subprocess
import sys
from pathlib import Path

from hrc_drake.experiments.registry import cells
from hrc_drake.paths import DIAGRAMS_DIR, DOCS_DIR


def cell_names() -> list[str]:
    """Every registered cell (hrc_drake/experiments/registry.py)."""
    return list(cells())


def graphviz_source(cell: str, max_depth: int = 1) -> str:
    """The Graphviz text of a cell's diagram (top level and one level of sub-diagrams)."""
    return cells()[cell].diagram().GetGraphvizString(max_depth=max_depth)


def render(cell: str, out_dir: Path = DIAGRAMS_DIR) -> Path:
    """Writes out_dir/<cell>.svg; raises RuntimeError when Graphviz is missing."""
    dot = shutil.which("dot")
    if dot is None:
        raise RuntimeError("Graphviz `dot` not found (Debian package graphviz; `make install` installs it)")
    out = out_dir / f"{cell}.svg"
    subprocess.run([dot, "-Tsvg", "-o", str(out)], input=graphviz_source(cell).encode(), check=True)
    return out


def svg_signature(svg: str) -> tuple[tuple[str, ...], int]:
    """What a picture shows, independent of layout and of the process's system ids: the sorted
    texts (system types and names, port names) and the number of edges."""
    texts = tuple(sorted(html.unescape(m).strip() for m in re.findall(r"<text[^>]*>([^<]*)</text>", svg)))
    return texts, len(re.findall(r'class="edge"', svg))


def render_dataflow(docs_dir: Path = DOCS_DIR) -> Path:
    """docs/dataflow.dot -> docs/dataflow.svg (the README's picture of the data flow and layers)."""
    dot = shutil.which("dot")
    if dot is None:
        raise RuntimeError("Graphviz `dot` not found (Debian package graphviz; `make install` installs it)")
    out = docs_dir / "dataflow.svg"
    subprocess.run([dot, "-Tsvg", "-o", str(out), str(docs_dir / "dataflow.dot")], check=True)
    return out


def main() -> int:
    for cell in cell_names():
        print(f"[diagrams] wrote {render(cell)}")
    print(f"[diagrams] wrote {render_dataflow()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
