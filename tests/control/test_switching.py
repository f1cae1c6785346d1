"""Switching functions (hrc_drake/control/switching.py; 001 Eq 10, 000 footnote 2, 001 §7.4)."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.control.switching import (
    SWITCHING_FACTORIES,
    SWITCHING_FUNCTIONS,
    one_sided,
    pos,
    quasi_continuous,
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
    # distance to sign at |x| = 5 width: 1 - tanh(5) < 1e-4; quasi-continuous 1 - 5/6
    tol = 1.0 / 6.0 + 1e-12 if name == "quasi_continuous" else 1e-4
    if name == "pos_sat":
        assert np.all(y[x <= 0] == 0.0) and np.all((0 <= y) & (y <= 1))
        np.testing.assert_allclose(y[big & (x > 0)], 1.0)
    else:
        np.testing.assert_allclose(y, -f(-x), atol=1e-15)  # odd
        assert np.all(np.abs(y) < 1.0) if name == "quasi_continuous" else np.all(np.abs(y) <= 1.0)
        np.testing.assert_allclose(y[big], np.sign(x[big]), atol=tol)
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


def test_quasi_continuous_and_one_sided():
    """001 §7.4 [17]: x / (|x| + w): 1/2 at |x| = w, 0.9 at 9 w, slope 1/w at 0;
    one_sided(f) is 0 for x <= 0 (001 Eq 13) and one_sided(sign) is pos."""
    w = 0.1
    qc = quasi_continuous(w)
    np.testing.assert_allclose(qc(np.array([-0.9, -0.1, 0.0, 0.1, 0.9])), [-0.9, -0.5, 0, 0.5, 0.9])
    assert float(qc(1e-9)) == pytest.approx(1e-8)
    x = np.linspace(-1.0, 1.0, 201)
    np.testing.assert_array_equal(one_sided(sign)(x), pos(x))
    y = one_sided(qc)(x)
    assert np.all(y[x <= 0] == 0.0)
    np.testing.assert_allclose(y[x > 0], qc(x[x > 0]))
    assert switching_function("quasi_continuous", w)(0.1) == pytest.approx(0.5)


# --- one tick of a level: Switching.tick, require_one_side / require_two_sided, reach_rates ----------

def test_tick_of_a_memoryless_switching_is_its_own_function_and_never_evaluates_phi():
    from hrc_drake.control.switching import make_switching

    sw = make_switching()
    f, x = sw.tick(lambda: (_ for _ in ()).throw(AssertionError("phi evaluated")), np.zeros(0), 0.01)
    assert f is sw.function and x.size == 0
    assert np.array_equal(f(np.array([-2.0, 0.5])), [-1.0, 1.0])


def test_tick_of_a_switching_with_memory_holds_the_value_of_one_step():
    from hrc_drake.control.switching import SwitchingConfig, make_switching

    sw = make_switching(SwitchingConfig(name="super_twisting", k1=0.7, k2=10.0))
    phi, x0 = np.array([0.3, -0.2]), sw.initial_state(2)
    value, x1 = sw.step(phi, x0, 0.01)
    f, x_next = sw.tick(lambda: phi, x0, 0.01)
    assert np.array_equal(x_next, x1) and np.array_equal(f(np.zeros(2)), value)


def test_required_kinds_of_switching_name_the_level():
    from hrc_drake.control.switching import make_switching, require_one_side, require_two_sided

    assert require_one_side(None, "L").one_side and not require_two_sided(None, "L").one_side
    with pytest.raises(ValueError, match="MyLevel needs a one-side"):
        require_one_side(make_switching(), "MyLevel")
    with pytest.raises(ValueError, match="MyLevel needs a two-sided"):
        require_two_sided(make_switching(one_side=True), "MyLevel")


def test_reach_rates_keep_w_u_on_satisfied_rows_and_scale_violated_ones():
    from hrc_drake.control.one_side import reach_rates

    phi = np.array([-0.1, 0.2])
    assert np.allclose(reach_rates(phi, [2.0, 3.0], 4.0), [8.0, 12.0])
    half = reach_rates(phi, 1.0, 4.0, lambda p: 0.5 * np.ones_like(p))
    assert np.allclose(half, [4.0, 2.0])
