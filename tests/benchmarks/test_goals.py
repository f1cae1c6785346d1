"""The performance goals of `hrc-drake bench` (hrc_drake/benchmarks/goals.py): fixed limits, the
verdicts they give, and the goal table of a bench run."""

from __future__ import annotations

import io
import json

import pytest

from hrc_drake.bench import run_bench
from hrc_drake.benchmarks import goals
from hrc_drake.benchmarks.compiled import GOAL_US


def _compiled(controller, us):
    return {"controller": controller, "compiled_us": us, "reference_us": 100.0, "diff_ik_us": 60.0,
            "speedup_vs_diff_ik": 60.0 / us, "goal_us": GOAL_US, "verdict": "pass"}


def test_systems_goal_is_the_ratio_to_the_compiled_tick():
    results = [{"name": goals.DRAKE_TICK_CASES["guided"] + " (kinematics+4 levels)", "median_us": 9.0},
               {"name": goals.DRAKE_TICK_CASES["wr"] + " (...)", "median_us": 700.0}]
    rows = {r["controller"]: r for r in goals.systems_rows(results, [_compiled("guided", 5.0), _compiled("wr", 7.0),
                                                                    _compiled("str", 3.0)])}
    assert set(rows) == {"guided", "wr"}                  # STR's Drake tick was not timed
    assert rows["guided"]["ratio"] == pytest.approx(1.8) and rows["guided"]["verdict"] == "pass"
    assert rows["wr"]["ratio"] == pytest.approx(100.0) and rows["wr"]["verdict"] == "fail"
    assert rows["wr"]["goal"] == goals.SYSTEMS_OVER_COMPILED_MAX == 2.0


def test_suite_goal_reads_the_last_whole_suite_run(tmp_path):
    assert goals.suite_row(tmp_path)["verdict"] == "not measured"
    (tmp_path / "runs").mkdir()
    record = tmp_path / "runs" / "test-suite.json"
    record.write_text(json.dumps({"wall_seconds": 300.0, "exit_status": 0}))
    assert goals.suite_row(tmp_path)["verdict"] == "pass"
    record.write_text(json.dumps({"wall_seconds": 300.0, "exit_status": 1}))   # a failing suite
    assert goals.suite_row(tmp_path)["verdict"] == "fail"
    record.write_text(json.dumps({"wall_seconds": 361.0, "exit_status": 0}))
    assert goals.suite_row(tmp_path)["verdict"] == "fail" and goals.SUITE_SECONDS_MAX == 360.0


def test_bench_prints_and_saves_the_compiled_goal_and_the_solver_scaling(tmp_path):
    out, text = tmp_path / "bench.json", io.StringIO()
    run_bench(quick=True, out=out, only=["compiled"], stream=text)
    data = json.loads(out.read_text())["goals"]
    rows = {r["controller"]: r for r in data["compiled"]}
    assert set(rows) == {"sanding", "guided", "wr", "str"}
    for r in rows.values():
        assert r["verdict"] in ("pass", "fail") and r["compiled_us"] > 0 and r["diff_ik_us"] > 0
        assert r["verdict"] == ("pass" if r["compiled_us"] <= 15.0 and r["speedup_vs_diff_ik"] >= 3.0 else "fail")
    assert {(r["joints"], r["levels"]) for r in data["tick_scaling"]} >= {(n, k) for n in (6, 7, 14) for k in (1, 8)}
    printed = text.getvalue()
    assert "performance goals" in printed and printed.count("  1 compiled ") == 4
    assert "5 scaling task-priority solve" in printed and "6 test suite" in printed
