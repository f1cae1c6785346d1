"""CommandIntegrator (hrc_drake/systems/controller/command_integrator.py) alone: 000 Table 1
lines 32-33, periodic at T_s, hold, non-finite input, acceleration bound and joint limits."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.systems.controller.command_integrator import CommandIntegrator


def test_integrator_follows_table1_lines_32_33():
    T_s = 0.01
    q0 = np.array([0.1, -0.2, 0.3])
    qdd = np.array([1.0, -2.0, 0.5])
    integ = CommandIntegrator(3, T_s, q0)
    ctx = integ.CreateDefaultContext()
    np.testing.assert_array_equal(integ.GetOutputPort("desired_state").Eval(ctx), np.r_[q0, 0, 0, 0])
    integ.GetInputPort("qdd_cmd").FixValue(ctx, qdd)
    q, qd = q0.copy(), np.zeros(3)
    for _ in range(5):
        xd = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
        ctx.SetDiscreteState(0, xd)
        qd = qd + qdd * T_s          # line 32
        q = q + qd * T_s             # line 33
        np.testing.assert_allclose(integ.GetOutputPort("q_cmd").Eval(ctx), q, atol=1e-15)
        np.testing.assert_allclose(integ.GetOutputPort("qd_cmd").Eval(ctx), qd, atol=1e-15)
        np.testing.assert_allclose(integ.GetOutputPort("qdd_applied").Eval(ctx), qdd)
        assert integ.GetOutputPort("fault").Eval(ctx)[0] == 0.0
    # outputs are state only (the joint loop receives what was held during the period)
    for i in range(integ.num_input_ports()):
        for o in range(integ.num_output_ports()):
            assert not integ.HasDirectFeedthrough(i, o)


def test_integrator_in_simulator_periodic_at_T_s():
    T_s = 0.01
    integ = CommandIntegrator(2, T_s, [0.0, 0.0])
    b = DiagramBuilder()
    b.AddSystem(integ)
    src = b.AddSystem(ConstantVectorSource([2.0, -1.0]))
    b.Connect(src.get_output_port(), integ.GetInputPort("qdd_cmd"))
    d = b.Build()
    sim = Simulator(d)
    sim.AdvanceTo(0.095)  # updates at t = 0, 0.01, ..., 0.09: 10 ticks
    ctx = integ.GetMyContextFromRoot(sim.get_context())
    k = 10
    np.testing.assert_allclose(integ.GetOutputPort("qd_cmd").Eval(ctx), [2.0 * k * T_s, -1.0 * k * T_s])
    # q after k semi-implicit steps: a T_s^2 k (k + 1) / 2
    np.testing.assert_allclose(integ.GetOutputPort("q_cmd").Eval(ctx),
                               np.array([2.0, -1.0]) * T_s**2 * k * (k + 1) / 2)


def test_integrator_hold_decelerates_to_a_stop_together():
    T_s = 0.01
    integ = CommandIntegrator(3, T_s, np.zeros(3), hold_decel=4.0)
    ctx = integ.CreateDefaultContext()
    integ.set_commanded_state(ctx, np.zeros(3), [0.8, -0.4, 0.2])
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [10.0, 10.0, 10.0])  # ignored while holding
    integ.GetInputPort("hold").FixValue(ctx, [1.0])
    speeds = []
    for _ in range(40):
        x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
        ctx.SetDiscreteState(0, x)
        qd = x[3:6]
        speeds.append(qd.copy())
        a = x[6:9]
        assert np.max(np.abs(a)) <= 4.0 + 1e-12
        # direction kept: velocity stays parallel to the initial one
        np.testing.assert_allclose(np.cross(qd, [0.8, -0.4, 0.2]), 0.0, atol=1e-12)
    speeds = np.array(speeds)
    norms = np.abs(speeds[:, 0])
    assert np.all(np.diff(norms) <= 1e-12)
    stop = int(np.argmax(norms == 0.0))
    assert stop == 19  # 0.8 rad/s at 4 rad/s² -> 0.2 s = 20 ticks
    assert np.all(speeds[stop:] == 0.0)
    assert integ.GetOutputPort("fault").Eval(ctx)[0] == 0.0


def test_integrator_non_finite_input_holds_and_faults():
    integ = CommandIntegrator(2, 0.01, [0.5, 0.5])
    ctx = integ.CreateDefaultContext()
    integ.set_commanded_state(ctx, [0.5, 0.5], [0.01, -0.02])
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [np.nan, 1.0])
    x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
    ctx.SetDiscreteState(0, x)
    assert np.all(np.isfinite(integ.GetOutputPort("desired_state").Eval(ctx)))
    assert integ.GetOutputPort("fault").Eval(ctx)[0] == 1.0
    np.testing.assert_allclose(integ.GetOutputPort("qd_cmd").Eval(ctx), [0.0, 0.0], atol=1e-15)
    # a non-finite hold signal also holds
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [1.0, 1.0])
    integ.GetInputPort("hold").FixValue(ctx, [np.nan])
    x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
    np.testing.assert_array_equal(x[2:4], [0.0, 0.0])


def test_integrator_acceleration_bound_keeps_direction_and_limits_clamp():
    integ = CommandIntegrator(2, 0.01, [0.0, 0.0], qdd_max=[1.0, 4.0], q_lower=[-1, -1], q_upper=[1, 0.0005])
    ctx = integ.CreateDefaultContext()
    integ.GetInputPort("qdd_cmd").FixValue(ctx, [2.0, 4.0])
    x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
    np.testing.assert_allclose(x[4:6], [1.0, 2.0])  # scaled by 1/2: direction kept
    ctx.SetDiscreteState(0, x)
    for _ in range(3):
        x = integ.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).get_value()
        ctx.SetDiscreteState(0, x)
    assert x[1] == 0.0005 and x[3] == 0.0  # joint 2 clamped at its upper limit, velocity zeroed
    assert x[0] > 0.0 and x[2] > 0.0
    with pytest.raises(ValueError):
        CommandIntegrator(2, 0.01, [2.0, 0.0], q_lower=[-1, -1], q_upper=[1, 1])
    with pytest.raises(ValueError):
        CommandIntegrator(2, 0.0, [0.0, 0.0])
