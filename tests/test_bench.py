"""`hrc-drake bench`: the report, its JSON and figures, and the vision goals it states."""

from __future__ import annotations

import io
import json

import numpy as np

from hrc_drake.bench import _vision_figure, run_bench
from hrc_drake.benchmarks.vision import GOALS, goal_verdicts, report


def _row(pos_max: float, rot_max: float, total_max: float, rt: float) -> dict:
    err = {"pos_mm": [0.1, 0.2, pos_max], "rot_deg": [0.01, 0.02, rot_max], "usable_fraction": 1.0}
    upd = {k: [10.0, 20.0, total_max] for k in ("render", "render_cloud", "icp", "total", "wait")}
    upd.update(over_frame_fraction=0.0, frames=10)
    return {"static": err, "moving": err, "update_ms": upd, "realtime_factor_vision_on": rt,
            "realtime_factor_vision_moving": rt, "realtime_factor_vision_off": 2 * rt}


def test_goal_verdicts_follow_the_goals():
    assert all(goal_verdicts(_row(0.5, 0.1, 30.0, 1.2)).values())
    v = goal_verdicts(_row(GOALS["pos_mm"] + 0.01, 0.6, 40.0, 0.9))
    assert not any(v.values()), v


def test_vision_figure_is_written(tmp_path):
    path = tmp_path / "v.png"
    _vision_figure({"a": _row(0.5, 0.1, 30.0, 1.2), "b": _row(1.5, 0.6, 40.0, 0.8)}, path)
    assert path.stat().st_size > 10_000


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


def test_bench_writes_json_and_figure(tmp_path):
    out = tmp_path / "bench.json"
    report_ = run_bench(quick=True, out=out, only=["one_side_smc"], stream=io.StringIO())
    data = json.loads(out.read_text())
    assert data["cases"] and all("one_side_smc" in c["name"] for c in data["cases"])
    assert np.isfinite(data["cases"][0]["median_us"]) and data["vision_sanding"] is None
    assert out.with_suffix(".png").stat().st_size > 10_000 and report_["cases"] == data["cases"]
