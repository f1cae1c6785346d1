"""The sanding cell's camera calibration with the robot (hrc_drake/perception/camera_calibration.py)
and the online refinement of the extrinsics in the cell (hrc_drake/vision/extrinsic_refinement.py).

Limits fixed before the runs: 000 §5.1's 1 mm (the estimate, and how far a camera's believed pose
misplaces the workpiece) and 0.5° for the estimate's rotation; BUMP_RECOVERY_TIME = 5 s for a
bumped camera to be back within 1 mm."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from hrc_drake.cells.sanding.camera_checks import BUMP_RECOVERY_TIME, POSE_ERROR_MAX
from hrc_drake.cells.sanding.cell import build_sanding_cell
from hrc_drake.cli import main
from hrc_drake.config import ConfigError, apply_overrides
from hrc_drake.experiments.runner import get_experiment, run_experiment
from hrc_drake.perception.camera_calibration import read_extrinsics, write_extrinsics
from hrc_drake.perception.camera_network import camera_specs

EXP = get_experiment("sanding-approach")


def _report(rot_deg: float, pos: float, seed: int):
    cfg = apply_overrides(EXP.default_config(), [
        "vision.mode=cameras", f"vision.cameras.calibration_error.rotation_std_deg={rot_deg}",
        f"vision.cameras.calibration_error.position_std={pos}", f"vision.cameras.calibration_error.seed={seed}"])
    cfg = EXP.derive(cfg, lambda key: False)
    lines = []
    cell = build_sanding_cell(cfg, operator_script=EXP.operator_script(cfg), calibration_log=lines.append)
    return cfg, cell.systems["camera_calibration"], lines


def _misplacement(X_bel: np.ndarray, X_true: np.ndarray, p_W: np.ndarray) -> float:
    """How far the believed pose puts the point p_W the camera sees (m)."""
    q = X_bel @ np.linalg.solve(X_true, np.r_[p_W, 1.0])
    return float(np.linalg.norm(q[:3] - p_W))


@pytest.mark.parametrize("rot_deg,pos,seed", [(0.1, 0.002, 1), (0.3, 0.005, 2), (0.3, 0.005, 3)])
def test_the_calibration_brings_every_camera_within_1_mm_at_the_door(rot_deg, pos, seed):
    cfg, rep, lines = _report(rot_deg, pos, seed)
    assert rep is not None and len(rep.cameras) == 3 and len(rep.poses) >= 2 and rep.workpiece_found
    specs = camera_specs(cfg.vision.cameras)
    door = np.array([0.75, 0.0, 0.28])
    before = [_misplacement(s.X_WC_calibrated, s.X_WC, door) for s in specs]
    after = [_misplacement(c.X_WC, s.X_WC, door) for c, s in zip(rep.cameras, specs)]
    assert max(before) > POSE_ERROR_MAX           # the errors are large enough to matter
    assert max(after) <= 0.6 * POSE_ERROR_MAX, (before, after)
    for c in rep.cameras:
        assert c.rmse < 3e-3 and c.inliers > 3000 and np.isfinite(c.condition)
        assert c.sigma_position < 0.5e-3 and np.degrees(c.sigma_rotation) < 0.05
    assert any("[calibrate]" in line and "poses" in line for line in lines)


def test_the_extrinsics_file_round_trip_and_bad_files(tmp_path):
    cfg, rep, _ = _report(0.1, 0.002, 1)
    path = write_extrinsics(tmp_path / "ext.yaml", rep, "sanding_cell")
    names = [c.name for c in rep.cameras]
    got = read_extrinsics(path, names)
    for c in rep.cameras:
        np.testing.assert_allclose(got[c.name], c.X_WC, atol=1e-12)
    with pytest.raises(ConfigError, match="vision.calibration.file: no such file"):
        read_extrinsics(tmp_path / "none.yaml", names)
    with pytest.raises(ConfigError, match="has no camera 'cam7'"):
        read_extrinsics(path, names + ["cam7"])
    bad = tmp_path / "bad.yaml"
    bad.write_text(path.read_text().replace("cameras:", "kameras:"))
    with pytest.raises(ConfigError, match="not an extrinsics file"):
        read_extrinsics(bad, names)
    text = path.read_text()
    skew = tmp_path / "skew.yaml"
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.strip() == "rotation:")
    lines[i + 1] = "  - - 2.0"                     # a rotation that is not one
    skew.write_text("\n".join(lines))
    with pytest.raises(ConfigError, match="not a finite rigid transform"):
        read_extrinsics(skew, names)


def test_calibrate_command_writes_a_file_the_cell_loads(tmp_path, capsys):
    out = tmp_path / "sanding.yaml"
    assert main(["calibrate", "sanding", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "cam0: rms residual" in text and out.is_file() and out.with_suffix(".png").is_file()
    run = run_experiment("sanding-approach", tmp_path / "run", duration=0.5, figures=False, replay=False,
                         overrides=["vision.cameras.calibration.mode=file",
                                    f"vision.cameras.calibration.file={out}"])
    s = run.signals
    assert 1e3 * np.max(s["vision/extrinsic_error_at_workpiece"][0]) < 1e3 * POSE_ERROR_MAX
    c = {c.name: c for c in run.checks}
    assert c["extrinsics_after_calibration"].passed and c["pose_estimate_error"].passed


@pytest.mark.parametrize("argv,needle", [
    (["calibrate", "guided", "--out", "x.yaml"], "has no camera network"),
    (["calibrate", "nothing", "--out", "x.yaml"], "neither an experiment nor a cell"),
    (["calibrate", "sanding", "--out", "x.txt"], "--out: a .yaml file"),
    (["calibrate", "sanding", "--out", "x.yaml", "--set", "vision.cameras.calibration.poses=1"],
     "vision.cameras.calibration.poses"),
])
def test_calibrate_bad_input_exits_2_and_names_it(argv, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "x.yaml").exists()


def test_a_bumped_camera_is_found_and_back_within_1_mm_within_5_s(tmp_path):
    """cam1 turned 0.5 deg at t = 2 s (shortened sanding-camera-bump: the approach's weight on the
    tool, the online refinement on): found, taken out of the estimate, re-estimated, trusted."""
    tb = 2.0
    run = run_experiment("sanding-approach", tmp_path / "bump", duration=tb + BUMP_RECOVERY_TIME + 1.0,
                         figures=False, replay=False,
                         overrides=[f"faults.cameras=[{{camera: cam1, kind: bump, t_start: {tb}, "
                                    f"rotation_deg: [0.5, 0.0, 0.0]}}]"])
    c = {c.name: c for c in run.checks}
    for name in ("bump_detected_cam1", "bump_recovered_cam1", "pose_estimate_error", "pose_estimate_rotation"):
        assert c[name].passed, (name, c[name].value)
    s = run.signals
    tv, status = s["vision/time"], s["vision/camera_status"]
    assert np.all(status[tv < tb] == 0) and np.any(status[tv >= tb, 1] == 1)
    assert np.all(status[-1] == 0)                  # trusted again, nobody dropped
    assert np.all(status[:, [0, 2]] == 0)           # the others were never suspected
    assert any("camera cam1: recalibrating" in n for n in run.summary["notes"])


def test_refinement_settings_are_validated():
    cfg = copy.deepcopy(EXP.default_config())
    for key, value, needle in (("vision.cameras.calibration.refine.gain", "0", "refine.gain"),
                               ("vision.cameras.calibration.refine.settle_threshold", "0.01", "settle_threshold"),
                               ("vision.cameras.calibration.mode", "guess", "calibration.mode"),
                               ("vision.cameras.calibration.mode", "file", "calibration.file")):
        with pytest.raises(ConfigError, match=needle):
            apply_overrides(cfg, [f"{key}={value}"]).validate()


def test_the_bump_and_the_refinement_give_the_same_numbers_inline_and_in_the_worker(tmp_path):
    """The refinement runs in the estimator (inline) or in the vision worker (process) with the
    same one-frame delays, and a bump moves the in-diagram sensors (a cell event) or the worker's
    own: the same estimate and the same camera status either way."""
    out = {}
    for pipe in ("inline", "process"):
        run = run_experiment("sanding-approach", tmp_path / pipe, duration=1.2, figures=False, replay=False,
                             overrides=[f"vision.cameras.pipeline={pipe}",
                                        "faults.cameras=[{camera: cam2, kind: bump, t_start: 0.3, "
                                        "rotation_deg: [0.0, 0.5, 0.0]}]"])
        out[pipe] = run.signals
    a, b = out["inline"], out["process"]
    np.testing.assert_allclose(a["workpiece/X_est"], b["workpiece/X_est"], atol=1e-9)
    np.testing.assert_array_equal(a["vision/camera_status"], b["vision/camera_status"])
    np.testing.assert_allclose(a["vision/extrinsic_error"], b["vision/extrinsic_error"], atol=1e-9)
    assert np.any(a["vision/camera_status"][:, 2] == 1)       # the bump was seen in both
