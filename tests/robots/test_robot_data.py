"""The vendored robot data (hrc_drake/robots/robot_data.py, hrc_drake/robots/data/)."""

from __future__ import annotations

import filecmp
from pathlib import Path

import pytest

from hrc_drake.robots.robot_data import DATA_DIR, ROBOT_DATA_FILES


REPO = Path(__file__).resolve().parents[2]
SHARED_DATA = REPO.parent / "shared" / "robot-data"


def test_vendored_data_is_verbatim_copy():
    if not SHARED_DATA.is_dir():
        pytest.skip("../shared/robot-data not present")
    for name in ROBOT_DATA_FILES.values():
        assert filecmp.cmp(DATA_DIR / name, SHARED_DATA / name, shallow=False), name
