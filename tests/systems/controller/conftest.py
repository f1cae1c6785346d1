"""Shared by the controller system tests on the KR6 + sanding tool (the sanding cell's controller
model, hrc_drake.cells.sanding.scene.build_control_plant): a configuration with the tool pointing
down and the controller's orientation reference (fixtures of the same names)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RotationMatrix

#: A KR6 configuration with the tool pointing down (z_T = -z_W) 0.73 m above the floor.
KR6_Q_TOOL_DOWN = np.array([0.0, -math.pi / 2, math.pi / 2, 0.0, math.pi / 2, 0.0])
#: Controller orientation reference of the sanding cell (COMMON.md): tool z pointing down.
R_WN_DOWN = RotationMatrix.MakeXRotation(math.pi)


@pytest.fixture(scope="session", name="KR6_Q_TOOL_DOWN")
def kr6_q_tool_down_fixture():
    return KR6_Q_TOOL_DOWN


@pytest.fixture(scope="session", name="R_WN_DOWN")
def r_wn_down_fixture():
    return R_WN_DOWN
