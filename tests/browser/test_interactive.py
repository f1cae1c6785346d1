"""A person at the live page guides the robot (`hrc-drake run NAME --meshcat --interactive`),
played by a real browser: the run is started as a user starts it, its printed URL opened in
headless Chromium, keys held and buttons clicked on the page; the recorded outputs then show
what the person did and that the constraints held.

- sanding-boundary: holding Q (push back along the tool axis, i.e. up, at the slider's 15 N)
  moves the tool up until the boundary's top face stops it; the boundary row becomes active;
  the tool stays inside (the FREE_CHECKS pass); the page's stop button ends the run and it
  writes signals.npz, summary.json and replay.html.
- bimanual-teleop: a gamepad injected into the page (navigator.getGamepads) pushes its left
  stick forward: the WR reference moves in +x, the WR Level 1 keeps the board inside.
"""

from __future__ import annotations

import json
import os
import queue
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

HRC = [sys.executable, "-m", "hrc_drake.cli"]
URL = re.compile(r"\[interactive\] open (http://\S+)")


class InteractiveRun:
    """`hrc-drake run ... --meshcat --interactive` in a subprocess; its output read line by line."""

    def __init__(self, args: list[str], out: Path) -> None:
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(HRC + ["run", *args, "--meshcat", "--interactive", "--out", str(out)],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        self.lines: "queue.Queue[str]" = queue.Queue()
        self.log: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line)

    def wait_for(self, pattern: re.Pattern, timeout: float = 120.0) -> re.Match:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.5)
            except queue.Empty:
                if self.proc.poll() is not None:
                    break
                continue
            self.log.append(line)
            m = pattern.search(line)
            if m:
                return m
        raise AssertionError(f"not printed: {pattern.pattern}; output so far:\n" + "".join(self.log))

    def finish(self, timeout: float = 180.0) -> int:
        code = self.proc.wait(timeout=timeout)
        while not self.lines.empty():
            self.log.append(self.lines.get())
        return code

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()


def test_sanding_guided_by_keys_against_the_boundary(meshcat_browser, tmp_path: Path):
    out = tmp_path / "run"
    run = InteractiveRun(["sanding-boundary", "--duration", "120", "--set", "vision.mode=ground_truth",
                          "--no-figures"], out)
    try:
        url = run.wait_for(URL).group(1)
        page = meshcat_browser()
        page.open(url)
        page.wait_for_paths(["/drake/visualizer/kr6_r900_sixx/link_6", "/drake/visualizer/sanding_tool/sander",
                             "/overlays/boundary/idle"])
        page.open_controls()
        page.wait_for_control("push -z, back (Q)")
        page.hold_key("KeyQ", 6.0)            # push up (back along the tool axis) and keep pushing
        page.page.wait_for_timeout(1500)       # the push ends `hold` s after the key is released
        page.click("stop and save the run (X)")
        code = run.finish()
    finally:
        run.kill()
    assert code == 0, "".join(run.log)
    assert "stopped from the page" in "".join(run.log)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interactive"] and summary["passed"], summary["checks"]
    assert {c["name"] for c in summary["checks"]} >= {"free_distance_positive", "free_sigma_max", "free_outside_region"}
    assert (out / "replay.html").stat().st_size > 100_000
    s = np.load(out / "signals.npz")
    n = min(len(s["robot/time"]), len(s["operator/time"]))     # both groups log at T_s from t = 0
    t, p, z = s["robot/time"][:n], s["robot/tool_p_W"][:n], s["robot/tool_z_W"][:n]
    F = s["operator/F_hand_W"][:n, :3]
    pushing = np.linalg.norm(F, axis=1) > 5.0
    assert pushing.any(), "the key press never reached the hand"
    k0 = int(np.argmax(pushing))
    # the hand pushed along -z of the tool axis at its start (towards world up), at the slider's 15 N
    assert np.dot(F[pushing].mean(0), -z[k0]) > 0.9 * 15.0 * 0.9
    moved = float(np.dot(p[-1] - p[k0], -z[k0]))
    assert moved > 0.05, f"the tool moved {moved:.3f} m in the pushed direction"
    assert s["robot/boundary_active"][:n][pushing].max() > 0.5, "the push never reached the boundary"
    assert float(np.max(s["robot/outside_region"])) <= 0.001
    assert t[-1] < 120.0                      # ended by the page's stop button


def test_bimanual_gamepad_moves_the_wr_reference(meshcat_browser, tmp_path: Path):
    out = tmp_path / "run"
    run = InteractiveRun(["bimanual-teleop", "--teleop", "gamepad", "--duration", "120", "--no-figures"], out)
    try:
        url = run.wait_for(URL).group(1)
        page = meshcat_browser(gamepad=True)
        page.open(url)
        page.wait_for_paths(["/drake/visualizer/iiwa14_r820/iiwa_link_7", "/overlays/wr_boundary/idle"])
        page.set_gamepad(axes=[0.0, -1.0, 0.0, 0.0])       # left stick fully forward: WR +x
        page.page.wait_for_timeout(8000)                   # >= 1 s simulated at the cell's x0.15-0.3
        page.set_gamepad(axes=[0.0, 0.0, 0.0, 0.0])
        page.page.wait_for_timeout(500)
        page.click("stop and save the run (X)")
        code = run.finish()
    finally:
        run.kill()
    assert code == 0, "".join(run.log)
    s = np.load(out / "signals.npz")
    ref = s["wr/p_ref"]
    dx = float(ref[:, 0].max() - ref[0, 0])
    assert dx > 0.02, f"the WR reference moved {dx:.3f} m in x"
    assert abs(float(ref[-1, 1] - ref[0, 1])) < 0.2 * dx     # along x, not y
    summary = json.loads((out / "summary.json").read_text())
    assert summary["passed"], summary["checks"]
