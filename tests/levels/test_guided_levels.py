"""The four levels of the guided cell, 001_920554ab7f6b80e6.txt §4.4-4.7 (Eqs 29-41), each alone:
FixValue the inputs, Eval the outputs against the equations, and a closed loop on a point tool for
the sign convention of the force levels (F_z,ref = −10 N is a push)."""

import numpy as np
import pytest

from hrc_drake.levels import force_derivative
from hrc_drake.levels.guidance import GuidanceLevel
from hrc_drake.levels.home_configuration import HomeConfigurationLevel
from hrc_drake.levels.speed_reduction import SpeedReductionLevel
from hrc_drake.levels.treatment_force import TreatmentForceLevel
from hrc_drake.systems.controller.types import Kinematics

N = 7
T_S = 0.02                                           # 001 §7.2 ii
L1 = dict(F_z_ref=-10.0, K_1=0.15, W1_bar=[0.75, 12.0, 12.0], u1_plus=0.06)   # §7.2 iii
L2 = dict(F_l0=3.0, K_2=0.075, W2_bar=1.0, u2_plus=0.2)                       # §7.2 iv
Q0 = np.radians([1.04, -36.41, -1.39, 95.24, 2.08, 30.19, 188.29])           # §7.2 vi


def kinematics(seed=0, valid=True) -> Kinematics:
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, N))
    qd = 0.1 * rng.normal(size=N)
    return Kinematics(q=rng.normal(size=N), qd=qd, p=np.zeros(6), pd=J @ qd, J=J,
                      J_n=rng.normal(size=(6, N)), R_WT=np.eye(3), p_WT=np.zeros(3), valid=valid)


def evaluate(level, kin, **inputs):
    ctx = level.CreateDefaultContext()
    level.get_input_port(0).FixValue(ctx, kin)
    for name, v in inputs.items():
        level.GetInputPort(name).FixValue(ctx, np.asarray(v, float))
    return ctx, level.eval_result(ctx)


def tick(level, ctx):
    """Applies the level's periodic update (its discrete state at the next tick)."""
    ctx.SetDiscreteState(0, level.eval_result(ctx).x_next)


def test_level1_is_eq_33_with_the_force_derivative_of_table_line_4():
    lvl = TreatmentForceLevel(N, T_S, **L1)
    kin = kinematics()
    F0 = np.array([0.3, -0.2, -8.0, 0.01, -0.02, 0.0])
    ctx, r = evaluate(lvl, kin, F_t=F0)
    np.testing.assert_allclose(r.task.A, 0.15 * kin.J_n[[2, 3, 4]])
    sigma = np.array([-8.0 + 10.0, 0.01, -0.02])
    np.testing.assert_allclose(r.outputs["sigma1"], sigma)
    np.testing.assert_allclose(r.outputs["phi1"], sigma)             # first sample: Ḟ = 0
    np.testing.assert_allclose(r.task.b, -np.array([0.75, 12, 12]) * np.sign(sigma) * 0.06)
    tick(lvl, ctx)
    F1 = F0 + np.array([0, 0, -2.5, -0.02, 0.03, 0])
    lvl.GetInputPort("F_t").FixValue(ctx, F1)
    r = lvl.eval_result(ctx)
    Fd = (F1 - F0) / T_S
    phi = np.array([F1[2] + 10.0, F1[3], F1[4]]) + 0.15 * Fd[[2, 3, 4]]
    np.testing.assert_allclose(r.outputs["phi1"], phi)
    np.testing.assert_allclose(r.task.b, -np.array([0.75, 12, 12]) * np.sign(phi) * 0.06)
    assert r.hold == 0.0


