"""The camera network as the sanding cell's workpiece-pose source
(hrc_drake/cells/sanding/camera_pose_source.py; 000 §1.3.2, §2.1, §5.1):
three Kinect-like cameras + ICP give X_WO without a prior scan, follow a relocated door, survive
occlusion by the robot arm and the operator's hand and one blocked camera; all cameras blocked ->
stale -> the tool stops and waits -> re-acquired by global registration -> the run continues.

Two short runs are shared by the tests (module fixtures):
- `faults`: the automatic cycle of experiment 3 (tool moving at up to 0.1 m/s) with cam0 blocked
  during [1.0, 2.0) s and all cameras during [2.5, 3.6) s, stale_stop_time 0.3 s, worker-process
  pipeline;
- `occlusion`: experiment 2's operator (the hand holds the tool from 1 s) and a relocation of the
  door by (4, 5) cm and 0.12 rad during [2, 5) s, inline pipeline (the cameras render in the
  diagram, so the test can look at their images).
"""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.sanding.cell import build_sanding_cell
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.cells.sanding.experiments import SandingBoundary, SandingManualAuto
from hrc_drake.cells.sanding.pose_sources import POSE_SOURCES
from hrc_drake.config import ConfigError, apply_overrides
from hrc_drake.systems.references.workpiece_stand import RelocationMove, RelocationScript
from hrc_drake.vision.tracker import MODE_GLOBAL


FAULT_ONE = (1.0, 2.0)      # cam0 blocked
FAULT_ALL = (2.5, 3.6)      # every camera blocked
STALE_STOP = 0.3
RELOC = (2.0, 3.0, [0.04, 0.05, 0.0, 0.12])   # t_start, duration, stand target
MM, DEG = 1e-3, np.pi / 180


def _simulate(cfg, exp, duration, relocation=None):
    cell = build_sanding_cell(cfg, operator_script=exp.operator_script(cfg),
                              relocation_script=relocation or exp.relocation_script())
    sim = Simulator(cell.diagram, cell.create_context())
    sim.Initialize()
    sim.AdvanceTo(duration)
    return cell, sim, cell.collect(sim.get_context())


@pytest.fixture(scope="module")
def faults():
    exp = SandingManualAuto(short=True)
    cfg = apply_overrides(exp.default_config(), [
        "vision.mode=cameras", "vision.cameras.pipeline=process", f"vision.stale_stop_time={STALE_STOP}",
        f"faults.cameras=[{{camera: cam0, t_start: {FAULT_ONE[0]}, t_end: {FAULT_ONE[1]}}}, "
        f"{{camera: all, t_start: {FAULT_ALL[0]}, t_end: {FAULT_ALL[1]}}}]"])
    cfg.validate()
    _, _, s = _simulate(cfg, exp, 5.0)
    return cfg, s


@pytest.fixture(scope="module")
def occlusion():
    exp = SandingBoundary()
    cfg = apply_overrides(exp.default_config(), ["vision.mode=cameras", "vision.cameras.pipeline=inline"])
    t0, dur, target = RELOC
    reloc = RelocationScript(moves=[RelocationMove(t_start=t0, duration=dur, target=target)])
    cell, sim, s = _simulate(cfg, exp, 6.0, reloc)
    return cfg, cell, sim, s


def _window(s, group, a, b):
    t = s[f"{group}/time"]
    return (t >= a) & (t < b)


def test_cameras_mode_is_registered_and_configured():
    assert "cameras" in POSE_SOURCES
    cfg = apply_overrides(SandingCellConfig(), ["vision.mode=cameras", "vision.stale_stop_time=0.4",
                                                "faults.cameras=[{camera: cam1, t_start: 1.0, t_end: 2.0}]"])
    cfg.validate()
    cam = cfg.camera_config()
    assert cam.stale_time == 0.4 and [f.camera for f in cam.faults] == ["cam1"]
    for bad, key in (("faults.cameras=[{camera: cam7, t_start: 1.0, t_end: 2.0}]", "faults.cameras[0].camera"),
                     ("faults.cameras=[{camera: cam0, t_start: 2.0, t_end: 1.0}]", "faults.cameras[0]"),
                     ("vision.stale_stop_time=0", "vision.stale_stop_time"),
                     ("vision.cameras.pipeline=gpu", "vision.cameras.pipeline"),
                     ("vision.cameras.registration.method=ndt", "vision.cameras.registration.method")):
        with pytest.raises(ConfigError) as e:
            apply_overrides(cfg, [bad]).validate()
        assert str(e.value).startswith(key), str(e.value)


