"""Access to the vendored robot-parameter files (``hrc_drake/robots/data/*.yaml``).

The files are verbatim copies of the project's robot-data set (see ``data/README.md``): joint
origins, axes and limits exactly as in each robot's source URDF (the canonical joint convention:
manufacturer axis angles), link inertials, source collision primitives and suggested primitive
envelopes. Pure Python (pyyaml), no pydrake import.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

#: Folder holding the vendored YAML files.
DATA_DIR: Path = Path(__file__).resolve().parent / "data"

#: Robot key -> vendored file name.
ROBOT_DATA_FILES: dict[str, str] = {
    "kr6": "kr6_r900_sixx.yaml",
    "iiwa14": "iiwa14_r820.yaml",
    "sawyer": "sawyer.yaml",
}


def robot_data_path(robot: str) -> Path:
    """Path of the vendored data file of ``robot`` ("kr6", "iiwa14" or "sawyer")."""
    try:
        return DATA_DIR / ROBOT_DATA_FILES[robot]
    except KeyError:
        raise ValueError(f"unknown robot {robot!r}; expected one of {sorted(ROBOT_DATA_FILES)}") from None


def load_robot_data(robot: str) -> dict[str, Any]:
    """The parsed data file of ``robot`` (a fresh dict on every call)."""
    with open(robot_data_path(robot), encoding="utf-8") as f:
        return yaml.safe_load(f)


def actuated_joint_names(robot: str) -> list[str]:
    """Names of the actuated joints of ``robot``, base to flange (the canonical joint order)."""
    return [j["name"] for j in load_robot_data(robot)["joints"]]
