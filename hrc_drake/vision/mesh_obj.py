"""Wavefront OBJ text of a triangle mesh, with one normal per face (flat shading).

Drake's VTK render engine rejects an OBJ without normals ("OBJ has no normals"), so every mesh
given to it (a workpiece file, an in-memory perception proxy) is written with "vn" lines.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def obj_text(vertices: np.ndarray, triangles: np.ndarray) -> str:
    """OBJ text of (vertices (V, 3), triangles (F, 3), 0-based): "v" lines (6 decimals), one
    "vn" line per face (unit normal of its counter-clockwise winding) and "f v//vn" lines."""
    v = np.asarray(vertices, float)
    t = np.asarray(triangles, np.int64)
    cr = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    n = cr / np.maximum(np.linalg.norm(cr, axis=1, keepdims=True), 1e-300)
    lines = [f"v {a:.6f} {b:.6f} {c:.6f}" for a, b, c in v]
    lines += [f"vn {a:.6f} {b:.6f} {c:.6f}" for a, b, c in n]
    lines += [f"f {a + 1}//{k + 1} {b + 1}//{k + 1} {c + 1}//{k + 1}" for k, (a, b, c) in enumerate(t)]
    return "\n".join(lines) + "\n"


def write_obj_with_normals(vertices: np.ndarray, triangles: np.ndarray, path) -> Path:
    """Writes `obj_text(vertices, triangles)` to `path` (folders created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(obj_text(vertices, triangles))
    return path
