"""SameInstantDifference (hrc_drake/systems/sensors/same_instant_difference.py): a − b from fresh
readings; the last difference held on a tick where one reading repeats bit for bit; NaN passed;
and in the guided cell, a treatment reading that stalls just before the hand takes the handle no
longer activates Level 2 (campaign seed 98 of sweeps/guided-treatment.yaml)."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.systems.sensors.same_instant_difference import SameInstantDifference

T_S = 0.02


class _Ticks:
    """Feeds (a, b) tick by tick: the output a consumer reads at the tick, then the tick's update."""

    def __init__(self, size: int = 3) -> None:
        self.sys = SameInstantDifference(size, T_S)
        self.ctx = self.sys.CreateDefaultContext()

    def __call__(self, a, b) -> np.ndarray:
        self.sys.GetInputPort("a").FixValue(self.ctx, np.asarray(a, float))
        self.sys.GetInputPort("b").FixValue(self.ctx, np.asarray(b, float))
        y = self.sys.GetOutputPort("a_minus_b").Eval(self.ctx).copy()
        self.ctx.SetDiscreteState(self.sys.EvalUniquePeriodicDiscreteUpdate(self.ctx))
        return y


def test_fresh_readings_give_their_difference():
    tick = _Ticks()
    rng = np.random.default_rng(0)
    for _ in range(20):
        a, b = rng.normal(size=3), rng.normal(size=3)
        assert np.array_equal(tick(a, b), a - b)


def test_one_repeated_reading_holds_the_last_difference_for_that_tick():
    tick = _Ticks()
    a0, b0 = np.array([1.0, 2.0, 3.0]), np.array([0.5, -3.0, 12.0])
    assert np.array_equal(tick(a0, b0), a0 - b0)
    a1 = np.array([7.0, -1.0, 3.5])                     # a moves on, b repeats (a stalled stream)
    assert np.array_equal(tick(a1, b0), a0 - b0)
    a2 = np.array([6.0, 0.0, 3.0])
    assert np.array_equal(tick(a2, b0.copy()), a0 - b0)  # still repeating: still the same-instant one
    b3 = np.array([0.4, -2.9, 12.1])                     # b fresh again: the difference at once
    assert np.array_equal(tick(a2 + 1.0, b3), a2 + 1.0 - b3)
    assert np.array_equal(tick(a2 + 1.0, b3 + 1.0), np.zeros(3) + (a2 + 1.0 - b3) * 1.0)  # a repeats


def test_both_repeating_is_their_unchanged_difference():
    tick = _Ticks()
    a, b = np.array([1.0, 2.0, 3.0]), np.array([0.25, 0.5, 0.75])
    for _ in range(5):
        assert np.array_equal(tick(a, b), a - b)


def test_a_non_finite_reading_passes_as_nan_and_is_no_repeat():
    tick = _Ticks()
    a, b = np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 2.0])
    tick(a, b)
    nan = np.full(3, np.nan)
    assert np.isnan(tick(a, nan)).all()          # the guard's NaN for a stale b reaches the level
    assert np.isnan(tick(nan, nan)).all()
    assert np.array_equal(tick(a, b), a - b)     # after a NaN, nothing counts as a repeat
    assert np.array_equal(tick(a + 1.0, b + 2.0), a - b - 1.0)


@pytest.mark.parametrize("size, period", [(0, T_S), (2.5, T_S), (6, 0.0), (6, float("nan"))])
def test_bad_arguments_are_refused(size, period):
    with pytest.raises(ValueError):
        SameInstantDifference(size, period)


def test_a_treatment_reading_stalling_as_the_hand_arrives_does_not_guide(tmp_path):
    """Campaign seed 98 (its draw, shortened to 2.2 s): the treatment reading froze 17 ms before
    the hand took the handle; its first repeat minus the fresh guide reading was a 7 N lateral
    'operator' force, and Level 2 guided for one tick with nobody at the handle."""
    import io

    from hrc_drake.cells.guided.checks import guidance_checks
    from hrc_drake.experiments.runner import run_experiment
    from hrc_drake.sweep.spec import load_spec

    draw = load_spec("guided-treatment").draw(98)
    (fault,) = draw.faults
    assert fault["kind"] == "treatment_frozen" and fault["t_start"] < draw.values["operator.t_attach"]
    out = run_experiment("guided-treatment", tmp_path, duration=2.2, overrides=list(draw.overrides), seed=98,
                         figures=False, replay=False, stream=io.StringIO())
    s = out.signals
    t = s["robot/time"]
    first_repeat = (t >= fault["t_start"]) & (t < fault["t_start"] + 0.02)
    assert first_repeat.any() and np.all(s["robot/F_treat_stale"][first_repeat] < 0.5)  # not yet flagged
    checks = {c.name: c for c in guidance_checks(s, out.config)}
    assert checks["level2_inactive_without_operator"].value == 0
