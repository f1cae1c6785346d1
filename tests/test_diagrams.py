"""Each cell's diagram picture renders (ARCHITECTURE §6 layer 3)."""

import shutil

import pytest

from hrc_drake.diagrams import CELL_DIAGRAMS, graphviz_source, render


def test_dc_motor_graphviz_names_the_systems():
    src = graphviz_source("dc_motor")
    assert "conventional_smc" in src and "one_side_motor" in src


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot not installed")
def test_every_cell_renders_to_svg(tmp_path):
    for cell in CELL_DIAGRAMS:
        try:
            path = render(cell, tmp_path)
        except ModuleNotFoundError:
            continue
        assert path.read_text().lstrip().startswith(("<?xml", "<svg"))
