"""Chattering-free switching of the SMC levels (hrc_drake/control/switching.py SwitchingConfig /
make_switching, hrc_drake/control/super_twisting.py; 001 §3.4 Eq 24 and §7.4).

The closed loop is the one every level sees (001 Eqs 15, 22-25): a double integrator
x' = v, v' = u + d(t) with the modified constraint phi = v + x/K (relative degree one,
L_g phi = 1, L_f phi = v/K + d), the switching law u = -W s u+ with s = switching value, held
over each period T_s (the plant is integrated exactly for the held u and d). g = W u+.

All limits below are computed from the parameters, never from the simulated signals:
  Delta_phi = T_s u+ W                                  001 Eq 24
  sign band          2 Delta_phi (1 + T_s/(2K))         Eq 24 plus one period of drift |L_f| < g
                                                        (Eq 11) and the T_s^2/2 term of the plant
  tanh band          w atanh(r),    r = 1.2 max|L_f|/g  quasi-static layer offset, 20 % margin
  quasi-cont. band   w r / (1 - r)                      same, for phi/(|phi| + w)
  super-twisting     (lambda^2 + alpha) T_s^2,  lambda = g k1, alpha = g k2   (Levant: O(T_s^2))
  twisting           2 g (r1 + r2) T_s^2                (Levant: O(T_s^2))
with the gains from Levant's rules for C = |d(L_f phi)/dt| <= (g + D0)/K + 2 pi F_D D0, and the
boundary layers w = 2 Delta_phi (contraction T_s g / w = 1/2 per period, no oscillation).
"reaches phi ~ 0 in finite time": |phi| stays inside the band for all t >= T_REACH.
High-frequency content: RMS of u above 1/(4 T_s) (Parseval) over [T_REACH, T_END].
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hrc_drake.control.smc import chattering_band, equality_smc, one_side_smc
from hrc_drake.control.super_twisting import (
    super_twisting_gains,
    super_twisting_step,
    twisting_gains,
    twisting_step,
)
from hrc_drake.control.switching import (
    SWITCHING_NAMES,
    MemorylessSwitching,
    Switching,
    SwitchingConfig,
    boundary_layer_rate,
    held,
    hyperbolic_tangent,
    make_switching,
    pos,
    positive_saturation,
    quasi_continuous,
    saturation,
    sign,
)

# --- the loop ---------------------------------------------------------------------------------
K = 0.1            # s, 001 Eq 22
W = 1.0
U_PLUS = 1.0       # m/s^2 (phi in m/s)
G = W * U_PLUS     # m/s^2, gain of s on d(phi)/dt
D0 = 0.25 * G      # m/s^2, disturbance amplitude
F_D = 0.5          # Hz, disturbance frequency
X0 = 0.05          # m: phi0 = X0 / K = 0.5 m/s
T_END = 5.0        # s

#: |d(L_f phi)/dt| = |(u + d)/K + d'| <= (g + D0)/K + 2 pi F_D D0 (|u| <= g): Levant's C.
C_BOUND = (G + D0) / K + 2.0 * math.pi * F_D * D0


def gains() -> dict[str, tuple[float, float]]:
    return {"super_twisting": super_twisting_gains(C_BOUND, G),
            "twisting": twisting_gains(C_BOUND, G, margin=1.2)}


def configs(T_s: float) -> dict[str, SwitchingConfig]:
    w = 2.0 * T_s * U_PLUS * W            # boundary layer: 2 Delta_phi
    (k1, k2), (r1, r2) = gains()["super_twisting"], gains()["twisting"]
    return {
        "sign": SwitchingConfig(),
        "tanh": SwitchingConfig("tanh", width=w),
        "quasi_continuous": SwitchingConfig("quasi_continuous", width=w),
        "super_twisting": SwitchingConfig("super_twisting", k1=k1, k2=k2),
        "twisting": SwitchingConfig("twisting", r1=r1, r2=r2),
    }


def band(name: str, T_s: float, lf_max: float) -> float:
    """Parameter-only bound of |phi| after reaching (module docstring)."""
    dphi = float(chattering_band(T_s, U_PLUS, W)[0])
    cfg = configs(T_s)[name]
    r = 1.2 * lf_max / G
    if name == "sign":
        return 2.0 * dphi * (1.0 + T_s / (2.0 * K))
    if name == "tanh":
        return cfg.width * math.atanh(r)
    if name == "quasi_continuous":
        return cfg.width * r / (1.0 - r)
    if name == "super_twisting":
        return ((G * cfg.k1) ** 2 + G * cfg.k2) * T_s ** 2
    return 2.0 * G * (cfg.r1 + cfg.r2) * T_s ** 2


def simulate(sw: Switching, T_s: float, x0: float, d) -> dict[str, np.ndarray]:
    """Closed loop of the module docstring; returns phi_k, u_k, the state after step k."""
    n = int(round(T_END / T_s))
    state = sw.initial_state(1)
    x, v = x0, 0.0
    phis, us, states = np.zeros(n), np.zeros(n), []
    for k in range(n):
        phi = v + x / K
        s, state = sw.step(np.array([phi]), state, T_s)
        u = -W * s[0] * U_PLUS
        a = u + d(k * T_s)
        x, v = x + v * T_s + 0.5 * a * T_s ** 2, v + a * T_s
        phis[k], us[k] = phi, u
        states.append(state.copy())
    return {"phi": phis, "u": us, "state": np.array(states)}


def hf_rms(u: np.ndarray, T_s: float) -> float:
    """RMS of the part of u above 1/(4 T_s) (one-sided spectrum, Parseval)."""
    uu = u - u.mean()
    n = uu.shape[0]
    U = np.fft.rfft(uu)
    f = np.fft.rfftfreq(n, T_s)
    wgt = np.full(U.shape, 2.0)
    wgt[0] = 1.0
    if n % 2 == 0:
        wgt[-1] = 1.0
    sel = f > 1.0 / (4.0 * T_s)
    return float(np.sqrt(np.sum(wgt[sel] * np.abs(U[sel]) ** 2) / n ** 2))


def reach_time(phi: np.ndarray, limit: float, T_s: float) -> float:
    """First time after which |phi| <= limit for good (inf if it ends outside)."""
    out = np.flatnonzero(np.abs(phi) > limit)
    if out.size == 0:
        return 0.0
    return math.inf if out[-1] == phi.size - 1 else (out[-1] + 1) * T_s


def t_reach() -> float:
    """3 x the sign law's reaching-time bound phi0 / (g - D0) (the drift v/K helps)."""
    return 3.0 * (X0 / K) / (G - D0)


