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


def parse_obj(text: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), triangles (F, 3), 0-based) of Wavefront OBJ text: "v" lines and "f"
    lines (any of the "i", "i/j", "i//k", "i/j/k" forms; polygons fanned into triangles;
    negative indices count from the end). Everything else is ignored."""
    verts: list[list[float]] = []
    tris: list[list[int]] = []
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v" and len(parts) >= 4:
            verts.append([float(parts[1]), float(parts[2]), float(parts[3])])
        elif parts[0] == "f" and len(parts) >= 4:
            idx = []
            for p in parts[1:]:
                i = int(p.split("/")[0])
                idx.append(i - 1 if i > 0 else len(verts) + i)
            tris.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return np.array(verts, float).reshape(-1, 3), np.array(tris, np.int64).reshape(-1, 3)
