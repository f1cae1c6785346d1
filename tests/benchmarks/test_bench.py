"""`hrc-drake bench` (hrc_drake/bench.py): its JSON and figures."""

from __future__ import annotations

import io
import json

import numpy as np

from hrc_drake.bench import _vision_figure, run_bench


def test_vision_figure_is_written(tmp_path, _row):
    path = tmp_path / "v.png"
    _vision_figure({"a": _row(0.5, 0.1, 30.0, 1.2), "b": _row(1.5, 0.6, 40.0, 0.8)}, path)
    assert path.stat().st_size > 10_000


def test_bench_writes_json_and_figure(tmp_path):
    out = tmp_path / "bench.json"
    report_ = run_bench(quick=True, out=out, only=["one_side_smc"], stream=io.StringIO())
    data = json.loads(out.read_text())
    assert data["cases"] and all("one_side_smc" in c["name"] for c in data["cases"])
    assert np.isfinite(data["cases"][0]["median_us"]) and data["vision_sanding"] is None
    assert out.with_suffix(".png").stat().st_size > 10_000 and report_["cases"] == data["cases"]
