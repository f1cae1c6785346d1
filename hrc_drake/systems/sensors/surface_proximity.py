"""SurfaceProximity: the vision data {d, n} of 000 Fig. 2 from a workpiece pose and its mesh.

000 §3.1: "d represents the length of the vector from the robot tool to the nearest point of the
workpiece, whereas n denotes the unit vector of the mentioned vector (note that n is normal to the
workpiece surface as long as it is smooth at the nearest point to the tool)". Here:

    p_O = X_WO⁻¹ p_W                                (tool point in the workpiece frame O)
    c_O = closest point of the mesh to p_O           (open3d RaycastingScene.compute_closest_points)
    d   = |c_O − p_O|,   n_W = R_WO (c_O − p_O) / d  (unit vector from the tool towards the surface)

If the tool point is inside the (closed) workpiece mesh, d is reported negative (−|c_O − p_O|)
and n_W still points from the tool into the material, i.e. n_W = −R_WO (c_O − p_O)/|c_O − p_O|,
so that n keeps the meaning "direction the tool z axis must point to" (000 Level 2) and the
approach constraint φ_d = ε_d − d − K_d1 ḋ (000 Eq. 10) is strongly active. Inside/outside is
decided by the outward normal of the nearest triangle. When |c_O − p_O| < 1e-9 m, n_W is the
inward triangle normal. By default n_W is the inward surface normal interpolated at the nearest
point ("smooth" mode, see MeshProximityQuery): on a faceted mesh the exact direction (c_O − p_O)
jumps between facets, which 000 does not have (its n comes from a smooth CAD model); the two agree
to the faceting angle (≈0.3° on the door panel).

Inputs:  "X_WO" (abstract RigidTransform: pose of the workpiece frame O in world, from the plant
         in ground-truth mode or from the pose estimator), "tool_p_W" (3, tool point in world).
Outputs: "d" (1, m), "n_W" (3), "valid" (1: 1.0 when inputs and result are finite), and
         "closest_p_W" (3, nearest surface point in world). Non-finite inputs give d = NaN,
         n_W = NaN, valid = 0: the levels then hold (COMMON.md robustness rule).

All outputs are direct feedthrough of the inputs and are evaluated on demand; in the sanding cell
only systems running at the controller period T_s (and loggers at T_s) read them, so the query
runs at most once per controller tick (Drake caches the output per context).
"""

from __future__ import annotations

import math

import numpy as np
import open3d as o3d
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context, LeafSystem, ValueProducer


def corner_normals(vertices: np.ndarray, triangles: np.ndarray,
                   crease_angle: float = np.radians(30.0)) -> np.ndarray:
    """Smoothed outward normals at each triangle corner, (T, 3, 3).

    The normal at corner (t, k) is the area-weighted mean of the normals of the faces around
    vertex triangles[t, k] that are within `crease_angle` of face t (smoothing groups), so that
    sharp feature edges (the turned-down rim, the window edge) keep separate normals on each side
    while the skin's curvature and gentle features (the 7° crease) are interpolated.
    """
    v = np.asarray(vertices, float)
    t = np.asarray(triangles, np.int64)
    cr = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])  # 2·area·normal
    area2 = np.linalg.norm(cr, axis=1)
    fn = cr / np.maximum(area2, 1e-300)[:, None]
    nv = len(v)
    # Vertex -> incident faces, padded table (V, max_valence).
    corner_v = t.reshape(-1)
    corner_f = np.repeat(np.arange(len(t)), 3)
    order = np.argsort(corner_v, kind="stable")
    cv, cf = corner_v[order], corner_f[order]
    counts = np.bincount(cv, minlength=nv)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    maxdeg = int(counts.max())
    table = -np.ones((nv, maxdeg), np.int64)
    rank = np.arange(len(cv)) - starts[cv]
    table[cv, rank] = cf
    inc = table[t]  # (T, 3, maxdeg) faces around each corner's vertex
    valid = inc >= 0
    inc_safe = np.where(valid, inc, 0)
    nn = fn[inc_safe]  # (T, 3, maxdeg, 3)
    dots = np.einsum("tkmj,tj->tkm", nn, fn)
    w = np.where(valid & (dots >= np.cos(crease_angle)), area2[inc_safe], 0.0)
    acc = np.einsum("tkm,tkmj->tkj", w, nn)
    norm = np.linalg.norm(acc, axis=2, keepdims=True)
    out = np.where(norm > 1e-300, acc / np.maximum(norm, 1e-300), fn[:, None, :])
    return out


