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


def _run_smoother(sm, pose_of_t, t_end, camera_period=1 / 30):
    """The input held between camera frames (as the camera network's estimate is); returns
    (times, smoothed poses) between updates."""
    from pydrake.math import RigidTransform
    from pydrake.systems.analysis import Simulator

    sim = Simulator(sm)
    ctx = sim.get_mutable_context()
    out, ts, t = [], [], 0.0
    while t < t_end:
        t_frame = np.floor(t / camera_period + 1e-9) * camera_period
        sm.GetInputPort("X_in").FixValue(ctx, pose_of_t(t_frame))
        t += 0.01
        sim.AdvanceTo(t - 0.005)
        out.append(RigidTransform(sm.GetOutputPort("X_WO").Eval(ctx)))
        ts.append(sim.get_context().get_time())
        sim.AdvanceTo(t)
    return np.array(ts), out


def test_pose_smoother_lead_removes_the_lag_of_a_moving_pose():
    """lead_baseline > 0 (module docstring): a door moving at 5 cm/s and turning at 0.05 rad/s,
    seen at 30 Hz, comes out of the filters without their 2 τ lag (~4.5 mm without the lead), and
    a 0.1 mm step still has no backward-difference spike."""
    from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

    from hrc_drake.systems.signals.pose_smoother import PoseSmoother

    v, w = np.array([0.03, -0.04, 0.0]), 0.05
    X = lambda t: RigidTransform(RollPitchYaw(0.0, 0.0, 0.3 + w * t), [0.7, 0.0, 0.3] + v * t)  # noqa: E731
    held = lambda t: X(t - 1 / 60)  # noqa: E731   frames held 1/30 s: the input is on average 1/60 s late
    errs = {}
    for base in (0.0, 0.1):
        sm = PoseSmoother(0.01, 0.05, base)
        ts, out = _run_smoother(sm, X, 1.5)
        k = ts > 0.8
        pairs = [(o, held(t)) for o, t in zip(np.array(out)[k], ts[k])]
        errs[base] = (max(np.linalg.norm(o.translation() - x.translation()) for o, x in pairs),
                      max(RotationMatrix(o.rotation().matrix() @ x.rotation().matrix().T).ToAngleAxis().angle()
                          for o, x in pairs))
    assert errs[0.0][0] > 4e-3 and errs[0.0][1] > 0.08 * w      # 2 τ = 0.09 s behind without the lead
    assert errs[0.1][0] < 1e-3 and errs[0.1][1] < 0.02 * w, errs  # the frames' own 33 ms steps remain
    sm = PoseSmoother(0.01, 0.05, 0.1)
    step = lambda t: RigidTransform([0.7, 0.0, 0.3 + (1e-4 if t >= 0.5 else 0.0)])  # noqa: E731
    ts, out = _run_smoother(sm, step, 1.5)
    z = np.array([o.translation()[2] for o in out])
    acc = np.diff(z, 2) / 0.01**2
    assert np.max(np.abs(acc)) < 0.1 * 1e-4 / 0.01**2
    assert z[-1] == pytest.approx(0.3001, abs=2e-6)
