"""Compiled task-priority solver on a packed stack (numba): 000 Eqs 4-6 (= 001 Eqs 5-7, 003 Eq 4
and its recursion),

    x_i = x_{i-1} + (A_i N_{i-1})^+ (b_i - A_i x_{i-1}),   N_i = N_{i-1} (I - (A_i N_{i-1})^+ A_i N_{i-1}),

in the null-space-basis form of hrc_drake/control/task_priority.py (read its docstring): N_{i-1}
is kept as Z Zᵀ (Z orthonormal, n x k); one SVD of A_i Z per level; singular values at or below
the threshold are neglected (000 §2.3), the threshold absolute (default) or ``sv_threshold
||A_i||_F`` (``relative``); empty levels, all-zero levels and levels without freedom left have
rank 0 and add nothing.

Same decisions, same x: the SVD is small_svd.hestenes_svd, with high relative accuracy, so the
ranks are those of numpy's LAPACK SVD except for singular values within a few ulps of the
threshold, and x (the minimum-norm least-squares step inside the remaining null space, unique)
agrees with the reference to rounding. Two differences of *representation* only: the SVD of a
level with fewer rows than free columns (m < k) is taken of (A_i Z)ᵀ (m(m−1)/2 rotations instead
of k(k−1)/2) and its null-space basis is then the Householder complement of the kept right
singular vectors (small_svd.orthonormal_complement), a different orthonormal basis of the same
space as the reference's V_{r:}; the singular values are not sorted.

Packed stack: A (R, n) with all levels' rows stacked in priority order, b (R,), level_rows (M,)
int64 row counts (sum = R).

API:
  solve_packed_into(A, b, level_rows, thr, relative, x, ranks, null_dims, contrib) -> int
      njit kernel writing into preallocated outputs: x (n,), ranks (M,) int64, null_dims (M,)
      int64, contrib (M, n); returns -1, or the 0-based index of the first level with a
      non-finite entry in A_i or b_i (outputs then undefined).
  solve_packed(A, b, level_rows, thr, relative) -> (qdd (n,), ranks (M,))
      njit, allocating; status as above is checked by the caller via the wrapper below.
  solve_task_priority_compiled(tasks, n, sv_threshold=1e-6, sv_relative=False)
      Python wrapper with the signature and result type (TaskPriorityResult, with contributions
      and null_dims) of the reference, same ValueErrors (shape errors of every level are
      checked before the non-finite check, which runs inside the kernel).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numba import njit

from hrc_drake.control.compiled.small_svd import hestenes_svd, orthonormal_complement
from hrc_drake.control.task_priority import TaskPriorityResult, checked_threshold, level_arrays


@njit(cache=True, fastmath=False)
def _kept_step(s, nsv, U, V, m, k, thr, res, keep, y):
    """The level's step in the current coordinates: for each singular value j < nsv above thr
    (keep[j] set, the rest cleared), y (k,) += V[:k, j] (U[:m, j]ᵀ res) / s_j², where one of
    the columns U[:, j], V[:, j] is the unit singular vector and the other s_j times the unit
    one (the G of hestenes_svd), so that y += v_j (u_jᵀ res) / s_j. Returns the rank kept."""
    r = 0
    for j in range(nsv):
        keep[j] = s[j] > thr
        if keep[j]:
            r += 1
            acc = 0.0
            for rr in range(m):
                acc += U[rr, j] * res[rr]
            coef = acc / s[j] / s[j]
            for c in range(k):
                y[c] += coef * V[c, j]
    return r


@njit(cache=True, fastmath=False)
def solve_packed_into(A, b, level_rows, thr_abs, relative, x, ranks, null_dims, contrib):
    """The recursion on a packed stack into preallocated outputs (module docstring).

    Args:
        A: (R, n) float64, the levels' rows in priority order. b: (R,) float64.
        level_rows: (M,) int64 rows per level. thr_abs: sv_threshold (>= 0). relative: bool,
            threshold sv_threshold ||A_i||_F.
        x: (n,) out, q̈. ranks, null_dims: (M,) int64 out. contrib: (M, n) out, x_i − x_{i−1}.

    Returns:
        -1, or the index of the first level with non-finite entries (outputs undefined then).
    """
    n = A.shape[1]
    M = level_rows.shape[0]
    for j in range(n):
        x[j] = 0.0
    Z = np.empty((n, n))
    Zn = np.empty((n, n))
    full = True               # Z = I (N_0) without building it
    k = n
    row0 = 0
    mmax = 0
    for i in range(M):
        if level_rows[i] > mmax:
            mmax = level_rows[i]
    w = max(mmax, n)
    G = np.empty((w, w))
    Vq = np.empty((w, w))
    Q = np.empty((n, n))
    P = np.empty((n, n))
    res = np.empty(max(mmax, 1))
    y = np.empty(n)
    keep = np.empty(w, dtype=np.bool_)
    for i in range(M):
        m = level_rows[i]
        r0 = row0
        row0 += m
        for j in range(n):
            contrib[i, j] = 0.0
        ranks[i] = 0
        if m == 0:
            null_dims[i] = k
            continue
        total = 0.0
        nonzero = False
        frob2 = 0.0
        for rr in range(r0, r0 + m):
            for c in range(n):
                a = A[rr, c]
                total += a
                frob2 += a * a
                if a != 0.0:
                    nonzero = True
            total += b[rr]
        if not math.isfinite(total):
            return i
        if k == 0 or not nonzero:
            null_dims[i] = k
            continue
        last = i == M - 1
        thr = thr_abs * math.sqrt(frob2) if relative else thr_abs
        # res = b_i − A_i x_{i−1}
        for rr in range(m):
            acc = 0.0
            for c in range(n):
                acc += A[r0 + rr, c] * x[c]
            res[rr] = b[r0 + rr] - acc
        # B = A_i Z (m x k), stored as G (m >= k) or its transpose (m < k)
        transposed = m < k
        for rr in range(m):
            for c in range(k):
                if full:
                    v = A[r0 + rr, c]
                else:
                    v = 0.0
                    for l in range(n):
                        v += A[r0 + rr, l] * Z[l, c]
                if transposed:
                    G[c, rr] = v
                else:
                    G[rr, c] = v
        for c in range(k):
            y[c] = 0.0
        if not transposed:
            # G = U S, Vq = V (k x k)
            s = hestenes_svd(G, Vq, m, k)
            r = _kept_step(s, k, G, Vq, m, k, thr, res, keep, y)
        else:
            # G = (A_i Z)ᵀ: G = V S, Vq = U (m x m)
            s = hestenes_svd(G, Vq, k, m)
            r = _kept_step(s, m, Vq, G, m, k, thr, res, keep, y)
        if r:
            for l in range(n):
                if full:
                    d = y[l]
                else:
                    d = 0.0
                    for c in range(k):
                        d += Z[l, c] * y[c]
                contrib[i, l] = d
                x[l] += d
        ranks[i] = r
        if not last and r:
            kn = k - r
            # the basis of the remaining null space in the current coordinates: Bn (k x kn)
            if not transposed:
                Bn = Vq          # columns j with keep[j] False
                cols = np.empty(kn, dtype=np.int64)
                cc = 0
                for j in range(k):
                    if not keep[j]:
                        cols[cc] = j
                        cc += 1
            else:
                cc = 0
                for j in range(m):
                    if keep[j]:
                        for c in range(k):
                            P[c, cc] = G[c, j]
                        cc += 1
                orthonormal_complement(P, k, r, Q)
                Bn = Q
                cols = np.arange(r, k)
            for l in range(n):
                for c in range(kn):
                    jc = cols[c]
                    if full:
                        Zn[l, c] = Bn[l, jc]
                    else:
                        acc = 0.0
                        for t in range(k):
                            acc += Z[l, t] * Bn[t, jc]
                        Zn[l, c] = acc
            Z, Zn = Zn, Z
            full = False
        k -= r
        null_dims[i] = k
    return -1


@njit(cache=True, fastmath=False)
def solve_packed(A, b, level_rows, thr_abs, relative):
    """(qdd (n,), ranks (M,)) of the packed stack; qdd is NaN-filled when a level has non-finite
    entries (the Python wrapper raises instead)."""
    n = A.shape[1]
    M = level_rows.shape[0]
    x = np.empty(n)
    ranks = np.empty(M, dtype=np.int64)
    null_dims = np.empty(M, dtype=np.int64)
    contrib = np.empty((M, n))
    bad = solve_packed_into(A, b, level_rows, thr_abs, relative, x, ranks, null_dims, contrib)
    if bad >= 0:
        x[:] = np.nan
    return x, ranks


@njit(cache=True, fastmath=False)
def solve_levels_into(A, b, level_rows, thr_abs, x, aux, aux_ranks):
    """The ticks' solve: solve_packed_into with an absolute threshold and the level row counts
    as a tuple (e.g. ``(3, 1, 6, n)``), x (n,) out; on success the ranks go to
    aux[aux_ranks:aux_ranks + M] (as floats). Returns -1 or the index of the first level with
    non-finite entries (aux untouched then)."""
    M = len(level_rows)
    rows = np.empty(M, dtype=np.int64)
    for i in range(M):
        rows[i] = level_rows[i]
    ranks = np.empty(M, dtype=np.int64)
    null_dims = np.empty(M, dtype=np.int64)
    contrib = np.empty((M, x.shape[0]))
    bad = solve_packed_into(A, b, rows, thr_abs, False, x, ranks, null_dims, contrib)
    if bad < 0:
        for i in range(M):
            aux[aux_ranks + i] = ranks[i]
    return bad


def pack_tasks(tasks: Sequence[tuple[np.ndarray, np.ndarray]], n: int
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A (R, n), b (R,), level_rows (M,) int64) of (A_i, b_i) pairs, with the reference's shape
    rules (a 1-D A_i of length n is one row, a scalar b_i one entry) and its ValueError."""
    As, bs, rows = [], [], []
    for i, (A_in, b_in) in enumerate(tasks):
        A, b = level_arrays(i, A_in, b_in, n)
        m = A.shape[0]
        As.append(A)
        bs.append(b)
        rows.append(m)
    A = np.ascontiguousarray(np.vstack(As)) if As else np.zeros((0, n))
    b = np.concatenate(bs) if bs else np.zeros(0)
    return A, b, np.asarray(rows, dtype=np.int64)


