"""The campaign's declaration (hrc_drake/sweep/spec.py: sweeps/NAME.yaml, the draws) and its
monitors (hrc_drake/sweep/invariants.py) on synthetic signals: no simulation."""

import math

import numpy as np
import pytest

from hrc_drake.sweep.faults import RECOVERY_MARGIN
from hrc_drake.sweep.invariants import (STOP_SPEED, commands_finite, detect_limit, fault_detected,
                                        fault_resumed, fault_stopped)
from hrc_drake.sweep.spec import SpecError, load_spec, sweepable

GOOD = """experiment: dc-motor-smc
duration: 1.0
parameters:
  motor.J_m: {uniform: [0.08, 0.12]}
invariants: [check:signals_finite]
"""


def _spec(tmp_path, text, name="dc-motor-smc"):
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    return load_spec(name, p)


def test_every_cell_has_a_campaign():
    from hrc_drake.experiments.registry import cells

    cell_of = {e.name: c.name for c in cells().values() for e in c.experiments()}
    assert {cell_of[n] for n in sweepable()} == set(cells())
    for name in sweepable():
        spec = load_spec(name)
        assert spec.invariants and spec.parameters and spec.figure


@pytest.mark.parametrize("text, named", [
    (GOOD.replace("duration: 1.0", "duration: 1.0\nfoo: 1"), "foo"),
    (GOOD.replace("uniform", "gaussian"), "gaussian"),
    (GOOD.replace("motor.J_m", "motor.J_x"), "motor.J_x"),
    (GOOD.replace("[0.08, 0.12]", "[0.12, 0.08]"), "empty range"),
    (GOOD.replace("{uniform: [0.08, 0.12]}", "{loguniform: [0.0, 0.1]}"), "low > 0"),
    (GOOD.replace("{uniform: [0.08, 0.12]}", "{choice: []}"), "motor.J_m"),
    (GOOD.replace("check:signals_finite", "always_fine"), "always_fine"),
    (GOOD.replace("duration: 1.0", "duration: -1"), "duration"),
    (GOOD.replace("experiment: dc-motor-smc", "experiment: sanding-boundary"), "experiment"),
    (GOOD + "faults:\n  cameras_lost: {probability: 0.5, start: [0.1, 0.2], length: [0.1, 0.2]}\n", "cameras_lost"),
])
def test_bad_sweep_files_name_the_key(tmp_path, text, named):
    with pytest.raises(SpecError, match=named.replace(".", r"\.").replace("[", r"\[")):
        _spec(tmp_path, text)


def test_fault_window_must_end_before_the_trial(tmp_path):
    text = GOOD.replace("experiment: dc-motor-smc", "experiment: bimanual-teleop").replace(
        "motor.J_m", "script_time_scale").replace("[0.08, 0.12]", "[0.5, 1.0]").replace("duration: 1.0", "duration: 2.0")
    text += "faults:\n  treatment_nan: {probability: 0.5, start: [1.0, 1.5], length: [0.2, 0.6]}\n"
    with pytest.raises(SpecError, match="before the trial's end"):
        _spec(tmp_path, text, "bimanual-teleop")


def test_a_trial_is_its_seed():
    spec = load_spec("sanding-random-push")
    a, b, c = spec.draw(11), spec.draw(11), spec.draw(12)
    assert a.overrides == b.overrides and a.faults == b.faults
    assert a.overrides != c.overrides
    # per-element bounds: torques drawn in their own (smaller) range
    noise = a.values["guidance_sensor.noise_std"]
    assert len(noise) == 6 and all(0 <= v <= 0.2 for v in noise[:3]) and all(0 <= v <= 0.01 for v in noise[3:])


def test_drawn_faults_are_apart_and_cover_every_kind():
    spec = load_spec("sanding-random-push")
    kinds = set()
    for s in range(300):
        fs = spec.draw(s).faults
        kinds |= {f["kind"] for f in fs}
        for f, g in zip(fs, fs[1:]):
            assert g["t_start"] >= f["t_end"] + RECOVERY_MARGIN
        for f in fs:
            assert f["t_end"] + 1.0 < spec.duration     # its resumption is inside the trial
    assert kinds == {"guidance_nan", "guidance_frozen", "camera_blocked", "cameras_lost"}


class _Cfg:
    T_s = 0.01

    class faults:
        stale_repeats = 1


