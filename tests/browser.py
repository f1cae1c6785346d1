"""Headless Chromium for the Meshcat page tests (Debian package chromium, installed by make install)."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

# Flags for a closed network: no background connections, no GPU, a fresh profile.
_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync",
          "--hide-scrollbars"]


def screenshot(html: Path, png: Path, size: tuple[int, int] = (900, 700), budget_ms: int = 8000) -> np.ndarray:
    """Renders `html` in headless Chromium and returns the screenshot as an (H, W, 3) float array."""
    import matplotlib.image as mpimg

    if CHROMIUM is None:
        raise RuntimeError("chromium not installed")
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([CHROMIUM, *_FLAGS, f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
                        f"--virtual-time-budget={budget_ms}", f"--screenshot={png}", html.resolve().as_uri()],
                       check=True, capture_output=True, timeout=120)
    return np.asarray(mpimg.imread(png))[..., :3]
