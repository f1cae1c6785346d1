"""The workpiece model used for registration: visible surface, closest-point grid, features.

000 §2.1 registers the camera point cloud against "the virtual model of the workpiece" with ICP;
the workpiece is "rigid and known a priori" (000 §1.3.2), but no previous scan is taken. So the
model is built from the workpiece mesh alone:

- the *visible surface*: the triangles that some camera of the network can see when the
  workpiece is at its nominal pose (a closed panel also has an inner side and hidden walls; a
  scene point matched to a hidden face, e.g. the inner panel 5 cm behind the skin, would bias a
  point-to-plane fit, so hidden faces are left out of the model);
- a *closest-point grid*: for every cell of a regular grid around the visible surface (spacing
  `grid_spacing`, out to `grid_margin`), the closest point of the visible surface to the cell
  centre and the normal of its triangle, computed once with open3d's RaycastingScene. ICP then
  finds a correspondence with one array lookup per scene point instead of a k-d tree query per
  point and iteration (the distance-transform idea of Fitzgibbon, "Robust registration of 2D and
  3D point sets", 2003). The lookup returns the closest point of the cell centre, at most
  √3/2·grid_spacing from the query; the point-to-plane residual uses that point's tangent plane,
  whose offset error is second order (curvature × spacing²) on smooth skin;
- a *model cloud* sampled on the visible surface (points + triangle normals), and at
  `global_voxel` its FPFH features for global registration (FPFH + RANSAC).

All quantities are in the workpiece frame O. Building takes ~1 s for the door panel; results are
cached per (mesh, view points, parameters) in this process, the last few (the model is immutable).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from hrc_drake.bounded_cache import BoundedCache


@dataclass(frozen=True)
class ModelParams:
    """Resolution of the registration model (none given by 000; chosen, in metres).

    grid_spacing: closest-point grid cell size (5 mm: half the 1 cm scene voxel).
    grid_margin: the grid extends this far from the visible surface; scene points farther from
        the model (in O, at the current pose guess) get no correspondence.
    sample_spacing: spacing of the model cloud (open3d ICP backend, visibility statistics).
    global_voxel: voxel of the clouds used by FPFH + RANSAC global registration.
    min_facing_cos: a face is visible from a camera when cos(normal, direction to the camera)
        exceeds this (grazing faces return no Kinect depth anyway).
    """

    grid_spacing: float = 0.005
    grid_margin: float = 0.03
    sample_spacing: float = 0.005
    global_voxel: float = 0.02
    min_facing_cos: float = 0.05


def sample_triangles(vertices: np.ndarray, triangles: np.ndarray, n: int, seed: int = 0
                     ) -> tuple[np.ndarray, np.ndarray]:
    """n points uniformly by area on the triangles (deterministic for a seed), with face normals."""
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    cr = np.cross(b - a, c - a)
    area = np.linalg.norm(cr, axis=1)
    keep = area > 0
    rng = np.random.default_rng(seed)
    ti = rng.choice(np.flatnonzero(keep), size=n, p=area[keep] / area[keep].sum())
    r1 = np.sqrt(rng.random(n))
    r2 = rng.random(n)
    pts = ((1 - r1)[:, None] * a[ti] + (r1 * (1 - r2))[:, None] * b[ti] + (r1 * r2)[:, None] * c[ti])
    return pts, cr[ti] / area[ti, None]


def _raycasting_scene(vertices: np.ndarray, triangles: np.ndarray):
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    mesh = o3d.t.geometry.TriangleMesh()
    mesh.vertex.positions = o3d.core.Tensor(vertices.astype(np.float32))
    mesh.triangle.indices = o3d.core.Tensor(triangles.astype(np.int32))
    scene.add_triangles(mesh)
    return scene


def visible_triangles(vertices: np.ndarray, triangles: np.ndarray, view_points: np.ndarray,
                      min_facing_cos: float = 0.05, tol: float = 1e-3) -> np.ndarray:
    """Boolean mask of the triangles seen (unoccluded, front-facing) from any of `view_points`.

    A triangle is seen when one of four probe points (its centroid and three points 80 % of the
    way to its vertices) is the first hit of the ray from the view point and the face turns
    towards the view point.
    """
    import open3d as o3d

    scene = _raycasting_scene(vertices, triangles)
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    g = (a + b + c) / 3.0
    cr = np.cross(b - a, c - a)
    nrm = cr / np.maximum(np.linalg.norm(cr, axis=1, keepdims=True), 1e-300)
    probes = [g] + [g + 0.8 * (v - g) for v in (a, b, c)]
    seen = np.zeros(len(triangles), bool)
    for vp in np.atleast_2d(view_points):
        for p in probes:
            d = p - vp
            dist = np.linalg.norm(d, axis=1)
            d = d / dist[:, None]
            facing = -(nrm * d).sum(axis=1) > min_facing_cos
            rays = np.hstack([np.broadcast_to(vp, d.shape), d]).astype(np.float32)
            t = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
            seen |= facing & (np.abs(t - dist) < tol + 1e-4 * dist)
    return seen


class ClosestPointGrid:
    """Closest point and normal of a triangle surface for every cell of a regular grid.

    Cells farther than `margin` from the surface are not stored (lookup reports no match).
    """

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, spacing: float, margin: float):
        self.spacing = float(spacing)
        self.margin = float(margin)
        lo = vertices[np.unique(triangles)].min(axis=0) - margin
        hi = vertices[np.unique(triangles)].max(axis=0) + margin
        self.origin = lo
        self.shape = tuple(int(k) for k in np.ceil((hi - lo) / spacing).astype(int))
        scene = _raycasting_scene(vertices, triangles)
        import open3d as o3d

        def closest(q: np.ndarray):
            ans = scene.compute_closest_points(o3d.core.Tensor(q.astype(np.float32)))
            return ans["points"].numpy().astype(np.float64), ans["primitive_normals"].numpy().astype(np.float64)

        # Coarse pass (4× spacing) to skip the cells that are far from the surface.
        k = 4
        cshape = tuple(int(np.ceil(s / k)) for s in self.shape)
        ci = np.stack(np.meshgrid(*[np.arange(s) for s in cshape], indexing="ij"), -1).reshape(-1, 3)
        cc = lo + (ci + 0.5) * spacing * k
        cp, _ = closest(cc)
        cdist = np.linalg.norm(cp - cc, axis=1).reshape(cshape)
        near_coarse = cdist <= margin + 0.5 * np.sqrt(3) * spacing * k
        fi = np.stack(np.meshgrid(*[np.arange(s) for s in self.shape], indexing="ij"), -1).reshape(-1, 3)
        fi = fi[near_coarse[fi[:, 0] // k, fi[:, 1] // k, fi[:, 2] // k]]
        fc = lo + (fi + 0.5) * spacing
        pts, nrm = closest(fc)
        dist = np.linalg.norm(pts - fc, axis=1)
        keep = dist <= margin + 0.5 * np.sqrt(3) * spacing
        fi, pts, nrm = fi[keep], pts[keep], nrm[keep]
        nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        # Stored with one empty cell of padding on every side, so that a query is clipped into
        # the padded box and anything outside the grid lands on an empty cell (no branch).
        self._padded_shape = tuple(s + 2 for s in self.shape)
        index = -np.ones(self._padded_shape, np.int32)
        index[fi[:, 0] + 1, fi[:, 1] + 1, fi[:, 2] + 1] = np.arange(len(fi), dtype=np.int32)
        self._flat = index.reshape(-1)
        self._data = np.hstack([pts, nrm])  # (M, 6): closest point, normal
        self._strides = np.array([self._padded_shape[1] * self._padded_shape[2], self._padded_shape[2], 1],
                                 np.int64)
        self._max_ijk = np.array(self._padded_shape, float) - 1.0
        self._origin_padded = lo - spacing

    @property
    def num_cells(self) -> int:
        return len(self._data)

    @property
    def points(self) -> np.ndarray:
        return self._data[:, :3]

    @property
    def normals(self) -> np.ndarray:
        return self._data[:, 3:]

    @property
    def upper(self) -> np.ndarray:
        """Upper corner of the grid box (the lower corner is `origin`)."""
        return self.origin + np.array(self.shape) * self.spacing

    def lookup(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(closest points (N,3), normals (N,3), matched (N,) bool) for query points q in O."""
        f = (q - self._origin_padded) * (1.0 / self.spacing)
        np.clip(f, 0.0, self._max_ijk, out=f)
        ijk = f.astype(np.int64)
        idx = np.take(self._flat, ijk @ self._strides)
        ok = idx >= 0
        d = np.take(self._data, np.where(ok, idx, 0), axis=0)
        return d[:, :3], d[:, 3:], ok


