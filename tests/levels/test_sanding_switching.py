"""The switching of the sanding cell's SMC levels (000_a0458bdf489b65e5.txt Eqs 17, 19, 22, 23)
as a configuration option (001_920554ab7f6b80e6.txt §7.4, hrc_drake/control/switching.py):
Level 1 (approach and boundary, one-side rows), Level 2 (surface orientation), Level 3
(operation mode). Each level with a chattering-free switching gives finite tasks and keeps the
switching memory in its discrete state; the default is the paper's sign / pos exactly."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from hrc_drake.control.orientation import orientation_of_vector
from hrc_drake.control.switching import SwitchingConfig, make_switching
from hrc_drake.levels.approach_and_boundary import ApproachAndBoundaryLevel
from hrc_drake.levels.operation_mode import OperationModeLevel
from hrc_drake.levels.surface_orientation import SurfaceOrientationLevel

#: Chattering-free variants of 001 §7.4 (gains in the units of each level's φ).
VARIANTS = {
    "tanh": SwitchingConfig(name="tanh", width=0.02),
    "sat": SwitchingConfig(name="sat", width=0.02),
    "quasi_continuous": SwitchingConfig(name="quasi_continuous", width=0.02),
    "super_twisting": SwitchingConfig(name="super_twisting", k1=2.0, k2=5.0),
    "twisting": SwitchingConfig(name="twisting", r1=4.0, r2=2.0),
}
ST = VARIANTS["super_twisting"]
X_WO = RigidTransform([0.5, 0.0, 0.2])       # tool at the superellipsoid centre: φ_b < 0
CENTER = (0.0, 0.0, 0.1)
N_APPROACH = np.array([0.0, 0.6, -0.8])


def fix(level, ctx, kin, **inputs):
    level.GetInputPort("kinematics").FixValue(ctx, kin)
    for name, v in inputs.items():
        level.GetInputPort(name).FixValue(ctx, v)
    return level.eval_result(ctx)


def tick(level, ctx):
    """The level's periodic update: its discrete state at the next tick."""
    ctx.SetDiscreteState(0, level.eval_result(ctx).x_next)


def state_size(level, ctx) -> int:
    return ctx.get_discrete_state_vector().size() if ctx.num_discrete_state_groups() else 0


# --- Level 1: approach and boundary (000 Eq 17, one-side) -----------------------------------------

def level1(N, L1, T_S, switching=None, activation="paper"):
    return ApproachAndBoundaryLevel(N, center_O=CENTER, activation=activation, T_s=T_S,
                                    switching=switching, **L1)


def level1_inputs(kin, L1, phi_d):
    """Inputs with the approach constraint at φ_d (Eq 10) and the boundary one inactive."""
    d = L1["eps_d"] + L1["K_d1"] * float(N_APPROACH @ (kin.J[:3] @ kin.qd)) - phi_d
    return dict(d=[d], n_W=N_APPROACH, X_WO=X_WO, vision_valid=[1.0])


@pytest.mark.parametrize("activation", ["paper", "predictive"])
@pytest.mark.parametrize("name", list(VARIANTS))
def test_level1_variants_give_finite_tasks_and_keep_their_memory(name, activation, N, L1, T_S,
                                                                  random_kinematics):
    sw = make_switching(VARIANTS[name], one_side=True)
    lvl = level1(N, L1, T_S, sw, activation)
    ctx = lvl.CreateDefaultContext()
    assert state_size(lvl, ctx) == sw.state_size(2)
    kin = random_kinematics(1)
    for k, phi_d in enumerate((0.01, 0.004, -0.003, 0.02)):
        r = fix(lvl, ctx, kin, **level1_inputs(kin, L1, phi_d))
        assert r.hold == 0.0 and r.task.A.shape == (2, N) and r.task.b.shape == (2,)
        assert np.all(np.isfinite(r.task.A)) and np.all(np.isfinite(r.task.b))
        if activation == "paper":
            assert np.any(r.task.A[0] != 0.0) == (phi_d > 0.0)          # active ⇔ φ > 0
            assert not r.task.A[1].any() and r.task.b[1] == 0.0         # boundary inactive
            assert (r.task.b[0] < 0.0) == (phi_d > 0.0)
        if sw.state_size(2):
            assert r.x_next.shape == (sw.state_size(2),) and np.all(np.isfinite(r.x_next))
            tick(lvl, ctx)
        else:
            assert r.x_next is None


