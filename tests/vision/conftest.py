"""Shared by the registration and tracking tests: the default vision configuration (CFG), the door
panel at the sanding cell's pose seen by the default three-camera layout with clutter, rendered
with open3d ray casting (same conventions as Drake's RgbdSensor, checked in
tests/perception/test_camera_network.py), the panel's model, and pose helpers (fixtures of the
same names; the panel, model and network are built once per session)."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from hrc_drake.perception.camera_network import camera_specs, intrinsics, model_params
from hrc_drake.perception.vision_config import VisionConfig
from hrc_drake.vision.synthetic import SyntheticNetwork, box_mesh
from hrc_drake.vision.workpiece_model import WorkpieceModel, cached_model
from hrc_drake.workpieces.door_panel import door_panel


CFG = VisionConfig()
X_WO_NOMINAL = RigidTransform([0.75, 0.0, 0.28]).GetAsMatrix4()  # the sanding cell's panel pose
CLUTTER = [box_mesh([-1.2, -1.5, -0.02], [1.8, 1.5, 0.0]),          # floor (cropped away)
           box_mesh([0.71, -0.04, 0.0], [0.79, 0.04, 0.18]),         # stand column
           box_mesh([0.45, -0.03, 0.18], [1.05, 0.03, 0.20])]        # mount bar


def pose(xyz, rpy_deg) -> np.ndarray:
    return RigidTransform(RollPitchYaw(np.deg2rad(rpy_deg)), xyz).GetAsMatrix4()


def pose_error(X_est: np.ndarray, X_true: np.ndarray) -> tuple[float, float]:
    """(position error m, rotation error deg)."""
    R = X_est[:3, :3] @ X_true[:3, :3].T
    return (float(np.linalg.norm(X_est[:3, 3] - X_true[:3, 3])),
            float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))))


@pytest.fixture(scope="session", name="CFG")
def cfg_fixture():
    return CFG


@pytest.fixture(scope="session", name="X_WO_NOMINAL")
def x_wo_nominal_fixture():
    return X_WO_NOMINAL


@pytest.fixture(scope="session", name="pose")
def pose_fixture():
    return pose


@pytest.fixture(scope="session", name="pose_error")
def pose_error_fixture():
    return pose_error


@pytest.fixture(scope="session")
def panel():
    return door_panel()


@pytest.fixture(scope="session")
def model(panel) -> WorkpieceModel:
    X_OW = np.linalg.inv(X_WO_NOMINAL)
    vp = np.array([X_OW[:3, :3] @ s.X_WC[:3, 3] + X_OW[:3, 3] for s in camera_specs(CFG)])
    return cached_model(panel.vertices, panel.triangles, vp, model_params(CFG))


@pytest.fixture(scope="session")
def network(panel) -> SyntheticNetwork:
    lo, hi = CFG.work_volume()
    return SyntheticNetwork(panel.vertices, panel.triangles, [s.X_WC for s in camera_specs(CFG)],
                            intr=intrinsics(CFG), noise=CFG.noise, box_lo=lo, box_hi=hi,
                            voxel=CFG.registration.voxel, stride=CFG.depth_camera.pixel_stride,
                            clutter=CLUTTER)
