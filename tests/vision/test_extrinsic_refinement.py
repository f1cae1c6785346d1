"""Online refinement of the extrinsics (hrc_drake/vision/extrinsic_refinement.py) on synthetic
clouds: three cameras see a workpiece and an arm; one is bumped 0.5 deg on its mount. The bumped
camera must be flagged, re-estimated against the geometry the others agree on and trusted
again; a camera knocked 10 deg is dropped; quiet refinements move a trusted camera only by
`gain` of the way."""

import math

import numpy as np
import pytest

from hrc_drake.vision.extrinsic_calibration import MeshSurface, point_displacement, pose_difference
from hrc_drake.vision.extrinsic_refinement import (CAMERA_DROPPED, CAMERA_RECALIBRATING, CAMERA_TRUSTED,
                                                   ExtrinsicRefinementConfig, WorkpieceReference, initial_extrinsics,
                                                   refine_extrinsics)
from hrc_drake.vision.icp import so3_exp
from hrc_drake.vision.pinhole import PinholeIntrinsics, raycast_depth, valid_depth_mask
from hrc_drake.vision.synthetic import (box_mesh, merge_meshes, raycasting_scene, ring_camera_poses,
                                        transform_points)
from hrc_drake.vision.workpiece_model import ClosestPointGrid

INTR = PinholeIntrinsics(width=200, height=160, fx=143.0, fy=143.0, cx=100.0, cy=80.0)
TRUE = ring_camera_poses([0.0, 0.0, 0.3], 1.6, 1.0, [0.0, 135.0, -135.0])




def _turned(mesh, w, c):
    v, t = mesh
    return (v - c) @ so3_exp(np.asarray(w, float)).T + c, t


# A workpiece of three boxes turned differently (every motion of a camera shows in its view) and
# an arm of two links.
WP = merge_meshes([box_mesh((-0.35, -0.25, 0.0), (0.35, 0.25, 0.08)),
             _turned(box_mesh((-0.25, -0.1, 0.08), (0.05, 0.1, 0.2)), [0.0, 0.0, 0.6], np.array([-0.1, 0, 0.14])),
             _turned(box_mesh((0.1, -0.2, 0.08), (0.3, 0.0, 0.16)), [0.3, 0.2, -0.4], np.array([0.2, -0.1, 0.12]))])
ARM = merge_meshes([box_mesh((-0.05, -0.05, 0.2), (0.05, 0.35, 0.6)),
              _turned(box_mesh((-0.04, 0.3, 0.55), (0.25, 0.38, 0.63)), [0.0, 0.5, 0.3], np.array([0.1, 0.34, 0.59]))])


def _bumped(X, deg):
    D = np.eye(4)
    D[:3, :3] = so3_exp(np.deg2rad(np.asarray(deg, float)))
    return X @ D


def _points(true_poses, seed):
    """Per camera, its points in its own frame (1 mm depth noise)."""
    rng = np.random.default_rng(seed)
    scene = raycasting_scene([WP, ARM])
    out = []
    for X in true_poses:
        d = raycast_depth(scene, INTR, X)
        m = valid_depth_mask(d, INTR)
        z = d[m].astype(float) + 0.001 * rng.standard_normal(int(m.sum()))
        out.append(INTR.rays[m] * z[:, None])
    return out


def _surfaces():
    return MeshSurface(*ARM), WorkpieceReference(ClosestPointGrid(*WP, 0.005, 0.03), np.eye(4))


PARAMS = ExtrinsicRefinementConfig(min_inliers=100)


def test_a_bumped_camera_is_flagged_reestimated_and_trusted_again():
    arm, wp = _surfaces()
    true = [TRUE[0], _bumped(TRUE[1], [0.5, 0.0, 0.0]), TRUE[2]]
    st = initial_extrinsics(TRUE)            # the belief: the mounting before the bump
    history = []
    for i in range(8):
        st = refine_extrinsics(st, PARAMS, 0.2 * i, _points(true, i), arm, wp)
        history.append(st.status)
    assert history[0] == (CAMERA_TRUSTED,) * 3                 # one refinement is not enough
    assert history[1][1] == CAMERA_RECALIBRATING and history[1][0] == history[1][2] == CAMERA_TRUSTED
    assert st.status == (CAMERA_TRUSTED,) * 3, history          # settled: trusted again
    dp, dr = pose_difference(st.X_WC[1], true[1])
    assert point_displacement(st.X_WC[1], true[1], _points(true, 99)[1]) < 1e-3, (dp, math.degrees(dr))
    for k in (0, 2):                                            # the others never moved more than noise
        assert pose_difference(st.X_WC[k], TRUE[k])[0] < 5e-4
    assert [e[1:] for e in st.events] == [(1, CAMERA_RECALIBRATING), (1, CAMERA_TRUSTED)]


def test_a_camera_knocked_off_its_mount_is_dropped():
    arm, wp = _surfaces()
    true = [TRUE[0], _bumped(TRUE[1], [0.0, 10.0, 0.0]), TRUE[2]]
    st = initial_extrinsics(TRUE)
    p = ExtrinsicRefinementConfig(min_inliers=100, max_rotation_deg=5.0, drop_after=0.6)
    for i in range(8):
        st = refine_extrinsics(st, p, 0.2 * i, _points(true, i), arm, wp)
    assert st.status[1] == CAMERA_DROPPED and st.status[0] == st.status[2] == CAMERA_TRUSTED
    assert st.excluded() == [False, True, False]


def test_quiet_refinements_move_a_trusted_camera_gain_of_the_way():
    """A 1 mm offset (below the bump threshold) is corrected slowly: each refinement takes `gain`
    of it, so after n refinements about (1 - gain)^n is left."""
    arm, wp = _surfaces()
    belief = [TRUE[0].copy(), TRUE[1].copy(), TRUE[2].copy()]
    belief[0][:3, 3] += [0.001, 0.0, 0.0]
    st = initial_extrinsics(belief)
    p = ExtrinsicRefinementConfig(min_inliers=100, gain=0.25)
    errs = []
    seen = _points(TRUE, 50)[0]
    for i in range(6):
        st = refine_extrinsics(st, p, 0.2 * i, _points(TRUE, i), arm, wp)
        errs.append(point_displacement(st.X_WC[0], TRUE[0], seen))     # how far it misplaces what it sees
    assert st.status == (CAMERA_TRUSTED,) * 3
    assert errs[0] == pytest.approx(0.75e-3, abs=1.5e-4)
    assert errs[-1] < 0.3e-3 and errs[-1] < errs[2] < errs[0]


def test_nothing_to_register_leaves_the_belief():
    st = initial_extrinsics(TRUE)
    new = refine_extrinsics(st, PARAMS, 0.0, [np.zeros((0, 3))] * 3, None, None)
    assert all(np.array_equal(a, b) for a, b in zip(new.X_WC, st.X_WC)) and new.status == st.status
