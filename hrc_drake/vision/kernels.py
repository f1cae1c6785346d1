"""Compiled (numba) inner loops of the tracking ICP (hrc_drake/vision/icp.py) and of the cloud
(hrc_drake/vision/cloud.py, hrc_drake/vision/depth_noise.py).

Why: the numpy code spends its time in temporaries and gathers, not in arithmetic. One
Gauss-Newton iteration on a 12 000-point door-panel cloud built ~15 arrays of N × 3 or N × 6
(transform, grid lookup, residuals, weights, Jacobian, weighted Jacobian), and the final
`evaluate` ~2.6 ms of boolean gathers: a tracking update took ~8 ms. `gauss_newton_system` and
`evaluate_registration` make one pass over the points (transform, closest-point-grid lookup,
gate, Tukey weight, the sums of H = Σ w J Jᵀ and b = −Σ w J r in local scalars).
`crop_indices`, `edge_flags` and `backproject` are the crop test, depth_noise.edge_pixels and
the back-projection of CameraProjector.points without temporaries (a camera's cloud ~0.6 ->
~0.3 ms). (The voxel downsampling stays on open3d: see hrc_drake/vision/cloud.py.)

Each kernel computes what the numpy code computes (`icp_reference`, `evaluate_reference`,
`depth_noise.edge_pixels_reference`), in another summation order for the sums:
tests/vision/test_kernels.py checks the agreement. Kernels are `@njit(cache=True)` (compiled once
per machine into numba's on-disk cache next to the sources, or NUMBA_CACHE_DIR; the first use
in a fresh checkout compiles for a few seconds) and without fast-math.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _cell(q0, q1, q2, origin, inv_spacing, max_ijk, strides, flat):
    """Index into the grid data of the cell containing (q0, q1, q2), or −1 (empty / outside /
    not finite); clipped into the padded box exactly like ClosestPointGrid.lookup."""
    f0 = (q0 - origin[0]) * inv_spacing
    f1 = (q1 - origin[1]) * inv_spacing
    f2 = (q2 - origin[2]) * inv_spacing
    if not (np.isfinite(f0) and np.isfinite(f1) and np.isfinite(f2)):
        return -1
    f0 = min(max(f0, 0.0), max_ijk[0])
    f1 = min(max(f1, 0.0), max_ijk[1])
    f2 = min(max(f2, 0.0), max_ijk[2])
    return flat[np.int64(f0) * strides[0] + np.int64(f1) * strides[1] + np.int64(f2) * strides[2]]


@njit(cache=True)
def box_mask(P, R, t, lo, hi):
    """Mask of the points P (N, 3) that R p + t maps into the box [lo, hi]."""
    n = P.shape[0]
    out = np.empty(n, np.bool_)
    for i in range(n):
        inside = True
        for a in range(3):
            q = R[a, 0] * P[i, 0] + R[a, 1] * P[i, 1] + R[a, 2] * P[i, 2] + t[a]
            if not (q >= lo[a] and q <= hi[a]):
                inside = False
                break
        out[i] = inside
    return out


#: the 21 sums of the upper triangle of H, row by row (h00 .. h05, h11 .. h15, .., h55)
_ZERO_SUMS = (0.0,) * 21


@njit(cache=True, fastmath=False)
def _moved(R, t, p0, p1, p2):
    """R p + t of one point."""
    return (R[0, 0] * p0 + R[0, 1] * p1 + R[0, 2] * p2 + t[0],
            R[1, 0] * p0 + R[1, 1] * p1 + R[1, 2] * p2 + t[1],
            R[2, 0] * p0 + R[2, 1] * p1 + R[2, 2] * p2 + t[2])


@njit(cache=True, fastmath=False)
def _plane_match(q0, q1, q2, origin, inv_spacing, max_ijk, strides, flat, data, gate2):
    """(found, r, n0, n1, n2) of the moved point q against the grid: found is False without a
    grid match or when |q − c|² > gate2; else r = n · (q − c), n the matched normal."""
    idx = _cell(q0, q1, q2, origin, inv_spacing, max_ijk, strides, flat)
    if idx < 0:
        return False, 0.0, 0.0, 0.0, 0.0
    d0, d1, d2 = q0 - data[idx, 0], q1 - data[idx, 1], q2 - data[idx, 2]
    if d0 * d0 + d1 * d1 + d2 * d2 > gate2:
        return False, 0.0, 0.0, 0.0, 0.0
    n0, n1, n2 = data[idx, 3], data[idx, 4], data[idx, 5]
    return True, d0 * n0 + d1 * n1 + d2 * n2, n0, n1, n2


@njit(cache=True, fastmath=False)
def _lever_cross(q0, q1, q2, g, n0, n1, n2):
    """(a, (q − g) × n) with a = q − g: the lever arm and the rotation part of the Jacobian row."""
    a0, a1, a2 = q0 - g[0], q1 - g[1], q2 - g[2]
    return a0, a1, a2, a1 * n2 - a2 * n1, a2 * n0 - a0 * n2, a0 * n1 - a1 * n0


@njit(cache=True, fastmath=False)
def _add_outer(h, w, J0, J1, J2, J3, J4, J5):
    """The 21 upper-triangle sums h (_ZERO_SUMS order) plus those of w J Jᵀ."""
    (h00, h01, h02, h03, h04, h05, h11, h12, h13, h14, h15,
     h22, h23, h24, h25, h33, h34, h35, h44, h45, h55) = h
    wj = w * J0
    h00 += wj * J0; h01 += wj * J1; h02 += wj * J2; h03 += wj * J3; h04 += wj * J4; h05 += wj * J5
    wj = w * J1
    h11 += wj * J1; h12 += wj * J2; h13 += wj * J3; h14 += wj * J4; h15 += wj * J5
    wj = w * J2
    h22 += wj * J2; h23 += wj * J3; h24 += wj * J4; h25 += wj * J5
    wj = w * J3
    h33 += wj * J3; h34 += wj * J4; h35 += wj * J5
    wj = w * J4
    h44 += wj * J4; h45 += wj * J5
    wj = w * J5
    h55 += wj * J5
    return (h00, h01, h02, h03, h04, h05, h11, h12, h13, h14, h15,
            h22, h23, h24, h25, h33, h34, h35, h44, h45, h55)


@njit(cache=True, fastmath=False)
def _store_symmetric(H, h):
    """H (6, 6) <- the symmetric matrix of the 21 upper-triangle sums h (_ZERO_SUMS order)."""
    k = 0
    for i in range(6):
        for j in range(i, 6):
            H[i, j] = h[k]
            H[j, i] = h[k]
            k += 1


@njit(cache=True)
def gauss_newton_system(P, R, t, origin, inv_spacing, max_ijk, strides, flat, data, g, gate2, kernel, H, b):
    """Fills H (6, 6) = Σ w J Jᵀ and b (6) = −Σ w J r of the points P (N, 3) moved by (R, t)
    (point-to-plane residual r = n · (q − c) against the grid's closest point c and normal n,
    J = [(q − g) × n, n], Tukey weight w of r with width `kernel`, only for |q − c|² <= gate2);
    returns the number of points with a non-zero weight. (The 21 + 6 sums are local scalars:
    accumulating into H directly was 3× slower.)"""
    h = _ZERO_SUMS
    b0 = b1 = b2 = b3 = b4 = b5 = 0.0
    count = 0
    for i in range(P.shape[0]):
        q0, q1, q2 = _moved(R, t, P[i, 0], P[i, 1], P[i, 2])
        found, r, n0, n1, n2 = _plane_match(q0, q1, q2, origin, inv_spacing, max_ijk, strides, flat, data, gate2)
        if not found:
            continue
        u = r / kernel
        if not abs(u) < 1.0:
            continue
        w = (1.0 - u * u) ** 2
        if w == 0.0:
            continue
        _, _, _, J0, J1, J2 = _lever_cross(q0, q1, q2, g, n0, n1, n2)
        J3, J4, J5 = n0, n1, n2
        wr = w * r
        b0 -= wr * J0; b1 -= wr * J1; b2 -= wr * J2; b3 -= wr * J3; b4 -= wr * J4; b5 -= wr * J5
        h = _add_outer(h, w, J0, J1, J2, J3, J4, J5)
        count += 1
    _store_symmetric(H, h)
    b[0], b[1], b[2], b[3], b[4], b[5] = b0, b1, b2, b3, b4, b5
    return count


@njit(cache=True)
def evaluate_registration(P, R, t, origin, inv_spacing, max_ijk, strides, flat, data, g, box_lo, box_hi,
                          gate2, kernel, H):
    """Scores the points P (N, 3) moved by (R, t): returns (points inside the grid box [box_lo,
    box_hi], inliers (a grid match, |q − c|² <= gate2, |r| < kernel), Σ r² of the inliers,
    Σ |q − g|² of the inliers) and fills H (6, 6) = Σ w J Jᵀ over the inliers (Tukey weights)."""
    h = _ZERO_SUMS
    n_near = 0
    n_in = 0
    sr2 = 0.0
    sl2 = 0.0
    for i in range(P.shape[0]):
        q0, q1, q2 = _moved(R, t, P[i, 0], P[i, 1], P[i, 2])
        if (q0 >= box_lo[0] and q0 <= box_hi[0] and q1 >= box_lo[1] and q1 <= box_hi[1]
                and q2 >= box_lo[2] and q2 <= box_hi[2]):
            n_near += 1
        found, r, n0, n1, n2 = _plane_match(q0, q1, q2, origin, inv_spacing, max_ijk, strides, flat, data, gate2)
        if not found:
            continue
        if not abs(r) < kernel:
            continue
        n_in += 1
        sr2 += r * r
        a0, a1, a2, J0, J1, J2 = _lever_cross(q0, q1, q2, g, n0, n1, n2)
        sl2 += a0 * a0 + a1 * a1 + a2 * a2
        u = r / kernel
        w = (1.0 - u * u) ** 2
        h = _add_outer(h, w, J0, J1, J2, n0, n1, n2)
    _store_symmetric(H, h)
    return n_near, n_in, sr2, sl2


@njit(cache=True)
def crop_indices(d, pixels, z_in, z_out, mask, use_mask):
    """Positions j into `pixels` whose depth d[pixels[j]] lies in [z_in[j], z_out[j]] (false for
    inf, nan and 0) and, with use_mask, whose pixel is not set in `mask` (flat bool image)."""
    n = pixels.shape[0]
    out = np.empty(n, np.int64)
    m = 0
    for j in range(n):
        p = pixels[j]
        z = d[p]
        if z >= z_in[j] and z <= z_out[j] and not (use_mask and mask[p]):
            out[m] = j
            m += 1
    return out[:m].copy()


@njit(cache=True)
def edge_flags(d, H, W, flat_index, jump):
    """hrc_drake.vision.depth_noise.edge_pixels on the flat depth image d (H × W)."""
    n = flat_index.shape[0]
    out = np.empty(n, np.bool_)
    for j in range(n):
        k = flat_index[j]
        col = k % W
        if k < W or k >= (H - 1) * W or col == 0 or col == W - 1:
            out[j] = True
            continue
        z = np.float64(d[k])
        e = False
        for off in (-W, W, -1, 1):
            zn = np.float64(d[k + off])
            if not (abs(zn - z) <= jump):
                e = True
                break
        out[j] = e
    return out


@njit(cache=True)
def backproject(rays, k, z, origin):
    """origin + rays[k[j]] · z[j] for every j: the world points of the kept pixels."""
    n = k.shape[0]
    out = np.empty((n, 3))
    for j in range(n):
        r = k[j]
        for a in range(3):
            out[j, a] = rays[r, a] * z[j] + origin[a]
    return out