def two_sided_disturbance(t: float) -> float:
    return D0 * math.sin(2.0 * math.pi * F_D * t)


def one_side_disturbance(t: float) -> float:
    """Always > 0: pushes phi into the non-allowed region phi > 0."""
    return D0 * (1.0 + 0.5 * math.sin(2.0 * math.pi * F_D * t))


@pytest.fixture(scope="module")
def two_sided_runs(T_S):
    return {name: simulate(make_switching(cfg), T_S, X0, two_sided_disturbance)
            for name, cfg in configs(T_S).items()}


@pytest.fixture(scope="module")
def one_side_runs(T_S):
    return {name: simulate(make_switching(cfg, one_side=True), T_S, -X0, one_side_disturbance)
            for name, cfg in configs(T_S).items()}


# --- two-sided (conventional) law ---------------------------------------------------------------
def test_parameters_are_in_the_papers_regime(T_S):
    """001 Eq 11 holds on the surface (|L_f| -> |d| <= D0 < g); the layers do not oscillate;
    every smooth variant's band is below the Eq 24 band, and the sign band is Eq 24 + drift."""
    assert D0 < G and t_reach() < T_END - 1.0
    dphi = float(chattering_band(T_S, U_PLUS, W)[0])
    cfg = configs(T_S)
    assert boundary_layer_rate(cfg["tanh"].width, T_S, G) == pytest.approx(0.5)
    for name in ("tanh", "quasi_continuous", "super_twisting", "twisting"):
        assert band(name, T_S, D0) < dphi, name
    assert band("sign", T_S, D0) == pytest.approx(2.0 * dphi * (1 + T_S / (2 * K)))


