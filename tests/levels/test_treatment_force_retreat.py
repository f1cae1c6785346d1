"""TreatmentForceLevel on sensor loss (hrc_drake/levels/treatment_force.py, project rule, not in
001 or 003): on_sensor_loss="hold" (default) is the holding equation of hrc_drake/levels/hold.py,
unchanged; "retreat" is J_n q̈ = −K_hold (J_n q̇ − v_target), v_target = −sign(F_z,ref) v_r along
the tool z, flagged on "hold", with the level's history restarted. Synthetic Kinematics as in
tests/levels/test_guided_levels.py."""

import numpy as np
import pytest

from hrc_drake.control.switching import SwitchingConfig, make_switching
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, hold_equation
from hrc_drake.levels.treatment_force import TreatmentForceLevel
from hrc_drake.systems.controller.types import Kinematics

N = 7
T_S = 0.02
L1_001 = dict(F_z_ref=-10.0, K_1=0.15, W1_bar=[0.75, 12.0, 12.0], u1_plus=0.06)   # 001 §7.2 iii
L1_003 = dict(F_z_ref=20.0, K_1=0.15, W1_bar=[0.75, 12.0, 12.0], u1_plus=0.06)    # 003: a +20 N push
LOST = {"nan": np.array([0.1, 0.2, np.nan, 0.0, 0.0, 0.0]),
        "all_nan": np.full(6, np.nan),
        "inf": np.array([0.0, 0.0, -8.0, np.inf, 0.0, 0.0])}


def kinematics(seed=0, valid=True, at_rest=False) -> Kinematics:
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, N))
    qd = np.zeros(N) if at_rest else 0.1 * rng.normal(size=N)
    return Kinematics(q=rng.normal(size=N), qd=qd, p=np.zeros(6), pd=J @ qd, J=J,
                      J_n=rng.normal(size=(6, N)), R_WT=np.eye(3), p_WT=np.zeros(3), valid=valid)


def evaluate(level, kin, F, ctx=None):
    ctx = ctx or level.CreateDefaultContext()
    level.get_input_port(0).FixValue(ctx, kin)
    level.GetInputPort("F_t").FixValue(ctx, np.asarray(F, float))
    return ctx, level.eval_result(ctx)


def drive(level, forces, kin):
    """Runs `level` through the force samples `forces` (one per tick); returns the context at the
    last sample (state of the tick before it) and the list of results."""
    ctx = level.CreateDefaultContext()
    results = []
    for F in forces:
        _, r = evaluate(level, kin, F, ctx)
        results.append(r)
        ctx.SetDiscreteState(0, r.x_next)
    return ctx, results


FINITE = [np.array([0.3, -0.2, -8.0, 0.01, -0.02, 0.0]),
          np.array([0.5, -0.4, -10.5, -0.01, 0.01, 0.0]),
          np.array([2.5, -1.9, -12.0, 0.02, 0.0, 0.1]),
          np.array([0.1, 0.0, -9.0, 0.0, -0.03, 0.0])]


@pytest.mark.parametrize("lost", sorted(LOST))
@pytest.mark.parametrize("kwargs", [{}, {"on_sensor_loss": "hold"},
                                    {"on_sensor_loss": "hold", "retreat_speed": 0.5, "hold_gain": 3.0}])
def test_hold_option_is_todays_hold_equation_exactly(kwargs, lost):
    lvl = TreatmentForceLevel(N, T_S, **L1_001, **kwargs)
    kin = kinematics(3)
    ctx, _ = drive(lvl, FINITE, kin)                   # a non-zero history before the loss
    _, r = evaluate(lvl, kin, LOST[lost], ctx)
    ref = hold_equation(kin, N, kwargs.get("hold_gain", DEFAULT_HOLD_GAIN), name="treatment_force")
    np.testing.assert_array_equal(r.task.A, ref.A)
    np.testing.assert_array_equal(r.task.b, ref.b)
    assert r.task.name == ref.name and r.task.diagnostics == ref.diagnostics
    assert r.hold == 1.0 and lvl.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    # the differences and the switching memory restart; the contact latch (the tool pushed with
    # more than |F_z,ref|/2 before the loss) is kept
    x0 = lvl.CreateDefaultContext().get_discrete_state_vector().CopyToVector()
    np.testing.assert_array_equal(r.x_next[:-1], x0[:-1])
    assert r.x_next[-1] == 1.0


