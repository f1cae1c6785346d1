"""Task-priority resolution of a stack of acceleration equalities A_i x = b_i.

Implements 000 Eqs 4-6 (= 001 Eqs 5-7, 003 Eq 4 and its recursion):

    x_i = x_{i-1} + (A_i N_{i-1})^+ (b_i - A_i x_{i-1}),                 (000 Eq 5 / 001 Eq 6)
    N_i = N_{i-1} (I - (A_i N_{i-1})^+ (A_i N_{i-1})),                    (000 Eq 6 / 001 Eq 7)
    x_0 = 0, N_0 = I, i = 1..M (i = 1 is the highest priority),

where ^+ is the Moore-Penrose pseudoinverse with small singular values neglected (000 §2.3: "a
threshold can be used to neglect the small singular values").

Implementation (mathematically identical to the recursion above, cheaper and better conditioned):
N_{i-1} is kept as Z Z^T with Z an orthonormal basis (n, k) of the remaining null space. With the
SVD A_i Z = U S V^T, one has A_i N_{i-1} = U S (Z V)^T with Z V orthonormal, so A_i N_{i-1} and
A_i Z share their singular values, (A_i N_{i-1})^+ = Z V S^-1 U^T, and
N_i = Z (I - V_r V_r^T) Z^T = Z' Z'^T with Z' = Z V_{r:} (the right singular vectors whose
singular value was neglected or zero). Hence one small SVD per level, no n x n products.

Threshold choice (000 gives no value): the threshold is ABSOLUTE by default -- singular values
s <= sv_threshold of A_i N_{i-1} are treated as zero -- which bounds every level's pseudoinverse
by ||(A_i N_{i-1})^+||_2 <= 1 / sv_threshold, hence the step
||x_i - x_{i-1}|| <= ||b_i - A_i x_{i-1}|| / sv_threshold. A threshold relative to the largest
singular value of the *projected* matrix (numpy's rcond) would be wrong here: a single row that
is almost in the row space of higher levels has one tiny singular value which a relative test
never drops. With ``sv_relative=True`` the threshold is ``sv_threshold * ||A_i||_F`` (Frobenius
norm of the *unprojected* A_i), which is scale-invariant per level and still catches that case.

Empty levels (A_i of shape (0, n)) and all-zero rows contribute nothing and rank 0. Inputs must be
finite (ValueError otherwise), so that bad data never becomes a NaN command silently.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Sequence

import numpy as np


@dataclass
class TaskPriorityResult:
    """Solution of the priority stack.

    Attributes:
        qdd: x_M, the commanded joint accelerations (n,) in rad/s^2 (or m/s^2 per joint type).
        contributions: x_i - x_{i-1} per level (n,) each; they sum to ``qdd``.
        ranks: rank of A_i N_{i-1} per level, after the singular-value threshold.
        null_dims: dimension of the null space left after each level (n - sum of ranks so far).
    """

    qdd: np.ndarray
    contributions: list[np.ndarray]
    ranks: list[int]
    null_dims: list[int] = field(default_factory=list)


def checked_threshold(n: int, sv_threshold: float) -> float:
    """float(sv_threshold), after the argument checks of solve_task_priority (shared with the
    compiled wrapper). Raises ValueError: n < 0, sv_threshold < 0 or NaN."""
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    thr = float(sv_threshold)
    if not thr >= 0.0:
        raise ValueError(f"sv_threshold must be >= 0, got {sv_threshold!r}")
    return thr


def level_arrays(i: int, A_in: np.ndarray, b_in: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(A (m, n), b (m,)) float arrays of level i (0-based) with the shape rules of
    solve_task_priority (a 1-D A_i of length n is one row, a scalar b_i one entry; shared with
    the compiled wrapper). Raises ValueError naming the level on a shape mismatch."""
    A = np.asarray(A_in, dtype=float)
    if A.ndim == 1:
        A = A.reshape(1, -1) if A.size else A.reshape(0, n)
    b = np.asarray(b_in, dtype=float).reshape(-1)
    if A.ndim != 2 or A.shape[1] != n or b.shape[0] != A.shape[0]:
        raise ValueError(
            f"level {i + 1}: A must be (m, {n}) and b (m,), got A {A.shape}, b {b.shape}"
        )
    return A, b


