"""Global registration (hrc_drake/vision/global_registration.py) without an initial guess, and a
scene without the panel refused."""

from __future__ import annotations

import numpy as np

from hrc_drake.perception.camera_network import camera_specs, tracker_params
from hrc_drake.vision.global_registration import global_register
from hrc_drake.vision.tracker import MODE_FAILED, TrackerState, tracker_step


def test_global_registration_without_initial_guess(model, network, X_WO_NOMINAL, pose_error, pose, CFG):
    cams = np.array([s.X_WC[:3, 3] for s in camera_specs(CFG)])
    for k, X in enumerate([X_WO_NOMINAL, pose([0.95, -0.2, 0.25], [0.0, 0.0, 35.0])]):
        f = network.frame(X, frame=10 + k)
        res = global_register(model, f.points, cams, tracker_params(CFG).global_params, seed=k)
        e, a = pose_error(np.linalg.inv(res.T_OW), X)
        assert e < 1e-3 and a < 0.1, (k, e, a)


def test_global_registration_refuses_a_scene_without_the_panel(model, network, CFG, pose):
    params = tracker_params(CFG)
    f = network.frame(pose([5.0, 5.0, 5.0], [0, 0, 0]), frame=20)   # panel far outside the crop
    assert f.num_points > 100                                      # the stand is still seen
    s = tracker_step(model, params, TrackerState(), f, t_now=0.0)
    assert not s.valid and not s.has_estimate and s.mode == MODE_FAILED


def test_rotation_prior_accepts_near_and_discards_far_candidates():
    from pydrake.math import RigidTransform, RollPitchYaw

    from hrc_drake.vision.global_registration import within_prior

    X = RigidTransform(RollPitchYaw(0.1, -0.2, 0.3), [0.7, 0.0, 0.3])
    T_OW = X.inverse().GetAsMatrix4()
    turned = lambda deg: RigidTransform(RollPitchYaw(0.0, 0.0, np.radians(deg)), [0.0, 0.0, 0.0]).multiply(X)
    assert within_prior(T_OW, None, 45.0) and within_prior(T_OW, turned(179.0).GetAsMatrix4(), 180.0)
    assert within_prior(T_OW, turned(44.0).GetAsMatrix4(), 45.0)
    assert not within_prior(T_OW, turned(46.0).GetAsMatrix4(), 45.0)
    assert not within_prior(T_OW, turned(180.0).GetAsMatrix4(), 45.0)


def test_global_registration_keeps_only_candidates_near_its_prior(model, network, X_WO_NOMINAL, pose_error, CFG):
    """With the prior at the true placement the true pose is found; with a prior turned 90° from
    it (a door that cannot be where the frame shows it) every candidate is discarded: None, not a
    pose far from the prior."""
    from dataclasses import replace

    from pydrake.math import RigidTransform, RollPitchYaw

    cams = np.array([s.X_WC[:3, 3] for s in camera_specs(CFG)])
    f = network.frame(X_WO_NOMINAL, frame=30)
    params = replace(tracker_params(CFG).global_params, prior_rotation_max_deg=30.0)
    res = global_register(model, f.points, cams, params, seed=3, prior_X_WO=X_WO_NOMINAL)
    e, a = pose_error(np.linalg.inv(res.T_OW), X_WO_NOMINAL)
    assert e < 1e-3 and a < 0.1, (e, a)
    far = RigidTransform(RollPitchYaw(0.0, 0.0, np.pi / 2), [0.0, 0.0, 0.0]).GetAsMatrix4() @ X_WO_NOMINAL
    assert global_register(model, f.points, cams, params, seed=3, prior_X_WO=far) is None