@pytest.mark.parametrize("lost", sorted(LOST))
@pytest.mark.parametrize("params, away", [(L1_001, +1.0), (L1_003, -1.0)])
def test_retreat_accelerates_the_tool_away_along_z_from_rest(params, away, lost):
    v_r = 0.03
    lvl = TreatmentForceLevel(N, T_S, **params, on_sensor_loss="retreat", retreat_speed=v_r)
    kin = kinematics(1, at_rest=True)
    ctx, r = evaluate(lvl, kin, LOST[lost])
    A, b = r.task.A, r.task.b
    assert A.shape == (6, N) and b.shape == (6,)
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(b))
    assert r.hold == 1.0 and r.task.diagnostics.get("hold") == 1.0
    assert lvl.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    qdd, *_ = np.linalg.lstsq(A, b, rcond=None)
    np.testing.assert_allclose(A @ qdd, b, atol=1e-9)             # 6 rows, 7 joints: solvable
    a_tool = kin.J_n @ qdd                                          # tool-frame acceleration
    assert np.sign(a_tool[2]) == away, a_tool
    np.testing.assert_allclose(a_tool, [0, 0, away * DEFAULT_HOLD_GAIN * v_r, 0, 0, 0], atol=1e-9)


def test_retreat_equation_while_moving_is_the_velocity_servo_on_J_n():
    lvl = TreatmentForceLevel(N, T_S, **L1_003, hold_gain=4.0, on_sensor_loss="retreat",
                              retreat_speed=0.05)
    kin = kinematics(4)
    _, r = evaluate(lvl, kin, LOST["nan"])
    np.testing.assert_allclose(r.task.A, kin.J_n)
    v_target = np.array([0, 0, -0.05, 0, 0, 0])
    np.testing.assert_allclose(r.task.b, -4.0 * (kin.J_n @ kin.qd - v_target))
    assert np.all(np.isnan(r.outputs["sigma1"])) and np.all(np.isnan(r.outputs["phi1"]))


def test_retreat_restarts_the_history_like_a_hold():
    sw = make_switching(SwitchingConfig(name="super_twisting", k1=2.0, k2=1.5))  # a memory
    lvls = {m: TreatmentForceLevel(N, T_S, **L1_001, switching=sw, F_xy_max=2.0, on_sensor_loss=m)
            for m in ("hold", "retreat")}
    kin = kinematics(5)
    x0 = lvls["retreat"].CreateDefaultContext().get_discrete_state_vector().CopyToVector()
    for m, lvl in lvls.items():
        ctx, res = drive(lvl, FINITE + [LOST["nan"]], kin)
        assert np.any(res[-2].x_next != x0), m                     # history built up ...
        np.testing.assert_array_equal(res[-1].x_next[:-1], x0[:-1])   # ... and dropped on the loss,
        assert res[-1].x_next[-1] == 1.0                             # but for the contact latch
        ctx.SetDiscreteState(0, res[-1].x_next)
        _, r = evaluate(lvl, kin, FINITE[2], ctx)                  # back: first sample, Ḟ = 0
        assert r.hold == 0.0
        np.testing.assert_allclose(r.outputs["phi1"], r.outputs["sigma1"])


@pytest.mark.parametrize("bad_kin", ["invalid", "nan_J_n"])
def test_retreat_with_unusable_kinematics_is_the_joint_space_hold(bad_kin):
    lvl = TreatmentForceLevel(N, T_S, **L1_003, on_sensor_loss="retreat")
    kin = kinematics(6, valid=bad_kin != "invalid")
    if bad_kin == "nan_J_n":
        kin.J_n[1, 2] = np.nan
    for F in (LOST["nan"], FINITE[0]):
        _, r = evaluate(lvl, kin, F)
        np.testing.assert_array_equal(r.task.A, np.eye(N))
        np.testing.assert_array_equal(r.task.b, -DEFAULT_HOLD_GAIN * kin.qd)
        assert r.hold == 1.0


