"""A dead vision worker process is a fault, not a crash (hrc_drake/perception/vision_worker.py
VisionPipeline; 000 §1.3.2: the workpiece located "in real-time" by the camera network).

- `WorkerClient`: a worker killed with SIGKILL while the simulation waits for it, or one that
  never answers, gives WorkerDied within a poll interval (resp. REPLY_TIMEOUT), never a hang.
- A real short run of the sanding cell (vision.mode = cameras, pipeline = process) with the
  camera fault kind "worker_kill": the estimate goes stale, Level 1 holds the robot, the worker is
  restarted, global registration re-acquires the panel, the run goes on and its summary says so.
- The restart limit: past MAX_WORKER_RESTARTS (0 here) the worker is not restarted, the estimate
  stays stale and the robot holds to the end of the run, still without an exception.
"""

from __future__ import annotations

import io
import json
import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

from hrc_drake.config import ConfigError
from hrc_drake.experiments.runner import run_experiment
from hrc_drake.perception import vision_worker as vw
from hrc_drake.perception.vision_config import CameraFaultConfig, VisionConfig
from hrc_drake.perception.vision_worker import FrameRequest, WorkerClient, WorkerDied
from hrc_drake.vision.tracker import MODE_GLOBAL, TrackerState

T_KILL = 0.3           # s, simulated: the worker is killed at the first camera instant from here on
DURATION = 3.0         # s, simulated
LIMIT_DURATION = 1.0   # s, simulated (the restart-limit run)
STALE_STOP = 0.2       # s, vision.stale_stop_time (the cell's default)
MM = 1e-3


# ------------------------------------------------------------------------------ the client
def _silent_client() -> WorkerClient:
    """A client whose worker process reads its requests and never answers."""
    return WorkerClient([sys.executable, "-c", "import sys, time; sys.stdin.read(); time.sleep(60)"])


def _request() -> FrameRequest:
    return FrameRequest(key=("test", 0), frame=0, t_capture=0.0, X_WF=np.zeros((0, 4, 4)),
                        prior=TrackerState(), t_now=0.0)


def test_a_worker_killed_while_awaited_gives_worker_died_at_once():
    client = _silent_client()
    gen = client.init("test", None)
    req = _request()
    assert client.submit("test", None, req) == gen
    pid = client.pid
    threading.Timer(0.3, os.kill, (pid, signal.SIGKILL)).start()
    t0 = time.monotonic()
    with pytest.raises(WorkerDied) as e:
        client.result("test", None, req, gen)
    assert e.value.code == -signal.SIGKILL
    assert time.monotonic() - t0 < 0.3 + 1.0
    # Found dead from then on, for every request of that generation; `init` starts a new one.
    with pytest.raises(WorkerDied):
        client.check(gen)
    assert client.init("test", None) == gen + 1 and client.pid != pid
    client.kill()


def test_a_worker_that_never_answers_is_killed_after_the_reply_timeout(monkeypatch):
    monkeypatch.setattr(vw, "REPLY_TIMEOUT", 0.5)
    client = _silent_client()
    gen = client.init("test", None)
    req = _request()
    client.submit("test", None, req)
    t0 = time.monotonic()
    with pytest.raises(WorkerDied) as e:
        client.result("test", None, req, gen)
    assert 0.5 <= time.monotonic() - t0 < 0.5 + 1.0
    assert e.value.code == -signal.SIGKILL


def test_worker_kill_fault_is_validated():
    VisionConfig(pipeline="process", faults=[CameraFaultConfig(kind="worker_kill", t_start=1.0)]).validate()
    for cfg, key in ((VisionConfig(pipeline="inline", faults=[CameraFaultConfig(kind="worker_kill", t_start=1.0)]),
                      "vision.faults[0].kind"),
                     (VisionConfig(pipeline="process", faults=[CameraFaultConfig(kind="worker_kill",
                                                                                 t_start=float("nan"))]),
                      "vision.faults[0].t_start"),
                     (VisionConfig(pipeline="process", faults=[CameraFaultConfig(kind="crash")]),
                      "vision.faults[0].kind")):
        with pytest.raises(ConfigError) as e:
            cfg.validate()
        assert str(e.value).startswith(key), str(e.value)


# ------------------------------------------------------------------------------ real runs
def _run(out_dir, duration: float, kills: list[float], weight_time: float = 0.2):
    """sanding-approach with the cameras in the worker process, the weight placed at weight_time
    (so the tool moves when the worker dies) and a worker_kill fault at each time of `kills`."""
    faults = ", ".join(f"{{kind: worker_kill, t_start: {t}}}" for t in kills)
    run_experiment("sanding-approach", out_dir, duration=duration, figures=False, replay=False,
                   stream=io.StringIO(),
                   overrides=["vision.mode=cameras", "vision.cameras.pipeline=process",
                              f"vision.stale_stop_time={STALE_STOP}", f"operator.weight_time={weight_time}",
                              f"vision.cameras.faults=[{faults}]"])
    summary = json.loads((out_dir / "summary.json").read_text())
    return dict(np.load(out_dir / "signals.npz")), summary


def _first(t: np.ndarray, mask: np.ndarray) -> float:
    assert mask.any()
    return float(t[np.argmax(mask)])


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    gen0 = vw.worker_client().generation
    t0 = time.perf_counter()
    s, summary = _run(tmp_path_factory.mktemp("worker_kill"), DURATION, [T_KILL])
    return s, summary, time.perf_counter() - t0, gen0


