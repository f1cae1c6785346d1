"""SurfaceProximity (hrc_drake/systems/sensors/surface_proximity.py) on the door panel: distance,
normal and invalid inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from hrc_drake.systems.sensors.surface_proximity import SurfaceProximity
from hrc_drake.workpieces.door_panel import door_panel


def test_surface_proximity_distance_normal_and_invalid_inputs():
    m = door_panel()
    sp = SurfaceProximity(m.vertices, m.triangles)
    ctx = sp.CreateDefaultContext()
    X_WO = RigidTransform(RotationMatrix.MakeZRotation(0.3), [0.7, 0.1, 0.3])
    sp.GetInputPort("X_WO").FixValue(ctx, X_WO)
    for p_O, d_expected in (([0.0, 0.0, 0.2], 0.2), ([0.0, 0.0, -0.01], -0.01)):
        sp.GetInputPort("tool_p_W").FixValue(ctx, X_WO.multiply(np.array(p_O)))
        assert sp.GetOutputPort("d").Eval(ctx)[0] == pytest.approx(d_expected, abs=1e-6)
        n_W = sp.GetOutputPort("n_W").Eval(ctx)
        np.testing.assert_allclose(n_W, -X_WO.rotation().matrix()[:, 2], atol=1e-3)
        assert sp.GetOutputPort("valid").Eval(ctx)[0] == 1.0
    # Above a tilted part of the skin n follows the skin normal (into the surface).
    x, y = -0.2, -0.25
    p_O = m.skin_point(x, y) + 0.05 * m.skin_normal(x, y)
    sp.GetInputPort("tool_p_W").FixValue(ctx, X_WO.multiply(p_O))
    assert sp.GetOutputPort("d").Eval(ctx)[0] == pytest.approx(0.05, abs=1e-3)
    n_O = X_WO.rotation().matrix().T @ sp.GetOutputPort("n_W").Eval(ctx)
    assert math.degrees(math.acos(np.clip(-n_O @ m.skin_normal(x, y), -1, 1))) < 0.5
    sp.GetInputPort("tool_p_W").FixValue(ctx, np.array([np.nan, 0.0, 0.0]))
    assert sp.GetOutputPort("valid").Eval(ctx)[0] == 0.0
    assert not np.isfinite(sp.GetOutputPort("d").Eval(ctx)[0])


@pytest.mark.parametrize("mode", ["smooth", "geometric"])
def test_one_point_query_equals_the_vectorized_query(mode):
    """The controller's one-point path (scalar arithmetic) gives what the vectorized path gives
    for the same point, inside and outside the panel, in both normal modes."""
    from hrc_drake.systems.sensors.surface_proximity import MeshProximityQuery

    m = door_panel()
    q = MeshProximityQuery(m.vertices, m.triangles, mode)
    rng = np.random.default_rng(3)
    P = np.c_[rng.uniform(-0.5, 0.5, (300, 2)), rng.uniform(-0.1, 0.2, 300)]
    d_all, u_all, c_all = q.query(P)
    assert (d_all < 0).any() and (d_all > 0).any()
    for i in range(P.shape[0]):
        d, u, c = q.query(P[i])
        np.testing.assert_allclose(d, d_all[i:i + 1], rtol=0, atol=1e-15)
        np.testing.assert_allclose(u, u_all[i:i + 1], rtol=0, atol=1e-15)
        np.testing.assert_allclose(c, c_all[i:i + 1], rtol=0, atol=1e-15)