def solve_task_priority(
    tasks: Sequence[tuple[np.ndarray, np.ndarray]],
    n: int,
    sv_threshold: float = 1e-6,
    sv_relative: bool = False,
) -> TaskPriorityResult:
    """Solve the prioritised stack A_i x = b_i (000 Eqs 4-6, 001 Eqs 5-7).

    Args:
        tasks: ordered (A_i, b_i), highest priority first; A_i (m_i, n), b_i (m_i,) (m_i may be 0;
            a 1-D A_i of length n is read as one row, a scalar b_i as a length-1 vector).
        n: number of unknowns (joints).
        sv_threshold: singular values of A_i N_{i-1} at or below this are neglected; absolute
            (units of A_i) unless ``sv_relative``.
        sv_relative: if True the threshold of level i is ``sv_threshold * ||A_i||_F``.

    Returns:
        TaskPriorityResult(qdd, contributions, ranks, null_dims).

    Raises:
        ValueError: shape mismatch or non-finite A_i / b_i.
    """
    thr_abs = checked_threshold(n, sv_threshold)
    x = np.zeros(n)
    contributions: list[np.ndarray] = []
    ranks: list[int] = []
    null_dims: list[int] = []
    Z: np.ndarray | None = None  # None means the full space (N_0 = I) without building I.
    k = n
    M = len(tasks)
    for i, (A_in, b_in) in enumerate(tasks):
        A, b = level_arrays(i, A_in, b_in, n)
        m = A.shape[0]
        # One reduction per level: a NaN/inf anywhere makes the sum non-finite (a finite-input
        # overflow to inf would only come from absurd magnitudes, also rejected).
        if m and not math.isfinite(A.sum() + b.sum()):
            raise ValueError(f"level {i + 1}: non-finite entries in A or b")
        if m == 0 or k == 0 or not A.any():
            # Empty level, no freedom left, or all-zero rows (e.g. every one-side constraint of
            # the level inactive, 000 Eq 17): rank 0, nothing to add, nothing to project out.
            contributions.append(np.zeros(n))
            ranks.append(0)
            null_dims.append(k)
            continue
        AZ = A if Z is None else A @ Z
        last = i == M - 1
        # The null-space basis is needed for the following levels only.
        U, s, Vt = np.linalg.svd(AZ, full_matrices=not last)
        thr = thr_abs * np.linalg.norm(A) if sv_relative else thr_abs
        r = int(np.count_nonzero(s > thr))
        if r:
            res = b - A @ x
            y = Vt[:r].T @ ((U[:, :r].T @ res) / s[:r])
            dx = y if Z is None else Z @ y
            x = x + dx
        else:
            dx = np.zeros(n)
        contributions.append(dx)
        ranks.append(r)
        if not last and r:
            V_null = Vt[r:].T
            Z = V_null if Z is None else Z @ V_null
        k -= r
        null_dims.append(k)
    return TaskPriorityResult(qdd=x, contributions=contributions, ranks=ranks, null_dims=null_dims)


def null_space_projector(
    tasks: Sequence[tuple[np.ndarray, np.ndarray]] | Sequence[np.ndarray],
    n: int,
    sv_threshold: float = 1e-6,
) -> np.ndarray:
    """N_M of 000 Eq 6 computed literally (n x n), for tests and diagnostics (not the hot path).

    Accepts either (A_i, b_i) pairs or bare A_i matrices.
    """
    N = np.eye(n)
    for item in tasks:
        A = np.asarray(item[0] if isinstance(item, tuple) else item, dtype=float).reshape(-1, n)
        if A.shape[0] == 0:
            continue
        AN = A @ N
        N = N @ (np.eye(n) - thresholded_pinv(AN, sv_threshold) @ AN)
    return N


def thresholded_pinv(A: np.ndarray, sv_threshold: float = 1e-6) -> np.ndarray:
    """Moore-Penrose pseudoinverse neglecting singular values <= sv_threshold (absolute)."""
    A = np.asarray(A, dtype=float)
    if A.size == 0:
        return np.zeros((A.shape[1], A.shape[0]))
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    keep = s > sv_threshold
    return (Vt[keep].T / s[keep]) @ U[:, keep].T