@pytest.mark.parametrize("extra", [{}, {"F_xy_max": 2.0},
                                   {"switching": make_switching(SwitchingConfig(
                                       name="super_twisting", k1=2.0, k2=1.5))}])
def test_finite_force_gives_identical_equations_with_both_options(extra):
    kin = kinematics(7)
    runs = {m: drive(TreatmentForceLevel(N, T_S, **L1_001, **extra, on_sensor_loss=m,
                                         retreat_speed=0.1), FINITE, kin)[1]
            for m in ("hold", "retreat")}
    for k, (rh, rr) in enumerate(zip(runs["hold"], runs["retreat"])):
        assert rh.hold == rr.hold == 0.0, k
        np.testing.assert_array_equal(rh.task.A, rr.task.A)
        np.testing.assert_array_equal(rh.task.b, rr.task.b)
        np.testing.assert_array_equal(rh.x_next, rr.x_next)
        assert rh.outputs.keys() == rr.outputs.keys()
        for name in rh.outputs:
            np.testing.assert_array_equal(rh.outputs[name], rr.outputs[name])
    assert np.any(runs["retreat"][-1].task.b != 0.0)


@pytest.mark.parametrize("kwargs, match", [
    ({"on_sensor_loss": "stop"}, "on_sensor_loss"),
    ({"on_sensor_loss": "Retreat"}, "on_sensor_loss"),
    ({"on_sensor_loss": None}, "on_sensor_loss"),
    ({"retreat_speed": 0.0}, "retreat_speed"),
    ({"retreat_speed": -0.02}, "retreat_speed"),
    ({"retreat_speed": np.nan}, "retreat_speed"),
    ({"retreat_speed": np.inf}, "retreat_speed"),
    ({"retreat_speed": "fast"}, "retreat_speed"),
    ({"on_sensor_loss": "retreat", "retreat_speed": -1.0}, "retreat_speed"),
    ({"on_sensor_loss": "retreat", "F_z_ref": 0.0}, "F_z_ref"),
    ({"on_sensor_loss": "retreat", "F_z_ref": np.nan}, "F_z_ref"),
])
def test_bad_arguments_raise(kwargs, match):
    params = {**L1_003, **kwargs}
    with pytest.raises(ValueError, match=match):
        TreatmentForceLevel(N, T_S, **params)


@pytest.mark.parametrize("params, into", [(L1_001, -1.0), (L1_003, +1.0)])
@pytest.mark.parametrize("mode", ["hold", "retreat"])
def test_sensor_loss_on_a_spring_surface_lifts_off_only_with_retreat(params, into, mode):
    """Point tool (J = J_n = I on 6 'joints') pressed at F_z,ref into a surface of stiffness k;
    `into` is the tool-frame z direction into the surface (001: −z, 003: +z) and F_t,z =
    sign(F_z,ref)·k·penetration. The sensor is then lost (NaN): "hold" stops in contact,
    "retreat" leaves the surface and settles at retreat_speed away from it."""
    k, v_r = 2000.0, 0.02
    lvl = TreatmentForceLevel(6, T_S, **params, on_sensor_loss=mode, retreat_speed=v_r)
    ctx = lvl.CreateDefaultContext()
    depth = abs(params["F_z_ref"]) / k                              # at F_z,ref, at rest
    vz = 0.0
    for _ in range(int(1.5 / T_S)):
        kin = Kinematics(q=np.zeros(6), qd=np.array([0, 0, vz, 0, 0, 0]), p=np.zeros(6),
                         pd=np.array([0, 0, vz, 0, 0, 0]), J=np.eye(6), J_n=np.eye(6),
                         R_WT=np.eye(3), p_WT=np.zeros(3))
        _, r = evaluate(lvl, kin, np.full(6, np.nan), ctx)
        assert r.hold == 1.0
        qdd = np.linalg.solve(r.task.A, r.task.b)
        vz += T_S * qdd[2]
        depth += T_S * into * vz
        ctx.SetDiscreteState(0, r.x_next)
    if mode == "hold":
        assert depth == pytest.approx(abs(params["F_z_ref"]) / k) and vz == 0.0
    else:
        assert depth < -0.005, depth                                # 5 mm clear of the surface
        assert into * vz == pytest.approx(-v_r, rel=1e-3)
