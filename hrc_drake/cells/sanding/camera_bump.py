"""sanding-camera-bump: the sanding cell (000_a0458bdf489b65e5.txt §5.1, §5.3) with one camera
knocked on its mount during the run.

The approach experiment's script (a 0.175 kg weight drives the tool to the door, the approach
constraint holds it at ε_d; hrc_drake/cells/sanding/experiments.py SandingApproach), run to
DURATION, with camera BUMPED_CAMERA turned by BUMP_DEG about its own x axis at BUMP_TIME (camera
fault kind "bump": its true pose changes, the cell's belief does not). Nothing in 000: its
cameras are calibrated once. The online refinement of the extrinsics
(hrc_drake/vision/extrinsic_refinement.py) has to find the camera, take it out of the estimate,
re-estimate it from the workpiece and the arm, and trust it again: the checks of
hrc_drake/cells/sanding/camera_checks.py (bump_detected_*, bump_recovered_*: back within 1 mm
BUMP_RECOVERY_TIME after the bump; the estimate within 1 mm outside that window).
"""

from __future__ import annotations

import copy

from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.cells.sanding.experiments import SandingApproach
from hrc_drake.perception.vision_config import CameraFaultConfig

BUMPED_CAMERA = "cam1"
BUMP_TIME = 20.0
BUMP_DEG = 0.5
DURATION = 30.0


class SandingCameraBump(SandingApproach):
    """The approach with BUMPED_CAMERA bumped BUMP_DEG at BUMP_TIME (module docstring)."""

    name = "sanding-camera-bump"
    figure = "§5.1"
    summary = (f"{BUMPED_CAMERA} is knocked {BUMP_DEG} deg on its mount at t = {BUMP_TIME:g} s; the online "
               "refinement finds it, re-estimates it and trusts it again")
    default_duration = DURATION
    interactive = False

    def configure(self, cfg: SandingCellConfig) -> SandingCellConfig:
        cfg = copy.deepcopy(super().configure(cfg))
        cfg.faults.cameras = list(cfg.faults.cameras) + [
            CameraFaultConfig(camera=BUMPED_CAMERA, kind="bump", t_start=BUMP_TIME, rotation_deg=[BUMP_DEG, 0.0, 0.0])]
        return cfg
