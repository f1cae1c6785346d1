"""PoseVelocity (hrc_drake/systems/signals/pose_velocity.py): the backward-difference velocity
of the pose the controllers read, clipped, zero at a gap."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from hrc_drake.systems.signals.pose_velocity import PoseVelocity, pose_velocity

T_S = 0.01


class MovingPose(LeafSystem):
    """X(t) held between ticks of T_S and updated at them, like the PoseSmoother's output: the origin moves at v, the
    axes turn about a fixed axis at rate w; NaN in [t0, t1)."""

    def __init__(self, v, w, nan_window=(np.inf, np.inf)):
        super().__init__()
        self.v, self.w, self.nan = np.asarray(v, float), np.asarray(w, float), nan_window
        self.DeclareAbstractOutputPort("X", lambda: AbstractValue.Make(RigidTransform()), self._calc)

    def pose(self, t):
        angle = np.linalg.norm(self.w) * t
        axis = self.w / np.linalg.norm(self.w)
        from pydrake.common.eigen_geometry import AngleAxis
        R = RotationMatrix(AngleAxis(angle, axis)).multiply(RotationMatrix(RollPitchYaw(0.1, 0.2, 0.3)))
        return RigidTransform(R, np.array([0.7, 0.0, 0.3]) + self.v * t)

    def _calc(self, context, out):
        # the value of the last update: X(t_k) on (t_k, t_k+1], as a discrete state reads
        t = max(0.0, (np.ceil(context.get_time() / T_S - 1e-9) - 1.0) * T_S)
        if self.nan[0] <= t < self.nan[1]:
            out.set_value(RigidTransform(RotationMatrix(), np.full(3, np.nan)))
        else:
            out.set_value(self.pose(t))


def run(v, w, t_end, speed_max=0.15, turn_rate_max=0.5, nan_window=(np.inf, np.inf)):
    b = DiagramBuilder()
    src = b.AddSystem(MovingPose(v, w, nan_window))
    vel = b.AddSystem(PoseVelocity(T_S, speed_max, turn_rate_max))
    b.Connect(src.get_output_port(), vel.GetInputPort("X_WO"))
    d = b.Build()
    sim = Simulator(d)
    sim.AdvanceTo(t_end)
    ctx = vel.GetMyContextFromRoot(sim.get_context())
    return vel.GetOutputPort("V_WO").Eval(ctx)


def test_velocity_of_a_moving_turning_pose():
    v, w = np.array([0.02, -0.01, 0.03]), np.array([0.0, 0.1, 0.2])
    V = run(v, w, 0.505)
    np.testing.assert_allclose(V[:3], w, atol=1e-9)
    np.testing.assert_allclose(V[3:], v, atol=1e-9)


def test_velocity_is_zero_at_the_start_and_after_a_gap_and_never_nan():
    v, w = np.array([0.02, 0.0, 0.0]), np.array([0.0, 0.0, 0.1])
    np.testing.assert_array_equal(run(v, w, 0.0), np.zeros(6))
    np.testing.assert_array_equal(run(v, w, 0.205, nan_window=(0.1, 0.2)), np.zeros(6))   # first tick back
    V = run(v, w, 0.155, nan_window=(0.1, 0.2))
    assert np.all(np.isfinite(V)) and not V.any()
    np.testing.assert_allclose(run(v, w, 0.215, nan_window=(0.1, 0.2))[3:], v, atol=1e-9)


def test_velocity_is_clipped_to_the_configured_limits():
    V = run(np.array([0.3, 0.4, 0.0]), np.array([2.0, 0.0, 0.0]), 0.305, speed_max=0.1, turn_rate_max=0.5)
    assert np.linalg.norm(V[3:]) == pytest.approx(0.1)
    np.testing.assert_allclose(V[3:] / 0.1, [0.6, 0.8, 0.0], atol=1e-9)
    assert np.linalg.norm(V[:3]) == pytest.approx(0.5)
    X0 = RigidTransform([0.0, 0.0, 0.0])
    np.testing.assert_allclose(pose_velocity(X0, RigidTransform([0.001, 0.0, 0.0]), T_S, 1.0, 1.0),
                               [0, 0, 0, 0.1, 0, 0], atol=1e-12)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_bad_parameters_are_refused(bad):
    with pytest.raises(ValueError, match="speed_max"):
        PoseVelocity(T_S, bad, 0.5)
