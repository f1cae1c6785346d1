"""TreatmentForceLevel's contact-loss rule (hrc_drake/levels/treatment_force.py, project rule, not
in 001): once the tool has pushed with |F_z,ref|/2, a push below contact_lost_fraction |F_z,ref|
replaces the three rows by H_1 J_n q̈ = −K_hold (H_1 J_n q̇ − [sign(F_z,ref) v_a, 0, 0]) until the
tool pushes with |F_z,ref|/2 again; before the first push, and with the rule off, the law is
001 Eq 33 unchanged."""

import numpy as np
import pytest

from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN
from hrc_drake.levels.treatment_force import H1_ROWS, TreatmentForceLevel
from hrc_drake.systems.controller.types import Kinematics

N, T_S = 7, 0.02
L1_001 = dict(F_z_ref=-10.0, K_1=0.15, W1_bar=[0.75, 12.0, 12.0], u1_plus=0.06)   # 001 §7.2 iii


def kinematics(seed: int) -> Kinematics:
    rng = np.random.default_rng(seed)
    J, qd = rng.normal(size=(6, N)), 0.1 * rng.normal(size=N)
    return Kinematics(q=rng.normal(size=N), qd=qd, p=np.zeros(6), pd=J @ qd, J=J,
                      J_n=rng.normal(size=(6, N)), R_WT=np.eye(3), p_WT=np.zeros(3))


def drive(level, forces, kin):
    """The level's results over one force sample per tick, its state carried from tick to tick."""
    ctx, out = level.CreateDefaultContext(), []
    level.get_input_port(0).FixValue(ctx, kin)
    for F in forces:
        level.GetInputPort("F_t").FixValue(ctx, np.asarray(F, float))
        out.append(level.eval_result(ctx))
        ctx.SetDiscreteState(0, out[-1].x_next)
    return ctx, out

PRESS = np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0])
AIR = np.zeros(6)
LIGHT = np.array([0.0, 0.0, -4.0, 0.0, 0.0, 0.0])       # between 0.2 and 0.5 of |F_z,ref|


def _lost_rows(kin, v_a):
    A = kin.J_n[list(H1_ROWS)]
    return A, -DEFAULT_HOLD_GAIN * (A @ kin.qd - np.array([-v_a, 0.0, 0.0]))


def test_contact_loss_rows_after_a_push_until_the_tool_pushes_again():
    kin = kinematics(3)
    level = TreatmentForceLevel(N, T_S, **L1_001, contact_lost_fraction=0.2, reapproach_speed=0.01)
    off = TreatmentForceLevel(N, T_S, **L1_001)
    seq = [AIR, AIR, PRESS, PRESS, AIR, AIR, LIGHT, PRESS, PRESS]
    _, res = drive(level, seq, kin)
    _, ref = drive(off, seq, kin)
    lost = [float(r.outputs["contact_lost"][0]) for r in res]
    assert lost == [0, 0, 0, 0, 1, 1, 1, 0, 0]                # the approach before the first push is 001's
    A, b = _lost_rows(kin, 0.01)
    for k in (4, 5, 6):
        np.testing.assert_allclose(res[k].task.A, A, atol=1e-12)
        np.testing.assert_allclose(res[k].task.b, b, atol=1e-12)
        assert res[k].hold == 0.0
    for k in (0, 1, 2, 3):                                     # identical to the rule turned off
        np.testing.assert_array_equal(res[k].task.A, ref[k].task.A)
        np.testing.assert_array_equal(res[k].task.b, ref[k].task.b)
    assert not any(float(r.outputs["contact_lost"][0]) for r in ref)
    # a light push while in contact (not below 0.2 |F_z,ref|) is no loss
    _, res = drive(level, [PRESS, LIGHT, LIGHT], kin)
    assert [float(r.outputs["contact_lost"][0]) for r in res] == [0, 0, 0]


def test_contact_loss_parameters_are_checked():
    with pytest.raises(ValueError, match="contact_lost_fraction"):
        TreatmentForceLevel(N, T_S, **L1_001, contact_lost_fraction=0.6)
    with pytest.raises(ValueError, match="reapproach_speed"):
        TreatmentForceLevel(N, T_S, **L1_001, contact_lost_fraction=0.2, reapproach_speed=0.0)


def test_the_contact_latch_survives_a_sensor_gap():
    """A NaN reading holds the arm and restarts the force differences, not the latch: a tool that
    had pushed and reads no force when the sensor returns has lost contact and comes back at v_a,
    instead of 001's force row accelerating it along its axis in the air (guided campaign, seed
    144: the arm ran 3.8 rad from home after a 0.42 s frozen reading)."""
    kin = kinematics(5)
    level = TreatmentForceLevel(N, T_S, **L1_001, contact_lost_fraction=0.2, reapproach_speed=0.01)
    gap = np.full(6, np.nan)
    _, res = drive(level, [PRESS, PRESS, gap, gap, AIR, AIR, PRESS], kin)
    assert [r.hold for r in res] == [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    assert [float(r.outputs["contact_lost"][0]) for r in res] == [0, 0, 0, 0, 1, 1, 0]
    A, b = _lost_rows(kin, 0.01)
    for k in (4, 5):
        np.testing.assert_allclose(res[k].task.A, A, atol=1e-12)
        np.testing.assert_allclose(res[k].task.b, b, atol=1e-12)
    # the differences restart after the gap: the first reading after it gives Ḟ = 0
    assert res[2].x_next[6] == 0.0 and res[3].x_next[-1] == 1.0
    # never pushed before the gap: 001's approach afterwards, as at the start
    _, res = drive(level, [AIR, gap, AIR], kin)
    assert [float(r.outputs["contact_lost"][0]) for r in res] == [0, 0, 0]
