"""A camera network simulated with open3d ray casting (no Drake): for tests and benchmarks.

Renders the same depth images as Drake's RgbdSensor would (z-depth, pinhole, Drake camera
frame; see hrc_drake/vision/pinhole.py) of a workpiece mesh at a pose plus static clutter
(floor, stand, a box occluder...), and turns them into `PointCloudFrame`s with exactly the code
path of the simulated camera network (`CameraProjector`, `merge_cloud`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from hrc_drake.vision.cloud import CameraProjector, PointCloudFrame, merge_cloud
from hrc_drake.vision.depth_noise import DepthNoiseConfig
from hrc_drake.vision.pinhole import PinholeIntrinsics, look_at, raycast_depth


def box_mesh(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box (vertices, outward triangles) between corners lo and hi."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    t = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, t


def merge_meshes(meshes: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """One (vertices, triangles) of several meshes."""
    vs, ts, n = [], [], 0
    for v, t in meshes:
        vs.append(np.asarray(v, float))
        ts.append(np.asarray(t, np.int64) + n)
        n += len(v)
    return np.vstack(vs), np.vstack(ts)


def raycasting_scene(meshes: list[tuple[np.ndarray, np.ndarray]]):
    """An open3d RaycastingScene of world meshes (for `raycast_depth`)."""
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    for v, t in meshes:
        m = o3d.t.geometry.TriangleMesh()
        m.vertex.positions = o3d.core.Tensor(np.asarray(v, np.float32))
        m.triangle.indices = o3d.core.Tensor(np.asarray(t, np.int32))
        scene.add_triangles(m)
    return scene


def ring_camera_poses(center, radius: float, height: float, azimuths_deg) -> list[np.ndarray]:
    """X_WC of cameras on a horizontal ring around `center`, looking at it."""
    c = np.asarray(center, float)
    return [look_at(c + np.array([radius * np.cos(a), radius * np.sin(a), height]), c)
            for a in np.deg2rad(np.asarray(azimuths_deg, float))]


def transform_points(X: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ X[:3, :3].T + X[:3, 3]


@dataclass
class SyntheticNetwork:
    """Workpiece + clutter seen by cameras, rendered with open3d.

    vertices, triangles: workpiece mesh in its frame O.
    cameras: true camera poses X_WC; calibrated: poses used for back-projection (default: true).
    clutter: static world meshes [(vertices_W, triangles)].
    """

    vertices: np.ndarray
    triangles: np.ndarray
    cameras: list[np.ndarray]
    intr: PinholeIntrinsics = field(default_factory=PinholeIntrinsics)
    noise: DepthNoiseConfig = field(default_factory=DepthNoiseConfig)
    box_lo: np.ndarray = field(default_factory=lambda: np.full(3, -np.inf))
    box_hi: np.ndarray = field(default_factory=lambda: np.full(3, np.inf))
    voxel: float = 0.01
    stride: int = 1
    clutter: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    calibrated: list[np.ndarray] | None = None

    def __post_init__(self) -> None:
        calib = self.calibrated or self.cameras
        self._projectors = [CameraProjector(self.intr, X, np.asarray(self.box_lo, float),
                                            np.asarray(self.box_hi, float), self.stride) for X in calib]

    def depth_images(self, X_WO: np.ndarray, extra: list[tuple[np.ndarray, np.ndarray]] = ()) -> list[np.ndarray]:
        import open3d as o3d

        scene = o3d.t.geometry.RaycastingScene()
        for v, t in [(transform_points(X_WO, self.vertices), self.triangles), *self.clutter, *extra]:
            m = o3d.t.geometry.TriangleMesh()
            m.vertex.positions = o3d.core.Tensor(np.asarray(v, np.float32))
            m.triangle.indices = o3d.core.Tensor(np.asarray(t, np.int32))
            scene.add_triangles(m)
        return [raycast_depth(scene, self.intr, X) for X in self.cameras]

    def frame(self, X_WO: np.ndarray, frame: int = 0, t: float = 0.0, blocked: tuple[int, ...] = (),
              extra: list[tuple[np.ndarray, np.ndarray]] = ()) -> PointCloudFrame:
        """The merged cloud of one frame (cameras in `blocked` give nothing; `extra` = occluders)."""
        t0 = time.perf_counter()
        depths = self.depth_images(X_WO, list(extra))
        t1 = time.perf_counter()
        calib = self.calibrated or self.cameras
        images = [(None, None) if i in blocked else (d, None) for i, d in enumerate(depths)]
        P, counts, ok = merge_cloud(images, self._projectors, self.noise, frame, self.voxel)
        return PointCloudFrame(points=P, t_capture=t, camera_points=counts, camera_ok=ok,
                               camera_positions=np.array([X[:3, 3] for X in calib]), frame=frame,
                               wall_time=time.perf_counter() - t0, render_wall_time=t1 - t0)
