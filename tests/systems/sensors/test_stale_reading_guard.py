"""StaleReadingGuard (hrc_drake/systems/sensors/stale_reading_guard.py) at the controller period of
001 (T_s = 20 ms), logged at every tick before that tick's updates (what a controller at T_s reads):
a fresh signal passes, a constant one becomes NaN after max_repeats repeats with "stale" = 1, a
frozen-then-moving one (SensorFault "frozen", or a held trajectory) recovers at its first change."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import ConstantVectorSource, Sine, TrajectorySource, VectorLogSink
from pydrake.trajectories import PiecewisePolynomial

from hrc_drake.systems.sensors.sensor_fault import SensorFaultConfig, add_sensor_fault
from hrc_drake.systems.sensors.stale_reading_guard import StaleReadingGuard, add_stale_guard

#: The controller period of 001 §7.2 ii (s).
T_S = 0.02
MAX_REPEATS = 3


def _run(builder: DiagramBuilder, source: OutputPort, t_final: float, max_repeats: int = MAX_REPEATS):
    """(ticks k, guard input, "out", "stale") logged at every tick k T_s."""
    out, stale = add_stale_guard(builder, "guard", source, T_S, max_repeats)
    n = source.size()
    logs = [builder.AddSystem(VectorLogSink(size, T_S)) for size in (n, n, 1)]
    for port, log in zip((source, out, stale), logs):
        builder.Connect(port, log.get_input_port())
    sim = Simulator(builder.Build())
    sim.AdvanceTo(t_final)
    ctx = sim.get_context()
    found = [log.FindLog(ctx) for log in logs]
    times = found[0].sample_times()
    k = np.round(times / T_S).astype(int)
    assert np.allclose(k * T_S, times, rtol=0.0, atol=1e-12)
    return (k, *(f.data().T for f in found))


def test_fresh_sine_passes_through():
    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(np.full(6, 2.0), np.full(6, 5.0), np.linspace(0.0, 1.0, 6)))
    _, u, y, stale = _run(builder, sine.get_output_port(0), 1.0)
    assert np.array_equal(y, u)
    assert not stale.any()


def test_constant_input_becomes_nan_after_max_repeats_samples():
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([1.5, -2.0, 0.25]))
    k, u, y, stale = _run(builder, src.get_output_port(), 0.3)
    fresh = k <= MAX_REPEATS           # sample 0 and its first MAX_REPEATS repeats
    assert fresh.sum() == MAX_REPEATS + 1
    assert np.array_equal(y[fresh], u[fresh])
    assert (stale[fresh] == 0.0).all()
    assert np.isnan(y[~fresh]).all()
    assert (stale[~fresh] == 1.0).all()


def test_max_repeats_zero_flags_the_first_repeat():
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([4.0]))
    k, _, y, stale = _run(builder, src.get_output_port(), 0.1, max_repeats=0)
    assert y[k == 0][0, 0] == 4.0 and stale[k == 0][0, 0] == 0.0
    assert np.isnan(y[k >= 1]).all() and (stale[k >= 1] == 1.0).all()


def test_frozen_sensor_fault_is_detected_and_recovers_when_the_reading_moves():
    """SensorFault "frozen" on [0.2, 0.4) s: the guard passes the frozen value for MAX_REPEATS
    ticks (it equals the sample of tick 9 bit for bit, so tick 10 is already its first repeat),
    outputs NaN from tick 10 + MAX_REPEATS, and passes the moving reading again from tick 20."""
    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(np.full(6, 2.0), np.full(6, 5.0), np.linspace(0.0, 1.0, 6)))
    faulty = add_sensor_fault(builder, "fault", sine.get_output_port(0),
                              SensorFaultConfig(kind="frozen", t_start=0.2, t_end=0.4), T_S)
    k, u, y, stale = _run(builder, faulty, 0.6)
    detected = (k >= 10 + MAX_REPEATS) & (k < 20)
    assert np.isnan(y[detected]).all() and (stale[detected] == 1.0).all()
    assert np.array_equal(y[~detected], u[~detected])
    assert (stale[~detected] == 0.0).all()
    assert np.array_equal(u[k == 10][0], u[k == 9][0])   # the frozen value


def test_held_trajectory_recovers_as_soon_as_the_input_changes():
    """A ramp held constant on [0.2, 0.5] s: stale from the (MAX_REPEATS + 1)-th repeat, fresh again
    at the first tick after the hold where the ramp has moved."""
    breaks = [0.0, 0.2, 0.5, 1.0]
    values = np.array([[0.0, 2.0, 2.0, 7.0]])
    builder = DiagramBuilder()
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(breaks, values)))
    k, u, y, stale = _run(builder, src.get_output_port(), 0.8)
    repeat = np.concatenate([[False], np.all(u[1:] == u[:-1], axis=1)])
    assert repeat.any()
    # consecutive repeat count of each tick
    count = np.zeros(len(k), dtype=int)
    for i in range(1, len(k)):
        count[i] = count[i - 1] + 1 if repeat[i] else 0
    expected_stale = count > MAX_REPEATS
    assert expected_stale.any() and not expected_stale[-1]
    assert np.array_equal(stale[:, 0] == 1.0, expected_stale)
    assert np.isnan(y[expected_stale]).all()
    assert np.array_equal(y[~expected_stale], u[~expected_stale])
    first_moving = np.flatnonzero(k * T_S > 0.5 + 1e-9)[0]
    assert not expected_stale[first_moving] and expected_stale[first_moving - 1]


def test_a_nan_input_is_a_dropout_not_a_stale_reading():
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([np.nan, 1.0]))
    _, _, y, stale = _run(builder, src.get_output_port(), 0.2)
    assert np.isnan(y[:, 0]).all() and (y[:, 1] == 1.0).all()
    assert not stale.any()


def test_outputs_at_a_tick_match_the_recorded_decision():
    """Evaluated with the pending input, the outputs show the decision the next update records."""
    guard = StaleReadingGuard(2, T_S, max_repeats=1)
    ctx = guard.CreateDefaultContext()
    guard.get_input_port().FixValue(ctx, [1.0, 2.0])
    stale = guard.GetOutputPort("stale")
    seen = []
    for _ in range(3):
        seen.append(stale.Eval(ctx)[0])
        x = guard.EvalUniquePeriodicDiscreteUpdate(ctx)
        ctx.SetDiscreteState(x.get_vector().get_value())
    assert seen == [0.0, 0.0, 1.0]
    guard.get_input_port().FixValue(ctx, [1.0, np.nextafter(2.0, 3.0)])   # one bit changed
    assert stale.Eval(ctx)[0] == 0.0
    assert np.array_equal(guard.GetOutputPort("out").Eval(ctx), [1.0, np.nextafter(2.0, 3.0)])


def test_constructor_rejects_bad_arguments():
    with pytest.raises(ValueError, match="size"):
        StaleReadingGuard(0, T_S, 3)
    with pytest.raises(ValueError, match="period"):
        StaleReadingGuard(6, -T_S, 3)
    with pytest.raises(ValueError, match="max_repeats"):
        StaleReadingGuard(6, T_S, -1)
    with pytest.raises(ValueError, match="max_repeats"):
        StaleReadingGuard(6, T_S, 1.5)
