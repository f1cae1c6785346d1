"""Headless Chromium for the Meshcat page tests (Debian package chromium, installed by make install)."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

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