@pytest.mark.parametrize("name", ["sign", "tanh", "quasi_continuous", "super_twisting", "twisting"])
def test_two_sided_reaches_and_stays_in_its_band(two_sided_runs, name, T_S):
    run = two_sided_runs[name]
    phi = run["phi"]
    lim = band(name, T_S, D0)
    assert abs(phi[0]) == pytest.approx(X0 / K) and abs(phi[0]) > 20 * lim
    assert reach_time(phi, lim, T_S) <= t_reach(), f"{name}: never settles within {lim:.3g}"
    assert np.all(np.abs(run["u"]) <= G * (1 + 1e-12))  # never more than the paper's W u+


def test_sign_really_chatters_at_the_eq24_scale(two_sided_runs, T_S):
    """The comparison is meaningful: after reaching, sign switches every few periods with an
    amplitude of order Delta_phi and its control is a +-W u+ square wave near f_s / 2."""
    k0 = int(round(t_reach() / T_S))
    run = two_sided_runs["sign"]
    dphi = float(chattering_band(T_S, U_PLUS, W)[0])
    assert np.abs(run["phi"][k0:]).max() >= 0.25 * dphi
    assert hf_rms(run["u"][k0:], T_S) >= 0.5 * G
    assert np.count_nonzero(np.diff(np.sign(run["u"][k0:]))) >= 0.5 * (run["u"].size - k0)


@pytest.mark.parametrize("name, hf_limit, max_changes", [
    ("tanh", G / 50, 10), ("quasi_continuous", G / 50, 10),
    ("super_twisting", G / 8, None), ("twisting", G / 4, None)])
def test_smooth_variants_have_less_high_frequency_control(two_sided_runs, T_S, name, hf_limit,
                                                          max_changes):
    """001 §7.4 / Fig. 9b: lower harmonics than the standard SMC (sign: >= G/2 above f_s/4).
    The boundary layers only follow d (a 0.5 Hz sine: 2 sign changes a period)."""
    k0 = int(round(t_reach() / T_S))
    u = two_sided_runs[name]["u"][k0:]
    assert hf_rms(u, T_S) <= hf_limit
    changes = np.count_nonzero(np.diff(np.sign(u)))
    if max_changes is not None:
        assert changes <= max_changes
    if name != "twisting":   # twisting keeps switching the sign of u, at a smaller amplitude
        assert changes < 0.5 * (u.size - 1) / 2            # sign: >= half of the periods


def test_super_twisting_integral_estimates_the_equivalent_control(two_sided_runs, T_S):
    """In the sliding mode z -> L_f phi / g = d / g (+ the small v/K), i.e. the integral carries
    the disturbance rejection and the proportional part only O(T_s) of phi^(1/2)."""
    k0 = int(round(t_reach() / T_S))
    run = two_sided_runs["super_twisting"]
    t = np.arange(run["u"].size) * T_S
    d = np.array([two_sided_disturbance(tk) for tk in t])
    z = run["state"][:, 0]
    k1 = gains()["super_twisting"][0]
    # |z - d/g| <= k1 sqrt(band) + |v/K| + lag  — take the proportional bound plus D0 / 10
    lim = k1 * math.sqrt(band("super_twisting", T_S, D0)) + 0.1 * D0 / G
    assert np.abs(z[k0:] - d[k0:] / G).max() <= lim


# --- one-side law -------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["sign", "tanh", "quasi_continuous", "super_twisting", "twisting"])
def test_one_side_does_nothing_in_the_allowed_region(one_side_runs, name, T_S):
    """001 Eq 13: u = 0 exactly at every step with phi <= 0 (from phi0 = -X0/K until the drift
    brings phi past 0), then the row is held at the boundary within its band."""
    run = one_side_runs[name]
    phi, u = run["phi"], run["u"]
    assert phi[0] == pytest.approx(-X0 / K)
    first = int(np.argmax(phi > 0))
    assert first > 10 and np.all(u[:first] == 0.0)
    assert np.all(u[phi <= 0.0] == 0.0) and np.all(u[phi > 0.0] < 0.0)
    k0 = int(round(t_reach() / T_S))
    assert phi[k0:].max() <= band(name, T_S, 1.5 * D0)


