"""Back-projection of depth images (hrc_drake/vision/cloud.py)."""

from __future__ import annotations

import numpy as np

from hrc_drake.vision.cloud import CameraProjector
from hrc_drake.vision.pinhole import PinholeIntrinsics, look_at


def test_projector_crops_to_the_work_box_exactly():
    intr = PinholeIntrinsics(width=64, height=48, fx=40.0, fy=40.0, cx=32.0, cy=24.0)
    X = look_at([0.0, -2.0, 1.0], [0.0, 0.0, 0.0])
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.6, 4.0, (48, 64)).astype(np.float32)
    lo, hi = np.array([-0.5, -0.5, -0.2]), np.array([0.5, 0.5, 0.4])
    p = CameraProjector(intr, X, lo, hi).points(depth, None, None)
    full = CameraProjector(intr, X, np.full(3, -np.inf), np.full(3, np.inf)).points(depth, None, None)
    inside = np.all((full >= lo) & (full <= hi), axis=1)
    assert len(p) == inside.sum() > 20
    assert np.allclose(np.sort(p, axis=0), np.sort(full[inside], axis=0))
