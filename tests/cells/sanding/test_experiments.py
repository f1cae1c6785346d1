"""The three sanding experiments of 000 §5.3 (hrc_drake/cells/sanding/experiments.py).

Run and checked (slow, checks of tests/cells/sanding/test_checks.py):
- sanding-approach: the full 25 s run, with the camera network and ICP (vision.mode = cameras, the
  default): the pose-estimate and calibration checks with the constraints.
- sanding-boundary: the full 90 s run, the operator pushing the faces with 5-20 N at up to
  0.2 m/s; with the default level1.activation (predictive, docs/constraints.md) σ_b stays below
  the fixed band T_s u1+ and the tool never leaves the region.
- sanding-manual-auto: the documented shortened run (SandingManualAuto(short=True), 105 s); the
  full 210 s run is `hrc-drake run sanding-manual-auto`.

The boundary and manual-auto runs here use the plant's pose of the door (vision.mode =
ground_truth), the same checks and limits: with the cameras a run costs 2.5 times the CPU (the
vision worker renders and registers on the second core), and the cameras' part of those scenarios
(the door relocated and tracked without a reset, the estimate within 1 mm under the arm's and the
hand's occlusion) is tested in tests/cells/sanding/test_camera_pose_source.py. Both experiments
with the cameras, at full length, are `hrc-drake run NAME` and `make reproduce`.

And, quick: the pose-estimate metrics and note; the scripted operator as configuration
(`operator` of diagrams/sanding_cell.yaml, hrc_drake/systems/operator/hand_model.py
OperatorConfig) read by the experiments' operator scripts (000_a0458bdf489b65e5.txt §5.3).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from hrc_drake.cells.sanding.experiments import SandingApproach, SandingBoundary, SandingManualAuto
from hrc_drake.config import apply_overrides
from hrc_drake.experiments.base import RunContext


#: the pose source of the boundary and manual-auto tests (module docstring)
GROUND_TRUTH = ["vision.mode=ground_truth"]


def _run(exp, tmp_path: Path, overrides: Sequence[str] = ()):
    cfg = apply_overrides(exp.default_config(), list(overrides))
    cfg.validate()
    res = exp.run(RunContext(config=cfg, duration=exp.default_duration, seed=0, out_dir=tmp_path,
                             replay=False))
    for k, v in res.signals.items():
        assert np.all(np.isfinite(v)), k
    return cfg, res, {c.name: c for c in exp.checks(res.signals, cfg)}


@pytest.mark.slow
def test_sanding_approach(tmp_path):
    cfg, res, checks = _run(SandingApproach(), tmp_path)
    failed = [f"{c.name}={c.value:.4g} ({c.limit})" for c in checks.values() if not c.passed]
    assert not failed, failed
    assert len(checks) == 10
    assert {"pose_estimate_error", "pose_estimate_rotation", "extrinsics_after_calibration"} <= set(checks)
    s = res.signals
    t = s["robot/time"]
    # The weight is placed at 2.3 s: automatic (hold) before, manual after.
    assert np.all(s["robot/mode"][t < 2.25] == 0.0) and np.all(s["robot/mode"][t > 2.5] == 1.0)
    # The tool starts ~0.25 m above the panel and ends at rest between eps_d and eps_d + band.
    assert s["robot/d"][0] == pytest.approx(0.25, abs=1e-3)
    assert cfg.level1.eps_d <= s["robot/d"][-1] <= cfg.level1.eps_d + cfg.T_s * cfg.level1.u1_plus
    # At rest the rigid tip keeps its margin and the sanding disc is pressed on the door.
    assert np.all(s["robot/d_true"] > 0.0) and not np.any(s["robot/rigid_contact"] > 0.5)
    assert np.all(s["robot/pad_contact_force"][t > t[-1] - 1.0] > 0.05)


@pytest.mark.slow
def test_sanding_boundary(tmp_path):
    exp = SandingBoundary()
    cfg, res, checks = _run(exp, tmp_path, GROUND_TRUTH)
    assert cfg.level1.activation == "predictive"
    failed = [f"{c.name}={c.value:.4g} ({c.limit})" for c in checks.values() if not c.passed]
    assert not failed, failed
    m = res.metrics
    assert m["boundary_sigma_max"] <= cfg.T_s * cfg.level1.u1_plus
    assert m["outside_region_max_m"] == 0.0
    assert checks["boundary_active_intervals"].value >= 6         # 000 Fig. 10: six intervals
    # The operator pushed: the hand force reached the scripted 5-20 N while the boundary held.
    F = np.linalg.norm(res.signals["operator/F_hand_W"][:, :3], axis=1)
    assert np.max(F) >= 18.0
    assert not any(n.startswith("differs from 000 Fig. 10") for n in res.notes), res.notes


@pytest.mark.slow
def test_sanding_manual_auto_short(tmp_path):
    cfg, res, checks = _run(SandingManualAuto(short=True), tmp_path, GROUND_TRUTH)
    failed = [f"{c.name}={c.value:.4g} ({c.limit})" for c in checks.values() if not c.passed]
    assert not failed, failed
    s = res.signals
    t = s["robot/time"]
    manual = s["robot/mode"] > 0.5
    assert manual[(t > 40) & (t < 55)].mean() > 0.95      # the operator's guidance is manual
    assert not manual[(t > 60) & (t < 97)].any()          # automatic again, through the relocation


def test_pose_estimate_metrics_and_note():
    from hrc_drake.cells.sanding.experiments import pose_estimate_metrics, pose_estimate_notes

    n = 200
    err = np.zeros((n, 2))
    err[:, 0] = np.linspace(0.0, 2e-3, n)          # up to 2 mm ...
    err[:, 1] = np.radians(0.1)
    valid = np.ones(n)
    valid[150:] = 0.0                               # ... but the last quarter (1.5-2 mm) is stale
    frames = 30
    sig = {"workpiece/time": np.arange(n) * 0.01, "workpiece/pose_error": err, "workpiece/est_valid": valid,
           "vision/time": np.arange(frames) / 30.0, "vision/frame": np.arange(frames, dtype=float),
           "vision/registered": np.r_[np.ones(20), np.zeros(10)], "vision/num_global": np.r_[np.ones(25), 2 * np.ones(5)],
           "vision/render_cloud_ms": np.full(frames, 20.0), "vision/icp_ms": np.r_[np.full(27, 8.0), np.full(3, 20.0)]}
    m = pose_estimate_metrics(sig)
    assert m["pose_usable_fraction"] == pytest.approx(0.75)
    assert m["pose_error_max_mm"] == pytest.approx(1e3 * err[149, 0])
    assert m["pose_error_rot_max_deg"] == pytest.approx(0.1)
    assert m["vision_frames"] == frames - 1                  # row 0 is the start-up acquisition
    assert m["vision_registered_fraction"] == pytest.approx(19 / 29)
    assert m["vision_global_registrations"] == 2
    assert m["vision_update_ms_median"] == pytest.approx(28.0)
    assert m["vision_updates_over_33ms_fraction"] == pytest.approx(3 / 29)
    note = pose_estimate_notes(m)
    assert len(note) == 1 and "1.50 mm" in note[0]
    assert pose_estimate_notes({"pose_error_max_mm": 0.6, "pose_error_median_mm": 0.2}) == []


def test_yaml_defaults_are_the_papers_weight():
    cfg = SandingApproach().default_config()
    op = cfg.operator
    assert (op.weight_mass, op.weight_time, op.push_scale, op.speed_scale) == (0.175, 2.3, 1.0, 1.0)
    (w,) = SandingApproach().operator_script(cfg).weights
    assert (w.mass, w.t_on) == (0.175, 2.3)


def test_set_operator_weight_changes_the_script():
    exp = SandingApproach()
    cfg = apply_overrides(exp.default_config(), ["operator.weight_mass=1", "operator.weight_time=4.5"])
    cfg.validate()
    (w,) = exp.operator_script(cfg).weights
    assert (w.mass, w.t_on) == (1.0, 4.5)
    cfg = apply_overrides(exp.default_config(), ["operator.weight_mass=0"])
    assert exp.operator_script(cfg).weights == []


def _abs_targets(script):
    return [np.asarray(w.p) for s in script.segments for w in s.waypoints if w.absolute]


@pytest.mark.parametrize("exp", [SandingBoundary(), SandingManualAuto(short=True)], ids=lambda e: e.name)
def test_speed_and_push_scales_change_the_hand_script(exp):
    base = exp.default_config()
    s0 = exp.operator_script(base)
    fast = exp.operator_script(apply_overrides(exp.default_config(), ["operator.speed_scale=2"]))
    for a, b in zip(s0.segments, fast.segments):
        assert (a.t_attach, a.t_detach) == (b.t_attach, b.t_detach)
        for wa, wb in zip(a.waypoints, b.waypoints):
            assert wb.t - b.t_attach == pytest.approx((wa.t - a.t_attach) / 2.0)
    hard = exp.operator_script(apply_overrides(exp.default_config(), ["operator.push_scale=2"]))
    moved = [float(np.linalg.norm(p - q)) for p, q in zip(_abs_targets(s0), _abs_targets(hard))]
    assert max(moved) > 0.01     # the push targets go further beyond the stops