def test_level1_tanh_replaces_pos_in_eq17_and_in_the_predictive_reaching_rate(N, L1, T_S,
                                                                             random_kinematics):
    w = VARIANTS["tanh"].width
    kin = random_kinematics(1)
    inputs = level1_inputs(kin, L1, 0.01)
    ref = level1(N, L1, T_S)
    sw = make_switching(VARIANTS["tanh"], one_side=True)
    lvl = level1(N, L1, T_S, sw)
    r0 = fix(ref, ref.CreateDefaultContext(), kin, **inputs)
    r = fix(lvl, lvl.CreateDefaultContext(), kin, **inputs)
    np.testing.assert_array_equal(r.task.A, r0.task.A)                 # same active rows
    assert r.task.b[0] == pytest.approx(-L1["u1_plus"] * np.tanh(0.01 / w), rel=1e-9)
    assert r0.task.b[0] == -L1["u1_plus"]
    pred = level1(N, L1, T_S, sw, "predictive")
    rows = fix(pred, pred.CreateDefaultContext(), kin, **inputs).task.one_side
    assert rows.reach_rate[0] == pytest.approx(L1["u1_plus"] * np.tanh(0.01 / w), rel=1e-9)


def test_level1_super_twisting_memory_integrates_resets_while_inactive_and_on_hold(
        N, L1, T_S, random_kinematics):
    sw = make_switching(ST, one_side=True)
    lvl = level1(N, L1, T_S, sw)
    ctx = lvl.CreateDefaultContext()
    kin = random_kinematics(1)
    phi = 0.01
    r = fix(lvl, ctx, kin, **level1_inputs(kin, L1, phi))
    assert r.task.b[0] == pytest.approx(-L1["u1_plus"] * min(1.0, ST.k1 * np.sqrt(phi)), rel=1e-9)
    np.testing.assert_allclose(r.x_next, [ST.k2 * T_S, 0.0])           # boundary row: reset
    tick(lvl, ctx)
    r = fix(lvl, ctx, kin, **level1_inputs(kin, L1, phi))
    assert r.task.b[0] == pytest.approx(
        -L1["u1_plus"] * min(1.0, ST.k1 * np.sqrt(phi) + ST.k2 * T_S), rel=1e-9)
    tick(lvl, ctx)
    r = fix(lvl, ctx, kin, **level1_inputs(kin, L1, -0.002))            # allowed region
    assert not r.task.A.any() and not r.task.b.any()
    np.testing.assert_array_equal(r.x_next, [0.0, 0.0])
    ctx.SetDiscreteState(0, [0.5, 0.0])
    bad = dict(level1_inputs(kin, L1, phi), d=[np.nan])                # hold: memory restarts
    r = fix(lvl, ctx, kin, **bad)
    assert r.hold == 1.0
    np.testing.assert_array_equal(r.x_next, [0.0, 0.0])


@pytest.mark.parametrize("activation", ["paper", "predictive"])
def test_level1_default_is_the_explicit_pos_of_eq17(activation, N, L1, T_S, random_kinematics):
    default = level1(N, L1, T_S, None, activation)
    explicit = level1(N, L1, T_S, make_switching(SwitchingConfig(), one_side=True), activation)
    for lvl in (default, explicit):
        assert lvl.CreateDefaultContext().num_discrete_state_groups() == 0   # stateless
    for seed, phi_d in ((1, 0.01), (2, -0.004), (3, 0.0)):
        kin = random_kinematics(seed)
        inputs = level1_inputs(kin, L1, phi_d)
        a = fix(default, default.CreateDefaultContext(), kin, **inputs).task
        b = fix(explicit, explicit.CreateDefaultContext(), kin, **inputs).task
        np.testing.assert_array_equal(a.A, b.A)
        np.testing.assert_array_equal(a.b, b.b)
        if activation == "predictive":
            for key in ("phi", "phi_free", "L", "reach_rate"):
                np.testing.assert_array_equal(getattr(a.one_side, key), getattr(b.one_side, key))
            np.testing.assert_array_equal(a.one_side.reach_rate, np.full(2, L1["u1_plus"]))


def test_level1_needs_a_one_side_switching(N, L1, T_S):
    with pytest.raises(ValueError, match="one-side"):
        level1(N, L1, T_S, make_switching(ST))


# --- Level 2: surface orientation (000 Eq 19) ------------------------------------------------------

