"""The workpiece pose estimator (hrc_drake/perception/workpiece_pose_estimator.py) behind the camera
network (add_vision, hrc_drake/perception/add_vision.py) as Drake systems (000 §1.3.2, §2.1, §5.1):
the one-frame delay, accuracy on a static and a moving panel, one camera blocked, all cameras
blocked (stale) and re-acquisition by global registration, the extrapolated output."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from hrc_drake.perception.add_vision import add_vision
from hrc_drake.perception.camera_network import tracker_params
from hrc_drake.perception.vision_config import CameraFaultConfig, VisionConfig
from hrc_drake.perception.workpiece_pose_estimator import DIAGNOSTICS, WorkpiecePoseEstimator
from hrc_drake.vision.tracker import MODE_GLOBAL, MODE_TRACK
from hrc_drake.workpieces.door_panel import door_panel


T_CAM = 1.0 / 30.0
V_MOVE = np.array([0.10, 0.05, 0.0])            # m/s during [1, 2) s
W_MOVE = 0.2                                    # rad/s about the vertical
X_JUMP = RigidTransform(RollPitchYaw(0.0, 0.0, np.deg2rad(25.0)), [0.87, -0.10, 0.28])  # at 2.6 s
D = {n: i for i, n in enumerate(DIAGNOSTICS)}


@pytest.fixture(scope="module")
def scenario(obj_path, _panel_plant, X0):
    """Static [0, 1) s, moving [1, 2), cam0 blocked [2, 2.5), all blocked [2.5, 3.0) while the panel
    is moved (2.6 s), re-acquisition [3.0, 3.7)."""
    b = DiagramBuilder()
    plant, sg, body = _panel_plant(b, obj_path)
    cfg = VisionConfig(faults=[CameraFaultConfig(camera="cam0", t_start=2.0, t_end=2.5),
                               CameraFaultConfig(camera="all", t_start=2.5, t_end=3.0)])
    ports = add_vision(b, plant, sg, body, door_panel(), cfg)
    est = ports["X_WO"].get_system()
    ex = b.AddSystem(WorkpiecePoseEstimator(est.model, tracker_params(cfg), cfg.period, cfg.stale_time, X0,
                                            extrapolate=True))
    b.Connect(ports["cloud"], ex.GetInputPort("cloud"))
    names = ["pose", "diagnostics", "valid", "stale", "usable", "age", "fitness", "X_true", "pose_error",
             "camera_ok", "num_points", "camera_wall_ms"]
    logs = {n: LogVectorOutput(ports[n], b, T_CAM) for n in names}
    logs["pose_extrapolated"] = LogVectorOutput(ex.GetOutputPort("pose"), b, T_CAM)
    d = b.Build()
    sim = Simulator(d)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyContextFromRoot(ctx)
    sim.AdvanceTo(1.0)
    plant.SetFreeBodySpatialVelocity(context=pc, body=body, V_JpJc=SpatialVelocity([0, 0, W_MOVE], V_MOVE))
    sim.AdvanceTo(2.0)
    plant.SetFreeBodySpatialVelocity(context=pc, body=body, V_JpJc=SpatialVelocity(np.zeros(3), np.zeros(3)))
    X_stop = plant.EvalBodyPoseInWorld(pc, body)
    sim.AdvanceTo(2.6)
    plant.SetFreeBodyPose(pc, body, X_JUMP)
    sim.AdvanceTo(3.7)
    out = {n: lg.FindLog(ctx).data().T for n, lg in logs.items()}
    out["t"] = logs["pose"].FindLog(ctx).sample_times()
    out["X_stop"] = X_stop
    return out


def _R(rpy):
    return RotationMatrix(RollPitchYaw(rpy)).matrix()


def _registration_errors(sc, mask):
    """Estimate vs the true pose at the capture time of its image (mm, deg)."""
    t = sc["t"]
    out = []
    for k in np.flatnonzero(mask):
        t_est = sc["diagnostics"][k, D["t_estimate"]]
        m = int(round(t_est / T_CAM))
        assert abs(t[m] - t_est) < 1e-6
        p, q = sc["pose"][k], sc["X_true"][m]
        R = _R(p[3:]) @ _R(q[3:]).T
        out.append((1e3 * np.linalg.norm(p[:3] - q[:3]), np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))))
    return np.array(out)


def test_one_frame_delay_and_camera_rate(scenario):
    t, dg = scenario["t"], scenario["diagnostics"]
    valid = scenario["valid"][:, 0] > 0.5
    # Acquired from the first frame (captured at t = 0) at the second update (t = T).
    k_first = int(np.argmax(valid))
    assert t[k_first] <= 3 * T_CAM + 1e-9
    assert dg[k_first, D["mode"]] == MODE_GLOBAL and dg[k_first, D["t_estimate"]] == pytest.approx(0.0)
    # Every camera frame is processed exactly once, one frame after capture: the logged sample at
    # t_k (taken before the updates at t_k) holds the estimate of the image captured at t_(k-2).
    good = valid & (t < 2.0)
    assert np.allclose(dg[good, D["frame"]], np.round(t[good] / T_CAM) - 2)
    assert np.allclose(scenario["age"][good, 0], 2 * T_CAM, atol=1e-6)
    assert np.all(scenario["stale"][good, 0] == 0) and np.all(scenario["usable"][good, 0] == 1)


def test_static_panel_accuracy(scenario):
    t = scenario["t"]
    mask = (t > 0.2) & (t < 1.0)
    assert np.all(scenario["valid"][mask, 0] == 1)
    e = _registration_errors(scenario, mask)
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)
    assert np.all(scenario["fitness"][mask, 0] > 0.9)
    assert np.all(scenario["diagnostics"][mask, D["eig_min"]] > 0.01)


def test_moving_panel_is_tracked_without_reset(scenario):
    t, dg = scenario["t"], scenario["diagnostics"]
    mask = (t > 1.1) & (t < 2.0)
    assert np.all(scenario["valid"][mask, 0] == 1)
    assert np.all(dg[mask, D["mode"]] == MODE_TRACK) and np.all(dg[mask, D["num_global"]] == 1)
    e = _registration_errors(scenario, mask)
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)
    # Against the current truth the held estimate lags by two frames: ~|v|·2T (7.5 mm here);
    # the extrapolated output removes most of it once the velocity window (4 frames) has seen
    # only the motion (the velocity steps at 1.0 s here).
    lag = 1e3 * scenario["pose_error"][mask, 0]
    speed = np.linalg.norm(V_MOVE)
    assert np.median(lag) == pytest.approx(1e3 * speed * 2 * T_CAM, rel=0.25)
    steady = mask & (t > 1.0 + 7 * T_CAM)
    ext = 1e3 * np.linalg.norm(scenario["pose_extrapolated"][steady, :3] - scenario["X_true"][steady, :3], axis=1)
    assert np.median(ext) < 0.1 * np.median(lag) and ext.max() < 1.0


def test_one_camera_blocked_keeps_tracking(scenario):
    t = scenario["t"]
    mask = (t > 2.1) & (t < 2.5)
    assert np.all(scenario["camera_ok"][mask, 0] == 0) and np.all(scenario["camera_ok"][mask, 1:] == 1)
    assert np.all(scenario["valid"][mask, 0] == 1)
    e = _registration_errors(scenario, mask)
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)


def test_all_cameras_blocked_goes_stale_then_reacquires(scenario):
    t, dg = scenario["t"], scenario["diagnostics"]
    stale = scenario["stale"][:, 0] > 0.5
    blocked = (t > 2.5 + 2.5 * T_CAM) & (t < 3.0)
    assert np.all(scenario["valid"][blocked, 0] == 0) and np.all(scenario["camera_ok"][blocked] == 0)
    # Stale exactly once the held estimate is older than stale_time (0.2 s).
    age = scenario["age"][:, 0]
    assert np.array_equal(stale[blocked], age[blocked] > 0.2)
    assert stale[(t > 2.8) & (t < 3.0)].all() and not stale[(t > 2.1) & (t < 2.55)].any()
    assert np.all(scenario["usable"][stale, 0] == 0)
    # The estimate is held while blocked (the panel was moved at 2.6 s: it is now wrong, and stale).
    held = scenario["pose"][blocked]
    assert np.ptp(held, axis=0).max() < 1e-9
    assert np.linalg.norm(held[0, :3] - scenario["X_stop"].translation()) < 1e-3
    # Re-acquired by global registration within a few frames of the cameras coming back.
    after = t >= 3.0
    k = np.flatnonzero(after & (scenario["valid"][:, 0] > 0.5))[0]
    assert t[k] < 3.0 + 5 * T_CAM
    assert dg[k, D["mode"]] == MODE_GLOBAL and dg[k, D["num_global"]] == 2
    mask = after & (t > t[k])
    assert np.all(scenario["valid"][mask, 0] == 1) and not stale[mask].any()
    e = _registration_errors(scenario, mask & (t > 3.2))
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)
    jump = scenario["pose"][mask][-1, :3] - X_JUMP.translation()
    assert np.linalg.norm(jump) < 1e-3
