"""The door panel (hrc_drake/workpieces/door_panel.py): a closed solid with its features, well
conditioned for point-to-plane ICP, and the committed OBJ is the generated one."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.paths import MODELS_DIR
from hrc_drake.systems.sensors.surface_proximity import MeshProximityQuery
from hrc_drake.workpieces.door_panel import door_panel


def test_door_panel_mesh_is_a_closed_solid_with_its_features():
    m = door_panel()
    o = m.to_open3d()
    assert o.is_watertight() and o.is_orientable() and not o.is_self_intersecting()
    lo, hi = m.bounds()
    np.testing.assert_allclose([lo[0], lo[1], hi[0], hi[1]], [-0.5, -0.4, 0.5, 0.4])
    assert hi[2] == pytest.approx(0.0, abs=1e-12)  # the crown (O origin) is the top of the skin
    assert m.skin_height(np.array(0.0), np.array(0.0)) == 0.0
    np.testing.assert_allclose(m.skin_normal(0.0, 0.0), [0, 0, 1], atol=1e-9)
    q = MeshProximityQuery(m.vertices, m.triangles)
    # Window opening: from its centre, 5 cm below the skin level, the nearest surface is far.
    x0, x1, y0, y1 = m.params.window
    d, _, _ = q.query(np.array([[0.5 * (x0 + x1), 0.5 * (y0 + y1), -0.05]]))
    assert d[0] > 0.05
    # Handle pocket: the skin inside it is pocket_depth below the skin around it.
    cx, cy = m.params.pocket_center
    assert m.skin_height(np.array(cx), np.array(cy)) == pytest.approx(
        m.skin_height(np.array(cx), np.array(cy), with_pocket=False) - m.params.pocket_depth)
    # Crease: slope discontinuity across y = crease_y.
    yc, h = m.params.crease_y, 1e-3
    s_above = (m.skin_height(np.array(0.0), np.array(yc + 2 * h)) - m.skin_height(np.array(0.0), np.array(yc + h))) / h
    s_below = (m.skin_height(np.array(0.0), np.array(yc - h)) - m.skin_height(np.array(0.0), np.array(yc - 2 * h))) / h
    assert s_below - s_above == pytest.approx(m.params.crease_slope, rel=0.05)


def test_door_panel_makes_point_to_plane_icp_well_conditioned():
    """All six directions of the point-to-plane normal equations are observable on the panel
    (a smooth curved patch alone leaves in-plane sliding nearly unobservable)."""
    o = door_panel().to_open3d()
    pc = o.sample_points_uniformly(20000, use_triangle_normal=True)
    P, N = np.asarray(pc.points), np.asarray(pc.normals)
    vis = N[:, 2] > -0.1  # what cameras above the panel can see
    J = np.hstack([np.cross(P[vis], N[vis]), N[vis]])
    w = np.linalg.eigvalsh(J.T @ J / vis.sum())
    assert w[-1] / w[0] < 100.0
    # ... while a smooth patch of the skin alone is degenerate.
    patch = vis & (N[:, 2] > 0.99) & (np.abs(P[:, 0]) < 0.3) & (np.abs(P[:, 1]) < 0.1)
    Jp = np.hstack([np.cross(P[patch], N[patch]), N[patch]])
    wp = np.linalg.eigvalsh(Jp.T @ Jp / patch.sum())
    assert wp[-1] / wp[0] > 1e4


def test_committed_panel_obj_has_face_normals_and_is_the_generated_one(tmp_path):
    committed = (MODELS_DIR / "workpieces" / "door_panel.obj").read_text()
    assert committed == door_panel().write_obj(tmp_path / "door_panel.obj").read_text()
    lines = committed.splitlines()
    vn = np.array([[float(x) for x in ln.split()[1:]] for ln in lines if ln.startswith("vn ")])
    faces = [ln for ln in lines if ln.startswith("f ")]
    assert len(vn) == len(faces) == len(door_panel().triangles)
    np.testing.assert_allclose(np.linalg.norm(vn, axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(vn, door_panel().face_normals(), atol=1e-6)
    assert all("//" in f for f in faces)