def test_killed_worker_is_a_fault_the_run_goes_on(killed):
    s, summary, wall, gen0 = killed
    frame = 1.0 / 30.0
    tv, tw, tr = s["vision/time"], s["workpiece/time"], s["robot/time"]
    assert summary["simulated_seconds"] == pytest.approx(DURATION) and tr[-1] >= DURATION - 0.011
    assert np.all(np.isfinite(s["robot/q_cmd"]))
    assert {c["name"]: c["passed"] for c in summary["checks"]}["signals_finite"]
    # Found dead (SIGKILL) at the first camera instant from T_KILL on, once; one restart.
    died = s["vision/worker_died"] > 0.5
    t_died = _first(tv, died)
    assert died.sum() == 1 and T_KILL - 1e-9 <= t_died < T_KILL + frame
    assert s["vision/worker_exit_code"][died][0] == -signal.SIGKILL
    assert s["vision/worker_restarts"][-1] == 1.0 and np.all(s["vision/worker_restarts"][tv < t_died] == 0.0)
    # No new estimate from then on: stale (unusable) after stale_stop_time since the last image.
    valid = s["workpiece/est_valid"] > 0.5
    assert np.all(valid[tw < t_died])
    t_stale = _first(tw, (tw > t_died) & ~valid)
    assert t_stale <= t_died + STALE_STOP + 2 * frame
    # The robot held while the estimate was stale: the weight's descent stopped, and it waited.
    t_back = _first(tw, (tw > t_stale) & valid)
    stale = (tr >= t_stale) & (tr < t_back)
    assert np.all(s["robot/hold"][stale] > 0.5) and not np.any(s["robot/hold"][tr < t_stale] > 0.5)
    speed = np.linalg.norm(s["robot/tool_twist_T"][:, :3], axis=1)
    assert speed[np.searchsorted(tr, t_stale)] > 5e-3
    assert np.all(speed[(tr > t_stale + 0.6) & (tr < t_back)] < 2e-3)
    # Frames again WORKER_RESTART_TIME after the death, re-acquired by global registration: usable
    # again one frame later, accurate, and the robot moves on.
    back = (tv > t_died) & (s["vision/registered"] > 0.5)
    assert _first(tv, back) == pytest.approx(t_died + vw.WORKER_RESTART_TIME + frame, abs=1e-6)
    assert s["vision/mode"][np.argmax(back)] == MODE_GLOBAL
    assert s["vision/num_global"][-1] == s["vision/num_global"][0] + 1
    assert t_back <= t_died + vw.WORKER_RESTART_TIME + frame + 0.01 + 1e-9
    assert np.all(valid[tw >= t_back]) and not np.any(s["robot/hold"][tr > t_back + 0.02] > 0.5)
    assert np.max(s["workpiece/pose_error"][tw >= t_back, 0]) < 1.0 * MM
    assert np.max(speed[tr > t_back + 0.3]) > 5e-3
    down = s["vision/worker_down"] > 0.5
    assert np.all(down[(tv >= t_died) & (tv <= t_died + vw.WORKER_RESTART_TIME + 1e-9)]) and not down[-1]
    # A new worker process serves the pipeline.
    client = vw.worker_client()
    assert client.generation > max(gen0, 0)
    client.check(client.generation)
    # The summary says so.
    m = summary["metrics"]
    assert m["vision_worker_restarts"] == 1.0 and m["vision_worker_deaths"] == 1.0
    assert m["vision_worker_stale_s"] == pytest.approx(t_back - t_stale, abs=1e-6)
    notes = [n for n in summary["notes"] if "vision worker" in n]
    assert notes == [f"the vision worker process died at t = {t_died:.2f} s (exit code -9, SIGKILL) and was "
                     f"restarted; the estimate was stale for {t_back - t_stale:.2f} s (t = {t_stale:.2f}-"
                     f"{t_back:.2f} s) and the robot held"], summary["notes"]
    print(f"run wall {wall:.1f} s; found dead at {t_died:.3f} s, stale {t_stale:.2f}-{t_back:.2f} s; "
          f"waited {s['vision/wait_ms'].max():.0f} ms for the new worker's first frame")


def test_past_the_restart_limit_the_robot_holds_to_the_end(monkeypatch, tmp_path):
    monkeypatch.setattr(vw, "MAX_WORKER_RESTARTS", 0)
    s, summary = _run(tmp_path, LIMIT_DURATION, [0.2])
    tv, tw, tr = s["vision/time"], s["workpiece/time"], s["robot/time"]
    died = np.flatnonzero(s["vision/worker_died"] > 0.5)
    assert len(died) == 1 and s["vision/worker_restarts"][-1] == 0.0
    t_died = float(tv[died[0]])
    assert np.all(s["vision/worker_down"][tv >= t_died] > 0.5)
    # Stale from stale_stop_time after the last image to the end; the robot holds to the end.
    valid = s["workpiece/est_valid"] > 0.5
    t_stale = _first(tw, (tw > t_died) & ~valid)
    assert t_stale <= t_died + STALE_STOP + 2 / 30.0 and not np.any(valid[tw >= t_stale])
    assert np.all(s["robot/hold"][tr >= t_stale] > 0.5)
    assert np.all(np.isfinite(s["robot/q_cmd"]))
    m = summary["metrics"]
    assert m["vision_worker_restarts"] == 0.0 and m["vision_worker_deaths"] == 1.0
    notes = [n for n in summary["notes"] if "vision worker" in n]
    assert notes == [f"the vision worker process died at t = {t_died:.2f} s (exit code -9, SIGKILL) and was not "
                     "restarted (after 0 restarts, the limit per run, hrc_drake/perception/vision_worker.py "
                     f"MAX_WORKER_RESTARTS); the estimate was stale from t = {t_stale:.2f} s to the end of the run "
                     f"({tw[-1] - t_stale:.2f} s) and the robot held"], summary["notes"]