def test_level1_bias_compensation_takes_the_tool_axis_jdot_qdot_off_the_force_row_only():
    """compensate_bias: K_1,z (H_1 J_n q̈)_z = −W̄ sign(φ) u⁺ − K_1,z z_Tᵀ J̇_v q̇ (module docstring)."""
    kin = kinematics(3)
    R = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])   # tool z = −world z
    kin.R_WT, kin.a_bias_W = R, np.array([0.4, -0.3, -0.12])           # 0.12 m/s² along +z_T
    F0 = np.array([0.3, -0.2, -8.0, 0.01, -0.02, 0.0])
    _, plain = evaluate(TreatmentForceLevel(N, T_S, **L1), kin, F_t=F0)
    _, comp = evaluate(TreatmentForceLevel(N, T_S, **L1, compensate_bias=True), kin, F_t=F0)
    np.testing.assert_array_equal(comp.task.A, plain.task.A)
    np.testing.assert_allclose(comp.task.b - plain.task.b, [-0.15 * 0.12, 0.0, 0.0], atol=1e-15)
    with pytest.raises(ValueError, match="compensate_bias"):
        TreatmentForceLevel(N, T_S, **L1, compensate_bias="yes")


@pytest.mark.parametrize("bad", ["nan_force", "invalid_kinematics"])
def test_level1_and_level2_hold_on_bad_input_and_restart_the_differences(bad):
    for cls, port, kw in ((TreatmentForceLevel, "F_t", L1), (GuidanceLevel, "F_g", L2)):
        lvl = cls(N, T_S, **kw)
        F = np.array([5.0, 1.0, -9.0, 0.0, 0.0, 0.0])
        if bad == "nan_force":
            F[2] = np.nan
        ctx, r = evaluate(lvl, kinematics(valid=bad != "invalid_kinematics"), **{port: F})
        assert r.hold == 1.0, cls.__name__
        assert np.all(np.isfinite(r.task.A)) and np.all(np.isfinite(r.task.b))
        x0 = lvl.CreateDefaultContext().get_discrete_state_vector().CopyToVector()   # the initial state
        n_state = force_derivative.STATE_SIZE + (1 if cls is TreatmentForceLevel else 0)   # + Level 1's contact latch
        assert x0.size == n_state and not x0.any()
        np.testing.assert_array_equal(r.x_next, x0)


def test_level2_inactive_below_F_l0_and_eq_38_above():
    lvl = GuidanceLevel(N, T_S, **L2)
    kin = kinematics(1)
    _, r = evaluate(lvl, kin, F_g=[2.0, 1.0, -4.0, 0.1, 0.0, 0.0])     # F_l = 2.24 N < 3 N
    assert r.outputs["active2"][0] == 0.0 and r.outputs["phi2"][0] < 0
    assert not np.any(r.task.A) and not np.any(r.task.b)
    F = np.array([4.0, -3.0, 0.0, 0.0, 0.0, 0.0])                        # F_l = 5 N
    _, r = evaluate(lvl, kin, F_g=F)
    assert r.outputs["active2"][0] == 1.0
    np.testing.assert_allclose(r.outputs["sigma2"], [2.0])
    np.testing.assert_allclose(r.task.A[0], 0.075 * (0.8 * kin.J_n[0] - 0.6 * kin.J_n[1]))
    np.testing.assert_allclose(r.task.b, [-1.0 * 0.2])
    with pytest.raises(ValueError, match="F_l0"):
        GuidanceLevel(N, T_S, F_l0=-1.0, K_2=0.075, W2_bar=1.0, u2_plus=0.2)


def test_level3_is_eq_40_and_level4_is_eq_41():
    kin = kinematics(2)
    _, r = evaluate(SpeedReductionLevel(N, T_S, 0.01, 1.1), kin)
    np.testing.assert_allclose(r.task.A, kin.J)
    np.testing.assert_allclose(r.task.b, -0.01 * kin.pd - np.sign(kin.pd) * 1.1)
    _, r = evaluate(HomeConfigurationLevel(N, Q0, 0.75, 4.5), kin)
    np.testing.assert_allclose(r.task.A, np.eye(N))
    np.testing.assert_allclose(r.task.b, -4.5 * kin.qd + 0.75 * (Q0 - kin.q))
    with pytest.raises(ValueError, match="q0"):
        HomeConfigurationLevel(N, Q0[:6], 0.75, 4.5)
    for lvl in (SpeedReductionLevel(N, T_S, 0.01, 1.1), HomeConfigurationLevel(N, Q0, 0.75, 4.5)):
        _, r = evaluate(lvl, kinematics(valid=False))
        assert r.hold == 1.0


