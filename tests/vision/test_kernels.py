"""The compiled kernels (hrc_drake/vision/kernels.py) against the numpy code they replace: ICP and
its evaluation (icp_reference, evaluate_reference), the edge test of the depth noise, and the
crop + back-projection of CameraProjector.points (the numpy formula of the module docstring)."""

from __future__ import annotations

import numpy as np

from hrc_drake.vision.cloud import CameraProjector
from hrc_drake.vision.depth_noise import DepthNoiseConfig, edge_pixels, edge_pixels_reference, frame_rng
from hrc_drake.vision.icp import TRACKING_STAGES, evaluate, evaluate_reference, icp, icp_reference, so3_exp
from hrc_drake.vision.pinhole import PinholeIntrinsics, look_at


def _start(X: np.ndarray, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    P = np.eye(4)
    P[:3, :3] = so3_exp(np.deg2rad(0.5) * rng.standard_normal(3))
    P[:3, 3] = 0.004 * rng.standard_normal(3)
    return np.linalg.inv(P @ X)


def test_compiled_icp_matches_the_numpy_reference(model, network, pose):
    X = pose([0.80, -0.05, 0.30], [2.0, -1.5, 8.0])
    P = network.frame(X, frame=3).points
    for seed in range(3):
        T0 = _start(X, seed)
        a = icp(model, P, T0)
        b = icp_reference(model, P, T0)
        assert a.iterations == b.iterations and a.num_inliers == b.num_inliers and a.num_near == b.num_near
        assert np.abs(a.T_OW - b.T_OW).max() < 1e-9
        assert abs(a.fitness - b.fitness) < 1e-12 and abs(a.inlier_rmse - b.inlier_rmse) < 1e-12
        assert np.allclose(a.hessian, b.hessian, rtol=1e-9, atol=1e-9 * np.abs(b.hessian).max())
        assert abs(a.lever - b.lever) < 1e-12


def test_compiled_evaluate_matches_the_numpy_reference_far_off_and_empty(model, network, pose):
    X = pose([0.80, -0.05, 0.30], [2.0, -1.5, 8.0])
    P = network.frame(X, frame=4).points
    for T in (np.linalg.inv(X), _start(X, 7), np.linalg.inv(pose([2.0, 1.0, 0.0], [0.0, 0.0, 90.0]))):
        a = evaluate(model, P, T, TRACKING_STAGES[-1])
        b = evaluate_reference(model, P, T, TRACKING_STAGES[-1])
        assert (a.num_near, a.num_inliers) == (b.num_near, b.num_inliers)
        assert a.fitness == b.fitness and np.allclose(a.hessian, b.hessian, rtol=1e-9, atol=1e-12)
    e = evaluate(model, np.zeros((0, 3)), np.eye(4), TRACKING_STAGES[-1])
    assert e.num_inliers == 0 and e.fitness == 0.0 and np.isinf(e.inlier_rmse)


def _depth() -> tuple[np.ndarray, PinholeIntrinsics, np.ndarray]:
    intr = PinholeIntrinsics(width=64, height=48, fx=40.0, fy=40.0, cx=32.0, cy=24.0)
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.6, 4.0, (48, 64)).astype(np.float32)
    depth[10:20, 10:30] = 1.5                    # a flat patch (no edges inside)
    depth[0:5, 40:50] = np.inf                   # no return
    depth[30:33, 5:9] = 0.0                      # too close
    depth[40, 20] = np.nan
    return depth, intr, look_at([0.0, -2.0, 1.0], [0.0, 0.0, 0.0])


def test_edge_flags_match_the_numpy_reference():
    depth, _, _ = _depth()
    k = np.flatnonzero(np.isfinite(depth.reshape(-1)) & (depth.reshape(-1) > 0))
    for jump in (0.05, 1.0):
        assert np.array_equal(edge_pixels(depth, k, jump), edge_pixels_reference(depth, k, jump))


def test_projector_points_are_the_numpy_formula():
    """crop_indices + backproject = the crop test and rays · z + origin of the numpy version."""
    from hrc_drake.vision.depth_noise import apply_depth_noise

    depth, intr, X = _depth()
    lo, hi = np.array([-0.5, -0.5, -0.2]), np.array([0.5, 0.5, 0.4])
    pr = CameraProjector(intr, X, lo, hi)
    mask = np.zeros(depth.shape, bool)
    mask[12:40, 0:20] = True
    noise = DepthNoiseConfig()
    for m in (None, mask):
        d = depth.reshape(-1)[pr.pixels]
        valid = (d >= pr.z_in) & (d <= pr.z_out)
        if m is not None:
            valid &= ~m.reshape(-1)[pr.pixels]
        k = np.flatnonzero(valid)
        z = d[k].astype(np.float64)
        assert np.array_equal(pr.points(depth, None, None, m), pr.rays_W[k] * z[:, None] + pr.origin)
        keep, zn = apply_depth_noise(z, pr.pixels[k], depth, noise, frame_rng(0, 0, 1))
        expected = pr.rays_W[k][keep] * zn[keep][:, None] + pr.origin
        assert np.array_equal(pr.points(depth, noise, frame_rng(0, 0, 1), m), expected)