def solve_task_priority_compiled(
    tasks: Sequence[tuple[np.ndarray, np.ndarray]],
    n: int,
    sv_threshold: float = 1e-6,
    sv_relative: bool = False,
) -> TaskPriorityResult:
    """solve_task_priority (hrc_drake/control/task_priority.py) on the compiled kernel: same
    arguments, same TaskPriorityResult (qdd, contributions, ranks, null_dims), same ValueErrors
    (n < 0, sv_threshold < 0 or NaN, shape mismatch, non-finite A_i / b_i naming the level)."""
    thr = checked_threshold(n, sv_threshold)
    A, b, rows = pack_tasks(tasks, n)
    M = rows.shape[0]
    x = np.empty(n)
    ranks = np.empty(M, dtype=np.int64)
    null_dims = np.empty(M, dtype=np.int64)
    contrib = np.empty((M, n))
    bad = solve_packed_into(A, b, rows, thr, bool(sv_relative), x, ranks, null_dims, contrib)
    if bad >= 0:
        raise ValueError(f"level {bad + 1}: non-finite entries in A or b")
    return TaskPriorityResult(qdd=x, contributions=list(contrib), ranks=[int(r) for r in ranks],
                              null_dims=[int(d) for d in null_dims])


__all__ = ["solve_packed_into", "solve_packed", "solve_levels_into", "pack_tasks", "solve_task_priority_compiled"]