class WorkpieceModel:
    """Registration model of one rigid workpiece (see module docstring).

    Args:
        vertices, triangles: the workpiece mesh in O (outward-oriented triangles).
        view_points_O: (K, 3) camera positions in O at the nominal workpiece pose, used to keep
            the visible surface; None keeps every triangle.
        params: resolutions.
    """

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray,
                 view_points_O: np.ndarray | None = None, params: ModelParams = ModelParams()):
        import open3d as o3d

        self.params = params
        self.vertices = np.asarray(vertices, float)
        self.triangles = np.asarray(triangles, np.int64)
        if view_points_O is None:
            self.visible = np.ones(len(self.triangles), bool)
        else:
            self.visible = visible_triangles(self.vertices, self.triangles, np.asarray(view_points_O, float),
                                             params.min_facing_cos)
        if not self.visible.any():
            raise ValueError("no triangle of the workpiece mesh is visible from the cameras at the nominal pose")
        tri = self.triangles[self.visible]
        self.visible_triangles = tri
        a, b, c = (self.vertices[tri[:, k]] for k in range(3))
        self.visible_area = float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())
        self.grid = ClosestPointGrid(self.vertices, tri, params.grid_spacing, params.grid_margin)

        n = int(np.ceil(2.0 * self.visible_area / params.sample_spacing ** 2))
        pts, nrm = sample_triangles(self.vertices, tri, n, seed=0)
        pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
        pcd.normals = o3d.utility.Vector3dVector(nrm)
        self.cloud = pcd.voxel_down_sample(params.sample_spacing)
        self.cloud.normalize_normals()
        self.cloud_global = pcd.voxel_down_sample(params.global_voxel)
        self.cloud_global.normalize_normals()
        self.fpfh_global = o3d.pipelines.registration.compute_fpfh_feature(
            self.cloud_global,
            o3d.geometry.KDTreeSearchParamHybrid(radius=5.0 * params.global_voxel, max_nn=100))
        lo = self.vertices[np.unique(tri)].min(axis=0)
        hi = self.vertices[np.unique(tri)].max(axis=0)
        self.aabb = (lo, hi)
        self.centroid = np.asarray(self.cloud.points).mean(axis=0)
        self.extent = float(np.linalg.norm(hi - lo))

    @property
    def points(self) -> np.ndarray:
        return np.asarray(self.cloud.points)

    @property
    def normals(self) -> np.ndarray:
        return np.asarray(self.cloud.normals)


#: a few models per process (hrc_drake/bounded_cache.py: a campaign's trials each have their own
#: camera view points)
_CACHE: BoundedCache[WorkpieceModel] = BoundedCache(4)


def cached_model(vertices: np.ndarray, triangles: np.ndarray, view_points_O: np.ndarray | None,
                 params: ModelParams = ModelParams()) -> WorkpieceModel:
    """`WorkpieceModel(...)`, built once per (mesh, view points rounded to 1 mm, params), the last
    few kept."""
    h = hashlib.sha1()
    h.update(np.ascontiguousarray(vertices, np.float64).tobytes())
    h.update(np.ascontiguousarray(triangles, np.int64).tobytes())
    if view_points_O is not None:
        h.update(np.round(np.asarray(view_points_O, float), 3).tobytes())
    h.update(repr(params).encode())
    key = h.hexdigest()
    return _CACHE.get_or_build(key, lambda: WorkpieceModel(vertices, triangles, view_points_O, params))
