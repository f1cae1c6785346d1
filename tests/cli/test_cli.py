"""The command line (hrc_drake/cli.py) and the output contract (shared/spec/outputs.md); the
scripted operator's settings through --set and show-config."""

import json
import subprocess
import sys

import numpy as np
import pytest

from hrc_drake.cli import main


def test_list_names_every_experiment(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "dc-motor-smc" in out and "001_920554ab7f6b80e6.txt" in out


def test_show_config_prints_resolved_yaml(capsys):
    assert main(["show-config", "dc-motor-smc", "--set", "controller.u_plus=12"]) == 0
    out = capsys.readouterr().out
    assert "u_plus: 12" in out and "T_s: 0.001" in out


def test_run_writes_the_contract(tmp_path, capsys):
    out = tmp_path / "dc"
    code = main(["run", "dc-motor-smc", "--out", str(out), "--duration", "3"])
    assert code == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("experiment", "paper", "parameters", "simulated_seconds", "wall_seconds",
                "realtime_factor", "metrics", "checks"):
        assert key in s
    assert s["simulated_seconds"] == 3.0 and s["passed"] is True
    assert all({"name", "value", "limit", "passed"} <= set(c) for c in s["checks"])
    sig = np.load(out / "signals.npz")
    for g in ("conventional", "one_side"):
        n = sig[f"{g}/time"].shape[0]
        for k in ("omega", "omega_ref", "error", "u"):
            assert sig[f"{g}/{k}"].shape == (n,) and sig[f"{g}/{k}"].dtype == np.float64
    assert (out / "figures" / "fig3_dc_motor_smc.png").exists()
    assert not (out / "replay.html").exists()  # no 3-D scene in this cell


def test_failed_check_exits_1_and_still_writes(tmp_path):
    out = tmp_path / "weak"
    code = main(["run", "dc-motor-smc", "--out", str(out), "--duration", "2",
                 "--set", "controller.u_plus=0.5", "--no-figures"])
    assert code == 1
    s = json.loads((out / "summary.json").read_text())
    assert s["passed"] is False and (out / "signals.npz").exists()


@pytest.mark.parametrize("args, needle", [
    (["run", "no-such-experiment"], "valid names: dc-motor-smc"),
    (["run", "dc-motor-smc", "--set", "controller.u_pluss=3"], "controller.u_pluss: unknown key"),
    (["run", "dc-motor-smc", "--set", "controller.u_plus=abc"], "u_plus"),
    (["run", "dc-motor-smc", "--set", "T_s=-0.001"], "T_s: must be > 0"),
    (["run", "dc-motor-smc", "--set", "controller.u_plus=0"], "controller.u_plus: must be > 0"),
    (["run", "dc-motor-smc", "--duration", "-1"], "--duration"),
    (["run", "dc-motor-smc", "--set", "noequals"], "dotted.key=value"),
    (["run", "dc-motor-smc", "--meshcat", "--interactive"], "cannot be guided from the page; these can: sanding-approach"),
    (["run", "sanding-boundary", "--interactive"], "--interactive: needs --meshcat"),
    (["run", "sanding-boundary", "--meshcat", "--interactive", "--set", "level1.u1_plus=-1"], "u1_plus"),
])
def test_bad_input_exits_2_naming_the_problem(args, needle, tmp_path, capsys):
    out = tmp_path / "never"
    assert main(args + ["--out", str(out)]) == 2
    assert needle in capsys.readouterr().err
    assert not (out / "signals.npz").exists()


def test_unwritable_output_folder_exits_2(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["run", "dc-motor-smc", "--out", str(blocker / "sub")]) == 2
    assert "--out" in capsys.readouterr().err


def test_console_script_usage_error_exit_code():
    r = subprocess.run([sys.executable, "-m", "hrc_drake.cli", "frobnicate"], capture_output=True, text=True)
    assert r.returncode == 2


def test_sanding_run_prints_the_pose_estimate(tmp_path, capsys):
    out = tmp_path / "sa"
    main(["run", "sanding-approach", "--out", str(out), "--duration", "0.6", "--no-figures", "--no-replay"])
    text = capsys.readouterr().out
    s = json.loads((out / "summary.json").read_text())
    m = s["metrics"]
    assert 0.0 < m["pose_error_median_mm"] <= m["pose_error_max_mm"] < 5.0
    assert m["pose_usable_fraction"] == 1.0 and m["vision_frames"] >= 15
    assert f"max {m['pose_error_max_mm']:.2f} mm" in text and "camera updates" in text


@pytest.mark.parametrize("argv, needle", [
    (["compare-activation", "sanding-approach", "--set", "level1.activation=paper"], "level1.activation"),
    (["compare-activation", "dc-motor-smc"], "level1.activation"),
    (["compare-activation", "no-such-experiment"], "unknown experiment"),
    (["compare-activation", "sanding-approach", "--set", "level1.W=-1"], "level1.W"),
])
def test_compare_activation_rejects_bad_input_before_simulating(argv, needle, tmp_path, capsys):
    from hrc_drake.cli import main

    assert main([*argv, "--out", str(tmp_path / "cmp")]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "cmp").exists()


def test_show_config_lists_the_operator(capsys):
    assert main(["show-config", "sanding-boundary", "--set", "operator.push_scale=1.5"]) == 0
    out = capsys.readouterr().out
    assert "operator:" in out and "push_scale: 1.5" in out and "weight_mass: 0.175" in out


@pytest.mark.parametrize("setting, needle", [
    ("operator.weight_mass=-1", "operator.weight_mass: must be >= 0"),
    ("operator.weight_time=-0.5", "operator.weight_time: must be >= 0"),
    ("operator.push_scale=-2", "operator.push_scale: must be >= 0"),
    ("operator.speed_scale=0", "operator.speed_scale: must be > 0"),
    ("operator.speed_scale=fast", "speed_scale"),
    ("operator.weight=1", "operator.weight: unknown key"),
])
def test_bad_operator_value_exits_2_naming_the_key(setting, needle, tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["run", "sanding-approach", "--set", setting, "--out", str(out), "--no-figures",
                 "--no-replay"]) == 2
    assert needle in capsys.readouterr().err
    assert not (out / "signals.npz").exists()
