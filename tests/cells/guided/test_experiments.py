"""The guided cell's experiments (001_920554ab7f6b80e6.txt §7.3, §7.4), shortened, through the
runner (summary.json, figures), asserting their checks.

guided-treatment: the claims that hold are asserted to pass; the ones the simulation does not
reproduce with 001's sign switching (README, "Guided cell: where it differs from 001": the stop
below 1 mm/s, the direction of motion, the home drift) are asserted to be evaluated (a finite
value against their fixed limit), so that they stay in summary.json and a fix shows up. With the
one-tick force difference of Table lines 4-5 (level1/level2.derivative_ticks=1) the sign law's
two-tick cycle also costs the 2° orthogonality and the smaller chattering of the held plate.
"""

import json

import numpy as np
import pytest

from hrc_drake.cells.guided.chattering import GuidedChattering, variant_config
from hrc_drake.cells.guided.experiments import GuidedTreatment
from hrc_drake.experiments.runner import run_experiment

#: a shorter guided-treatment: faster strokes of the same kind, a quicker lift
SHORT_TREATMENT = ["operator.t_attach=1.0", "operator.speed_scale=2.0", "operator.regrab_delay=1.0",
                   "operator.table_strokes=[[0.04, 0.0], [0.04, 0.015], [0.0, 0.0]]",
                   "operator.held_strokes=[[0.03, 0.0], [0.0, 0.0]]", "plate.lift_duration=2.0",
                   "plate.lift_time=7.0"]
TREATMENT_PASSING = ("contact_kept", "force_within_band", "force_rms", "torque_alpha_rms", "torque_beta_rms",
                     "tool_normal_to_plate", "held_chattering_smaller", "level2_active_only_if_phi2_positive",
                     "level2_inactive_without_operator", "coverage_table", "coverage_held", "home_bounded",
                     "level4_smallest", "signals_finite")
#: with 001's one-tick force difference (hrc_drake/levels/force_derivative.py)
ONE_TICK = ["level1.derivative_ticks=1", "level2.derivative_ticks=1"]


def test_default_duration_is_the_timeline_of_the_defaults():
    exp = GuidedTreatment()
    assert exp.duration_for(exp.default_config()) == pytest.approx(exp.default_duration, abs=0.05)


def test_guided_treatment_shortened(tmp_path):
    out = run_experiment("guided-treatment", tmp_path / "gt", overrides=SHORT_TREATMENT, replay=False)
    summary = json.loads((tmp_path / "gt" / "summary.json").read_text())
    checks = {c["name"]: c for c in summary["checks"]}
    for name in TREATMENT_PASSING:
        assert checks[name]["passed"], checks[name]
    assert all(np.isfinite(c["value"]) for c in summary["checks"]), summary["checks"]
    assert {"held_chattering_smaller", "stop_after_release1", "stop_after_release2"} <= set(checks)
    figs = sorted(p.name for p in (tmp_path / "gt" / "figures").glob("*.png"))
    assert figs == ["constraints.png", "level_contributions.png", "tool_path_3d.png", "tool_path_plate.png"]
    assert out.summary["metrics"]["first_contact_s"] < 0.5


def test_guided_treatment_shortened_with_the_one_tick_force_difference(tmp_path):
    """Table lines 4-5 as written: the sign law's two-tick cycle hides the mean of the torques
    from φ_1 (hrc_drake/levels/force_derivative.py), and the tool leans off the plate's normal."""
    out = run_experiment("guided-treatment", tmp_path / "gt1", overrides=SHORT_TREATMENT + ONE_TICK,
                         replay=False, figures=False)
    checks = {c.name: c for c in out.checks}
    assert not checks["tool_normal_to_plate"].passed and checks["tool_normal_to_plate"].value > 4.0
    assert not checks["held_chattering_smaller"].passed
    assert checks["contact_kept"].passed


