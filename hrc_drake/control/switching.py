"""Switching functions of the sliding-mode control laws.

Implements:
  * ``sign``: the sign function of the conventional SMC (001 Eq 10, 000 Eqs 19, 22, 23),
    with ``sign(0) = 0``.
  * ``pos``: the positive function of the one-side SMC, 000 footnote 2 / 000 Eq 9:
    ``pos(x) = 0`` if ``x <= 0`` else ``1``, element-wise on vectors.
    (001 Eq 13 leaves ``pos(0)`` undefined; 000 footnote 2 fixes it to 0, used here.)

Chattering-free variants (001 §7.4 lists hyperbolic tangent, quasi-continuous, twisting and
super-twisting SMC as the options tried, the super-twisting one being the best):
  * memoryless variants are *functions of phi only*.  The parameter-free ones are in
    ``SWITCHING_FUNCTIONS``; the ones with a boundary-layer width are built by the factories in
    ``SWITCHING_FACTORIES`` (``"sat"``, ``"tanh"``, ``"quasi_continuous"`` for two-sided laws,
    ``"pos_sat"`` for the one-side law; ``one_sided(f)`` makes any of them one-side).
    ``switching_function(name, width)`` resolves either kind.
  * variants with memory (twisting, super-twisting) need an integrator state that must live in the
    Drake Context; their pure ``step(phi, state, gains, T_s) -> (value, next_state)`` functions
    are in ``super_twisting.py``.

The configurable choice, one per SMC level (001 §7.4):
  * ``SwitchingConfig(name, width, k1, k2, r1, r2)``, a plain dataclass for the
    typed YAML configs, ``validate(prefix)`` raising ``ValueError("<prefix>.<key>: ...")`` (the
    caller re-raises it as hrc_drake.config.ConfigError, which control/ may not import);
    the default is the paper's sign switching.
  * ``make_switching(config, one_side)`` -> a ``Switching``: the uniform stateful interface
    ``state_size(m)``, ``initial_state(m)``, ``step(phi, state, T_s) -> (value, next_state)``
    for both the two-sided law (001 Eq 10) and the one-side law (001 Eq 13).  Memoryless
    variants have state size 0.  ``held(value)`` turns the value of one tick into the ``switch``
    callable that the laws of ``smc.py`` take, so they are used unchanged.

Every switching function maps an array (any shape) to a float array of the same shape, and a
scalar to a 0-d array; the two-sided ones are odd with range [-1, 1], the one-side ones have
range [0, 1] and are 0 for ``phi <= 0``.
"""


# No ``from __future__ import annotations`` here: Drake's yaml_load_typed reads the field types of
# SwitchingConfig from dataclasses.fields, which would then be strings.
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike

from hrc_drake.control.super_twisting import phi_vector, super_twisting_step, twisting_step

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


def quasi_continuous(width: float) -> SwitchingFunction:
    """Regularized quasi-continuous switching x / (|x| + width) (001 §7.4, its ref. [17]).

    For relative degree one Levant's quasi-continuous controller (2005, r = 1) is
    -alpha x / |x| = -alpha sign(x); the width (> 0, units of phi) makes it continuous at 0
    (slope 1/width there; 1/2 at |x| = width, 0.9 at |x| = 9 width).
    """
    w = _check_width(width)

    def qc(x: ArrayLike) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        return a / (np.abs(a) + w)

    return qc


