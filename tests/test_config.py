"""Configuration overrides (hrc_drake/config.py): other values kept, unknown keys rejected."""

import pytest

from hrc_drake.cells.dc_motor.config import DcMotorConfig
from hrc_drake.config import ConfigError, apply_overrides


def test_overrides_keep_other_values_and_reject_unknown_keys():
    cfg = apply_overrides(DcMotorConfig(), ["motor.R_m=2", "reference.amplitude=0.2"])
    assert cfg.motor.R_m == 2.0 and cfg.reference.amplitude == 0.2 and cfg.motor.L_m == 0.5
    with pytest.raises(ConfigError, match="motor.nope"):
        apply_overrides(DcMotorConfig(), ["motor.nope=1"])
    with pytest.raises(ConfigError, match="T_s.x"):
        apply_overrides(DcMotorConfig(), ["T_s.x=1"])
