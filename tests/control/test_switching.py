"""Switching functions (hrc_drake/control/switching.py; 001 Eq 10, 000 footnote 2, 001 §7.4)."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.control.switching import (
    SWITCHING_FACTORIES,
    SWITCHING_FUNCTIONS,
    pos,
    sign,
    switching_function,
)


def test_sign_and_pos():
    x = np.array([-2.0, -1e-300, 0.0, 1e-300, 3.0])
    np.testing.assert_array_equal(sign(x), [-1, -1, 0, 1, 1])
    np.testing.assert_array_equal(pos(x), [0, 0, 0, 1, 1])  # pos(0) = 0 (000 footnote 2)
    assert float(sign(0.0)) == 0.0 and float(pos(0.0)) == 0.0
    assert float(sign(-0.5)) == -1.0 and float(pos(0.5)) == 1.0
    assert SWITCHING_FUNCTIONS["sign"] is sign and SWITCHING_FUNCTIONS["pos"] is pos


@pytest.mark.parametrize("name", sorted(SWITCHING_FACTORIES))
def test_boundary_layer_variants(name):
    width = 0.2
    f = switching_function(name, width)
    x = np.linspace(-1.0, 1.0, 2001)
    y = f(x)
    assert y.shape == x.shape and np.all(np.diff(y) >= -1e-15)  # monotone
    big = np.abs(x) >= 5 * width
    if name == "pos_sat":
        assert np.all(y[x <= 0] == 0.0) and np.all((0 <= y) & (y <= 1))
        np.testing.assert_allclose(y[big & (x > 0)], 1.0)
    else:
        np.testing.assert_allclose(y, -f(-x), atol=1e-15)  # odd
        assert np.all(np.abs(y) <= 1.0)
        np.testing.assert_allclose(y[big], np.sign(x[big]), atol=1e-4)
    # continuous: no jump larger than the slope allows
    assert np.abs(np.diff(y)).max() <= (x[1] - x[0]) / width * 1.0001


def test_switching_function_lookup_errors():
    assert switching_function("sign") is sign
    with pytest.raises(ValueError):
        switching_function("sign", 0.1)
    with pytest.raises(ValueError):
        switching_function("sat")
    with pytest.raises(ValueError):
        switching_function("sat", 0.0)
    with pytest.raises(KeyError):
        switching_function("super_twisting_guess")
