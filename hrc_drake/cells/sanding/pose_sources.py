"""Where the sanding cell's controllers get the workpiece pose: `vision.mode` -> source.

- "ground_truth": the panel body pose in the plant (the true pose).
- "cameras": three RGB-D cameras + ICP (000_a0458bdf489b65e5.txt §1.3.2, §2.1, §5.1;
  hrc_drake/cells/sanding/camera_pose_source.py).

Each source is a function (SandingCellParts) -> PoseSourcePorts; the cell wires every consumer of
the pose (proximity, Level 1, the automatic cycle, the overlays, the X_est log) to its "X_WO".
The list of valid vision modes is this mapping's keys.
"""

from __future__ import annotations

from typing import Callable

from hrc_drake.cells.common.pose_source import PoseSourcePorts
from hrc_drake.cells.sanding.camera_pose_source import camera_pose_source
from hrc_drake.cells.sanding.parts import SandingCellParts


def ground_truth_pose_source(parts: SandingCellParts) -> PoseSourcePorts:
    """X_WO = the panel body pose in the plant (the true pose)."""
    src = parts.true_pose
    return PoseSourcePorts(src.GetOutputPort("X_WO"), src.GetOutputPort("valid"),
                           src.GetOutputPort("fitness"))


PoseSourceFactory = Callable[[SandingCellParts], PoseSourcePorts]

POSE_SOURCES: dict[str, PoseSourceFactory] = {
    "ground_truth": ground_truth_pose_source,
    "cameras": camera_pose_source,
}