def test_vision_run_logs_the_workpiece_and_vision_groups(occlusion):
    _, _, _, s = occlusion
    for k in ("X_true", "X_est", "est_valid", "icp_fitness", "pose_error", "pose_error_xyz"):
        assert f"workpiece/{k}" in s, k
    for k in ("frame", "registered", "mode", "fitness", "num_points", "camera_ok", "render_ms", "icp_ms"):
        assert f"vision/{k}" in s, k
    for k, v in s.items():
        assert np.all(np.isfinite(v)), k
    # One row per camera frame; row k >= 1 holds the registration of frame k − 1 (one-frame
    # delay); row 0 that of frame 0, acquired before the run starts (global registration).
    f = s["vision/frame"]
    assert f[0] == 0.0 and s["vision/mode"][0] == MODE_GLOBAL and s["vision/registered"][0] == 1.0
    np.testing.assert_array_equal(f[1:], np.arange(len(f) - 1))
    assert np.all(s["workpiece/est_valid"] == 1.0) and not np.any(s["robot/hold"] > 0.5)
    # The estimate is the registration, not the truth: small but non-zero errors.
    ok = s["workpiece/est_valid"] > 0.5
    assert np.all(s["workpiece/pose_error"][ok, 0] > 0.0)


def test_arm_and_hand_occlusion_keeps_the_estimate_accurate(occlusion):
    cfg, cell, sim, s = occlusion
    still = _window(s, "workpiece", 0.2, RELOC[0])      # the hand holds the tool from 1 s on
    assert np.all(s["workpiece/est_valid"][still] == 1.0)
    assert np.max(s["workpiece/pose_error"][still, 0]) < 1.0 * MM
    assert np.max(s["workpiece/pose_error"][still, 1]) < 0.5 * DEG
    # The operator's hand and forearm are in the depth images: parking them changes pixels.
    root = sim.get_context()
    sensors = [cell.diagram.GetSubsystemByName(f"rgbd_{c.name}") for c in cfg.camera_config().camera_list()]

    def images():
        return [np.asarray(x.depth_image_32F_output_port().Eval(x.GetMyContextFromRoot(root)).data).copy()
                for x in sensors]

    with_hand = images()
    hand = cell.diagram.GetSubsystemByName("operator_hand_geometry")
    assert hand.attached(root.get_time())
    hand.GetMyMutableContextFromRoot(root).SetDiscreteState(np.array([0.0, 0.0, -5.0]))
    without = images()
    changed = [int(np.sum(~np.isclose(a, b, equal_nan=True))) for a, b in zip(with_hand, without)]
    assert max(changed) > 300, changed
    # Every frame registered while the arm and the hand are over the panel.
    assert np.all(s["vision/registered"][_window(s, "vision", 0.1, RELOC[0])] == 1.0)


def test_relocation_is_tracked_without_reset(occlusion):
    _, _, _, s = occlusion
    t0, dur, target = RELOC
    moving = _window(s, "workpiece", t0, t0 + dur)
    after = _window(s, "workpiece", t0 + dur + 0.3, 99.0)
    assert np.all(s["workpiece/est_valid"][moving | after] == 1.0)
    # No re-acquisition: one global registration at start-up, tracked ever since.
    late = s["vision/time"] > 0.2
    assert np.all(s["vision/num_global"][late] == 1.0) and not np.any(s["vision/mode"][late] == MODE_GLOBAL)
    # Extrapolated estimate: within 1 mm / 0.5° also while the door moves at up to ~4 cm/s.
    assert np.max(s["workpiece/pose_error"][moving, 0]) < 1.0 * MM
    assert np.max(s["workpiece/pose_error"][moving | after, 1]) < 0.5 * DEG
    assert np.max(s["workpiece/pose_error"][after, 0]) < 1.0 * MM
    X = s["workpiece/X_est"]
    moved = X[after][-1] - X[s["workpiece/time"] < t0][-1]
    assert np.linalg.norm(moved[:2]) == pytest.approx(np.hypot(*target[:2]), abs=2e-3)
    assert moved[5] == pytest.approx(target[3], abs=2e-3)


