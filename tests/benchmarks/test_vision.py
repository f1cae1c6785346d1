"""The vision bench (hrc_drake/benchmarks/vision.py): the report and the goals it states."""

from __future__ import annotations

import io

from hrc_drake.benchmarks.vision import (GOALS, SUMMARY_KEY, _linear_verdict, goal_update_p99, goal_verdicts, report,
                                        scaling_verdict, vision_scaling)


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
    assert "sanding-approach" in text and "goals:" in text and "p99" in text
    for key in ("update_ms", "update_ms_moving"):
        u = r[key]
        assert u["total"][0] <= u["total_p99"] <= u["total"][2] and 0.0 <= u["over_frame_fraction"] <= 1.0
    g = rows[SUMMARY_KEY]                          # the summary over the experiments
    assert sorted(rows) == sorted(["sanding-approach", SUMMARY_KEY])
    assert g["limit_ms"] == GOALS["update_ms"] and g["verdict"] in ("pass", "fail")
    assert g["p99_ms"] == r["goal_update_p99"]["p99_ms"] and g["accuracy_verdict"] == "pass"
    assert g["pos_mm_max"] == max(r["static"]["pos_mm"][2], r["moving"]["pos_mm"][2])


def test_goal_update_p99_follows_the_goals(_row):
    row = _row(0.5, 0.1, 30.0, 1.2)
    row["update_ms"]["total_p99"] = 25.0
    g = goal_update_p99(row)
    assert g["verdict"] == "pass" and g["accuracy_verdict"] == "pass" and g["p99_ms"] == 25.0
    row["update_ms_moving"] = dict(row["update_ms"], total_p99=GOALS["update_ms"] + 1.0)
    assert goal_update_p99(row)["verdict"] == "fail"
    assert goal_update_p99(_row(GOALS["pos_mm"] + 0.1, 0.1, 30.0, 1.2))["accuracy_verdict"] == "fail"


def test_linear_verdict_names_the_point_off_the_line():
    assert _linear_verdict([1, 2, 3, 4], [2.0, 4.0, 6.0, 8.0], "t", "camera")["linear"]
    v = _linear_verdict([1, 2, 3, 4], [2.0, 4.0, 6.0, 16.0], "t", "camera")
    assert not v["linear"] and "not linear: at" in v["verdict"]


def test_vision_scaling_rows_for_each_camera_count_tiny():
    out = io.StringIO()
    rows = vision_scaling(quick=True, cameras=[1, 2, 3], voxels=[0.015], frames=1, stream=out)
    cams = [r for r in rows if r["axis"] == "cameras" and r.get("kind") != "verdict"]
    assert [r["cameras"] for r in cams] == [1, 2, 3]
    assert cams[0]["points"] < cams[1]["points"] < cams[2]["points"] and all(r["total_ms"] > 0 for r in cams)
    assert all(r["accepted_fraction"] == 1.0 and r["pos_mm_max"] < GOALS["pos_mm"] for r in cams)
    pts = [r for r in rows if r["axis"] == "points" and r.get("kind") != "verdict"]
    assert [r["voxel"] for r in pts] == [0.015]
    verdicts = {r["axis"]: r for r in rows if r.get("kind") == "verdict"}
    assert set(verdicts) == {"cameras", "points"} and "per camera" in verdicts["cameras"]["verdict"]
    assert "cameras:" in scaling_verdict(rows) and "points:" in scaling_verdict(rows)
    assert "vision scaling" in out.getvalue()
