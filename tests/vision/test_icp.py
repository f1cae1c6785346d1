"""ICP and its conditioning (hrc_drake/vision/icp.py) on the door panel seen by the default
three-camera layout (tests/vision/conftest.py): noisy, partly occluded, one camera blocked."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.vision.icp import conditioning, icp, so3_exp
from hrc_drake.vision.synthetic import box_mesh
from hrc_drake.vision.workpiece_model import WorkpieceModel


def perturbed(X: np.ndarray, trans: float, rot_deg: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.standard_normal(3)
    d = rng.standard_normal(3)
    P = np.eye(4)
    P[:3, :3] = so3_exp(np.deg2rad(rot_deg) * a / np.linalg.norm(a))
    P[:3, 3] = trans * d / np.linalg.norm(d)
    return P @ X


def test_icp_recovers_the_pose_from_a_noisy_cloud(model, network, pose, pose_error):
    X = pose([0.80, -0.05, 0.30], [2.0, -1.5, 8.0])
    f = network.frame(X, frame=1)
    assert f.num_points > 3000
    for seed in range(3):
        X0 = perturbed(X, 0.01, 2.0, seed)
        res = icp(model, f.points, np.linalg.inv(X0))
        e, a = pose_error(np.linalg.inv(res.T_OW), X)
        assert e < 0.5e-3 and a < 0.05, (e, a)
        assert res.fitness > 0.9 and res.inlier_rmse < 3e-3


def test_icp_with_part_of_the_panel_occluded(model, network, X_WO_NOMINAL, pose_error):
    X = X_WO_NOMINAL
    # A board 0.13 m above the front half of the panel (the operator / the robot in the way).
    occluder = box_mesh([0.1, -0.6, 0.40], [0.8, 0.6, 0.42])
    f_full = network.frame(X, frame=2)
    f = network.frame(X, frame=2, extra=[occluder])
    on_panel = lambda pts: int(np.sum(pts[:, 2] < 0.35))   # the board itself is at z >= 0.40
    assert on_panel(f.points) < 0.75 * on_panel(f_full.points)   # a large part of the panel is hidden
    assert np.sum(f.points[:, 2] > 0.39) > 500                    # and the board is in the cloud
    res = icp(model, f.points, np.linalg.inv(perturbed(X, 0.008, 1.5, 4)))
    e, a = pose_error(np.linalg.inv(res.T_OW), X)
    assert e < 1e-3 and a < 0.1, (e, a)


@pytest.mark.parametrize("blocked", [(0,), (1,), (2,)])
def test_icp_with_one_camera_blocked(model, network, blocked, pose, pose_error):
    X = pose([0.70, 0.10, 0.28], [0.0, 0.0, -15.0])
    f = network.frame(X, frame=3, blocked=blocked)
    assert f.camera_points[blocked[0]] == 0 and f.num_points > 1500
    res = icp(model, f.points, np.linalg.inv(perturbed(X, 0.008, 1.5, 5)))
    e, a = pose_error(np.linalg.inv(res.T_OW), X)
    assert e < 1e-3 and a < 0.1, (blocked, e, a)


def test_conditioning_flat_plate_is_degenerate_panel_is_not(model, network, X_WO_NOMINAL):
    # Flat plate: in-plane translations and the rotation about its normal are unconstrained.
    v = np.array([[-0.5, -0.4, 0.0], [0.5, -0.4, 0.0], [0.5, 0.4, 0.0], [-0.5, 0.4, 0.0]])
    plate = WorkpieceModel(v, np.array([[0, 1, 2], [0, 2, 3]]), None)
    g = np.random.default_rng(0).uniform([-0.45, -0.35, 0.0], [0.45, 0.35, 0.0], (3000, 3))
    res_plate = icp(plate, g, np.eye(4))
    ev_plate = conditioning(res_plate).eigenvalues
    assert np.sum(ev_plate < 1e-6) == 3
    f = network.frame(X_WO_NOMINAL, frame=4)
    c = conditioning(icp(model, f.points, np.linalg.inv(X_WO_NOMINAL)))
    assert c.eigenvalues[0] > 0.01 and c.condition < 100.0, c.eigenvalues
    assert np.all(c.std_translation < 2e-4)             # predicted noise-only error << 1 mm