def _signals(hold, speed, T=0.01, n=400):
    t = np.arange(n) * T
    tw = np.zeros((n, 6))
    tw[:, 0] = speed(t)
    return {"robot/time": t, "robot/hold": hold(t).astype(float), "robot/tool_twist_T": tw,
            "robot/q_cmd": np.zeros((n, 6)), "robot/qd_cmd": np.zeros((n, 6))}


FAULT = {"kind": "guidance_nan", "t_start": 1.0, "t_end": 2.5, "sensor": "force", "group": "robot"}


def test_fault_monitors_pass_a_prompt_stop_and_resumption():
    s = _signals(lambda t: (t >= 1.01) & (t < 2.51), lambda t: np.where(t < 1.0, 0.2, 0.2 * np.exp(-5 * (t - 1.0))))
    assert fault_detected(s, _Cfg, [FAULT]).passed
    assert fault_stopped(s, _Cfg, [FAULT]).passed
    r = fault_resumed(s, _Cfg, [FAULT])
    assert r.passed and math.isclose(r.value, 0.01, abs_tol=1e-9)


def test_fault_monitors_fail_late_detection_no_stop_no_resumption():
    late = _signals(lambda t: (t >= 1.2) & (t < 2.5), lambda t: 0 * t)
    assert detect_limit(FAULT, _Cfg) == pytest.approx(0.03)
    assert not fault_detected(late, _Cfg, [FAULT]).passed
    moving = _signals(lambda t: t >= 1.01, lambda t: 0 * t + 2 * STOP_SPEED)
    assert not fault_stopped(moving, _Cfg, [FAULT]).passed
    stuck = _signals(lambda t: t >= 1.01, lambda t: 0 * t)
    assert fault_stopped(stuck, _Cfg, [FAULT]).passed
    assert not fault_resumed(stuck, _Cfg, [FAULT]).passed
    never = _signals(lambda t: t < 0, lambda t: 0 * t)
    assert not fault_detected(never, _Cfg, [FAULT]).passed


def test_a_tool_carried_by_a_moving_workpiece_counts_as_stopped_and_one_moving_on_it_does_not():
    """fault_stopped with robot/v_workpiece logged: at rest in the world or at rest on the
    workpiece (Level 1 carrying the tool away from a door that comes at it); moving relative to
    both is not stopped."""
    def with_door(v_tool, v_door):
        s = _signals(lambda t: t >= 1.01, lambda t: 0 * t + v_tool)
        t = s["robot/time"]
        s["robot/tool_p_W"] = np.outer(t, [v_tool, 0.0, 0.0])
        s["robot/v_workpiece"] = np.tile([v_door, 0.0, 0.0], (len(t), 1))
        s["robot/n_W"] = np.tile([0.0, 0.0, -1.0], (len(t), 1))
        s["robot/approach_active"] = np.zeros(len(t))
        return s

    assert fault_stopped(with_door(3 * STOP_SPEED, 3 * STOP_SPEED), _Cfg, [FAULT]).passed    # carried
    assert fault_stopped(with_door(0.0, 3 * STOP_SPEED), _Cfg, [FAULT]).passed               # still
    assert not fault_stopped(with_door(3 * STOP_SPEED, 0.0), _Cfg, [FAULT]).passed           # moving
    assert not fault_stopped(with_door(3 * STOP_SPEED, -3 * STOP_SPEED), _Cfg, [FAULT]).passed
    # along the normal while the approach row acts (a door rising into the tool): stopped
    s = _signals(lambda t: t >= 1.01, lambda t: 0 * t + 3 * STOP_SPEED)
    t = s["robot/time"]
    s["robot/tool_p_W"] = np.outer(t, [0.0, 0.0, 3 * STOP_SPEED])
    s["robot/v_workpiece"] = np.tile([3 * STOP_SPEED, 0.0, 3 * STOP_SPEED], (len(t), 1))
    s["robot/n_W"] = np.tile([0.0, 0.0, -1.0], (len(t), 1))
    s["robot/approach_active"] = np.ones(len(t))
    assert fault_stopped(s, _Cfg, [FAULT]).passed
    s["robot/approach_active"] = np.zeros(len(t))
    assert not fault_stopped(s, _Cfg, [FAULT]).passed


