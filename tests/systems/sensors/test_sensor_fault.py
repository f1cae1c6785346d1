"""SensorFault (hrc_drake/systems/sensors/sensor_fault.py) between a Sine source and a logger
sampling at the controller period of 001 (T_s = 20 ms): pass-through outside the fault window, NaN
inside it for "nan", the last value sampled before t_start (bit-identical) for "frozen", recovery
at t_end; add_sensor_fault and SensorFaultConfig (YAML loading, validation naming the key)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Sine, VectorLogSink

from hrc_drake.config import ConfigError
from hrc_drake.systems.sensors.sensor_fault import SensorFault, SensorFaultConfig, add_sensor_fault

#: The controller period of 001 §7.2 ii (s).
T_S = 0.02
#: A 3-entry reading that changes at every tick.
AMPLITUDE, FREQUENCY, PHASES = 5.0, 3.0, np.array([0.0, 1.0, 2.0])


def _run(config: SensorFaultConfig, t_final: float = 0.6):
    """(tick times, input log, output log), logged at every tick k T_s before that tick's updates
    (what a controller at T_s reads)."""
    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(np.full(3, AMPLITUDE), np.full(3, FREQUENCY), PHASES))
    out = add_sensor_fault(builder, "fault", sine.get_output_port(0), config, T_S)
    log_in = builder.AddSystem(VectorLogSink(3, T_S))
    log_out = builder.AddSystem(VectorLogSink(3, T_S))
    builder.Connect(sine.get_output_port(0), log_in.get_input_port())
    builder.Connect(out, log_out.get_input_port())
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(t_final)
    ctx = sim.get_context()
    a = log_in.FindLog(ctx)
    b = log_out.FindLog(ctx)
    assert np.array_equal(a.sample_times(), b.sample_times())
    return a.sample_times(), a.data().T, b.data().T


def _ticks(times: np.ndarray) -> np.ndarray:
    k = np.round(times / T_S).astype(int)
    assert np.allclose(k * T_S, times, rtol=0.0, atol=1e-12)
    return k


def test_nan_fault_replaces_the_reading_inside_the_window_only():
    times, u, y = _run(SensorFaultConfig(kind="nan", t_start=0.2, t_end=0.4))
    k = _ticks(times)
    inside = (k >= 10) & (k < 20)
    assert inside.sum() == 10
    assert np.isnan(y[inside]).all()
    assert np.array_equal(y[~inside], u[~inside])          # bit-identical pass-through
    assert np.isfinite(u).all()


def test_frozen_fault_holds_the_last_sample_before_t_start_bit_for_bit():
    times, u, y = _run(SensorFaultConfig(kind="frozen", t_start=0.2, t_end=0.4))
    k = _ticks(times)
    inside = (k >= 10) & (k < 20)
    last_before = u[k == 9][0]
    assert np.array_equal(y[inside], np.tile(last_before, (inside.sum(), 1)))
    assert np.array_equal(y[~inside], u[~inside])
    # the window really hides a changing signal
    assert not np.array_equal(u[k == 19][0], last_before)


def test_output_recovers_at_t_end():
    times, u, y = _run(SensorFaultConfig(kind="frozen", t_start=0.1, t_end=0.3))
    k = _ticks(times)
    first_after = np.flatnonzero(k == 15)[0]
    assert np.array_equal(y[first_after:], u[first_after:])
    assert not np.array_equal(y[first_after - 1], u[first_after - 1])


def test_negative_t_end_lasts_until_the_end_of_the_run():
    times, u, y = _run(SensorFaultConfig(kind="nan", t_start=0.3, t_end=-1.0))
    k = _ticks(times)
    assert np.isnan(y[k >= 15]).all()
    assert np.array_equal(y[k < 15], u[k < 15])


def test_frozen_before_any_sample_is_nan():
    fault = SensorFault(2, SensorFaultConfig(kind="frozen", t_start=0.0), T_S)
    ctx = fault.CreateDefaultContext()
    fault.get_input_port().FixValue(ctx, [1.0, 2.0])
    assert np.isnan(fault.get_output_port().Eval(ctx)).all()


def test_between_ticks_the_output_follows_the_window_in_time():
    """Outside the window the output is the live input (direct feedthrough), also between ticks."""
    fault = SensorFault(1, SensorFaultConfig(kind="nan", t_start=0.2, t_end=0.4), T_S)
    ctx = fault.CreateDefaultContext()
    fault.get_input_port().FixValue(ctx, [3.25])
    for t, expected in [(0.19, 3.25), (0.21, math.nan), (0.39, math.nan), (0.41, 3.25)]:
        ctx.SetTime(t)
        y = fault.get_output_port().Eval(ctx)[0]
        assert (math.isnan(y) and math.isnan(expected)) or y == expected, (t, y)


def test_window_edges_tolerate_one_rounding_step():
    fault = SensorFault(1, SensorFaultConfig(kind="nan", t_start=0.3, t_end=0.5), T_S)
    assert fault.active(0.3 - 1e-12) and fault.active(0.3)
    assert not fault.active(0.3 - 1e-3)
    assert not fault.active(0.5 - 1e-12) and fault.active(0.5 - 1e-3)


def test_kind_none_adds_no_system():
    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(1.0, 1.0, 0.0, 2))
    port = sine.get_output_port(0)
    assert add_sensor_fault(builder, "fault", port, SensorFaultConfig(), T_S) is port
    assert len(builder.GetSystems()) == 1


def test_fault_system_is_added_under_its_name():
    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(1.0, 1.0, 0.0, 6))
    out = add_sensor_fault(builder, "treatment_sensor_fault", sine.get_output_port(0),
                           SensorFaultConfig(kind="nan", t_start=1.0), T_S)
    assert out.get_system().get_name() == "treatment_sensor_fault"
    assert out.size() == 6


def test_config_loads_from_yaml():
    cfg = yaml_load_typed(schema=SensorFaultConfig, data="kind: frozen\nt_start: 1.5\nt_end: 2.0\n")
    assert (cfg.kind, cfg.t_start, cfg.t_end) == ("frozen", 1.5, 2.0)
    cfg.validate("treatment_sensor_fault")


@pytest.mark.parametrize("fields, key", [
    (dict(kind="stuck"), "treatment_sensor_fault.kind"),
    (dict(kind="nan", t_start=-0.1), "treatment_sensor_fault.t_start"),
    (dict(kind="nan", t_start=math.nan), "treatment_sensor_fault.t_start"),
    (dict(kind="nan", t_start=1.0, t_end=1.0), "treatment_sensor_fault.t_end"),
    (dict(kind="frozen", t_start=1.0, t_end=0.5), "treatment_sensor_fault.t_end"),
    (dict(kind="frozen", t_end=math.inf), "treatment_sensor_fault.t_end"),
])
def test_config_validation_names_the_key(fields, key):
    with pytest.raises(ConfigError, match=rf"^{key}: "):
        SensorFaultConfig(**fields).validate("treatment_sensor_fault")


def test_valid_configs_pass_validation():
    for cfg in (SensorFaultConfig(), SensorFaultConfig(kind="nan", t_start=0.0, t_end=-1.0),
                SensorFaultConfig(kind="frozen", t_start=2.0, t_end=3.0)):
        cfg.validate("guide_sensor_fault")


def test_constructor_rejects_bad_arguments():
    with pytest.raises(ValueError, match="size"):
        SensorFault(0, SensorFaultConfig(), T_S)
    with pytest.raises(ValueError, match="period"):
        SensorFault(3, SensorFaultConfig(), 0.0)
    with pytest.raises(ConfigError, match=r"^config\.kind: "):
        SensorFault(3, SensorFaultConfig(kind="bad"), T_S)
