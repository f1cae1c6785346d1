"""The force derivative of the force levels (hrc_drake/levels/force_derivative.py): the papers'
one-tick backward difference, or the mean of the last two, which a two-tick zigzag cannot hide
the mean of σ from."""

import numpy as np
import pytest

from hrc_drake.levels import force_derivative as fd

T = 0.02


def _rates(samples, ticks):
    x, out = fd.initial_state(), []
    for F in samples:
        Fd, x = fd.force_rate(np.full(6, F), x, T, ticks)
        out.append(Fd[0])
    return np.array(out)


def test_one_tick_is_the_backward_difference_and_restarts_at_zero():
    F = [1.0, 1.5, 1.0, 2.0]
    np.testing.assert_allclose(_rates(F, 1), [0.0, 0.5 / T, -0.5 / T, 1.0 / T])
    # the first sample after a restart: 0; the second: the one-tick difference even with 2 ticks
    np.testing.assert_allclose(_rates(F, 2)[:2], [0.0, 0.5 / T])


def test_two_ticks_cancel_a_two_tick_zigzag_and_keep_a_ramp():
    k = np.arange(12)
    zigzag = 3.0 + 0.3 * (-1.0) ** k                   # a mean of 3 under the chattering
    assert np.max(np.abs(_rates(zigzag, 1)[2:])) == pytest.approx(0.6 / T)
    np.testing.assert_allclose(_rates(zigzag, 2)[2:], 0.0, atol=1e-9)
    ramp = 0.1 * k
    np.testing.assert_allclose(_rates(ramp, 2)[2:], 0.1 / T)
    np.testing.assert_allclose(_rates(ramp, 1)[1:], 0.1 / T)


def test_one_previous_sample_gives_the_one_tick_difference():
    prev, F = np.arange(6.0), np.arange(6.0) + 0.2
    Fd, x_next = fd.force_rate(F, fd.with_previous(prev), T, 2)
    np.testing.assert_allclose(Fd, 0.2 / T)
    np.testing.assert_array_equal(x_next[:6], F)
    np.testing.assert_array_equal(x_next[7:], prev)
    assert x_next[6] == 2.0 and x_next.size == fd.STATE_SIZE


@pytest.mark.parametrize("bad", [0, 3, -1, 1.5, float("nan"), "2"])
def test_only_one_or_two_ticks(bad):
    with pytest.raises(ValueError, match="derivative_ticks"):
        fd.check_window(bad)
