"""A car-door-like panel as a closed triangle mesh (the workpiece of 000 §5.1, "a car door").

The paper's workpiece is a real car door, located by a camera network with ICP (000 §2.1, §5.1).
No geometry is given, so this module builds a door-like panel with the features that make a
point-to-plane ICP well conditioned in all six degrees of freedom and that make the surface
treatment non-trivial:

- a skin curved in both directions (radius ``R_x`` along the door length, ``R_y`` along its
  height, crowned outwards),
- a character (crease) line along x: a slope discontinuity of the skin at ``y = crease_y``,
- a window opening through the panel (a rectangular hole in the upper part),
- a handle recess (an elliptical pocket of depth ``pocket_depth`` below the window),
- a flanged rim: the skin is turned down by ``thickness`` all round the outer edge and round the
  window opening (the side walls of the shell), closed by an inner panel that follows the skin
  at the same offset, so that the mesh is a closed, consistently oriented solid (needed for a
  rigid hydroelastic geometry and for signed inside/outside tests).

Workpiece frame O (the frame of the pose "X_WO" every controller system reads; the boundary
superellipsoid of 000 Eq. 13 is expressed in it, 000 footnote 3):
    origin: the point of the outer skin above the planform centre (x = y = 0), i.e. the crown
            of the skin (the pocket and the crease are away from it);
    z axis: the outward skin normal at the origin (the side the tool works from);
    x axis: along the door length (front -> rear), tangent to the skin at the origin;
    y axis: along the door height (bottom -> window), y = z × x.
All of the panel lies at z <= 0 in O (the crown is the highest point of the skin).

Units: metres. Pure numpy; ``to_open3d`` builds an ``open3d.geometry.TriangleMesh`` on demand.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class DoorPanelParams:
    """Shape parameters of the door panel (none are given by 000; all chosen here, in metres).

    length, height: planform extent along O's x and y (a front door skin is ~1.0 x 0.8 m).
    R_x, R_y: radii of curvature of the skin along x and along y (outward crown).
    crease_y: y of the character line; crease_slope: extra downward slope (dz/dy, unitless) of
        the skin below the line (a kink of atan(crease_slope) ≈ 6.8° for 0.12).
    window: (x_min, x_max, y_min, y_max) of the window opening, on grid lines.
    pocket_center, pocket_axes, pocket_depth, pocket_blend: the handle recess (elliptical, depth
        below the skin, width of the smooth wall).
    thickness: depth of the turned-down rim / offset of the inner panel.
    spacing: mesh grid spacing (all feature lines lie on grid lines).
    """

    length: float = 1.0
    height: float = 0.8
    R_x: float = 4.0
    R_y: float = 1.8
    crease_y: float = -0.08
    crease_slope: float = 0.12
    window: tuple[float, float, float, float] = (-0.40, 0.36, 0.14, 0.34)
    pocket_center: tuple[float, float] = (0.28, 0.06)
    pocket_axes: tuple[float, float] = (0.09, 0.035)
    pocket_depth: float = 0.018
    pocket_blend: float = 0.02
    thickness: float = 0.05
    spacing: float = 0.01


@dataclass
class DoorPanelMesh:
    """A closed triangle mesh in the workpiece frame O (see module docstring).

    vertices: (V, 3) float64, metres, in O.
    triangles: (T, 3) int64, counter-clockwise seen from outside (outward normals).
    params: the shape parameters used.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    params: DoorPanelParams = field(default_factory=DoorPanelParams)

    # ---------------------------------------------------------------- queries
    def skin_height(self, x: np.ndarray, y: np.ndarray, with_pocket: bool = True) -> np.ndarray:
        """z of the outer skin above planform point (x, y) in O (ignores the window hole)."""
        return skin_height(self.params, np.asarray(x, float), np.asarray(y, float), with_pocket)

    def skin_point(self, x: float, y: float) -> np.ndarray:
        """The point [x, y, z_skin(x, y)] of the outer skin, in O."""
        return np.array([x, y, float(self.skin_height(np.array(x), np.array(y)))])

    def skin_normal(self, x: float, y: float, h: float = 1e-4) -> np.ndarray:
        """Outward unit normal of the skin at planform (x, y), by central differences (in O)."""
        zx = (self.skin_height(np.array(x + h), np.array(y)) - self.skin_height(np.array(x - h), np.array(y))) / (2 * h)
        zy = (self.skin_height(np.array(x), np.array(y + h)) - self.skin_height(np.array(x), np.array(y - h))) / (2 * h)
        n = np.array([-float(zx), -float(zy), 1.0])
        return n / np.linalg.norm(n)

    def in_window(self, x: float, y: float) -> bool:
        x0, x1, y0, y1 = self.params.window
        return x0 < x < x1 and y0 < y < y1

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    def to_open3d(self):
        """open3d.geometry.TriangleMesh of this mesh (with vertex normals)."""
        import open3d as o3d

        m = o3d.geometry.TriangleMesh(
            o3d.utility.Vector3dVector(self.vertices),
            o3d.utility.Vector3iVector(self.triangles.astype(np.int32)))
        m.compute_vertex_normals()
        return m

    def to_tensor_open3d(self):
        """open3d.t.geometry.TriangleMesh (float32), e.g. for RaycastingScene."""
        import open3d as o3d

        return o3d.t.geometry.TriangleMesh.from_legacy(self.to_open3d())

    def face_normals(self) -> np.ndarray:
        """(T, 3) outward unit normal of each triangle."""
        v, t = self.vertices, self.triangles
        cr = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
        return cr / np.maximum(np.linalg.norm(cr, axis=1, keepdims=True), 1e-300)

    def write_obj(self, path: str | Path) -> Path:
        """Write a Wavefront OBJ (vertices in O, metres; faces 1-based, outward).

        Each face carries its own normal (``vn`` lines, ``f a//k b//k c//k``: flat shading, so the
        rim, crease and pocket edges stay sharp): Drake's VTK render engine (the depth cameras)
        refuses an OBJ without normals; the proximity (hydroelastic) reader uses the positions."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        lines = ["# car-door-like panel, hrc_drake.workpieces.door_panel; frame O, metres",
                 f"# {len(self.vertices)} vertices, {len(self.triangles)} triangles, closed, outward normals",
                 "o door_panel"]
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in self.vertices]
        lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in self.face_normals()]
        lines += [f"f {a + 1}//{k + 1} {b + 1}//{k + 1} {c + 1}//{k + 1}"
                  for k, (a, b, c) in enumerate(self.triangles)]
        path.write_text("\n".join(lines) + "\n")
        return path


def skin_height(p: DoorPanelParams, x: np.ndarray, y: np.ndarray, with_pocket: bool = True) -> np.ndarray:
    """Outer-skin height z(x, y) in O: double crown + crease kink (+ handle pocket)."""
    z = -(x ** 2) / (2.0 * p.R_x) - (y ** 2) / (2.0 * p.R_y)
    z = z - p.crease_slope * np.maximum(0.0, p.crease_y - y)
    if with_pocket:
        cx, cy = p.pocket_center
        ax, ay = p.pocket_axes
        r = np.sqrt(((x - cx) / ax) ** 2 + ((y - cy) / ay) ** 2)  # 1 on the pocket edge
        # Smooth wall: full depth inside r <= 1 - blend/ax, zero outside r >= 1 (smoothstep).
        r_in = 1.0 - p.pocket_blend / min(ax, ay)
        s = np.clip((1.0 - r) / (1.0 - r_in), 0.0, 1.0)
        s = s * s * (3.0 - 2.0 * s)
        z = z - p.pocket_depth * s
    return z


def build_door_panel(params: DoorPanelParams | None = None) -> DoorPanelMesh:
    """Build the closed door-panel mesh (see module docstring for features and frame O)."""
    p = params or DoorPanelParams()
    nx = int(round(p.length / p.spacing))
    ny = int(round(p.height / p.spacing))
    xs = np.linspace(-p.length / 2, p.length / 2, nx + 1)
    ys = np.linspace(-p.height / 2, p.height / 2, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")  # node (i, j)

    # Active cells: every grid cell except those inside the window opening.
    cx = 0.5 * (xs[:-1] + xs[1:])
    cy = 0.5 * (ys[:-1] + ys[1:])
    CX, CY = np.meshgrid(cx, cy, indexing="ij")
    x0, x1, y0, y1 = p.window
    active = ~((CX > x0) & (CX < x1) & (CY > y0) & (CY < y1))

    used = np.zeros((nx + 1, ny + 1), bool)
    used[:-1, :-1] |= active
    used[1:, :-1] |= active
    used[:-1, 1:] |= active
    used[1:, 1:] |= active
    idx = -np.ones((nx + 1, ny + 1), np.int64)
    idx[used] = np.arange(int(used.sum()))
    nv = int(used.sum())

    top = np.stack([X[used], Y[used], skin_height(p, X[used], Y[used], True)], axis=1)
    bot = np.stack([X[used], Y[used], skin_height(p, X[used], Y[used], False) - p.thickness], axis=1)
    vertices = np.vstack([top, bot])

    tris: list[np.ndarray] = []
    ai, aj = np.nonzero(active)
    v00 = idx[ai, aj]
    v10 = idx[ai + 1, aj]
    v11 = idx[ai + 1, aj + 1]
    v01 = idx[ai, aj + 1]
    # Top skin, outward = +z: counter-clockwise seen from above.
    tris.append(np.stack([v00, v10, v11], 1))
    tris.append(np.stack([v00, v11, v01], 1))
    # Inner panel, outward = -z: reversed, offset by nv.
    tris.append(np.stack([v00, v11, v10], 1) + nv)
    tris.append(np.stack([v00, v01, v11], 1) + nv)

    # Rim walls on every boundary edge of the active region. For an active cell, its edges in
    # counter-clockwise order (seen from above) are (00->10), (10->11), (11->01), (01->00); an
    # edge is on the boundary when the neighbour across it is missing or inactive.
    def neighbour_active(i: np.ndarray, j: np.ndarray) -> np.ndarray:
        ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        out = np.zeros(i.shape, bool)
        out[ok] = active[i[ok], j[ok]]
        return out

    edges = [
        (v00, v10, neighbour_active(ai, aj - 1)),
        (v10, v11, neighbour_active(ai + 1, aj)),
        (v11, v01, neighbour_active(ai, aj + 1)),
        (v01, v00, neighbour_active(ai - 1, aj)),
    ]
    for a, b, nb in edges:
        a, b = a[~nb], b[~nb]
        # Wall quad (top a, top b, bottom b, bottom a); outward = to the right of a->b seen
        # from above, i.e. away from the active cell.
        tris.append(np.stack([a, b + nv, b], 1))
        tris.append(np.stack([a, a + nv, b + nv], 1))

    triangles = np.vstack(tris).astype(np.int64)
    return DoorPanelMesh(vertices=vertices, triangles=triangles, params=p)


_CACHE: dict[DoorPanelParams, DoorPanelMesh] = {}


def door_panel(params: DoorPanelParams | None = None) -> DoorPanelMesh:
    """Cached `build_door_panel` (the mesh is immutable by convention)."""
    p = params or DoorPanelParams()
    if p not in _CACHE:
        _CACHE[p] = build_door_panel(p)
    return _CACHE[p]


def door_panel_open3d(params: DoorPanelParams | None = None):
    """open3d.geometry.TriangleMesh of the (default) door panel, in O."""
    return door_panel(params).to_open3d()


def sample_surface_points(n: int, seed: int = 0, params: DoorPanelParams | None = None) -> np.ndarray:
    """n points sampled uniformly (by area) on the panel surface, in O (e.g. for ICP tests)."""
    m = door_panel(params).to_open3d()
    pcd = m.sample_points_uniformly(number_of_points=n, seed=seed) if _has_seed_arg() else m.sample_points_uniformly(n)
    return np.asarray(pcd.points)


def _has_seed_arg() -> bool:
    import inspect

    import open3d as o3d

    try:
        return "seed" in inspect.signature(o3d.geometry.TriangleMesh.sample_points_uniformly).parameters
    except (TypeError, ValueError):
        return False
