"""One-sided Jacobi (Hestenes) SVD of the tiny matrices of a priority stack (numba).

The task-priority recursion (000 Eqs 5-6, 001 Eqs 6-7; hrc_drake/control/task_priority.py) needs
one SVD per level of A_i Z, at most 14 columns and a few rows here. numba's np.linalg.svd needs
scipy's LAPACK, which the project does not install, so this is a small, accurate kernel:

Hestenes' method orthogonalises the columns g_1..g_q of a (p, q) matrix G by plane rotations
(G <- G R, V <- V R, V = I at the start) until every pair is orthogonal to working precision:

    α = g_i·g_i,  β = g_j·g_j,  γ = g_i·g_j,   rotate when |γ| > tol √(αβ)
    ζ = (β − α) / (2γ),  t = sign(ζ) / (|ζ| + √(1 + ζ²)),  c = 1/√(1 + t²),  s = c t
    g_i <- c g_i − s g_j,   g_j <- s g_i + c g_j   (the same on the columns of V)

At convergence G = U S with orthonormal U (where s_j = ||g_j|| > 0) and G_in = U S Vᵀ with V
orthogonal, i.e. an SVD (unsorted). One-sided Jacobi computes the singular values to high
*relative* accuracy (Demmel & Veselić 1992), so the absolute singular-value threshold of the
solver (task_priority.py) takes the same decisions as LAPACK's gesdd except for values within a
few ulps of the threshold. All loops are plain scalar loops (no BLAS): the matrices are ≤ 14 wide.

Also here: ``orthonormal_complement``, an orthonormal basis of the complement of the span of a
few orthogonal columns (Householder QR), used when the SVD was taken of the transpose.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Rotation threshold: a pair is orthogonal when |g_i·g_j| <= JACOBI_TOL ||g_i|| ||g_j||.
JACOBI_TOL = 1e-15
#: Upper bound on the sweeps (convergence is quadratic; ≤ 10 sweeps for these sizes).
MAX_SWEEPS = 60


@njit(cache=True, fastmath=False)
def _set_identity(V, q):
    """V[:q, :q] <- I."""
    for i in range(q):
        for j in range(q):
            V[i, j] = 0.0
        V[i, i] = 1.0


@njit(cache=True, fastmath=False)
def _column_norm2(G, j, r0, r1):
    """Σ_{r0 <= r < r1} G[r, j]², summed in row order."""
    acc = 0.0
    for r in range(r0, r1):
        acc += G[r, j] * G[r, j]
    return acc


@njit(cache=True, fastmath=False)
def hestenes_svd(G, V, p, q):
    """One-sided Jacobi on the first p rows and q columns of G, in place (module docstring).

    Args:
        G: (≥p, ≥q) float64, overwritten by U S (column j has norm s_j).
        V: (≥q, ≥q) float64, overwritten by the orthogonal V (its leading q x q block is set to
            the identity first).
        p, q: the used rows and columns.

    Returns:
        s (q,): the singular values (column norms of the result), unsorted.
    """
    _set_identity(V, q)
    # squared column norms, recomputed after each rotation (the cheaper update α' = α − tγ,
    # β' = β + tγ cancels, even below zero, for tiny columns)
    norms = np.empty(q)
    for j in range(q):
        norms[j] = _column_norm2(G, j, 0, p)
    for _sweep in range(MAX_SWEEPS):
        rotated = False
        for i in range(q - 1):
            for j in range(i + 1, q):
                alpha = norms[i]
                beta = norms[j]
                if alpha == 0.0 or beta == 0.0:
                    continue
                gamma = 0.0
                for r in range(p):
                    gamma += G[r, i] * G[r, j]
                if abs(gamma) <= JACOBI_TOL * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                ni = 0.0
                nj = 0.0
                for r in range(p):
                    gi = G[r, i]
                    gj = G[r, j]
                    a = c * gi - s * gj
                    bb = s * gi + c * gj
                    G[r, i] = a
                    G[r, j] = bb
                    ni += a * a
                    nj += bb * bb
                for r in range(q):
                    vi = V[r, i]
                    vj = V[r, j]
                    V[r, i] = c * vi - s * vj
                    V[r, j] = s * vi + c * vj
                norms[i] = ni
                norms[j] = nj
        if not rotated:
            break
    sv = np.empty(q)
    for j in range(q):
        sv[j] = math.sqrt(_column_norm2(G, j, 0, p))
    return sv


@njit(cache=True, fastmath=False)
def orthonormal_complement(P, k, r, Q):
    """Q[:, :k] <- an orthogonal k x k matrix whose last k − r columns span the orthogonal
    complement of the columns of P[:k, :r] (r ≤ k, P of full column rank, e.g. orthogonal
    columns). Householder QR of P: Q = H_1 ··· H_r, the last k − r columns of Q are the basis.
    P is overwritten."""
    _set_identity(Q, k)
    vbuf = np.empty(k)
    for c in range(r):
        # Householder vector of P[c:k, c]
        norm2 = _column_norm2(P, c, c, k)
        nrm = math.sqrt(norm2)
        if nrm == 0.0:
            continue
        x0 = P[c, c]
        alpha = -nrm if x0 >= 0.0 else nrm
        for i in range(c, k):
            vbuf[i] = P[i, c]
        vbuf[c] = x0 - alpha
        vnorm2 = norm2 - x0 * x0 + vbuf[c] * vbuf[c]
        if vnorm2 == 0.0:
            continue
        scale = 2.0 / vnorm2
        # P <- H P (remaining columns)
        for j in range(c, r):
            dot = 0.0
            for i in range(c, k):
                dot += vbuf[i] * P[i, j]
            f = scale * dot
            for i in range(c, k):
                P[i, j] -= f * vbuf[i]
        # Q <- Q H (accumulate from the right: Q = H_1 H_2 ...)
        for i in range(k):
            dot = 0.0
            for l in range(c, k):
                dot += Q[i, l] * vbuf[l]
            f = scale * dot
            for l in range(c, k):
                Q[i, l] -= f * vbuf[l]


def svd(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U, s, Vt) of a small matrix (m, n), sorted descending, thin (k = min(m, n)); for tests and
    diagnostics. Zero singular values get arbitrary orthonormal U columns."""
    A = np.ascontiguousarray(A, dtype=float)
    m, n = A.shape
    if m >= n:
        G = A.copy()
        V = np.empty((n, n))
        s = hestenes_svd(G, V, m, n)
        order = np.argsort(-s, kind="stable")
        s = s[order]
        G, V = G[:, order], V[:, order]
        U = np.zeros((m, n))
        for j in range(n):
            if s[j] > 0.0:
                U[:, j] = G[:, j] / s[j]
        U = _complete_columns(U, s > 0.0)
        return U, s, V.T
    U2, s, Vt2 = svd(A.T)
    return Vt2.T, s, U2.T


def _complete_columns(U: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """Replace the columns of U not in `keep` by an orthonormal completion."""
    if keep.all():
        return U
    m = U.shape[0]
    K = U[:, keep]
    Q = np.empty((m, m))
    P = np.ascontiguousarray(K.copy())
    orthonormal_complement(P, m, K.shape[1], Q)
    out = U.copy()
    out[:, ~keep] = Q[:, K.shape[1]:K.shape[1] + int((~keep).sum())]
    return out


__all__ = ["hestenes_svd", "orthonormal_complement", "svd", "JACOBI_TOL", "MAX_SWEEPS"]