def test_one_side_high_frequency_content(one_side_runs, T_S):
    """pos chatters between 0 and W u+ (duty L_f/g in [1/8, 3/8]); super-twisting and the layers
    have less above f_s / 4."""
    k0 = int(round(t_reach() / T_S))
    hf = {n: hf_rms(r["u"][k0:], T_S) for n, r in one_side_runs.items()}
    assert hf["sign"] >= 0.25 * G
    assert hf["super_twisting"] <= 0.2 * G
    assert hf["tanh"] <= G / 50 and hf["quasi_continuous"] <= G / 50


@pytest.mark.parametrize("name", ["super_twisting", "twisting"])
def test_one_side_memory_is_reset_when_inactive(one_side_runs, name):
    run = one_side_runs[name]
    inactive = run["phi"] <= 0.0
    assert inactive.any() and (~inactive).any()
    # the integrator (super-twisting z; twisting s) after every inactive step is exactly 0
    np.testing.assert_array_equal(run["state"][inactive, 0], 0.0)


def test_super_twisting_one_side_does_not_wind_up(T_S):
    k1, k2 = 2.0, 5.0
    z = np.zeros(1)
    for _ in range(50):                                  # active: z grows to 50 k2 T_s
        s, z = super_twisting_step([0.01], z, k1, k2, T_S, one_side=True)
    assert z[0] == pytest.approx(min(50 * k2 * T_S, 1.0))
    z2 = np.zeros(1)
    for _ in range(100):                                 # a long inactive spell
        s, z = super_twisting_step([-1.0], z, k1, k2, T_S, one_side=True)
        assert s[0] == 0.0 and z[0] == 0.0
        _, z2 = super_twisting_step([-1.0], z2, k1, k2, T_S)  # two-sided: winds up to -1
    assert z2[0] == -1.0
    s, z = super_twisting_step([1e-4], z, k1, k2, T_S, one_side=True)
    assert s[0] == pytest.approx(k1 * 1e-2)              # restarts from k1 phi^(1/2), no windup
    assert z[0] == pytest.approx(k2 * T_S)


# --- the step formulas --------------------------------------------------------------------------
def test_super_twisting_step_formula():
    phi = np.array([0.04, -0.09, 0.0, 4.0, -4.0])
    z = np.array([0.1, 0.2, -0.3, 0.5, 0.99])
    s, zn = super_twisting_step(phi, z, k1=2.0, k2=5.0, T_s=0.01)
    np.testing.assert_allclose(s, [0.5, -0.4, -0.3, 1.0, -1.0])
    np.testing.assert_allclose(zn, [0.15, 0.15, -0.3, 0.55, 0.94])
    s1, zn1 = super_twisting_step(phi, z, k1=2.0, k2=5.0, T_s=0.01, one_side=True)
    np.testing.assert_allclose(s1, [0.5, 0.0, 0.0, 1.0, 0.0])
    np.testing.assert_allclose(zn1, [0.15, 0.0, 0.0, 0.55, 0.0])
    np.testing.assert_array_equal(z, [0.1, 0.2, -0.3, 0.5, 0.99])      # inputs not mutated


def test_twisting_step_formula():
    T, r1, r2 = 0.01, 10.0, 4.0
    # moving away (phi, increment same sign): r1 + r2; toward: r1 - r2
    s, x = twisting_step([0.2, 0.2, -0.1], [0.0, 0.5, 0.0, 0.1, 0.3, 0.0], r1, r2, T)
    np.testing.assert_allclose(s, [0.14, 0.56, -0.14])
    np.testing.assert_allclose(x, [0.14, 0.56, -0.14, 0.2, 0.2, -0.1])
    s, x = twisting_step([0.2, -0.1], [0.995, 0.5, 0.1, 0.0], r1, r2, T, one_side=True)
    np.testing.assert_allclose(s, [1.0, 0.0])
    np.testing.assert_allclose(x, [1.0, 0.0, 0.2, -0.1])


