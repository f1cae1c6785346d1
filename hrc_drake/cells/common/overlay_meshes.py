"""Triangle meshes of the constraint surfaces drawn in Meshcat by the cells' overlays (the
superellipsoid σ = 0 of 000 Eq 13 / 003 Eq 30)."""

from __future__ import annotations

import numpy as np

from hrc_drake.control.superellipsoid import superellipsoid_mesh


def grid_triangles(n_rows: int, n_lon: int) -> np.ndarray:
    """Faces (3, F) of a grid of n_rows × n_lon vertices (row-major), periodic in the column: two
    triangles per cell between rows i, i + 1 and columns j, j + 1 (mod n_lon)."""
    faces = []
    for i in range(n_rows - 1):
        for j in range(n_lon):
            a = i * n_lon + j
            b = i * n_lon + (j + 1) % n_lon
            c = (i + 1) * n_lon + j
            d = (i + 1) * n_lon + (j + 1) % n_lon
            faces.append([a, c, b])
            faces.append([b, c, d])
    return np.asarray(faces, dtype=np.int32).T.copy()


def boundary_mesh(center: np.ndarray, W: float, H: float, M: float, m: float,
                  n_lat: int = 48, n_lon: int = 96) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (3, V) and faces (3, F) of the surface σ_b = 0 of 000 Eq. 13 (in its frame), from
    the grid of hrc_drake.control.superellipsoid.superellipsoid_mesh."""
    X, Y, Z = superellipsoid_mesh(center, W, H, M, m, n_lat, n_lon)
    V = np.stack([X.ravel(), Y.ravel(), Z.ravel()])
    return V, grid_triangles(n_lat + 1, n_lon)