N_SURFACE = np.array([0.1, -0.2, -1.0])


def level2(N, L2, T_S, R_WN, switching=None):
    return SurfaceOrientationLevel(N, T_S, R_WN=RotationMatrix(R_WN), switching=switching, **L2)


@pytest.mark.parametrize("name", list(VARIANTS))
def test_level2_variants_give_finite_tasks_and_keep_their_memory(name, N, L2, T_S, R_WN,
                                                                  random_kinematics):
    sw = make_switching(VARIANTS[name])
    lvl = level2(N, L2, T_S, R_WN, sw)
    ctx = lvl.CreateDefaultContext()
    assert state_size(lvl, ctx) == 5 + sw.state_size(2)
    kin = random_kinematics(6)
    for k in range(4):
        r = fix(lvl, ctx, kin, n_W=N_SURFACE + [0.02 * k, 0.0, 0.0])
        assert r.hold == 0.0 and r.task.b.shape == (2,) and np.all(np.isfinite(r.task.b))
        assert r.x_next.shape == (5 + sw.state_size(2),) and np.all(np.isfinite(r.x_next))
        tick(lvl, ctx)


def test_level2_super_twisting_replaces_sign_in_eq19_and_restarts_on_hold(N, L2, T_S, R_WN,
                                                                         random_kinematics):
    lvl = level2(N, L2, T_S, R_WN, make_switching(ST))
    ctx = lvl.CreateDefaultContext()
    kin = random_kinematics(6)
    r = fix(lvl, ctx, kin, n_W=N_SURFACE)
    o_ref = np.array(orientation_of_vector(R_WN.T @ N_SURFACE))
    e, ed = o_ref - kin.p[3:5], -kin.pd[3:5]                          # first tick: ȯ_ref = 0
    Kp, Kd, u2 = L2["K_p2"], L2["K_d2"], L2["u2_plus"]
    phi = ed + Kp / Kd * e
    s = np.clip(ST.k1 * np.sqrt(np.abs(phi)) * np.sign(phi), -1.0, 1.0)
    np.testing.assert_allclose(r.task.b, Kd * ed + Kp * e + s * u2, rtol=1e-12)
    np.testing.assert_allclose(r.x_next[5:], ST.k2 * T_S * np.sign(phi))
    tick(lvl, ctx)
    r = fix(lvl, ctx, kin, n_W=[np.nan, 0.0, -1.0])
    assert r.hold == 1.0
    np.testing.assert_array_equal(r.x_next[5:], np.zeros(2))


def test_level2_default_is_the_explicit_sign_of_eq19(N, L2, T_S, R_WN, random_kinematics):
    default = level2(N, L2, T_S, R_WN)
    explicit = level2(N, L2, T_S, R_WN, make_switching(SwitchingConfig()))
    ctxs = [lvl.CreateDefaultContext() for lvl in (default, explicit)]
    assert [state_size(lvl, c) for lvl, c in zip((default, explicit), ctxs)] == [5, 5]
    for k in range(4):
        kin = random_kinematics(20 + k)
        rs = [fix(lvl, c, kin, n_W=N_SURFACE + [0.03 * k, 0.01, 0.0])
              for lvl, c in zip((default, explicit), ctxs)]
        np.testing.assert_array_equal(rs[0].task.b, rs[1].task.b)
        np.testing.assert_array_equal(rs[0].x_next, rs[1].x_next)
        for lvl, c in zip((default, explicit), ctxs):
            tick(lvl, c)


def test_level2_needs_a_two_sided_switching(N, L2, T_S, R_WN):
    with pytest.raises(ValueError, match="two-sided"):
        level2(N, L2, T_S, R_WN, make_switching(ST, one_side=True))


# --- Level 3: operation mode (000 Eqs 22, 23) ------------------------------------------------------

F_MANUAL = np.array([0.5, -0.3, 1.7, 0.02, 0.0, -0.01])


def level3(N, L3, T_S, switching=None):
    return OperationModeLevel(N, T_S, switching=switching, **L3)


def level3_inputs(F):
    return dict(F=F, p_ref_position=np.array([0.52, 0.01, 0.28]), o_ref=np.array([0.05, -0.01]))


