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
