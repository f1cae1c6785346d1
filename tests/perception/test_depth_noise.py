"""The depth-noise system (hrc_drake/perception/depth_noise.py) on an image."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder


def test_depth_noise_system_on_an_image():
    from pydrake.common.value import Value
    from pydrake.systems.primitives import ConstantValueSource
    from pydrake.systems.sensors import ImageDepth32F

    from hrc_drake.perception.depth_noise import DepthNoise
    from hrc_drake.vision.depth_noise import DepthNoiseConfig

    img = ImageDepth32F(64, 48)
    img.mutable_data[:] = 2.0
    img.mutable_data[:, :10] = np.inf
    b = DiagramBuilder()
    src = b.AddSystem(ConstantValueSource(Value(img)))
    cfg = DepthNoiseConfig(edge_dropout=0.0, quantization=0.0, dropout=0.1)
    dn = b.AddSystem(DepthNoise(cfg, 64, 48))
    b.Connect(src.get_output_port(), dn.get_input_port())
    d = b.Build()
    ctx = d.CreateDefaultContext()
    out = np.asarray(dn.get_output_port().Eval(dn.GetMyContextFromRoot(ctx)).data).reshape(48, 64)
    assert np.all(np.isinf(out[:, :10]))
    meas = out[:, 10:]
    lost = meas == 0.0
    assert 0.05 < lost.mean() < 0.15
    assert np.std(meas[~lost] - 2.0) == pytest.approx(cfg.sigma(2.0), rel=0.15)
