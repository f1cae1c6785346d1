"""The package's layers, read from the imports of every module (ast; function-level imports
count too):

    control/                      pure numpy: no pydrake, nothing else of hrc_drake
    vision/                       pure models: nothing from systems/, levels/, perception/, cells/, experiments/
    systems/, levels/             LeafSystems: nothing from perception/, cells/, experiments/, benchmarks/
    perception/                   camera network, estimator: nothing from cells/, experiments/
    cells/common/                 nothing from a particular cell
    cells/<cell>/                 nothing from another cell
and no import cycle between modules.
"""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "hrc_drake"


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every module `path` imports (absolute names; `from a import b` counts a.b when a.b is a
    module of the package, else a)."""
    tree = ast.parse(path.read_text(), str(path))
    me = _module_name(path)
    pkg_of_me = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = pkg_of_me.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            for a in node.names:
                cand = f"{base}.{a.name}"
                out.add(cand if cand in MODULES else base)
    return out


MODULES = {_module_name(p): p for p in PKG.rglob("*.py")}
GRAPH = {m: {i for i in _imports(p) if i.startswith("hrc_drake")} for m, p in MODULES.items()}
ALL_IMPORTS = {m: _imports(p) for m, p in MODULES.items()}


def _under(module: str, *packages: str) -> bool:
    return any(module == f"hrc_drake.{p}" or module.startswith(f"hrc_drake.{p}.") for p in packages)


def _violations(of: tuple[str, ...], forbidden: tuple[str, ...]) -> list[str]:
    return sorted(f"{m} imports {i}" for m, deps in GRAPH.items() if _under(m, *of)
                  for i in deps if _under(i, *forbidden))


def test_control_is_pure_numpy():
    bad = sorted(f"{m} imports {i}" for m, deps in ALL_IMPORTS.items() if _under(m, "control")
                 for i in deps if i.startswith("pydrake") or (i.startswith("hrc_drake") and not _under(i, "control")))
    assert bad == []


@pytest.mark.parametrize("of, forbidden", [
    (("vision",), ("systems", "levels", "perception", "cells", "experiments", "benchmarks")),
    (("systems", "levels"), ("perception", "cells", "experiments", "benchmarks")),
    (("perception",), ("cells", "experiments", "benchmarks")),
    (("cells.common",), ("cells.sanding", "cells.dc_motor")),
    (("config", "outputs", "paths", "simulation", "robots", "modelgen", "workpieces"),
     ("systems", "levels", "perception", "cells", "experiments", "benchmarks")),
])
def test_no_import_from_a_higher_layer(of, forbidden):
    assert _violations(of, forbidden) == []


def test_cells_do_not_import_each_other():
    cells = sorted({m.split(".")[2] for m in MODULES if _under(m, "cells") and m.count(".") >= 2} - {"common"})
    bad = []
    for c in cells:
        others = tuple(f"cells.{o}" for o in cells if o != c)
        bad += _violations((f"cells.{c}",), others)
    assert bad == []


def test_no_import_cycles():
    """Tarjan's strongly connected components of the module graph: every one is a single module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH.get(v, ()):
            if w not in MODULES or w == v:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    import sys
    sys.setrecursionlimit(10000)
    for m in sorted(MODULES):
        if m not in index:
            visit(m)
    assert cycles == []


def test_the_layer_rules_can_fail():
    """The reader finds a forbidden import when one is there (a check that cannot fail is none)."""
    src = "from hrc_drake.cells.sanding.config import SandingCellConfig\nimport pydrake.all\n"
    tree = ast.parse(src)
    names = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)} | \
            {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert any(_under(i, "cells") for i in names) and any(i.startswith("pydrake") for i in names)
    assert "hrc_drake.cells.sanding.cell" in GRAPH["hrc_drake.cells.sanding.experiments"]
