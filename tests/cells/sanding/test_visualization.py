"""The sanding cell's Meshcat visualization (hrc_drake/cells/sanding/visualization.py, overlays.py):
the overlays and the recorded replay, and the replay page of a sanding run opened in a real
headless browser (ARCHITECTURE §6 layer 5)."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.sanding.cell import build_sanding_cell
from hrc_drake.experiments.runner import run_experiment


# Headless Chromium for the Meshcat page test (Debian package chromium, installed by make install).
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


# Flags for a closed network: no background connections, no GPU (WebGL through SwiftShader, which
# Chromium no longer falls back to by itself), a fresh profile.
_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
          "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update",
          "--disable-sync", "--hide-scrollbars"]


# `--virtual-time-budget` hangs headless Chromium 156 on the Meshcat page in about half of the starts
# (measured: 9 of 14 runs did not end within 40 s); `--timeout` (a wall-clock cap on the load) ended
# 18 of 18 runs in 2.4-2.7 s with the same picture. A start that still hangs is retried.
_ATTEMPTS = 3
_ATTEMPT_TIMEOUT_S = 60.0


def screenshot(html: Path, png: Path, size: tuple[int, int] = (900, 700), load_ms: int = 15000) -> np.ndarray:
    """Renders `html` in headless Chromium and returns the screenshot as an (H, W, 3) float array."""
    import matplotlib.image as mpimg

    if CHROMIUM is None:
        raise RuntimeError("chromium not installed")
    errors: list[str] = []
    for _ in range(_ATTEMPTS):
        with tempfile.TemporaryDirectory() as profile:
            try:
                subprocess.run([CHROMIUM, *_FLAGS, f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
                                f"--timeout={load_ms}", f"--screenshot={png}", html.resolve().as_uri()],
                               check=True, capture_output=True, timeout=_ATTEMPT_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                errors.append(f"no screenshot within {_ATTEMPT_TIMEOUT_S:.0f} s")
                continue
        return np.asarray(mpimg.imread(png))[..., :3]
    raise RuntimeError(f"headless Chromium failed {_ATTEMPTS} times: " + "; ".join(errors))


def test_meshcat_overlays_and_replay(manual_cfg):
    from pydrake.geometry import Meshcat

    meshcat = Meshcat()
    cell = build_sanding_cell(manual_cfg(), meshcat=meshcat)
    sim = Simulator(cell.diagram, cell.create_context())
    cell.start_recording()
    sim.AdvanceTo(0.3)
    html = cell.finish_recording()
    assert meshcat.get_mutable_recording().frames_per_second() == 20.0
    empty = Meshcat().StaticHtml()
    assert len(html) > len(empty) + 500_000   # the scene (panel mesh, robot, overlays) is embedded
    for path in ("/overlays/boundary/idle", "/overlays/n_arrow", "/overlays/nearest/active"):
        assert meshcat.HasPath(path), path


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (make install installs it)")
def test_sanding_replay_shows_the_robot_and_the_boundary(tmp_path):
    out = tmp_path / "run"
    with open("/dev/null", "w") as quiet:
        outcome = run_experiment("sanding-approach", out, duration=0.5, figures=False, replay=True,
                                 stream=quiet, overrides=["vision.mode=ground_truth"])
    html = out / "replay.html"
    assert outcome.summary["files"]["replay"] == "replay.html" and html.stat().st_size > 100_000
    img = screenshot(html, tmp_path / "replay.png")
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    orange = (r > 0.8) & (g > 0.25) & (g < 0.6) & (b < 0.2)          # the KR6 links
    pink = (r > 0.7) & (b > 0.6) & (g < r - 0.1) & (g < b - 0.05)    # the boundary superellipsoid
    assert orange.mean() > 0.005, f"robot not visible ({orange.mean():.4f} of the pixels are orange)"
    assert pink.mean() > 0.002, f"boundary not visible ({pink.mean():.4f} of the pixels are pink)"
