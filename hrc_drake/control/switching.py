"""Switching functions of the sliding-mode control laws.

Implements:
  * ``sign``: the sign function of the conventional SMC (001 Eq 10, 000 Eqs 19, 22, 23),
    with ``sign(0) = 0``.
  * ``pos``: the positive function of the one-side SMC, 000 footnote 2 / 000 Eq 9:
    ``pos(x) = 0`` if ``x <= 0`` else ``1``, element-wise on vectors.
    (001 Eq 13 leaves ``pos(0)`` undefined; 000 footnote 2 fixes it to 0, used here.)

Chattering-free variants (001 §7.4 lists hyperbolic tangent, quasi-continuous, twisting and
super-twisting SMC as the options tried, the super-twisting one being the best):
  * memoryless variants are *functions of phi only* and live here.  The parameter-free ones are in
    ``SWITCHING_FUNCTIONS``; the ones with a boundary-layer width are built by the factories in
    ``SWITCHING_FACTORIES`` (``"sat"``, ``"tanh"`` for two-sided laws, ``"pos_sat"`` for the
    one-side law).  ``switching_function(name, width)`` resolves either kind.
  * variants with memory (twisting, super-twisting) need an integrator state that must live in the
    Drake Context; they belong in their own module (e.g. ``super_twisting.py``) as a pure
    ``step(phi, state, params, T_s) -> (output, next_state)`` function and are *not* registered
    here, because the laws in ``smc.py`` take a memoryless ``switch(phi)`` callable.

Every switching function maps an array (any shape) to a float array of the same shape, and a
scalar to a 0-d array; the two-sided ones are odd with range [-1, 1], the one-side ones have
range [0, 1] and are 0 for ``phi <= 0``.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import ArrayLike

SwitchingFunction = Callable[[ArrayLike], np.ndarray]


def sign(x: ArrayLike) -> np.ndarray:
    """Sign function of the conventional SMC (001 Eq 10): -1, 0 or +1, with sign(0) = 0."""
    return np.sign(np.asarray(x, dtype=float))


def pos(x: ArrayLike) -> np.ndarray:
    """Positive function of the one-side SMC (000 footnote 2, 000 Eq 9, 001 Eq 13).

    pos(x) = 0 for x <= 0, 1 for x > 0 (element-wise). NaN maps to 0 (comparison is False);
    callers must screen non-finite inputs themselves.
    """
    return (np.asarray(x, dtype=float) > 0.0).astype(float)


def saturation(width: float) -> SwitchingFunction:
    """Boundary-layer replacement of ``sign``: sat(x / width) = clip(x / width, -1, 1).

    A standard chattering-free variant (boundary-layer SMC); 001 §7.4 does not give its formula.
    ``width`` (> 0) is in the units of phi. Outside |x| <= width it equals ``sign``.
    """
    w = _check_width(width)

    def sat(x: ArrayLike) -> np.ndarray:
        return np.clip(np.asarray(x, dtype=float) / w, -1.0, 1.0)

    return sat


def hyperbolic_tangent(width: float) -> SwitchingFunction:
    """Hyperbolic-tangent commutation function tanh(x / width) (001 §7.4, its ref. [7]).

    ``width`` (> 0) is in the units of phi; tanh(1) ~ 0.76 at |x| = width.
    """
    w = _check_width(width)

    def tanh(x: ArrayLike) -> np.ndarray:
        return np.tanh(np.asarray(x, dtype=float) / w)

    return tanh


def positive_saturation(width: float) -> SwitchingFunction:
    """Boundary-layer replacement of ``pos`` for the one-side SMC: clip(x / width, 0, 1).

    Zero for x <= 0 (so the allowed region is untouched, as with ``pos``), ramps to 1 over
    0 < x <= width. ``width`` (> 0) is in the units of phi.
    """
    w = _check_width(width)

    def pos_sat(x: ArrayLike) -> np.ndarray:
        return np.clip(np.asarray(x, dtype=float) / w, 0.0, 1.0)

    return pos_sat


def _check_width(width: float) -> float:
    w = float(width)
    if not (np.isfinite(w) and w > 0.0):
        raise ValueError(f"boundary-layer width must be finite and > 0, got {width!r}")
    return w


#: Parameter-free switching functions, by name. "sign" for the conventional/hybrid laws,
#: "pos" for the one-side law.
SWITCHING_FUNCTIONS: dict[str, SwitchingFunction] = {
    "sign": sign,
    "pos": pos,
}

#: Chattering-free (boundary-layer) variants, by name: factory(width) -> switching function.
#: "sat" and "tanh" replace "sign"; "pos_sat" replaces "pos".
SWITCHING_FACTORIES: dict[str, Callable[[float], SwitchingFunction]] = {
    "sat": saturation,
    "tanh": hyperbolic_tangent,
    "pos_sat": positive_saturation,
}


def switching_function(name: str, width: float | None = None) -> SwitchingFunction:
    """Look a switching function up by name.

    Args:
        name: a key of ``SWITCHING_FUNCTIONS`` (``width`` must be None) or of
            ``SWITCHING_FACTORIES`` (``width`` required, in the units of phi).
        width: boundary-layer width for the factory variants.

    Raises:
        KeyError: unknown name. ValueError: missing/unexpected/invalid width.
    """
    if name in SWITCHING_FUNCTIONS:
        if width is not None:
            raise ValueError(f"switching function {name!r} takes no width")
        return SWITCHING_FUNCTIONS[name]
    if name in SWITCHING_FACTORIES:
        if width is None:
            raise ValueError(f"switching function {name!r} needs a boundary-layer width")
        return SWITCHING_FACTORIES[name](width)
    known = sorted(SWITCHING_FUNCTIONS) + sorted(SWITCHING_FACTORIES)
    raise KeyError(f"unknown switching function {name!r}; known: {known}")