class MeshProximityQuery:
    """Nearest-point queries on a fixed triangle mesh given in its own frame O (open3d).

    normal_mode "smooth" (default): n is the inward normal interpolated (barycentric, corner
    normals of `corner_normals`) at the nearest point. "geometric": n = ±(c − p)/|c − p| exactly.
    For a tool point above the interior of a facet both agree up to the faceting of the mesh
    (spacing / radius ≈ 0.3° for the door panel); the smooth normal avoids the step changes of n
    between facets, which the backward differences of 000 Table 1 lines 8-9 would turn into
    acceleration spikes in Level 2. d is the exact distance to the mesh in both modes.
    """

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, normal_mode: str = "smooth") -> None:
        if normal_mode not in ("smooth", "geometric"):
            raise ValueError(f"normal_mode must be 'smooth' or 'geometric' (got {normal_mode!r})")
        self.normal_mode = normal_mode
        mesh = o3d.t.geometry.TriangleMesh()
        mesh.vertex.positions = o3d.core.Tensor(np.asarray(vertices, np.float32))
        mesh.triangle.indices = o3d.core.Tensor(np.asarray(triangles, np.int32))
        self._scene = o3d.t.geometry.RaycastingScene()
        self._scene.add_triangles(mesh)
        self._v = np.asarray(vertices, float)
        self._t = np.asarray(triangles, np.int64)
        nrm = np.cross(self._v[self._t[:, 1]] - self._v[self._t[:, 0]],
                       self._v[self._t[:, 2]] - self._v[self._t[:, 0]])
        self._tri_normals = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
        self._corner_normals = corner_normals(self._v, self._t) if normal_mode == "smooth" else None

    def query(self, p_O: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For points p_O (k, 3) in O: signed distances (k,) (negative inside), unit vectors
        n_O (k, 3) from the points towards the surface (into the material when inside), and the
        closest points c_O (k, 3)."""
        p = np.atleast_2d(np.asarray(p_O, float))
        res = self._scene.compute_closest_points(o3d.core.Tensor(p.astype(np.float32)), nthreads=1)
        if p.shape[0] == 1:
            return self._one(p[0], res)
        tri = res["primitive_ids"].numpy().astype(np.int64)
        # open3d works in float32: ~6e-8 m resolution at the panel's size (|p_O| < 1.5 m).
        c = res["points"].numpy().astype(float)
        n_tri = self._tri_normals[tri]
        delta = c - p
        dist = np.linalg.norm(delta, axis=1)
        inside = np.einsum("ij,ij->i", -delta, n_tri) < 0.0  # p behind the nearest face
        d = np.where(inside, -dist, dist)
        if self._corner_normals is not None:
            uv = res["primitive_uvs"].numpy().astype(float)
            bary = np.clip(np.stack([1.0 - uv[:, 0] - uv[:, 1], uv[:, 0], uv[:, 1]], axis=1), 0.0, 1.0)
            bary /= bary.sum(axis=1, keepdims=True)
            ns = np.einsum("ik,ikj->ij", bary, self._corner_normals[tri])
            u = -ns / np.maximum(np.linalg.norm(ns, axis=1, keepdims=True), 1e-300)
        else:
            safe = dist > 1e-9
            u = np.where(safe[:, None], delta / np.where(safe, dist, 1.0)[:, None], -n_tri)
            u = np.where(inside[:, None] & safe[:, None], -u, u)
        return d, u, c


    def _one(self, p: np.ndarray, res) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`query` for one point (the controller's tool point at every tick) in scalar
        arithmetic: the same formulas without the vectorized path's small-array overheads."""
        tri = int(res["primitive_ids"].numpy()[0])
        c = res["points"].numpy()[0].astype(float)
        dx, dy, dz = c[0] - p[0], c[1] - p[1], c[2] - p[2]
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        nx, ny, nz = self._tri_normals[tri]
        inside = -(dx * nx + dy * ny + dz * nz) < 0.0
        d = -dist if inside else dist
        if self._corner_normals is not None:
            u1, u2 = (float(v) for v in res["primitive_uvs"].numpy()[0])
            b = [min(max(1.0 - u1 - u2, 0.0), 1.0), min(max(u1, 0.0), 1.0), min(max(u2, 0.0), 1.0)]
            total = b[0] + b[1] + b[2]
            cn = self._corner_normals[tri]
            ns = (b[0] / total) * cn[0] + (b[1] / total) * cn[1] + (b[2] / total) * cn[2]
            u = -ns / max(math.sqrt(float(ns @ ns)), 1e-300)
        elif dist > 1e-9:
            u = np.array([dx, dy, dz]) / dist
            if inside:
                u = -u
        else:
            u = -self._tri_normals[tri]
        return np.array([d]), u[None, :], c[None, :]


class SurfaceProximity(LeafSystem):
    """d and n_W of 000 Fig. 2 from "X_WO", "tool_p_W" and the workpiece mesh (see module doc).

    Args:
        vertices, triangles: the workpiece mesh in its frame O (e.g. DoorPanelMesh fields).
        normal_mode: "smooth" (interpolated normal at the nearest point, default) or
            "geometric" (n = (c − p)/|c − p| exactly); see MeshProximityQuery.
    """

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, normal_mode: str = "smooth") -> None:
        super().__init__()
        self._query = MeshProximityQuery(vertices, triangles, normal_mode)
        self._X_port = self.DeclareAbstractInputPort("X_WO", AbstractValue.Make(RigidTransform()))
        self._p_port = self.DeclareVectorInputPort("tool_p_W", 3)
        self._cache = self.DeclareCacheEntry(
            "proximity",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(10)), calc=self._calc_cache),
            prerequisites_of_calc={self.input_port_ticket(self._X_port.get_index()),
                                   self.input_port_ticket(self._p_port.get_index())})
        self.DeclareVectorOutputPort("d", 1, lambda c, o: o.SetFromVector(self._get(c)[0:1]),
                                     prerequisites_of_calc={self._cache.ticket()})
        self.DeclareVectorOutputPort("n_W", 3, lambda c, o: o.SetFromVector(self._get(c)[1:4]),
                                     prerequisites_of_calc={self._cache.ticket()})
        self.DeclareVectorOutputPort("valid", 1, lambda c, o: o.SetFromVector(self._get(c)[4:5]),
                                     prerequisites_of_calc={self._cache.ticket()})
        self.DeclareVectorOutputPort("closest_p_W", 3, lambda c, o: o.SetFromVector(self._get(c)[5:8]),
                                     prerequisites_of_calc={self._cache.ticket()})

    def _get(self, context: Context) -> np.ndarray:
        return self._cache.Eval(context)

    def _calc_cache(self, context: Context, out) -> None:
        X_WO: RigidTransform = self._X_port.Eval(context)
        p_W = self._p_port.Eval(context)
        res = np.full(10, np.nan)
        res[4] = 0.0
        M = X_WO.GetAsMatrix4()
        # one reduction each: a NaN / inf anywhere makes the sum non-finite
        if math.isfinite(float(M.sum())) and math.isfinite(float(p_W.sum())):
            R_WO, p_WO = M[:3, :3], M[:3, 3]
            p_O = R_WO.T @ (p_W - p_WO)
            d, u_O, c_O = self._query.query(p_O[None, :])
            res[0] = d[0]
            res[1:4] = R_WO @ u_O[0]
            res[4] = 1.0
            res[5:8] = R_WO @ c_O[0] + p_WO
            if not math.isfinite(float(res[:8].sum())):
                res[:8] = np.nan
                res[4] = 0.0
        out.set_value(res)

    def query_world(self, X_WO: RigidTransform, p_W: np.ndarray) -> tuple[float, np.ndarray]:
        """Convenience (outside a diagram): (d, n_W) for one tool point."""
        p_O = X_WO.inverse().multiply(np.asarray(p_W, float))
        d, u_O, _ = self._query.query(p_O[None, :])
        return float(d[0]), X_WO.rotation().matrix() @ u_O[0]
