"""The Meshcat replay page of a sanding run, opened in a real headless browser (ARCHITECTURE §6 layer 5)."""

import pytest

from browser import CHROMIUM, screenshot
from hrc_drake.experiments.runner import run_experiment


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
