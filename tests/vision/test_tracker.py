"""The tracker (hrc_drake/vision/tracker.py; 000 §2.1, §5.1): follows a moving panel without reset,
all cameras blocked then re-acquired, a lost warm start rejected, non-finite points ignored."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hrc_drake.perception.camera_network import tracker_params
from hrc_drake.vision.tracker import MODE_GLOBAL, MODE_NONE, MODE_TRACK, TrackerState, tracker_step


def test_tracker_follows_a_moving_panel_without_reset(model, network, CFG, pose, pose_error, X_WO_NOMINAL):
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


def test_tracker_all_cameras_blocked_then_reacquired_by_global_registration(model, network, X_WO_NOMINAL, CFG, pose, pose_error):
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


def test_tracker_rejects_a_warm_start_that_lost_the_panel(model, network, pose, CFG, X_WO_NOMINAL, pose_error):
    """A local ICP from a far-off pose must not be accepted as tracking."""
    params = replace(tracker_params(CFG), lost_after=100)
    s0 = TrackerState(X_WO=X_WO_NOMINAL, has_estimate=True, t_estimate=0.0)
    far = pose([1.15, 0.3, 0.28], [0.0, 0.0, 40.0])
    s = tracker_step(model, params, s0, network.frame(far, frame=1, t=CFG.period), t_now=2 * CFG.period)
    assert not s.valid or pose_error(s.X_WO, far)[0] < 1e-3


def test_tracker_ignores_non_finite_points_and_never_outputs_nan(model, network, CFG, X_WO_NOMINAL):
    params = tracker_params(CFG)
    f = network.frame(X_WO_NOMINAL, frame=30)
    s = tracker_step(model, params, TrackerState(), f, t_now=CFG.period)
    assert s.valid
    bad = replace(f, points=np.full_like(f.points, np.nan), frame=31)
    s2 = tracker_step(model, params, s, bad, t_now=2 * CFG.period)
    assert not s2.valid and np.all(np.isfinite(s2.X_WO)) and np.allclose(s2.X_WO, s.X_WO)