def test_no_fault_is_not_a_violation_and_a_nan_command_is():
    s = _signals(lambda t: t < 0, lambda t: 0 * t)
    assert fault_detected(s, _Cfg, []).passed and math.isnan(fault_detected(s, _Cfg, []).value)
    assert commands_finite(s, _Cfg, []).passed
    s["robot/qd_cmd"][5, 2] = np.nan
    r = commands_finite(s, _Cfg, [])
    assert not r.passed and r.value == 1.0


def test_the_figure_takes_the_parameters_that_separate_the_violations():
    from hrc_drake.sweep.report import figure_parameters, separation

    assert separation([1, 2, 3, 4], [False, False, True, True]) == 0.5
    assert separation([1, 2, 3, 4], [True, False, False, True]) == 0.0
    assert separation([1, 2, 3, 4], [False, False, False, False]) == 0.0
    spec = load_spec("dc-motor-smc")
    rows = [{"status": "ok", "passed": str(j < 0.1), "param:motor.J_m": j, "param:reference.offset": o,
             "param:motor.b_m": 0.1, "param:motor.R_m": 1.0, "param:motor.L_m": 0.5, "param:motor.omega0": 0.0,
             "param:reference.amplitude": 0.1}
            for j, o in ((0.08, 0.02), (0.09, 0.09), (0.11, 0.05), (0.12, 0.01), (0.115, 0.08))]
    axes, scores = figure_parameters(spec, rows)
    assert axes[0] == "motor.J_m" and scores["motor.J_m"] == 0.5
    assert figure_parameters(spec, [dict(r, passed="True") for r in rows])[0] == spec.figure


def test_a_parameter_the_campaign_sets_is_recorded_as_it_ran():
    """--set applies after the draw, so the trial's row shows the --set value, not the draw."""
    from hrc_drake.sweep.trial import effective_values

    drawn = {"vision.cameras.calibration_error.rotation_std_deg": 0.23, "scenario.push_force": 12.0}
    got = effective_values(drawn, ["vision.cameras.calibration_error.rotation_std_deg=0.3", "level1.activation=paper"])
    assert got == {"vision.cameras.calibration_error.rotation_std_deg": 0.3, "scenario.push_force": 12.0}


def test_contact_true_excuses_the_bimanual_retreat_only_until_contact_is_due_again():
    """contact_true: the true force after the first contact; the bimanual STR lifts the brush on a
    lost treatment reading (retreat), so from the fault's start to RESUME_CONTACT s after its end a
    lift is no violation, and no longer after that; the guided cell (which holds) is judged throughout."""
    from types import SimpleNamespace

    from hrc_drake.sweep.invariants import RESUME_CONTACT, contact_true

    t = np.arange(0.0, 6.0, 1 / 75)
    press = np.where(t > 0.5, 20.0, 0.0)
    lifted = press.copy()
    lifted[(t >= 2.0) & (t < 2.0 + 0.6 + 1.0)] = 0.0           # off the board during the fault, back 1 s later
    cfg = SimpleNamespace(str=SimpleNamespace(level2=SimpleNamespace(F_z_ref=20.0)))
    from hrc_drake.sweep.faults import admit

    fault = admit("bimanual_cell", [{"kind": "treatment_frozen", "t_start": 2.0, "t_end": 2.6}])[0]
    assert fault["lifts"]
    F = lambda fz: np.column_stack([np.zeros((len(t), 2)), -fz, np.zeros((len(t), 3))])  # noqa: E731
    sig = {"str/time": t, "str/F_true": F(lifted)}
    assert contact_true(sig, cfg, [fault]).passed
    assert not contact_true(sig, cfg, []).passed                 # the same lift without a fault
    late = press.copy()
    late[(t >= 2.0) & (t < 2.6 + RESUME_CONTACT + 0.2)] = 0.0     # not back in time
    assert not contact_true({"str/time": t, "str/F_true": F(late)}, cfg, [fault]).passed
    guided_cfg = SimpleNamespace(level1=SimpleNamespace(F_z_ref=-10.0))
    g_fault = admit("guided_cell", [{"kind": "treatment_frozen", "t_start": 2.0, "t_end": 2.6}])[0]
    assert not g_fault["lifts"]
    gsig = {"robot/time": t, "robot/F_treat_true": F(-lifted / 2)}
    assert not contact_true(gsig, guided_cfg, [g_fault]).passed
