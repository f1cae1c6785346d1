"""PoseSmoother (hrc_drake/systems/signals/pose_smoother.py)."""

from __future__ import annotations

import numpy as np
import pytest


def test_pose_smoother_turns_steps_into_a_smooth_pose_and_holds_on_bad_input():
    """hrc_drake/systems/signals/pose_smoother.py: a 0.1 mm / 0.05° step of the input reaches the output
    with a continuous rate (no backward-difference spike), converges to it, and a non-finite input
    leaves the output where it was."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.systems.analysis import Simulator

    from hrc_drake.systems.signals.pose_smoother import PoseSmoother

    T_s, tau = 0.01, 0.05
    sm = PoseSmoother(T_s, tau)
    sim = Simulator(sm)
    ctx = sim.get_mutable_context()
    X0 = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3), [0.7, 0.0, 0.3])
    X1 = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3 + np.radians(0.05)), [0.7, 0.0, 0.3001])
    sm.GetInputPort("X_in").FixValue(ctx, X0)
    sim.AdvanceTo(0.1)
    out = lambda: sm.GetOutputPort("X_WO").Eval(ctx)  # noqa: E731
    assert np.allclose(out().GetAsMatrix4(), X0.GetAsMatrix4())
    sm.GetInputPort("X_in").FixValue(ctx, X1)
    z = []
    for k in range(1, 80):
        sim.AdvanceTo(0.1 + (k + 0.5) * T_s)    # between two updates
        z.append(out().translation()[2])
    acc = np.diff(np.asarray(z), 2) / T_s**2
    assert np.max(np.abs(acc)) < 0.1 * 1e-4 / T_s**2            # a raw step: 1e-4 / T_s² = 1 m/s²
    assert z[-1] == pytest.approx(0.3001, abs=2e-6)
    assert np.allclose(out().rotation().matrix(), X1.rotation().matrix(), atol=1e-6)
    M = X1.GetAsMatrix4()
    M[0, 3] = np.nan
    sm.GetInputPort("X_in").FixValue(ctx, RigidTransform(M))
    sim.AdvanceTo(sim.get_context().get_time() + 0.1)
    assert np.all(np.isfinite(out().GetAsMatrix4()))
    with pytest.raises(ValueError):
        PoseSmoother(T_s, 0.0)
