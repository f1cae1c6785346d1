"""The bimanual experiments (003_add137451ab957de.txt §6.3), shortened (the teleoperation scripts
two to four times faster: board and brush at most about 0.2 m/s and 0.2 rad/s), through the runner,
asserting their checks. Faster than that the paper's STR Level 2 cannot turn the brush with the board
(its tilt acceleration is at most W̄_s2 u_s2⁺ / K_s2 = 0.3 rad/s²: with Exp 7 three times faster,
0.4 rad/s, the brush lags 13.6° and leaves its band; README). Exp 7 (bimanual-teleop) carries the checks of Exps 1, 2, 3 and 6 (boundaries, angles,
force, torques, perpendicularity); Exps 4 and 5 have their own. The full-length runs are
`hrc-drake run NAME` (README)."""

import json

import numpy as np

import pytest

from hrc_drake.cells.bimanual.experiments import experiments
from hrc_drake.experiments.runner import run_experiment

#: claims the simulation does not reproduce (README, "The bimanual cell (003)"): Exp 4's brush kept
#: farther inside by the moving boundary, and the torques changing sign within 4 s (Exps 6, 7);
#: asserted evaluated (a finite value against their fixed limit), so that a fix shows up
NOT_HOLDING = {"bimanual-moving-boundary": {"str_tool_kept_inside"},
               "bimanual-teleop": {"torque_alpha_sign_changes", "torque_beta_sign_changes"}}


def test_seven_experiments_in_paper_order():
    assert [e.name for e in experiments()] == [
        "bimanual-wr-boundary", "bimanual-wr-orientation", "bimanual-str-boundary", "bimanual-moving-boundary",
        "bimanual-push", "bimanual-tilt", "bimanual-teleop"]
    for e in experiments():
        e.default_config().validate()


@pytest.mark.parametrize("name, scale", [("bimanual-teleop", 0.5), ("bimanual-moving-boundary", 0.25),
                                         ("bimanual-push", 1 / 3)])
def test_shortened(tmp_path, name, scale):
    out = run_experiment(name, tmp_path / name, overrides=[f"script_time_scale={scale}"], replay=False)
    summary = json.loads((tmp_path / name / "summary.json").read_text())
    checks = {c["name"]: c for c in summary["checks"]}
    skip = NOT_HOLDING.get(name, set())
    assert skip <= set(checks)
    for n, c in checks.items():
        assert (c["passed"] or n in skip) and np.isfinite(c["value"]), c
    assert len(summary["checks"]) >= 6
    assert list((tmp_path / name / "figures").glob("*.png"))
    assert out.summary["metrics"]["first_contact_s"] < 1.5
