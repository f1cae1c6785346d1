"""Vision pipeline without Drake rendering: depth noise, pinhole geometry, ICP, conditioning,
global registration and the tracker (000 §2.1, §5.1), on the door panel seen by the default
three-camera layout, rendered with open3d ray casting (same conventions as Drake's RgbdSensor,
checked in test_vision_system.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from hrc_drake.perception.camera_network import camera_specs, intrinsics, model_params, tracker_params
from hrc_drake.vision.depth_noise import DepthNoiseConfig, apply_depth_noise, edge_pixels, frame_rng
from hrc_drake.perception.vision_config import VisionConfig
from hrc_drake.vision.cloud import CameraProjector
from hrc_drake.vision.global_registration import global_register
from hrc_drake.vision.icp import conditioning, icp, so3_exp
from hrc_drake.vision.pinhole import PinholeIntrinsics, look_at
from hrc_drake.vision.synthetic import SyntheticNetwork, box_mesh
from hrc_drake.vision.tracker import MODE_FAILED, MODE_GLOBAL, MODE_NONE, MODE_TRACK, TrackerState, tracker_step
from hrc_drake.vision.workpiece_model import WorkpieceModel, cached_model
from hrc_drake.workpieces.door_panel import door_panel

CFG = VisionConfig()
X_WO_NOMINAL = RigidTransform([0.75, 0.0, 0.28]).GetAsMatrix4()  # the sanding cell's panel pose
CLUTTER = [box_mesh([-1.2, -1.5, -0.02], [1.8, 1.5, 0.0]),          # floor (cropped away)
           box_mesh([0.71, -0.04, 0.0], [0.79, 0.04, 0.18]),         # stand column
           box_mesh([0.45, -0.03, 0.18], [1.05, 0.03, 0.20])]        # mount bar


def pose(xyz, rpy_deg) -> np.ndarray:
    return RigidTransform(RollPitchYaw(np.deg2rad(rpy_deg)), xyz).GetAsMatrix4()


def pose_error(X_est: np.ndarray, X_true: np.ndarray) -> tuple[float, float]:
    """(position error m, rotation error deg)."""
    R = X_est[:3, :3] @ X_true[:3, :3].T
    return (float(np.linalg.norm(X_est[:3, 3] - X_true[:3, 3])),
            float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))))


@pytest.fixture(scope="module")
def panel():
    return door_panel()


@pytest.fixture(scope="module")
def model(panel) -> WorkpieceModel:
    X_OW = np.linalg.inv(X_WO_NOMINAL)
    vp = np.array([X_OW[:3, :3] @ s.X_WC[:3, 3] + X_OW[:3, 3] for s in camera_specs(CFG)])
    return cached_model(panel.vertices, panel.triangles, vp, model_params(CFG))


@pytest.fixture(scope="module")
def network(panel) -> SyntheticNetwork:
    lo, hi = CFG.work_volume()
    return SyntheticNetwork(panel.vertices, panel.triangles, [s.X_WC for s in camera_specs(CFG)],
                            intr=intrinsics(CFG), noise=CFG.noise, box_lo=lo, box_hi=hi,
                            voxel=CFG.registration.voxel, stride=CFG.depth_camera.pixel_stride,
                            clutter=CLUTTER)


def perturbed(X: np.ndarray, trans: float, rot_deg: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.standard_normal(3)
    d = rng.standard_normal(3)
    P = np.eye(4)
    P[:3, :3] = so3_exp(np.deg2rad(rot_deg) * a / np.linalg.norm(a))
    P[:3, 3] = trans * d / np.linalg.norm(d)
    return P @ X


# ----------------------------------------------------------------------------- geometry, noise
def test_look_at_puts_target_on_the_optical_axis_and_image_y_down():
    X = look_at([2.0, 1.0, 1.5], [0.5, 0.0, 0.3])
    R, p = X[:3, :3], X[:3, 3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)
    t_C = R.T @ (np.array([0.5, 0.0, 0.3]) - p)
    assert np.allclose(t_C[:2], 0.0, atol=1e-12) and t_C[2] > 0
    assert R[:, 1] @ np.array([0, 0, 1.0]) < 0          # image y points down in the world
    with pytest.raises(ValueError):
        look_at([0, 0, 2.0], [0, 0, 0.0])


def test_kinect_intrinsics_field_of_view():
    intr = intrinsics(CFG)
    assert (intr.width, intr.height) == (512, 424)
    assert np.degrees(intr.fov_x) == pytest.approx(70.0, abs=0.5)
    assert np.degrees(intr.fov_y) == pytest.approx(60.0, abs=0.5)
    # The centre of the image (between the two middle pixels) is the optical axis.
    assert np.allclose(intr.rays[211:213, 255:257, :2].mean(axis=(0, 1)), 0.0, atol=1e-12)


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


# ----------------------------------------------------------------------------- registration
def test_icp_recovers_the_pose_from_a_noisy_cloud(model, network):
    X = pose([0.80, -0.05, 0.30], [2.0, -1.5, 8.0])
    f = network.frame(X, frame=1)
    assert f.num_points > 3000
    for seed in range(3):
        X0 = perturbed(X, 0.01, 2.0, seed)
        res = icp(model, f.points, np.linalg.inv(X0))
        e, a = pose_error(np.linalg.inv(res.T_OW), X)
        assert e < 0.5e-3 and a < 0.05, (e, a)
        assert res.fitness > 0.9 and res.inlier_rmse < 3e-3


def test_icp_with_part_of_the_panel_occluded(model, network):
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
def test_icp_with_one_camera_blocked(model, network, blocked):
    X = pose([0.70, 0.10, 0.28], [0.0, 0.0, -15.0])
    f = network.frame(X, frame=3, blocked=blocked)
    assert f.camera_points[blocked[0]] == 0 and f.num_points > 1500
    res = icp(model, f.points, np.linalg.inv(perturbed(X, 0.008, 1.5, 5)))
    e, a = pose_error(np.linalg.inv(res.T_OW), X)
    assert e < 1e-3 and a < 0.1, (blocked, e, a)


def test_conditioning_flat_plate_is_degenerate_panel_is_not(model, network):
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


def test_global_registration_without_initial_guess(model, network):
    cams = np.array([s.X_WC[:3, 3] for s in camera_specs(CFG)])
    for k, X in enumerate([X_WO_NOMINAL, pose([0.95, -0.2, 0.25], [0.0, 0.0, 35.0])]):
        f = network.frame(X, frame=10 + k)
        res = global_register(model, f.points, cams, tracker_params(CFG).global_params, seed=k)
        e, a = pose_error(np.linalg.inv(res.T_OW), X)
        assert e < 1e-3 and a < 0.1, (k, e, a)


def test_global_registration_refuses_a_scene_without_the_panel(model, network):
    params = tracker_params(CFG)
    f = network.frame(pose([5.0, 5.0, 5.0], [0, 0, 0]), frame=20)   # panel far outside the crop
    assert f.num_points > 100                                      # the stand is still seen
    s = tracker_step(model, params, TrackerState(), f, t_now=0.0)
    assert not s.valid and not s.has_estimate and s.mode == MODE_FAILED


# ----------------------------------------------------------------------------- tracker
def test_tracker_follows_a_moving_panel_without_reset(model, network):
    params = tracker_params(CFG)
    T = CFG.period
    v = np.array([0.15, -0.08, 0.0])       # m/s
    w = np.deg2rad(15.0)                   # rad/s about the vertical
    s = TrackerState()
    errors = []
    for k in range(14):
        t = k * T
        X = pose(X_WO_NOMINAL[:3, 3] + v * t, [0.0, 0.0, np.degrees(w * t)])
        s = tracker_step(model, params, s, network.frame(X, frame=k, t=t), t_now=t + T)
        assert s.valid, k
        assert s.mode == (MODE_GLOBAL if k == 0 else MODE_TRACK), (k, s.mode)
        errors.append(pose_error(s.X_WO, X))
    e = np.array(errors)
    assert e[:, 0].max() < 1e-3 and e[:, 1].max() < 0.1, e.max(axis=0)
    assert s.num_global == 1


def test_tracker_all_cameras_blocked_then_reacquired_by_global_registration(model, network):
    params = tracker_params(CFG)
    T = CFG.period
    X1 = X_WO_NOMINAL
    s = TrackerState()
    for k in range(3):
        s = tracker_step(model, params, s, network.frame(X1, frame=k, t=k * T), t_now=(k + 1) * T)
    assert s.valid and s.mode == MODE_TRACK
    n_global = s.num_global
    # All three cameras blocked for 8 frames; meanwhile the stand moves the panel by 0.2 m, 30°.
    X2 = pose([0.95, 0.15, 0.24], [0.0, 0.0, 30.0])
    for k in range(3, 11):
        s = tracker_step(model, params, s, network.frame(X2, frame=k, t=k * T, blocked=(0, 1, 2)),
                         t_now=(k + 1) * T)
        assert not s.valid and s.mode == MODE_NONE
    assert s.failures == 8 and pose_error(s.X_WO, X1)[0] < 1e-3     # the old estimate is held
    s = tracker_step(model, params, s, network.frame(X2, frame=11, t=11 * T), t_now=12 * T)
    assert s.valid and s.mode == MODE_GLOBAL and s.num_global == n_global + 1
    e, a = pose_error(s.X_WO, X2)
    assert e < 1e-3 and a < 0.1, (e, a)
    s = tracker_step(model, params, s, network.frame(X2, frame=12, t=12 * T), t_now=13 * T)
    assert s.valid and s.mode == MODE_TRACK


def test_tracker_rejects_a_warm_start_that_lost_the_panel(model, network):
    """A local ICP from a far-off pose must not be accepted as tracking."""
    params = replace(tracker_params(CFG), lost_after=100)
    s0 = TrackerState(X_WO=X_WO_NOMINAL, has_estimate=True, t_estimate=0.0)
    far = pose([1.15, 0.3, 0.28], [0.0, 0.0, 40.0])
    s = tracker_step(model, params, s0, network.frame(far, frame=1, t=CFG.period), t_now=2 * CFG.period)
    assert not s.valid or pose_error(s.X_WO, far)[0] < 1e-3


def test_tracker_ignores_non_finite_points_and_never_outputs_nan(model, network):
    params = tracker_params(CFG)
    f = network.frame(X_WO_NOMINAL, frame=30)
    s = tracker_step(model, params, TrackerState(), f, t_now=CFG.period)
    assert s.valid
    bad = replace(f, points=np.full_like(f.points, np.nan), frame=31)
    s2 = tracker_step(model, params, s, bad, t_now=2 * CFG.period)
    assert not s2.valid and np.all(np.isfinite(s2.X_WO)) and np.allclose(s2.X_WO, s.X_WO)