def test_one_camera_blocked_keeps_the_estimate_accurate(faults):
    cfg, s = faults
    frame = 1.0 / cfg.vision.cameras.rate_hz
    one = _window(s, "vision", FAULT_ONE[0] + 2 * frame, FAULT_ONE[1])
    assert np.all(s["vision/camera_ok"][one, 0] == 0.0) and np.all(s["vision/camera_ok"][one, 1:] == 1.0)
    assert np.all(s["vision/registered"][one] == 1.0)
    w = _window(s, "workpiece", *FAULT_ONE)
    assert np.all(s["workpiece/est_valid"][w] == 1.0)
    assert np.max(s["workpiece/pose_error"][w, 0]) < 1.0 * MM
    assert np.max(s["workpiece/pose_error"][w, 1]) < 0.5 * DEG


def test_all_cameras_blocked_stale_hold_then_reacquired(faults):
    cfg, s = faults
    tr, tw, tv = s["robot/time"], s["workpiece/time"], s["vision/time"]
    a, b = FAULT_ALL
    frame = 1.0 / cfg.vision.cameras.rate_hz
    for k, v in s.items():     # commands, and the levels' diagnostics on the last estimate
        assert np.all(np.isfinite(v)), k
    # Flagged at once (no registration from the first blocked frame's update on) ...
    assert np.all(s["vision/registered"][(tv > a + 2 * frame) & (tv < b)] == 0.0)
    # ... usable until stale_stop_time has passed since the last image seen (the frame before a),
    # then not, at the next controller tick.
    valid = s["workpiece/est_valid"]
    t_last = (np.ceil(a / frame - 1e-9) - 1) * frame
    assert np.max(s["vision/t_estimate"][tv < b]) == pytest.approx(t_last)
    t_stale = tw[np.argmax((tw > a) & (valid < 0.5))]
    assert t_last + STALE_STOP < t_stale <= t_last + STALE_STOP + cfg.T_s + 1e-9
    assert np.all(valid[(tw > a) & (tw < t_stale)] == 1.0)
    # The levels hold while it is stale: the tool decelerates to a stop and waits.
    hold = s["robot/hold"] > 0.5
    stale = np.interp(tr, tw, valid) < 0.5
    assert np.all(hold[stale & (tr > 0.1)])
    speed = np.linalg.norm(s["robot/tool_twist_T"][:, :3], axis=1)
    assert speed[np.searchsorted(tr, t_stale)] > 0.01                 # it was moving
    assert np.all(speed[(tr > t_stale + 0.6) & (tr < b)] < 2e-3)     # and has stopped
    # The automatic cycle pauses with the hold (its stage does not run on while the robot waits)
    # and resumes the stage it was in.
    held = (tr > t_stale + cfg.T_s) & (tr < b)
    stage_point = np.stack([s["robot/auto_stage"][held], s["robot/auto_point"][held]], axis=1)
    assert len(np.unique(stage_point, axis=0)) == 1
    # View back: global registration re-acquires, the estimate is usable and accurate again,
    # the hold is released and the cycle moves the tool again.
    back = (tv >= b) & (tv < b + 4 * frame)
    assert np.any(s["vision/mode"][back] == MODE_GLOBAL)
    t_back = tw[np.argmax((tw > b) & (valid > 0.5))]
    assert t_back <= b + 3 * frame + cfg.T_s
    after = tw > t_back
    assert np.all(valid[after] == 1.0)
    assert np.max(s["workpiece/pose_error"][after, 0]) < 1.0 * MM
    assert not np.any(hold[tr > t_back + 0.02])
    assert np.max(speed[tr > t_back]) > 5e-3


def test_process_pipeline_gives_the_inline_numbers():
    exp = SandingManualAuto(short=True)
    out = []
    for pipe in ("inline", "process"):
        cfg = apply_overrides(exp.default_config(), ["vision.mode=cameras", f"vision.cameras.pipeline={pipe}"])
        cell, sim, s = _simulate(cfg, exp, 0.5)
        out.append(s)
    a, b = out
    np.testing.assert_allclose(a["workpiece/X_est"], b["workpiece/X_est"], atol=1e-9)
    np.testing.assert_allclose(a["robot/q"], b["robot/q"], atol=1e-9)
    np.testing.assert_array_equal(a["vision/inliers"][1:-1], b["vision/inliers"][1:-1])
    # The result comes from the context, not from wall-clock timing: a copy of the context with
    # the same pending request (the worker answers it once) continues identically.
    vp = cell.diagram.GetSubsystemByName("vision_pipeline")
    sim2 = Simulator(cell.diagram, sim.get_context().Clone())
    for x in (sim, sim2):
        x.AdvanceTo(0.6)
    X1, X2 = (vp.tracker_state(vp.GetMyContextFromRoot(x.get_context())).X_WO for x in (sim, sim2))
    np.testing.assert_array_equal(X1, X2)
