"""The minimum-jerk time law shared by the automatic cycle and the hand model."""

import numpy as np
import pytest

from hrc_drake.control.min_jerk import MIN_JERK_PEAK_RATE, min_jerk


def test_min_jerk_ends_rate_and_derivative():
    assert min_jerk(0.0) == (0.0, 0.0) and min_jerk(1.0) == (1.0, 0.0)
    assert min_jerk(-0.5) == (0.0, 0.0) and min_jerk(2.0) == (1.0, 0.0)     # clamped
    u = np.linspace(0.0, 1.0, 2001)
    s, ds = np.array([min_jerk(x) for x in u]).T
    assert np.all(np.diff(s) >= 0.0)
    assert ds.max() == pytest.approx(MIN_JERK_PEAK_RATE) and u[np.argmax(ds)] == pytest.approx(0.5)
    h = 1e-6
    for x in (0.1, 0.37, 0.8):
        fd = (min_jerk(x + h)[0] - min_jerk(x - h)[0]) / (2 * h)
        assert min_jerk(x)[1] == pytest.approx(fd, rel=1e-7)
