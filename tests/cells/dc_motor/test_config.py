"""The DC-motor cell's configuration (hrc_drake/cells/dc_motor/config.py): invalid values are named."""

import pytest

from hrc_drake.cells.dc_motor.config import DcMotorConfig
from hrc_drake.config import ConfigError


def test_invalid_parameters_are_named():
    cfg = DcMotorConfig()
    cfg.controller.u_plus = -1.0
    with pytest.raises(ConfigError, match="controller.u_plus"):
        cfg.validate()
    cfg = DcMotorConfig()
    cfg.T_s = 0.0
    with pytest.raises(ConfigError, match="T_s"):
        cfg.validate()
