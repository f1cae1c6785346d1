"""Pinhole geometry (hrc_drake/vision/pinhole.py)."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.vision.pinhole import look_at


def test_look_at_puts_target_on_the_optical_axis_and_image_y_down():
    X = look_at([2.0, 1.0, 1.5], [0.5, 0.0, 0.3])
    R, p = X[:3, :3], X[:3, 3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)
    t_C = R.T @ (np.array([0.5, 0.0, 0.3]) - p)
    assert np.allclose(t_C[:2], 0.0, atol=1e-12) and t_C[2] > 0
    assert R[:, 1] @ np.array([0, 0, 1.0]) < 0          # image y points down in the world
    with pytest.raises(ValueError):
        look_at([0, 0, 2.0], [0, 0, 0.0])