def one_sided(f: SwitchingFunction) -> SwitchingFunction:
    """One-side version of a two-sided switching function: f(x) where x > 0, else 0
    (001 Eq 13: no action in the allowed region). one_sided(sign) is ``pos``."""

    def g(x: ArrayLike) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        return np.where(a > 0.0, f(a), 0.0)

    return g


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
#: "sat", "tanh" and "quasi_continuous" replace "sign"; "pos_sat" replaces "pos".
SWITCHING_FACTORIES: dict[str, Callable[[float], SwitchingFunction]] = {
    "sat": saturation,
    "tanh": hyperbolic_tangent,
    "quasi_continuous": quasi_continuous,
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


# --- configurable, stateful switching of an SMC level (001 §7.4) ---------------------------------

#: Names accepted by ``SwitchingConfig.name``, with the parameters each one uses.
SWITCHING_NAMES: dict[str, tuple[str, ...]] = {
    "sign": (),
    "sat": ("width",),
    "tanh": ("width",),
    "quasi_continuous": ("width",),
    "super_twisting": ("k1", "k2"),
    "twisting": ("r1", "r2"),
}


@dataclass
class SwitchingConfig:
    """The switching of one SMC level, 001 §7.4 (the ``switching:`` block of a level config).

    Default: ``sign``, the paper's law (001 Eq 10 for equality rows, ``pos`` of 001 Eq 13 for
    one-side rows). Parameters not used by ``name`` are ignored (but must be finite and >= 0),
    so a config can switch between variants with a single ``name`` override.

    Attributes:
        name: "sign" | "sat" | "tanh" | "quasi_continuous" | "super_twisting" | "twisting".
        width: boundary-layer width of sat / tanh(phi/width) / phi/(|phi| + width), in the
            units of phi, > 0. Near phi = 0 the discrete loop converges without oscillation
            when width > T_s W u+ (the band of 001 Eq 24), see ``boundary_layer_rate``; with a
            drift it settles at the offset width atanh(L_f phi / (W u+)) (tanh).
        k1: super-twisting proportional gain [phi^(-1/2)]; lambda = W u+ k1 (super_twisting.py).
        k2: super-twisting integral gain [1/s]; alpha = W u+ k2.
        r1, r2: twisting rates [1/s], r1 > r2 > 0.

    On one-side rows the memory of super_twisting / twisting is reset to 0 at every step with
    phi <= 0 (super_twisting.py), so an inactive row does not wind up.
    """

    name: str = "sign"
    width: float = 0.0
    k1: float = 0.0
    k2: float = 0.0
    r1: float = 0.0
    r2: float = 0.0

    def validate(self, prefix: str = "switching") -> None:
        """Raises ValueError("<prefix>.<key>: ...") for the first invalid value (the config
        layer re-raises it as hrc_drake.config.ConfigError)."""
        key = (lambda k: f"{prefix}.{k}") if prefix else (lambda k: k)
        if not isinstance(self.name, str) or self.name not in SWITCHING_NAMES:
            raise ValueError(f"{key('name')}: unknown switching {self.name!r}; "
                             f"known: {', '.join(SWITCHING_NAMES)}")
        used = SWITCHING_NAMES[self.name]
        for k in ("width", "k1", "k2", "r1", "r2"):
            v = getattr(self, k)
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.floating,
                                                                      np.integer)):
                raise ValueError(f"{key(k)}: must be a number (got {v!r})")
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{key(k)}: must be finite and >= 0 (got {v!r})")
            if k in used and not v > 0.0:
                raise ValueError(f"{key(k)}: must be > 0 for switching {self.name!r} (got {v!r})")
        if self.name == "twisting" and not self.r1 > self.r2:
            raise ValueError(f"{key('r1')}: twisting needs r1 > r2 (got r1={self.r1!r}, "
                             f"r2={self.r2!r})")


class Switching:
    """A level's switching law with its state (uniform interface of every variant).

    A level with m rows of one law keeps ``initial_state(m)`` in its discrete state (appended to
    its own layout; nothing for size 0), and at every tick k (period T_s):

        value, x_next = switching.step(phi_k, x_k, T_s)
        b = -W * value * u+                         # 001 Eq 10 / Eq 13 with value for sign/pos
        # or any law of smc.py unchanged:  equality_smc(phi, W, u+, switch=held(value)),
        # one_side_smc(phi, Lg, W, u+, activation=held(value))  (active rows: value > 0)

    and writes x_next back (back to ``initial_state(m)`` whenever the level holds or restarts).
    ``step`` is pure: it may be evaluated any number of times per tick.

    Attributes: name (the SwitchingConfig name), one_side (inequality law, 001 Eq 13).
    """

    def __init__(self, name: str, one_side: bool) -> None:
        self.name = name
        self.one_side = bool(one_side)

    def state_size(self, m: int) -> int:
        """Number of state values for m rows (0: memoryless)."""
        return 0

    def initial_state(self, m: int) -> np.ndarray:
        """State at the start (and after a restart) for m rows."""
        return np.zeros(self.state_size(int(m)))

    def step(self, phi: ArrayLike, state: ArrayLike, T_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(value (m,), next_state) for phi (m,) held over one period T_s (s).

        value replaces sign(phi) (two-sided, in [-1, 1]) or pos(phi) (one-side, in [0, 1],
        0 exactly where phi <= 0) in b = -W value u+.

        Raises:
            ValueError: phi not a finite vector, state of the wrong size, T_s <= 0.
        """
        raise NotImplementedError

    def tick(self, phi: ArrayLike | Callable[[], ArrayLike], state: ArrayLike,
             T_s: float) -> tuple[SwitchingFunction, np.ndarray]:
        """(switching function of this tick, next state): what a level passes to the laws of
        smc.py as ``switch``. A switching with memory is stepped once on phi (a callable is
        evaluated here, only when needed) and its value held (``held``); a memoryless one
        (``MemorylessSwitching``) gives its own function, e.g. sign: the paper's law exactly."""
        value, x_next = self.step(phi() if callable(phi) else phi, state, T_s)
        return held(value), x_next

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, one_side={self.one_side})"


