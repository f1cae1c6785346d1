"""The vision bench (hrc_drake/benchmarks/vision.py): the report and the goals it states."""

from __future__ import annotations

import io

from hrc_drake.benchmarks.vision import GOALS, goal_verdicts, report


def test_goal_verdicts_follow_the_goals(_row):
    assert all(goal_verdicts(_row(0.5, 0.1, 30.0, 1.2)).values())
    v = goal_verdicts(_row(GOALS["pos_mm"] + 0.01, 0.6, 40.0, 0.9))
    assert not any(v.values()), v


def test_vision_report_measures_a_short_run():
    out = io.StringIO()
    rows = report(quick=True, stream=out, duration=0.8, names=["sanding-approach"])
    r = rows["sanding-approach"]
    for label in ("static", "moving"):
        med, p95, mx = r[label]["pos_mm"]
        assert 0.0 < med <= p95 <= mx < 5.0, r[label]
        assert r[label]["usable_fraction"] > 0.5
    assert r["update_ms"]["frames"] >= 15 and r["update_ms"]["total"][0] > 1.0
    assert r["realtime_factor_vision_off"] > 0.0 and r["realtime_factor_vision_on"] > 0.0
    text = out.getvalue()
    assert "sanding-approach" in text and "goals:" in text
