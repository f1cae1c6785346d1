"""The notebooks of notebooks/: committed without outputs, and each executes top to bottom.

The notebooks are kept in git clean: no outputs and no execution counts in any code cell (the
first test). Each is executed with nbclient in a fresh kernel of this interpreter, whose working
directory is the repository root and whose runs write under HRC_NOTEBOOK_OUT = pytest's tmp_path.
The test then asserts that no cell raised an error and that the expected outputs appeared: a check
table, PNG figures, the embedded replay where the cell has a 3-D scene.

The kernel is started from a kernelspec that this test writes into tmp_path. Its argv is
sys.executable -m ipykernel_launcher, so the test does not depend on an installed "python3"
kernelspec (none is needed after `pip install -e '.[dev]'`), nor on which Python such a spec
would point at.

Needs nbformat, nbclient and ipykernel (the dev extras). Executing all four notebooks takes about
a minute and a half here (2 vCPUs), so the execution tests are marked slow.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
NOTEBOOK_DIR = REPO / "notebooks"

#: notebook -> what its executed outputs must contain: text snippets (stream or text/plain
#: outputs), at least this many PNG images, and whether a Meshcat replay is embedded.
EXPECTED: dict[str, dict] = {
    "000_sanding.ipynb": {
        "text": ["check", "approach_distance_positive", "[sanding-approach] t =", "measured descent speed"],
        "min_png": 6,
        "replay": True,
    },
    "001_guided_and_dc_motor.ipynb": {
        "text": ["check", "conventional_phi_in_band", "[dc-motor-smc] t =", "[guided-treatment] t =",
                 "contact_kept", "largest equivalent voltage"],
        "min_png": 5,
        "replay": True,
    },
    "003_bimanual.ipynb": {
        "text": ["check", "str_boundary_within_band", "[bimanual-str-boundary] t =", "first reaches 18 N"],
        "min_png": 5,
        "replay": True,
    },
    "build_your_own_cell.ipynb": {
        "text": ["check", "boundary_layer_error_bounded", "robot.task_priority_solver", "voltage switches"],
        "min_png": 3,
        "replay": False,
    },
}

#: Longest a single cell may run (s) before nbclient stops the notebook.
CELL_TIMEOUT = 600


def _require(module: str):
    try:
        return __import__(module)
    except ImportError as e:  # the dev extras are missing
        pytest.fail(f"{module} is needed to execute the notebooks (pip install -e '.[dev]'): {e}")


def test_every_notebook_is_listed():
    """Each notebook in notebooks/ is one of the notebooks this test executes, and vice versa."""
    found = sorted(p.name for p in NOTEBOOK_DIR.glob("*.ipynb"))
    assert found == sorted(EXPECTED), f"notebooks/ holds {found}, the test expects {sorted(EXPECTED)}"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_committed_without_outputs(name):
    """No outputs, no execution counts (read as plain JSON: this test needs no Jupyter package)."""
    nb = json.loads((NOTEBOOK_DIR / name).read_text(encoding="utf-8"))
    dirty = [i for i, c in enumerate(nb["cells"])
             if c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count") is not None)]
    assert not dirty, (f"{name}: code cells {dirty} have outputs or execution counts; clear them before "
                       "committing (notebooks/README.md)")
    assert nb["metadata"].get("kernelspec", {}).get("language") == "python"


def _kernel_manager(tmp_path: Path):
    """An AsyncKernelManager whose kernel is this interpreter's ipykernel, from a kernelspec in
    tmp_path (found first and only there: no dependence on the machine's kernelspecs)."""
    _require("ipykernel")
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager

    spec_dir = tmp_path / "kernels" / "hrc-drake-test"
    spec_dir.mkdir(parents=True)
    (spec_dir / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "hrc_drake test kernel",
        "language": "python",
    }))
    ksm = KernelSpecManager(kernel_dirs=[str(tmp_path / "kernels")], ensure_native_kernel=False)
    return AsyncKernelManager(kernel_name="hrc-drake-test", kernel_spec_manager=ksm)


def _outputs(nb) -> tuple[str, int, list[str]]:
    """(all text of stream and text/plain outputs, number of PNG images, HTML outputs)."""
    text, png, htmls = [], 0, []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        for out in cell.get("outputs", []):
            if out.output_type == "stream":
                text.append(out.text)
            elif out.output_type in ("display_data", "execute_result"):
                data = out.get("data", {})
                png += "image/png" in data
                if "text/html" in data:
                    htmls.append(data["text/html"])
                if "text/plain" in data:
                    text.append(data["text/plain"])
            elif out.output_type == "error":
                pytest.fail(f"cell raised {out.ename}: {out.evalue}")
    return "".join(text), png, htmls


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_notebook_executes(name, tmp_path):
    nbformat = _require("nbformat")
    _require("nbclient")
    from nbclient import NotebookClient

    nb = nbformat.read(NOTEBOOK_DIR / name, as_version=4)
    out_root = tmp_path / "out"
    env = dict(os.environ, HRC_NOTEBOOK_OUT=str(out_root), MPLBACKEND="module://matplotlib_inline.backend_inline",
               PYDEVD_DISABLE_FILE_VALIDATION="1")
    client = NotebookClient(nb, km=_kernel_manager(tmp_path), timeout=CELL_TIMEOUT,
                            resources={"metadata": {"path": str(REPO)}})
    t0 = time.perf_counter()
    client.execute(env=env)     # raises CellExecutionError naming the cell on any error
    wall = time.perf_counter() - t0
    print(f"{name}: executed in {wall:.1f} s")

    text, png, htmls = _outputs(nb)
    exp = EXPECTED[name]
    missing = [s for s in exp["text"] if s not in text]
    assert not missing, f"{name}: expected output not found: {missing}"
    assert png >= exp["min_png"], f"{name}: {png} PNG images displayed, expected >= {exp['min_png']}"
    replays = [h for h in htmls if "<iframe srcdoc=" in h and "meshcat" in h.lower()]
    if exp["replay"]:
        assert replays, f"{name}: no embedded Meshcat replay"
    else:
        assert not replays, f"{name}: a replay was embedded where none is expected"
    assert out_root.is_dir() and any(out_root.rglob("signals.npz")), \
        f"{name}: no run wrote its signals.npz under HRC_NOTEBOOK_OUT"
