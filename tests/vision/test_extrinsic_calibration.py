"""Joint extrinsic calibration on synthetic clouds (hrc_drake/vision/extrinsic_calibration.py):
cameras off by 0.1-0.3 deg and 2-5 mm are brought back to the truth by registering their depth
images of a known "arm" (boxes and a sphere at several known poses) and of a free workpiece."""

import numpy as np
import pytest

from hrc_drake.vision.depth_noise import DepthNoiseConfig, apply_depth_noise
from hrc_drake.vision.extrinsic_calibration import (GridSurface, MeshSurface, Observation, point_displacement,
                                                    pose_difference, solve_extrinsics)
from hrc_drake.vision.icp import so3_exp
from hrc_drake.vision.pinhole import PinholeIntrinsics, raycast_depth, valid_depth_mask
from hrc_drake.vision.synthetic import (box_mesh, merge_meshes, raycasting_scene, ring_camera_poses,
                                        transform_points)
from hrc_drake.vision.workpiece_model import ClosestPointGrid

INTR = PinholeIntrinsics(width=256, height=212, fx=182.75, fy=182.75, cx=128.0, cy=106.0)






def _arm(k: int):
    """A two-link 'arm' (boxes) with a ball, posed differently for pose k."""
    a = 0.6 * k
    R = so3_exp(np.array([0.3 * np.sin(a), 0.4 * np.cos(1.3 * a), a]))
    base = np.array([0.2 * np.cos(a), 0.2 * np.sin(a), 0.75])
    parts = []
    for lo, hi in (((-0.05, -0.05, -0.25), (0.05, 0.05, 0.25)), ((0.05, -0.04, 0.15), (0.35, 0.04, 0.23))):
        v, t = box_mesh(lo, hi)
        parts.append((v @ R.T + base, t))
    return merge_meshes(parts)


def _perturbed(X, rot_deg, pos, rng):
    Y = X.copy()
    Y[:3, :3] = so3_exp(np.deg2rad(rot_deg) * rng.standard_normal(3)) @ X[:3, :3]
    Y[:3, 3] = X[:3, 3] + pos * rng.standard_normal(3)
    return Y


def _points_C(depth, noise=None, rng=None):
    m = valid_depth_mask(depth, INTR)
    z = depth[m].astype(float)
    if noise is not None:
        pix = np.flatnonzero(m.reshape(-1))
        keep, z = apply_depth_noise(z, pix, depth, noise, rng)
        return INTR.rays[m][keep] * z[keep][:, None]
    return INTR.rays[m] * z[:, None]


@pytest.mark.parametrize("rot_deg,pos,seed", [(0.1, 0.002, 1), (0.3, 0.005, 2), (0.3, 0.005, 3)])
def test_joint_calibration_recovers_cameras_and_workpiece(rot_deg, pos, seed):
    rng = np.random.default_rng(seed)
    true = ring_camera_poses([0.0, 0.0, 0.4], 1.6, 1.0, [0.0, 135.0, -135.0])
    start = [_perturbed(X, rot_deg, pos, rng) for X in true]
    wp = box_mesh((-0.3, -0.2, 0.0), (0.3, 0.2, 0.12))         # the free workpiece (frame B)
    X_WB = np.eye(4)
    X_WB[:3, 3] = [0.02, -0.01, 0.2]
    X_WB0 = X_WB.copy()
    X_WB0[:3, 3] += [0.004, 0.003, -0.002]
    grid = GridSurface(ClosestPointGrid(*wp, 0.005, 0.06))
    noise = DepthNoiseConfig()
    obs = []
    for k in range(6):
        arm = _arm(k)
        depths = [raycast_depth(raycasting_scene([arm, (transform_points(X_WB, wp[0]), wp[1])]), INTR, X) for X in true]
        arm_s = MeshSurface(*arm)
        for c, d in enumerate(depths):
            p = _points_C(d, noise, np.random.default_rng(100 * k + c))
            obs.append(Observation(c, p, arm_s))
            obs.append(Observation(c, p, grid, body=0))
    sol = solve_extrinsics(obs, start, [X_WB0])
    for c, X in enumerate(true):
        dp0, dr0 = pose_difference(start[c], X)
        dp, dr = pose_difference(sol.cameras[c].X_WC, X)
        assert dp < 1e-3 and np.rad2deg(dr) < 0.05, (c, dp0, np.rad2deg(dr0), dp, np.rad2deg(dr))
        assert sol.cameras[c].rmse < 3e-3
        assert np.isfinite(sol.cameras[c].condition) and sol.cameras[c].sigma_position < 1e-3
    dpb, drb = pose_difference(sol.bodies[0], X_WB)
    assert dpb < 1e-3 and np.rad2deg(drb) < 0.05


def test_one_pose_of_a_box_leaves_a_camera_unconstrained_and_says_so():
    """A single flat face seen by a camera constrains 3 of its 6 degrees of freedom: the
    information matrix shows it (a near-zero eigenvalue, a huge condition number)."""
    true = ring_camera_poses([0.0, 0.0, 0.0], 1.5, 1.5, [0.0])
    plane = box_mesh((-0.4, -0.4, -0.02), (0.4, 0.4, 0.0))
    d = raycast_depth(raycasting_scene([plane]), INTR, true[0])
    sol = solve_extrinsics([Observation(0, _points_C(d), MeshSurface(*plane))], true)
    assert sol.cameras[0].eigenvalues[0] < 1e-6 * sol.cameras[0].eigenvalues[-1]
    assert sol.cameras[0].condition > 1e6


def test_a_camera_that_sees_nothing_is_kept_and_reported():
    true = ring_camera_poses([0.0, 0.0, 0.4], 1.6, 1.0, [0.0, 135.0])
    arm = _arm(0)
    s = MeshSurface(*arm)
    d = raycast_depth(raycasting_scene([arm]), INTR, true[0])
    sol = solve_extrinsics([Observation(0, _points_C(d), s), Observation(1, np.zeros((0, 3)), s)], true)
    assert sol.cameras[1].inliers == 0 and np.isinf(sol.cameras[1].condition)
    assert np.array_equal(sol.cameras[1].X_WC, true[1])


def test_bad_input_is_refused():
    X = np.eye(4)
    s = MeshSurface(*box_mesh((0, 0, 0), (1, 1, 1)))
    with pytest.raises(ValueError, match="camera 1"):
        solve_extrinsics([Observation(1, np.zeros((3, 3)), s)], [X])
    with pytest.raises(ValueError, match="non-finite"):
        solve_extrinsics([Observation(0, np.full((3, 3), np.nan), s)], [X])


def test_point_displacement():
    X = np.eye(4)
    Y = np.eye(4)
    Y[:3, 3] = [0.003, 0.0, 0.004]
    assert point_displacement(X, Y, np.random.default_rng(0).random((50, 3))) == pytest.approx(0.005)
