"""The purity of hrc_drake.control: no module of it imports Drake."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path


CONTROL_DIR = Path(__file__).resolve().parents[2] / "hrc_drake" / "control"


def test_control_package_has_no_drake_import():
    for path in sorted(CONTROL_DIR.glob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            assert not any(n.split(".")[0] == "pydrake" for n in names), f"{path.name} imports pydrake"
    code = (
        "import sys, importlib, pkgutil, hrc_drake.control as c\n"
        "for m in pkgutil.iter_modules(c.__path__): importlib.import_module('hrc_drake.control.' + m.name)\n"
        "print(any(k.split('.')[0] == 'pydrake' for k in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
