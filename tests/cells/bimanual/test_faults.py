"""The bimanual cell under bad input (issue rule: bad input never corrupts a run): a lost or frozen
treatment sensor makes the STR's Level 2 lift the brush off the board (no run-away, finite
signals) and the contact resumes when the reading returns; a teleoperation reference that jumps or
goes non-finite is limited, not followed."""

import numpy as np
import pytest

from hrc_drake.cells.bimanual.cell import build_bimanual_cell
from hrc_drake.cells.bimanual.config import BimanualCellConfig
from hrc_drake.cells.common.runtime import simulate_cell
from hrc_drake.config import apply_overrides, load_config
from hrc_drake.paths import diagram_config

T_FAULT, T_CLEAR, T_END = 3.0, 4.0, 5.5


def _run(overrides, duration=T_END):
    cfg = apply_overrides(load_config(BimanualCellConfig, diagram_config("bimanual_cell")), overrides)
    return simulate_cell(build_bimanual_cell(cfg), duration).signals, cfg


def _commands_finite(s):
    return all(np.all(np.isfinite(v)) for k, v in s.items() if k.endswith(("q_cmd", "qd_cmd", "qdd_cmd")))


@pytest.mark.parametrize("kind", ["nan", "frozen"])
def test_lost_treatment_sensor_lifts_the_brush_and_contact_resumes(kind):
    s, cfg = _run([f"faults.treatment_sensor.kind={kind}", f"faults.treatment_sensor.t_start={T_FAULT}",
                   f"faults.treatment_sensor.t_end={T_CLEAR}"])
    t = s["str/time"]
    F_true = -s["str/F_true"][:, 2]          # what the brush exerts on the board (N)
    z = s["str/tool_p_W"][:, 2]
    before = (t > T_FAULT - 0.3) & (t < T_FAULT)
    assert np.all(F_true[before] > 15.0)      # pressing before the fault
    during = (t > T_FAULT + 0.1) & (t < T_CLEAR)
    assert np.all(s["str/hold"][during] > 0.5)
    assert np.all(np.isnan(s["str/F"][during, 2]))           # the reading shows as lost
    if kind == "frozen":
        assert np.all(s["str/F_stale"][during] > 0.5)
    lifted = (t > T_FAULT + 0.9) & (t < T_CLEAR)
    assert np.all(F_true[lifted] < 0.5)       # off the board
    assert np.max(F_true[t > T_FAULT]) < 30.0  # never crushed
    # lifted at the retreat speed (0.02 m/s), not run away
    rise = z[np.searchsorted(t, T_CLEAR) - 1] - z[np.searchsorted(t, T_FAULT)]
    assert 0.005 < rise < 0.03
    assert np.all(F_true[t > T_END - 0.5] > 5.0)             # contact again after the reading returns
    assert _commands_finite(s)


def test_jumping_and_non_finite_references_are_limited():
    s, cfg = _run(["wr.teleop.jump_time=1.0", "wr.teleop.jump=[0.5, 0.0, 0.0, 0.0, 0.0, 0.0]",
                   "str.teleop.nan_from=1.5", "str.teleop.nan_to=2.5",
                   "wr.teleop.nan_from=2.5", "wr.teleop.nan_to=3.0"], duration=3.2)
    t = s["wr/time"]
    used = s["wr/p_ref_used"][:, :3]
    step = np.linalg.norm(np.diff(used, axis=0), axis=1)
    assert np.max(step) <= cfg.wr.level3.max_ref_speed * cfg.wr.T_w * (1 + 1e-9)
    assert np.any(s["wr/ref_limited"][(t > 1.0) & (t < 1.5)] > 0.5)
    assert np.all(np.isfinite(used)) and np.all(np.isfinite(s["str/p_ref_used"]))
    ts = s["str/time"]
    nan_window = (ts > 1.6) & (ts < 2.4)
    assert np.all(np.isnan(s["str/p_sb_ref"][nan_window]))
    assert np.all(s["str/ref_limited"][nan_window] > 0.5)
    # the WR boundary still holds with the limited jump (0.5 m beyond a 6 cm region)
    assert np.max(s["wr/sigma1"]) <= cfg.wr.T_w * cfg.wr.level1.u_w1_plus
    assert _commands_finite(s)
