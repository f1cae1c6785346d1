"""The sanding cell's scene (hrc_drake/cells/sanding/scene.py): the controller's model of the tool."""

from __future__ import annotations

import numpy as np

from hrc_drake.cells.sanding.scene import build_control_plant


def test_tool_model_frames_and_sensor_weld():
    cp, tcp = build_control_plant()
    ctx = cp.CreateDefaultContext()
    X_T0_TCP = tcp.CalcPose(ctx, cp.GetFrameByName("tool0"))
    np.testing.assert_allclose(X_T0_TCP.translation(), [0, 0, 0.08], atol=1e-12)  # d_tool, 000 Table 2
    np.testing.assert_allclose(X_T0_TCP.rotation().matrix(), np.eye(3), atol=1e-12)
    # The tcp frame coincides with the generated model's 000 DH end frame.
    X = tcp.CalcPose(ctx, cp.GetFrameByName("dh000_end"))
    np.testing.assert_allclose(X.GetAsMatrix4(), np.eye(4), atol=1e-12)
    assert cp.GetJointByName("ft_sensor_weld").type_name() == "weld"