@pytest.mark.parametrize("name", list(VARIANTS))
def test_level3_variants_give_finite_tasks_and_keep_their_memory(name, N, L3, T_S,
                                                                  random_kinematics):
    sw = make_switching(VARIANTS[name])
    lvl = level3(N, L3, T_S, sw)
    ctx = lvl.CreateDefaultContext()
    assert state_size(lvl, ctx) == 15 + sw.state_size(6)
    for k, F in enumerate((F_MANUAL, F_MANUAL, np.zeros(6), np.zeros(6), F_MANUAL)):
        r = fix(lvl, ctx, random_kinematics(30 + k), **level3_inputs(F))
        assert r.hold == 0.0 and r.task.b.shape == (6,) and np.all(np.isfinite(r.task.b))
        assert r.x_next.shape == (15 + sw.state_size(6),) and np.all(np.isfinite(r.x_next))
        tick(lvl, ctx)


def test_level3_super_twisting_in_both_laws_with_a_restart_at_the_change_of_mode(
        N, L3, T_S, random_kinematics):
    lvl = level3(N, L3, T_S, make_switching(ST))
    ctx = lvl.CreateDefaultContext()
    kin = random_kinematics(9)
    C, u3m = L3["C3"], L3["u3m_plus"]
    phi = C * (kin.J_n @ kin.qd) - F_MANUAL                          # Eq 22's sliding variable
    r = fix(lvl, ctx, kin, **level3_inputs(F_MANUAL))
    s = np.clip(ST.k1 * np.sqrt(np.abs(phi)) * np.sign(phi), -1.0, 1.0)
    np.testing.assert_allclose(r.task.b, F_MANUAL - (phi + F_MANUAL) - s * u3m, rtol=1e-12)
    np.testing.assert_allclose(r.x_next[15:], ST.k2 * T_S * np.sign(phi))
    tick(lvl, ctx)
    r = fix(lvl, ctx, kin, **level3_inputs(F_MANUAL))                 # memory carried on
    s = np.clip(ST.k1 * np.sqrt(np.abs(phi)) * np.sign(phi) + ST.k2 * T_S * np.sign(phi), -1, 1)
    np.testing.assert_allclose(r.task.b, -C * (kin.J_n @ kin.qd) + F_MANUAL - s * u3m, rtol=1e-12)
    tick(lvl, ctx)
    # Automatic now (Eq 23): the memory of the manual law is not used.
    r = fix(lvl, ctx, kin, **level3_inputs(np.zeros(6)))
    p_ref = np.concatenate([[0.52, 0.01, 0.28], [0.05, -0.01], [kin.p[5]]])
    e, ed = p_ref - kin.p, -kin.pd
    Kp, Kd, u3a = L3["K_p3"], L3["K_d3"], L3["u3a_plus"]
    phi = ed + Kp / Kd * e
    s = np.clip(ST.k1 * np.sqrt(np.abs(phi)) * np.sign(phi), -1.0, 1.0)
    np.testing.assert_allclose(r.task.b, Kd * ed + Kp * e + s * u3a, rtol=1e-12)
    tick(lvl, ctx)
    r = fix(lvl, ctx, kin, **level3_inputs(np.array([0, 0, np.inf, 0, 0, 0])))   # hold
    assert r.hold == 1.0
    np.testing.assert_array_equal(r.x_next[15:], np.zeros(6))


def test_level3_default_is_the_explicit_sign_of_eqs22_23(N, L3, T_S, random_kinematics):
    default = level3(N, L3, T_S)
    explicit = level3(N, L3, T_S, make_switching(SwitchingConfig()))
    ctxs = [lvl.CreateDefaultContext() for lvl in (default, explicit)]
    assert [state_size(lvl, c) for lvl, c in zip((default, explicit), ctxs)] == [15, 15]
    for k, F in enumerate((F_MANUAL, np.zeros(6), np.zeros(6), F_MANUAL, np.zeros(6))):
        kin = random_kinematics(40 + k)
        rs = [fix(lvl, c, kin, **level3_inputs(F)) for lvl, c in zip((default, explicit), ctxs)]
        np.testing.assert_array_equal(rs[0].task.b, rs[1].task.b)
        np.testing.assert_array_equal(rs[0].x_next, rs[1].x_next)
        for lvl, c in zip((default, explicit), ctxs):
            tick(lvl, c)


def test_level3_needs_a_two_sided_switching(N, L3, T_S):
    with pytest.raises(ValueError, match="two-sided"):
        level3(N, L3, T_S, make_switching(ST, one_side=True))