class MemorylessSwitching(Switching):
    """sign / pos and the boundary-layer variants: value = f(phi), no state.

    ``function`` is the plain switching function (for the ``switch=`` argument of smc.py)."""

    def __init__(self, name: str, function: SwitchingFunction, one_side: bool) -> None:
        super().__init__(name, one_side)
        self.function = function

    def step(self, phi: ArrayLike, state: ArrayLike, T_s: float) -> tuple[np.ndarray, np.ndarray]:
        p = phi_vector(phi)
        if not (np.isfinite(float(T_s)) and float(T_s) > 0.0):
            raise ValueError(f"T_s must be finite and > 0, got {T_s!r}")
        if np.asarray(state, dtype=float).size != 0:
            raise ValueError(f"{self.name!r} switching has no state, got {np.shape(state)}")
        return np.asarray(self.function(p), dtype=float), np.zeros(0)

    def tick(self, phi: ArrayLike | Callable[[], ArrayLike], state: ArrayLike,
             T_s: float) -> tuple[SwitchingFunction, np.ndarray]:
        return self.function, np.zeros(0)


class SuperTwistingSwitching(Switching):
    """Normalized discrete super-twisting (super_twisting.super_twisting_step); state z (m,)."""

    def __init__(self, k1: float, k2: float, one_side: bool = False) -> None:
        super().__init__("super_twisting", one_side)
        self.k1, self.k2 = float(k1), float(k2)

    def state_size(self, m: int) -> int:
        return int(m)

    def step(self, phi: ArrayLike, state: ArrayLike, T_s: float) -> tuple[np.ndarray, np.ndarray]:
        return super_twisting_step(phi, state, self.k1, self.k2, T_s, self.one_side)


class TwistingSwitching(Switching):
    """Normalized discrete twisting (super_twisting.twisting_step); state [s, phi_prev] (2m,)."""

    def __init__(self, r1: float, r2: float, one_side: bool = False) -> None:
        super().__init__("twisting", one_side)
        self.r1, self.r2 = float(r1), float(r2)

    def state_size(self, m: int) -> int:
        return 2 * int(m)

    def step(self, phi: ArrayLike, state: ArrayLike, T_s: float) -> tuple[np.ndarray, np.ndarray]:
        return twisting_step(phi, state, self.r1, self.r2, T_s, self.one_side)


def make_switching(config: SwitchingConfig | None = None, one_side: bool = False,
                   prefix: str = "switching") -> Switching:
    """The ``Switching`` of ``config`` (default: the paper's sign) for a two-sided law
    (001 Eq 10, one_side=False) or the one-side law (001 Eq 13, one_side=True).

    Raises:
        ValueError: invalid config, message "<prefix>.<key>: ..." (``SwitchingConfig.validate``).
    """
    cfg = SwitchingConfig() if config is None else config
    cfg.validate(prefix)
    name = cfg.name
    if name == "super_twisting":
        return SuperTwistingSwitching(cfg.k1, cfg.k2, one_side)
    if name == "twisting":
        return TwistingSwitching(cfg.r1, cfg.r2, one_side)
    if name == "sign":
        return MemorylessSwitching(name, pos if one_side else sign, one_side)
    f = SWITCHING_FACTORIES[name](cfg.width)
    if one_side:
        f = positive_saturation(cfg.width) if name == "sat" else one_sided(f)
    return MemorylessSwitching(name, f, one_side)


def require_one_side(switching: Switching | None, what: str) -> Switching:
    """The switching of a one-side level (default: pos, 001 Eq 13 / 003 Eq 12); ValueError
    naming `what` for a two-sided one."""
    sw = make_switching(one_side=True) if switching is None else switching
    if not sw.one_side:
        raise ValueError(f"{what} needs a one-side switching (make_switching(..., one_side=True))")
    return sw


def require_two_sided(switching: Switching | None, what: str) -> Switching:
    """The switching of an equality level (default: sign, 001 Eq 10); ValueError naming `what`
    for a one-side one."""
    sw = make_switching() if switching is None else switching
    if sw.one_side:
        raise ValueError(f"{what} needs a two-sided switching (make_switching(config))")
    return sw


def held(value: ArrayLike) -> SwitchingFunction:
    """The switching function of one tick: returns ``value`` (from ``Switching.step``) for an
    argument of the same shape. Lets the laws of smc.py take a stateful switching unchanged,
    e.g. ``equality_smc(phi, W, u+, switch=held(value))``."""
    v = np.atleast_1d(np.asarray(value, dtype=float)).copy()

    def f(x: ArrayLike) -> np.ndarray:
        if np.atleast_1d(np.asarray(x)).shape != v.shape:
            raise ValueError(f"held switching value has shape {v.shape}, asked for {np.shape(x)}")
        return v.copy()

    return f


def boundary_layer_rate(width: float, T_s: float, g: ArrayLike) -> np.ndarray:
    """T_s g / width, with g = W u+ (units of phi/s): the loop gain of one period of a
    boundary-layer switching (slope 1/width at phi = 0) in the discrete loop of 001 §3.4,
    phi_{k+1} ~ (1 - rate) phi_k + T_s L_f phi near phi = 0.

    < 1: monotone convergence inside the layer (width above the band of 001 Eq 24);
    1..2: decaying oscillation; >= 2: no convergence, chattering like sign.
    """
    return float(T_s) * np.abs(np.asarray(g, dtype=float)) / _check_width(width)