def _spring_loop(switching=None, k=2000.0, seconds=20.0):
    """Level 1 alone on a point tool (J_n = I on 6 'joints') above a surface of stiffness k (N/m),
    the tool frame's z from the surface to the tool, F_t the wrench the tool exerts on the surface
    (F_t,z = −k·penetration); q̈ = A⁺b integrated as in Table line 23. Returns F_t,z per tick."""
    lvl = TreatmentForceLevel(6, T_S, **L1, switching=switching)
    ctx = lvl.CreateDefaultContext()
    z, vz = 0.002, 0.0                                              # 2 mm above the surface
    Fz = []
    for _ in range(int(seconds / T_S)):
        F = np.array([0, 0, -k * max(0.0, -z), 0, 0, 0], float)
        kin = Kinematics(q=np.zeros(6), qd=np.array([0, 0, vz, 0, 0, 0]), p=np.zeros(6),
                         pd=np.zeros(6), J=np.eye(6), J_n=np.eye(6), R_WT=np.eye(3), p_WT=np.zeros(3))
        lvl.get_input_port(0).FixValue(ctx, kin)
        lvl.GetInputPort("F_t").FixValue(ctx, F)
        r = lvl.eval_result(ctx)
        qdd = np.linalg.pinv(r.task.A) @ r.task.b
        vz += T_S * qdd[2]
        z += T_S * vz
        ctx.SetDiscreteState(0, r.x_next)
        Fz.append(F[2])
    return np.array(Fz)


def test_level1_super_twisting_chatters_less_than_sign():
    """001 §7.4: the super-twisting variant (the paper's best) keeps F_z at F_z,ref with less
    tick-to-tick switching of the force than the sign law. Gains from Levant's rule
    (control/super_twisting.py) with g = W̄_1z k u1+ (the gain of the switching on φ̇_z) and a
    drift bound C = g / 1 s."""
    from hrc_drake.control.super_twisting import super_twisting_gains
    from hrc_drake.control.switching import SwitchingConfig, make_switching

    k = 2000.0
    g = 0.75 * k * 0.06
    k1, k2 = super_twisting_gains(g / 1.0, g)
    st = make_switching(SwitchingConfig(name="super_twisting", k1=float(k1), k2=float(k2)))
    tails = {}
    for name, sw in (("sign", None), ("super_twisting", st)):
        Fz = _spring_loop(sw, k)
        tail = Fz[-int(5.0 / T_S):]
        assert np.all(tail < 0), f"{name}: contact lost"
        assert abs(np.mean(tail) + 10.0) < 0.5, name
        tails[name] = tail
    jitter = {n: float(np.sqrt(np.mean(np.diff(v) ** 2))) for n, v in tails.items()}
    assert jitter["super_twisting"] * 3.0 <= jitter["sign"], jitter


def test_level1_presses_with_F_z_ref_on_a_spring_surface():
    """Sign convention (F_z,ref = −10 N is a push; _spring_loop): F_t,z settles in the chattering
    band of 001 Eq 24 around F_z,ref."""
    k = 2000.0                                                      # N/m, a soft plate
    tail = _spring_loop(None, k)[-int(5.0 / T_S):]
    band = T_S * 0.06 * 0.75 * k                                    # Δφ of Eq 24 with W_1,z = W̄ k
    assert np.all(tail < 0), "contact lost"
    assert abs(np.mean(tail) + 10.0) < 0.5
    assert np.max(np.abs(tail + 10.0)) <= 4 * band + 0.5, (np.max(np.abs(tail + 10.0)), band)
