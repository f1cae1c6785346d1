"""Logged poses (xyz + Drake RollPitchYaw rows, shared/spec/outputs.md) turned back into rotation
matrices, vectorised over a run's rows (the cells' checks and figures)."""

from __future__ import annotations

import numpy as np


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotation matrices of Drake RollPitchYaw rows (R = Rz(y) Ry(p) Rx(r))."""
    r, p, y = rpy[:, 0], rpy[:, 1], rpy[:, 2]
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
                     np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
                     np.stack([-sp, cp * sr, cp * cr], -1)], -2)
