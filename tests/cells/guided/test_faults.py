"""Bad sensor readings in the guided cell (001_920554ab7f6b80e6.txt §7.1: two Nano25 sensors): a
NaN or a frozen (bit-identical, stale) reading of either sensor makes the levels that read it
hold; the robot stops on the plate without losing or crushing the contact (the true contact
force stays a push of the order of F_z,ref), the joint commands stay finite, and the faulty
reading is reported (NaN in the logged wrench, `F_*_stale` for a frozen one, `hold`)."""

import numpy as np
import pytest

from hrc_drake.cells.common.runtime import simulate_cell
from hrc_drake.cells.guided.cell import build_guided_cell
from hrc_drake.cells.guided.checks import SPEED_WINDOW, averaged_velocity, force_band
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.config import ConfigError, apply_overrides

T_FAULT = 1.5
DURATION = 3.5
#: signals that carry each sensor's reading (NaN while it is lost)
CARRIES = {"treatment_sensor": ("F_treat", "sigma1", "phi1", "F_level2", "sigma2", "phi2"),
           "guide_sensor": ("F_guide", "F_level2", "sigma2", "phi2")}


@pytest.mark.parametrize("sensor", ["treatment_sensor", "guide_sensor"])
@pytest.mark.parametrize("kind", ["nan", "frozen"])
def test_a_lost_sensor_holds_the_robot_on_the_plate(sensor, kind):
    cfg = apply_overrides(GuidedCellConfig(), ["level2.force=guide_minus_treatment",
                                               f"faults.{sensor}.kind={kind}",
                                               f"faults.{sensor}.t_start={T_FAULT}"])
    s = simulate_cell(build_guided_cell(cfg), DURATION).signals
    t = s["robot/time"]
    detect = T_FAULT + (cfg.faults.stale_repeats + 1) * cfg.T_s if kind == "frozen" else T_FAULT
    before, lost = t < T_FAULT - cfg.T_s, t >= detect + cfg.T_s
    assert s["robot/hold"][before].max() == 0.0
    assert s["robot/hold"][lost].min() == 1.0                       # held from detection on
    if kind == "frozen":
        assert s[f"robot/{'F_treat' if sensor == 'treatment_sensor' else 'F_guide'}_stale"][lost].min() == 1.0
    # commands and the measured state stay finite; the faulty reading is reported as NaN
    carries = {f"robot/{k}" for k in CARRIES[sensor]}
    for key, v in s.items():
        if key in carries:
            assert np.all(np.isnan(v[lost])), key
        else:
            assert np.all(np.isfinite(v)), key
    # the tool stops where it is: 1.5 s after the hold its speed, averaged over SPEED_WINDOW, is
    # below what Level 1's sliding mode leaves when it still acts (guide sensor lost): a drift
    # across Eq 24's force band, 2 Δφ_z / K_t,s,z, within one window
    v = averaged_velocity(t, s["robot/tool_p_W"], SPEED_WINDOW)
    still = t >= detect + 1.5
    v_max = 2.0 * force_band(cfg) / cfg.contact.stiffness()[0] / SPEED_WINDOW
    assert np.max(np.linalg.norm(v[still], axis=1)) < v_max
    # the contact is kept and not crushed (true contact force, the sensor's own reading)
    Fz_true = -s["robot/F_treat_true"][:, 2]        # robot-side convention: a push is < 0
    assert np.all(Fz_true[t >= 0.5] < -2.0) and np.all(Fz_true[t >= 0.5] > -25.0)


def test_fault_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="faults.guide_sensor.kind"):
        apply_overrides(GuidedCellConfig(), ["faults.guide_sensor.kind=stuck"]).validate()
    with pytest.raises(ConfigError, match="faults.stale_repeats"):
        apply_overrides(GuidedCellConfig(), ["faults.stale_repeats=0"]).validate()
