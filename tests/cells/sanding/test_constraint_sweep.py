"""The Level 1 constraints of the sanding cell (000_a0458bdf489b65e5.txt §3.2) under weights on
the tool and hand pushes against every face of the allowed region and down onto the panel
(hrc_drake/cells/sanding/constraint_sweep.py), in the default mode (level1.activation as in
diagrams/sanding_cell.yaml): the tool point never reaches the surface and never gets more than
1 mm outside the superellipsoid. The limits are fixed here, not taken from the runs."""

from __future__ import annotations

import pytest

from hrc_drake.cells.sanding.constraint_sweep import cases, run_all

pytestmark = pytest.mark.slow

#: The true distance of the tool point to the surface stays above this (m).
MIN_TRUE_DISTANCE = 0.0
#: The tool stays at most this far outside the region (m).
MAX_OUTSIDE = 1e-3

CASES = cases()


@pytest.fixture(scope="module")
def rows() -> dict[str, dict]:
    """Every case run once, two at a time (the machine has two cores)."""
    return {r["name"]: r for r in run_all(activation=None, workers=2)}


def test_the_sweep_covers_weights_pushes_and_faces():
    names = [c.name for c in CASES]
    assert len(names) == len(set(names)) == 24
    assert {c.level for c in CASES if c.kind == "weight"} == {0.175, 0.5, 1.0, 2.0}
    assert {c.level for c in CASES if c.kind == "push"} == {2.0, 5.0, 10.0, 20.0, 30.0}
    assert {c.face for c in CASES if c.kind == "push"} == {"top", "+x", "-x", "+y", "-y", "down"}


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_constraints_hold(case, rows):
    r = rows[case.name]
    assert r["finite"], "non-finite signals"
    if case.kind == "push":     # the push reached the level asked for
        assert r["F_hand_max_N"] == pytest.approx(case.level, rel=0.02)
    assert r["d_true_min_m"] > MIN_TRUE_DISTANCE, r
    assert r["outside_max_m"] <= MAX_OUTSIDE, r
