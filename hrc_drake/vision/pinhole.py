"""Pinhole depth-camera geometry (Drake's camera convention) and a synthetic depth renderer.

Camera frame C (as Drake's RgbdSensor): origin at the optical centre, +z along the optical axis,
+x to the right of the image, +y down. A depth image holds the z coordinate in C of the first
surface hit by the pixel's ray (Drake's ImageDepth32F convention), `inf` when nothing is hit
within range ("too far") and 0 when closer than the minimum range ("too close").

`raycast_depth` renders such an image with open3d's RaycastingScene. It is used by the tests and
benchmarks to produce clouds without building a Drake diagram; the simulated cell renders with
Drake's VTK engine (hrc_drake/perception/camera_network.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class PinholeIntrinsics:
    """Depth camera intrinsics (pixels) and valid range (m).

    Defaults: a Kinect v2 (Xbox One) depth camera, 512 × 424 px, f = 365.5 px, which gives a
    field of view of 2·atan(256/365.5) = 70.0° × 2·atan(212/365.5) = 60.2°, and a range of
    0.5-4.5 m (the values published for the sensor; 000 §5.1 only says "Microsoft Kinect").
    """

    width: int = 512
    height: int = 424
    fx: float = 365.5
    fy: float = 365.5
    cx: float = 256.0
    cy: float = 212.0
    z_min: float = 0.5
    z_max: float = 4.5

    @property
    def fov_x(self) -> float:
        return 2.0 * float(np.arctan(0.5 * self.width / self.fx))

    @property
    def fov_y(self) -> float:
        return 2.0 * float(np.arctan(0.5 * self.height / self.fy))

    @cached_property
    def rays(self) -> np.ndarray:
        """(H, W, 3) ray per pixel in C with z = 1, so that p_C = depth · ray.

        Drake's convention (checked against RenderEngineVtk images): pixel (u, v) covers
        [u, u+1) × [v, v+1) and its ray passes through its centre (u + ½, v + ½); the principal
        point (cx, cy) is in the same continuous coordinates, (W/2, H/2) for a centred one.
        """
        u, v = np.meshgrid(np.arange(self.width, dtype=np.float64) + 0.5,
                           np.arange(self.height, dtype=np.float64) + 0.5)
        return np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, np.ones_like(u)], axis=-1)


def look_at(position, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """4×4 pose X_WC of a camera at `position` whose optical axis (+z) points at `target`.

    The image x axis is horizontal (perpendicular to `up`), image y points "down" (against up).
    Raises ValueError when the optical axis is parallel to `up`.
    """
    p = np.asarray(position, float)
    z = np.asarray(target, float) - p
    nz = np.linalg.norm(z)
    if nz < 1e-9:
        raise ValueError("camera target coincides with its position")
    z = z / nz
    x = np.cross(z, np.asarray(up, float))
    nx = np.linalg.norm(x)
    if nx < 1e-6:
        raise ValueError("camera optical axis is parallel to the up vector")
    x = x / nx
    y = np.cross(z, x)
    X = np.eye(4)
    X[:3, :3] = np.stack([x, y, z], axis=1)
    X[:3, 3] = p
    return X


def valid_depth_mask(depth: np.ndarray, intr: PinholeIntrinsics) -> np.ndarray:
    """Pixels whose depth is a measurement (finite, within [z_min, z_max])."""
    return np.isfinite(depth) & (depth >= intr.z_min) & (depth <= intr.z_max)


def deproject(depth: np.ndarray, mask: np.ndarray, intr: PinholeIntrinsics, X_WC: np.ndarray) -> np.ndarray:
    """Points in world (N, 3) of the pixels in `mask`: p_W = R_WC (z · ray) + p_WC."""
    p_C = intr.rays[mask] * depth[mask][:, None]
    return p_C @ X_WC[:3, :3].T + X_WC[:3, 3]


def raycast_depth(scene, intr: PinholeIntrinsics, X_WC: np.ndarray) -> np.ndarray:
    """Depth image (H, W) float32 of an open3d RaycastingScene (geometry in world) seen from X_WC.

    Same conventions as Drake's depth images: z in C, inf beyond z_max or no hit, 0 below z_min.
    """
    import open3d as o3d

    d = intr.rays @ X_WC[:3, :3].T
    origins = np.broadcast_to(X_WC[:3, 3], d.shape)
    rays = np.concatenate([origins, d], axis=-1).astype(np.float32)
    t = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()  # in units of |d|, i.e. z in C
    t = t.astype(np.float32)
    t[~np.isfinite(t) | (t > intr.z_max)] = np.inf
    t[t < intr.z_min] = 0.0
    return t
