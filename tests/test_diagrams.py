"""Each cell's diagram picture (ARCHITECTURE §6 layer 3): diagrams/<cell>.svg is committed for
every registered cell and is what `make diagrams` renders today."""

import re
import shutil

import pytest

from hrc_drake.diagrams import cell_names, graphviz_source, render, svg_signature
from hrc_drake.paths import DIAGRAMS_DIR


def test_dc_motor_graphviz_names_the_systems():
    src = graphviz_source("dc_motor")
    assert "conventional_smc" in src and "one_side_motor" in src


def test_sanding_graphviz_shows_the_controller_parts():
    src = graphviz_source("sanding_cell")
    for name in ("robot.kinematics", "robot.level1_approach_boundary", "robot.task_priority_solver",
                 "robot.command_integrator", "guidance_sensor", "surface_proximity", "plant"):
        assert name in src, name


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot not installed")
@pytest.mark.parametrize("cell", cell_names())
def test_committed_picture_is_current(cell, tmp_path):
    committed = DIAGRAMS_DIR / f"{cell}.svg"
    assert committed.exists(), f"diagrams/{cell}.svg is missing: run `make diagrams`"
    fresh = render(cell, tmp_path)
    assert fresh.read_text().lstrip().startswith(("<?xml", "<svg"))
    assert svg_signature(committed.read_text()) == svg_signature(fresh.read_text()), \
        f"diagrams/{cell}.svg is stale: run `make diagrams` and commit it"


def test_signature_sees_a_changed_picture():
    svg = '<svg><g class="node"><title>s1</title><text>plant</text></g></svg>'
    assert svg_signature(svg) != svg_signature(svg.replace("plant", "plant2"))
    assert svg_signature(svg) == svg_signature(re.sub("s1", "s99", svg))
