"""Every part of every cell is on the live Meshcat page (`hrc-drake run NAME --meshcat`), in a
real browser: every body of the plant with illustration geometry (the robots, tools, sensors,
workpieces, stands, tables) and the cell's overlays, each with its meshes, rendered.

What was seen before this test existed: `chromium --headless --screenshot --timeout=N` of the
live sanding page showed only the floor and the table. Measured since: that one-shot mode shows
nothing of a Meshcat holding only the door mesh (2.3 MB) and a sphere even with N = 60 s, while
the same page in a browser session driven through the DevTools protocol (here, Playwright) has
both within 1.5 s, and every part of every cell within 5 s; window.stop() on such a page does
not cut its websocket stream. The live page is sound; the one-shot screenshot mode is not a
probe of it. This test opens the page as a person's browser does (it stays open).
The replay page (self-contained) is tested in tests/cells/sanding/test_visualization.py.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.analysis import Simulator

from hrc_drake.experiments.base import RunContext
from hrc_drake.experiments.registry import experiments
from hrc_drake.config import apply_overrides

#: the cells' overlays (hrc_drake/cells/sanding/overlays.py, hrc_drake/cells/bimanual/overlays.py)
OVERLAYS = {
    "sanding": ["/overlays/boundary/idle", "/overlays/boundary/active", "/overlays/n_arrow/shaft",
                "/overlays/n_arrow/head", "/overlays/nearest/idle", "/overlays/tool_ref"],
    "guided": ["/overlays/treatment_force/held/scaled/shaft", "/overlays/treatment_force/off/scaled/head",
               "/overlays/guidance/idle",
               "/overlays/hand_force/scaled/shaft"],
    "bimanual": ["/overlays/str_region/active/0", "/overlays/str_region/idle/0", "/overlays/str_ref",
                 "/overlays/wr_boundary/idle"],
}


def body_paths(plant) -> list[str]:
    """Where Drake's MeshcatVisualizer puts each body with illustration geometry."""
    out = []
    for i in range(plant.num_bodies()):
        b = plant.get_body(BodyIndex(i))
        if plant.GetVisualGeometriesForBody(b):
            out.append(f"/drake/visualizer/{plant.GetModelInstanceName(b.model_instance())}/{b.name()}")
    return out


@pytest.mark.parametrize("name, overrides, cell", [
    ("sanding-boundary", [], "sanding"),
    ("sanding-boundary", ["vision.mode=ground_truth"], "sanding"),
    ("guided-treatment", [], "guided"),
    ("bimanual-teleop", [], "bimanual"),
])
def test_every_part_on_the_live_page(meshcat_browser, tmp_path: Path, name, overrides, cell):
    exp = experiments()[name]
    cfg = apply_overrides(exp.default_config(), overrides)
    built = exp.build(RunContext(config=cfg, duration=1.0, seed=0, out_dir=tmp_path, replay=False,
                                 live_meshcat=True))
    sim = Simulator(built.diagram, built.create_context())
    sim.Initialize()                         # the first publish: the scene goes to the page
    paths = body_paths(built.plant)
    assert len(paths) >= 10, paths           # robots with their links, tools, workpieces, stands
    page = meshcat_browser()
    page.open(built.meshcat.web_url())
    tree = page.wait_for_paths(paths + [p for p in OVERLAYS[cell] if built.meshcat.HasPath(p)])
    assert all(built.meshcat.HasPath(p) for p in OVERLAYS[cell]), "an overlay the test expects is not drawn"
    robot = [p for p in paths if "kr6" in p or "sawyer" in p or "iiwa" in p]
    assert robot and all(tree[p] > 0 for p in robot)
    sim.AdvanceTo(0.3)                        # the run publishes poses while the page is open
    page.wait_for_paths(paths, timeout=10.0)
    page.page.wait_for_timeout(500)
    assert page.triangles_rendered() > 1000
    assert not page.errors, page.errors