#: 001 §7.4's super-twisting in Levels 1 and 3 (Level 1 in Eq 24 band units; README)
#: The one-tick force difference of Table lines 4-5: the two-tick default answers the sign law's
#: two-tick cycle (hrc_drake/levels/force_derivative.py), which a continuous switching does not
#: have; with two ticks this shortened run also misses the force band and the first stop.
SUPER_TWISTING_L1_L3 = ["level1.phi_scale=[2.667,0.0483,0.0483]", "level1.switching.name=super_twisting",
                        "level1.switching.k1=0.671", "level1.switching.k2=11",
                        "level3.switching.name=super_twisting", "level3.switching.k1=1", "level3.switching.k2=1",
                        "level1.derivative_ticks=1", "level2.derivative_ticks=1"]
#: the claims that do not hold with it either (README: the strokes' decelerations, a reversal
#: after each release). The reversal after the second release is rounding-sensitive: the numpy
#: and the compiled task-priority solver, equal within 4e-14 on every stack of this run, give
#: -0.27 and -5.8 mm/s (limit -1 mm/s); the controllers run the compiled one.
ST_NOT_HOLDING = {"guided_along_force", "no_reversal_after_release1", "no_reversal_after_release2"}


def test_guided_treatment_shortened_with_super_twisting_in_levels_1_and_3(tmp_path):
    out = run_experiment("guided-treatment", tmp_path / "st", overrides=SHORT_TREATMENT + SUPER_TWISTING_L1_L3,
                         replay=False, figures=False)
    failed = {c.name for c in out.checks if not c.passed}
    assert failed == ST_NOT_HOLDING, failed


def test_chattering_variants_set_only_the_switching():
    exp = GuidedChattering()
    cfg = exp.default_config()
    assert cfg.path.enabled and cfg.level1.F_xy_max == 15.0 and cfg.path.bump_height > 0
    st = variant_config(cfg, "super_twisting")
    assert st.level1.switching.name == "super_twisting" and st.level1.switching.k1 > 0
    assert st.level1.phi_scale == cfg.level1.phi_scale and st.path == cfg.path
    assert variant_config(cfg, "sign").level1.switching.name == "sign"


def test_guided_chattering_sign_against_super_twisting(tmp_path, monkeypatch):
    """Sign and super-twisting (the paper's best) over the bump: the path starts earlier and the
    run ends past the bump (the lap of the full run is 6 s at the same speed)."""
    monkeypatch.setattr(GuidedChattering, "variants", ("sign", "super_twisting"))
    out = run_experiment("guided-chattering", tmp_path / "ch", duration=5.6,
                         overrides=["path.t_start=1.4", "path.ramp=0.5"], replay=False)
    failed = [c.name for c in out.checks if not c.passed]
    assert failed == [], failed
    assert (tmp_path / "ch" / "figures" / "paths_and_spectra.png").stat().st_size > 10_000


def test_chattering_checks_of_a_run_shorter_than_the_lap_fail_without_raising():
    """A run that ends before the path's lap (e.g. --duration 1) gives failed, not-evaluable
    checks, not an exception (the runner must still write its outputs)."""
    from hrc_drake.cells.guided.chattering_checks import chattering_checks, variant_metrics

    cfg = GuidedChattering().default_config()
    t = np.arange(0.0, 1.0, cfg.T_s)
    n = len(t)
    F = np.zeros((n, 6))
    F[:, 2] = -10.0
    s = {}
    for v in ("sign", "super_twisting"):
        s.update({f"robot_{v}/time": t, f"robot_{v}/F_treat": F, f"robot_{v}/phi1": np.zeros((n, 3)),
                  f"robot_{v}/tool_p_W": np.zeros((n, 3)), f"robot_{v}/p_ref_xy": np.zeros((n, 2))})
    checks = {c.name: c for c in chattering_checks(s, cfg, ("sign", "super_twisting"))}
    assert not checks["super_twisting_lower_hf_power_alpha"].passed
    assert not checks["bump_crossed_sign"].passed and checks["contact_kept_sign"].passed
    assert variant_metrics(s, cfg, ("sign", "super_twisting")) == {}
