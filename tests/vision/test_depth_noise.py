"""The depth-noise model (hrc_drake/vision/depth_noise.py): range-dependent noise, dropped pixels,
seeded frames, edge pixels."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.vision.depth_noise import DepthNoiseConfig, apply_depth_noise, edge_pixels, frame_rng


def test_depth_noise_grows_with_range_drops_pixels_and_is_seeded():
    cfg = DepthNoiseConfig(edge_dropout=0.0, quantization=0.0)
    H, W = 200, 200
    for z0 in (1.0, 3.0):
        depth = np.full((H, W), z0, np.float32)
        k = np.arange(H * W)
        keep, zn = apply_depth_noise(depth.reshape(-1), k, depth, cfg, frame_rng(7, 0, 0))
        assert abs((~keep).mean() - cfg.dropout) < 0.005
        assert np.std(zn - z0) == pytest.approx(cfg.sigma(z0), rel=0.03)
    assert cfg.sigma(3.0) > 2.0 * cfg.sigma(1.0)
    a = apply_depth_noise(depth.reshape(-1), k, depth, cfg, frame_rng(7, 1, 5))[1]
    b = apply_depth_noise(depth.reshape(-1), k, depth, cfg, frame_rng(7, 1, 5))[1]
    c = apply_depth_noise(depth.reshape(-1), k, depth, cfg, frame_rng(7, 1, 6))[1]
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_edge_pixels_flag_depth_discontinuities_only():
    depth = np.full((10, 10), 2.0, np.float32)
    depth[:, 5:] = 1.0                                  # a 1 m step between columns 4 and 5
    depth[2, 2] = np.inf                                # a hole
    k = np.arange(100)
    e = edge_pixels(depth, k, 0.05).reshape(10, 10)
    assert e[4, 4] and e[4, 5] and not e[4, 3] and not e[4, 6]
    assert e[1, 2] and e[2, 1] and not e[5, 2]
