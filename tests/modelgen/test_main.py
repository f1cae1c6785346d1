"""`python -m hrc_drake.modelgen` (hrc_drake/modelgen/__main__.py): its exit codes."""

from __future__ import annotations

import subprocess
import sys


def test_cli_check_exit_codes(tmp_path):
    cmd = [sys.executable, "-m", "hrc_drake.modelgen", "--out", str(tmp_path)]
    assert subprocess.run(cmd + ["--check"], capture_output=True).returncode == 1
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    assert (tmp_path / "package.xml").is_file()
    assert subprocess.run(cmd + ["--check"], capture_output=True).returncode == 0