def test_gain_rules():
    k1, k2 = super_twisting_gains(4.0, 2.0)
    assert (k1, k2) == pytest.approx((1.5 * 2.0 / 2.0, 1.1 * 4.0 / 2.0))
    r1, r2 = twisting_gains(3.0, 1.5, margin=1.5)
    assert r2 > 3.0 / 1.5 and r1 - r2 > 3.0 / 1.5
    for bad in [(0.0, 1.0), (1.0, -1.0), (math.nan, 1.0)]:
        with pytest.raises(ValueError):
            super_twisting_gains(*bad)
    with pytest.raises(ValueError):
        twisting_gains(1.0, 1.0, margin=1.0)


# --- the uniform interface ----------------------------------------------------------------------
def _cfg(name: str) -> SwitchingConfig:
    return SwitchingConfig(name, width=0.1, k1=2.0, k2=5.0, r1=10.0, r2=4.0)


@pytest.mark.parametrize("one_side", [False, True])
@pytest.mark.parametrize("name", sorted(SWITCHING_NAMES))
def test_interface_shapes_ranges_and_purity(name, one_side):
    sw = make_switching(_cfg(name), one_side)
    m = 4
    n = sw.state_size(m)
    assert n == {"super_twisting": m, "twisting": 2 * m}.get(name, 0)
    x = sw.initial_state(m)
    assert x.shape == (n,) and np.all(x == 0.0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        phi = rng.normal(0.0, 0.3, m)
        phi[0] = 0.0
        x_before = x.copy()
        s, x_next = sw.step(phi, x, 0.01)
        s2, x_next2 = sw.step(phi, x, 0.01)                   # pure: same answer, no mutation
        np.testing.assert_array_equal(x, x_before)
        np.testing.assert_array_equal(s, s2)
        np.testing.assert_array_equal(x_next, x_next2)
        assert s.shape == (m,) and x_next.shape == (n,)
        if one_side:
            assert np.all(s[phi <= 0] == 0.0) and np.all(s[phi > 0] > 0.0) and np.all(s <= 1.0)
        else:
            assert np.all(np.abs(s) <= 1.0)
        x = x_next


@pytest.mark.parametrize("name", sorted(SWITCHING_NAMES))
def test_step_rejects_bad_inputs(name):
    sw = make_switching(_cfg(name))
    x = sw.initial_state(2)
    with pytest.raises(ValueError, match="non-finite"):
        sw.step([0.1, math.nan], x, 0.01)
    with pytest.raises(ValueError, match="state"):
        sw.step([0.1, 0.2], np.zeros(x.size + 1), 0.01)
    with pytest.raises(ValueError, match="T_s"):
        sw.step([0.1, 0.2], x, 0.0)


def test_memoryless_variants_are_the_switching_functions():
    phi = np.linspace(-0.5, 0.5, 101)
    w = 0.1
    expect = {
        ("sign", False): sign(phi), ("sign", True): pos(phi),
        ("sat", False): saturation(w)(phi), ("sat", True): positive_saturation(w)(phi),
        ("tanh", False): hyperbolic_tangent(w)(phi),
        ("tanh", True): np.where(phi > 0, np.tanh(phi / w), 0.0),
        ("quasi_continuous", False): phi / (np.abs(phi) + w),
        ("quasi_continuous", True): np.where(phi > 0, phi / (phi + w), 0.0),
    }
    for (name, one_side), y in expect.items():
        sw = make_switching(SwitchingConfig(name, width=w), one_side)
        assert isinstance(sw, MemorylessSwitching) and sw.state_size(101) == 0
        s, x = sw.step(phi, sw.initial_state(101), 0.01)
        np.testing.assert_allclose(s, y, atol=1e-15, err_msg=f"{name} one_side={one_side}")
        np.testing.assert_allclose(sw.function(phi), y, atol=1e-15)
        assert x.shape == (0,)
    np.testing.assert_allclose(quasi_continuous(w)(phi), expect[("quasi_continuous", False)])
    assert make_switching().function is sign and make_switching(one_side=True).function is pos


def test_held_plugs_a_stateful_value_into_the_smc_laws():
    sw = make_switching(_cfg("super_twisting"), one_side=True)
    phi = np.array([0.04, -0.2, 0.01])
    s, _ = sw.step(phi, np.array([0.1, 0.3, 0.0]), 0.01)
    Lg = np.arange(9.0).reshape(3, 3) + 1.0
    A, b = one_side_smc(phi, Lg, [1.0, 2.0, 3.0], 0.5, activation=held(s))
    np.testing.assert_allclose(b, -np.array([1.0, 2.0, 3.0]) * s * 0.5)
    np.testing.assert_array_equal(A[1], 0.0)                     # phi <= 0: trivial row 0 = 0
    np.testing.assert_array_equal(A[[0, 2]], Lg[[0, 2]])
    sw2 = make_switching(_cfg("super_twisting"))
    s2, _ = sw2.step(phi, np.zeros(3), 0.01)
    np.testing.assert_allclose(equality_smc(phi, 2.0, 0.5, switch=held(s2)), -2.0 * s2 * 0.5)
    with pytest.raises(ValueError, match="shape"):
        held(s2)(np.zeros(2))


# --- configuration ------------------------------------------------------------------------------
def test_default_config_is_the_papers_sign():
    cfg = SwitchingConfig()
    cfg.validate()
    assert cfg.name == "sign"
    sw = make_switching(cfg)
    assert sw.state_size(3) == 0
    np.testing.assert_array_equal(sw.step([-2.0, 0.0, 3.0], np.zeros(0), 0.01)[0], [-1, 0, 1])
    # parameters of other variants are ignored (one override switches the variant)
    SwitchingConfig("sign", width=0.3, k1=1.0).validate()


@pytest.mark.parametrize("cfg, key", [
    (SwitchingConfig("super-twisting"), "name"),
    (SwitchingConfig("pos"), "name"),
    (SwitchingConfig(3), "name"),
    (SwitchingConfig("tanh"), "width"),
    (SwitchingConfig("quasi_continuous", width=-0.1), "width"),
    (SwitchingConfig("sat", width=math.inf), "width"),
    (SwitchingConfig("super_twisting", k1=1.0), "k2"),
    (SwitchingConfig("super_twisting", k1=math.nan, k2=1.0), "k1"),
    (SwitchingConfig("twisting", r1=1.0, r2=2.0), "r1"),
    (SwitchingConfig("twisting", r1=2.0), "r2"),
    (SwitchingConfig("sign", k1=-1.0), "k1"),
    (SwitchingConfig("sign", width="0.1"), "width"),
    (SwitchingConfig("sign", r2=True), "r2"),
])
def test_bad_config_names_the_key(cfg, key):
    with pytest.raises(ValueError, match=rf"^level1\.switching\.{key}: "):
        cfg.validate("level1.switching")
    with pytest.raises(ValueError, match=rf"^switching\.{key}: "):
        make_switching(cfg)
    with pytest.raises(ValueError, match=rf"^{key}: "):
        cfg.validate("")


def test_boundary_layer_offset_versus_super_twisting_under_a_constant_drift(T_S):
    """Why 001 §7.4 preferred super-twisting: a boundary layer trades chattering for an offset
    phi = w atanh(L_f / g) that grows with the drift, while super-twisting's integral absorbs the
    drift and keeps |phi| = O(T_s^2)."""
    d = 0.5 * G
    k0 = int(round(t_reach() / T_S))
    cfg = configs(T_S)
    tanh_run = simulate(make_switching(cfg["tanh"]), T_S, X0, lambda t: d)
    st_run = simulate(make_switching(cfg["super_twisting"]), T_S, X0, lambda t: d)
    offset = cfg["tanh"].width * math.atanh(d / G)
    np.testing.assert_allclose(tanh_run["phi"][-50:], offset, rtol=0.02)
    assert np.abs(st_run["phi"][k0:]).max() <= band("super_twisting", T_S, d) < offset
