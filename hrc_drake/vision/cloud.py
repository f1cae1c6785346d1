"""From depth images to the merged, cropped, downsampled world cloud of the camera network.

Per camera (`CameraProjector`, precomputed once): the pixels whose rays can reach the work
volume, valid depths (finite, in range), optional pixel stride, back-projection with the
camera's *calibrated* pose X_WC, crop to the work volume (an axis-aligned box in world), then the
depth noise model on the kept pixels only (crop first: the noise is per pixel and independent of
the crop, and most pixels of a cell camera see the floor, so this saves most of the noise cost).
Merge all cameras, voxel-downsample with open3d (centroid per voxel): `merge_cloud`.

`PointCloudFrame` is the value the camera network stores in its state and outputs on its
abstract "cloud" port.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hrc_drake.vision.depth_noise import DepthNoiseConfig, apply_depth_noise, frame_rng
from hrc_drake.vision.pinhole import PinholeIntrinsics


@dataclass
class PointCloudFrame:
    """One merged camera-network frame.

    points: (N, 3) world points (m) after merge, crop and voxel downsampling.
    t_capture: simulation time at which the images were taken (s); -inf before the first frame.
    camera_points: points per camera before downsampling (0 for a blocked camera).
    camera_ok: per camera, False while it is blocked (fault injection) or gives no point.
    camera_positions: (K, 3) calibrated camera positions in world (for normal orientation).
    frame: index of the frame (0, 1, ...); -1 before the first frame.
    wall_time: wall-clock seconds spent rendering and building the cloud (diagnostic only);
    render_wall_time: the rendering part of it; cpu_time, render_cpu_time: the same in CPU
    seconds of this process (all threads; insensitive to other processes on the machine).
    camera_points_C: per camera, at most the network's refine_points of its points in its own
    frame (every camera that rendered, also those kept out of the merge), for the online
    refinement of the extrinsics (hrc_drake/vision/extrinsic_refinement.py); empty when not asked.
    reference_poses: (R, 4, 4) world poses at capture of the frames of the known moving geometry
    (the arm), for the same refinement.
    """

    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    t_capture: float = float("-inf")
    camera_points: list[int] = field(default_factory=list)
    camera_ok: list[bool] = field(default_factory=list)
    camera_positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    frame: int = -1
    wall_time: float = 0.0
    render_wall_time: float = 0.0
    cpu_time: float = 0.0
    render_cpu_time: float = 0.0
    camera_points_C: list = field(default_factory=list)
    reference_poses: np.ndarray = field(default_factory=lambda: np.zeros((0, 4, 4)))

    @property
    def num_points(self) -> int:
        return int(len(self.points))


class CameraProjector:
    """Back-projection of one camera's depth images into the work volume, precomputed.

    For the calibrated pose, every pixel ray p(z) = p_WC + z · r_W (z = depth, r_W = R_WC ray_C
    with unit z in C) meets the work box for z in an interval [z_in, z_out] (slab test), computed
    once. A pixel's point is inside the box exactly when its depth is in that interval
    intersected with the sensor range, so a frame only compares depths against two stored
    bounds and back-projects the pixels that pass; rays that miss the box are never looked at.

    Args:
        intr: intrinsics (valid range [z_min, z_max] applied here).
        X_WC: 4×4 calibrated camera pose used for back-projection.
        box_lo, box_hi: work volume corners in world (±inf allowed: no crop on that axis).
        stride: use every stride-th pixel in u and v.
    """

    def __init__(self, intr: PinholeIntrinsics, X_WC: np.ndarray, box_lo: np.ndarray, box_hi: np.ndarray,
                 stride: int = 1) -> None:
        self.intr = intr
        self.X_WC = np.asarray(X_WC, float)
        self.lo = np.asarray(box_lo, float)
        self.hi = np.asarray(box_hi, float)
        self.origin = self.X_WC[:3, 3].copy()
        H, W = intr.height, intr.width
        lattice = np.zeros((H, W), bool)
        lattice[::stride, ::stride] = True  # stride lattice anchored at pixel (0, 0)
        pix = np.flatnonzero(lattice)
        rays = intr.rays.reshape(-1, 3)[pix] @ self.X_WC[:3, :3].T
        z_in = np.full(len(pix), intr.z_min)
        z_out = np.full(len(pix), intr.z_max)
        with np.errstate(divide="ignore", invalid="ignore"):
            for ax in range(3):
                r = rays[:, ax]
                o = self.origin[ax]
                t1 = (self.lo[ax] - o) / r
                t2 = (self.hi[ax] - o) / r
                tmin = np.where(r != 0, np.minimum(t1, t2), np.where((o >= self.lo[ax]) & (o <= self.hi[ax]), -np.inf, np.inf))
                tmax = np.where(r != 0, np.maximum(t1, t2), np.where((o >= self.lo[ax]) & (o <= self.hi[ax]), np.inf, -np.inf))
                z_in = np.maximum(z_in, np.nan_to_num(tmin, nan=-np.inf))
                z_out = np.minimum(z_out, np.nan_to_num(tmax, nan=np.inf))
        hit = z_in <= z_out
        self.pixels = pix[hit]
        self.rays_W = rays[hit]
        self.z_in = z_in[hit].astype(np.float32)
        self.z_out = z_out[hit].astype(np.float32)

    @property
    def num_pixels(self) -> int:
        """Pixels whose ray crosses the work box (the most points a frame can give)."""
        return len(self.pixels)

    def points(self, depth: np.ndarray, noise: DepthNoiseConfig | None, rng: np.random.Generator | None,
               mask: np.ndarray | None = None) -> np.ndarray:
        """World points (M, 3) of `depth` (H, W) inside the work box, with depth noise applied.

        `mask`: optional (H, W) bool of pixels that give no depth (occlusion fault injection).
        The crop uses the true depth; the noise is then applied along each kept pixel's ray.
        """
        from hrc_drake.vision.kernels import backproject, crop_indices

        flat = np.ascontiguousarray(depth).reshape(-1)
        use_mask = mask is not None
        m = np.ascontiguousarray(mask).reshape(-1) if use_mask else np.zeros(1, bool)
        # depth in [z_in, z_out] (false for inf, nan and 0 = "too close"), not masked
        k = crop_indices(flat, self.pixels, self.z_in, self.z_out, m, use_mask)
        if len(k) == 0:
            return np.zeros((0, 3))
        pix = self.pixels[k]
        z = flat[pix].astype(np.float64)
        if noise is not None and noise.enabled and rng is not None:
            keep, z = apply_depth_noise(z, pix, depth, noise, rng)
            k, z = k[keep], z[keep]
        return backproject(self.rays_W, k, z, self.origin)


def depth_to_world_points(depth: np.ndarray, intr: PinholeIntrinsics, X_WC: np.ndarray,
                          box_lo: np.ndarray, box_hi: np.ndarray, noise: DepthNoiseConfig | None,
                          rng: np.random.Generator | None, stride: int = 1,
                          mask: np.ndarray | None = None) -> np.ndarray:
    """One-off `CameraProjector(intr, X_WC, box_lo, box_hi, stride).points(depth, noise, rng, mask)`."""
    return CameraProjector(intr, X_WC, box_lo, box_hi, stride).points(depth, noise, rng, mask)


def voxel_downsample(points: np.ndarray, voxel: float) -> np.ndarray:
    """Centroid per occupied voxel (open3d `voxel_down_sample`); voxel <= 0 returns the input.

    Kept on open3d (~2 ms for a sanding-cell frame) although a compiled hash-table version
    gave the same centroids in ~0.4 ms: its points came in another order, and global
    registration (RANSAC over the cloud, hrc_drake/vision/global_registration.py) depends on
    the order of its input, so the sanding-boundary cell then re-acquired the door 180° turned
    (a symmetric fit with 95 % fitness)."""
    if voxel <= 0 or len(points) == 0:
        return np.asarray(points, float)
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, float)))
    return np.asarray(pcd.voxel_down_sample(voxel).points)


def merge_cloud(images: list[tuple[np.ndarray | None, np.ndarray | None]], projectors: list[CameraProjector],
                noise: DepthNoiseConfig, frame: int, voxel: float, excluded: list[bool] | None = None,
                keep_points: int = 0, corrections: list[np.ndarray | None] | None = None
                ) -> tuple[np.ndarray, list[int], list[bool]] | tuple:
    """Merged, voxel-downsampled world cloud of one frame from (depth or None if blocked, mask)
    per camera; returns (points, points per camera, camera ok). excluded: cameras whose points
    are not merged (they count as not ok). keep_points > 0: also returns, per camera, at most
    that many of its points (evenly strided) in its own frame (empty for a blocked camera).
    corrections: per camera a 4×4 applied to its world points after the projector (a belief of
    its pose other than the projector's; None = none)."""
    pts, counts, ok, own = [], [], [], []
    for i, (depth, mask) in enumerate(images):
        if depth is None:
            counts.append(0)
            ok.append(False)
            own.append(np.zeros((0, 3)))
            continue
        p = projectors[i].points(depth, noise, frame_rng(noise.seed, i, frame), mask)
        if keep_points > 0:
            q = p if len(p) <= keep_points else p[::int(np.ceil(len(p) / keep_points))]
            X = projectors[i].X_WC
            own.append((q - X[:3, 3]) @ X[:3, :3])
        D = corrections[i] if corrections is not None else None
        if D is not None and len(p):
            p = p @ D[:3, :3].T + D[:3, 3]
        if excluded is not None and excluded[i]:
            counts.append(len(p))
            ok.append(False)
            continue
        pts.append(p)
        counts.append(len(p))
        ok.append(len(p) > 0)
    P = voxel_downsample(np.vstack(pts), voxel) if pts else np.zeros((0, 3))
    if keep_points > 0:
        return P, counts, ok, own
    return P, counts, ok
