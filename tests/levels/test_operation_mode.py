"""Level 3, operation mode (hrc_drake/levels/operation_mode.py, 000 Eqs 20-23): manual admittance
and automatic tracking, alone."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN
from hrc_drake.levels.operation_mode import OperationModeLevel


@pytest.fixture(scope="session", name="level3")
def level3_factory(N, T_S, L3):
    def level3():
        return OperationModeLevel(N, T_S, **L3)

    return level3


def test_level3_manual_mode_is_eq22(level3, random_kinematics, L3, sign):
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(9)
    F = np.array([0.5, -0.3, 1.7, 0.02, 0.0, -0.01])
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("F").FixValue(ctx, F)
    sys.GetInputPort("p_ref_position").FixValue(ctx, [0.0, 0.0, 0.0])
    task = sys.GetOutputPort("task").Eval(ctx)
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    v_n = kin.J_n @ kin.qd
    np.testing.assert_allclose(task.A, L3["M3"] * kin.J_n)
    np.testing.assert_allclose(
        task.b, F - L3["C3"] * v_n - sign(L3["C3"] * v_n - F) * L3["u3m_plus"])


def test_level3_mode_threshold_uses_norm_of_6d_wrench(level3):
    sys = level3()
    ctx = sys.CreateDefaultContext()
    port = sys.GetInputPort("F")
    port.FixValue(ctx, [0.6, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 0.0
    port.FixValue(ctx, [0.6, 0.6, 0.6, 0.0, 0.0, 0.0])            # |F| = 1.04 >= 1
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    port.FixValue(ctx, [0.0, 0.0, 0.0, 0.6, 0.0, 0.9])            # torques count too
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    port.FixValue(ctx, [np.nan, 0, 0, 0, 0, 0])                   # untrustworthy → manual
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 1.0
    # "mode" depends on F only: no feedthrough from the cycle's reference.
    for name in ("p_ref_position", "kinematics", "o_ref"):
        assert not sys.HasDirectFeedthrough(sys.GetInputPort(name).get_index(),
                                            sys.GetOutputPort("mode").get_index())


def test_level3_automatic_mode_is_eq23_with_level2_references(level3, random_kinematics, L3, sign):
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(10)
    pbar = np.array([0.52, 0.01, 0.28])
    o_ref = np.array([0.05, -0.01])
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("F").FixValue(ctx, np.zeros(6))
    sys.GetInputPort("p_ref_position").FixValue(ctx, pbar)
    sys.GetInputPort("o_ref").FixValue(ctx, o_ref)
    task = sys.GetOutputPort("task").Eval(ctx)
    assert sys.GetOutputPort("mode").Eval(ctx)[0] == 0.0
    p_ref = np.concatenate([pbar, o_ref, [kin.p[5]]])         # yaw held at its current value
    np.testing.assert_allclose(sys.GetOutputPort("p_ref").Eval(ctx), p_ref)
    e = p_ref - kin.p
    ed = -kin.pd                                              # first automatic tick: ṗ_ref = 0
    Kp, Kd, u = L3["K_p3"], L3["K_d3"], L3["u3a_plus"]
    np.testing.assert_allclose(task.A, kin.J)
    np.testing.assert_allclose(task.b, Kd * ed + Kp * e + sign(ed + Kp / Kd * e) * u)


def test_level3_without_o_ref_uses_current_roll_pitch(level3, random_kinematics):
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(11)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("F").FixValue(ctx, np.zeros(6))
    sys.GetInputPort("p_ref_position").FixValue(ctx, kin.p[:3])
    np.testing.assert_allclose(sys.GetOutputPort("p_ref").Eval(ctx), kin.p)


def test_level3_yaw_held_from_activation_and_differences_restart(level3, random_kinematics, reach_tick, L3, run_tick_updates, sign):
    sys = level3()
    sim = Simulator(sys)
    ctx = sim.get_mutable_context()
    F_port, k_port = sys.GetInputPort("F"), sys.GetInputPort("kinematics")
    sys.GetInputPort("p_ref_position").FixValue(ctx, [0.5, 0.0, 0.3])
    sys.GetInputPort("o_ref").FixValue(ctx, [0.0, 0.0])

    def tick(k, gamma, F, update=True):
        kin = random_kinematics(12, p=[0.5, 0.0, 0.3, 0.0, 0.0, gamma])
        k_port.FixValue(ctx, kin)
        F_port.FixValue(ctx, F)
        reach_tick(sim, k)
        out = sys.GetOutputPort("p_ref").Eval(ctx)[5], sys.GetOutputPort("mode").Eval(ctx)[0]
        if update:
            run_tick_updates(sim, k)
        return out

    zero, push = np.zeros(6), np.array([0, 0, 5.0, 0, 0, 0])
    assert tick(0, 0.3, zero) == (pytest.approx(0.3), 0.0)
    assert tick(1, 0.5, zero) == (pytest.approx(0.3), 0.0)      # held
    assert tick(2, 0.6, zero) == (pytest.approx(0.3), 0.0)
    assert tick(3, 0.7, push) == (pytest.approx(0.7), 1.0)      # manual: current yaw
    assert tick(4, 0.9, zero) == (pytest.approx(0.9), 0.0)      # re-activated: new held yaw
    assert tick(5, 1.0, zero, update=False) == (pytest.approx(0.9), 0.0)
    # On re-activation the difference history restarted: at tick 4 ṗ_ref = 0, so b has no
    # p̈_ref spike although p_ref's yaw jumped from 0.3 to 0.9 between automatic phases.
    kin = random_kinematics(12, p=[0.5, 0.0, 0.3, 0.0, 0.0, 1.0])
    b = sys.GetOutputPort("task").Eval(ctx).b
    p_ref = np.array([0.5, 0.0, 0.3, 0.0, 0.0, 0.9])
    e = p_ref - kin.p
    ed = np.zeros(6) - kin.pd    # tick 5: count 1 → ṗ_ref = (p_ref − p_ref,prev)/T_s = 0
    Kp, Kd, u = L3["K_p3"], L3["K_d3"], L3["u3a_plus"]
    np.testing.assert_allclose(b, Kd * ed + Kp * e + sign(ed + Kp / Kd * e) * u, atol=1e-12)


def test_level3_hold_rules(level3, random_kinematics):
    sys = level3()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(13)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    # Automatic with a non-finite reference → hold.
    sys.GetInputPort("F").FixValue(ctx, np.zeros(6))
    sys.GetInputPort("p_ref_position").FixValue(ctx, [np.nan, 0.0, 0.3])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    task = sys.GetOutputPort("task").Eval(ctx)
    np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.pd)
    # Manual mode does not use the reference → no hold.
    sys.GetInputPort("F").FixValue(ctx, [0, 0, 3.0, 0, 0, 0])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 0.0
    # Non-finite wrench → manual, hold.
    sys.GetInputPort("F").FixValue(ctx, [0, 0, np.inf, 0, 0, 0])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    assert np.all(np.isfinite(sys.GetOutputPort("task").Eval(ctx).b))
