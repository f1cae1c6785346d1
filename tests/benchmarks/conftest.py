"""Shared by the bench tests: a synthetic row of the vision bench report (fixture `_row`)."""

from __future__ import annotations

import pytest


def _row(pos_max: float, rot_max: float, total_max: float, rt: float) -> dict:
    err = {"pos_mm": [0.1, 0.2, pos_max], "rot_deg": [0.01, 0.02, rot_max], "usable_fraction": 1.0}
    upd = {k: [10.0, 20.0, total_max] for k in ("render", "render_cloud", "icp", "total", "wait")}
    upd.update(over_frame_fraction=0.0, frames=10)
    return {"static": err, "moving": err, "update_ms": upd, "realtime_factor_vision_on": rt,
            "realtime_factor_vision_moving": rt, "realtime_factor_vision_off": 2 * rt}


@pytest.fixture(scope="session", name="_row")
def row_fixture():
    return _row
