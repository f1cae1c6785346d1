"""The compiled task-priority solver (hrc_drake/control/compiled/task_priority.py) against the numpy
reference solve_task_priority (hrc_drake/control/task_priority.py, 000 Eqs 4-6 / 001 Eqs 5-7):
same ranks and null-space dimensions, same q̈ and per-level contributions to 1e-12 on the
papers' stack shapes; on random ill-conditioned stacks both carry the rounding error
eps·κ·|x| of the problem, so there the bound is scaled by the conditioning (docstring of
``_tolerance``). Also the small SVD kernel against numpy, near-threshold singular values,
all-zero / empty levels, the relative threshold and the ValueErrors.
"""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.control.compiled.small_svd import svd as small_svd
from hrc_drake.control.compiled.task_priority import (pack_tasks, solve_packed, solve_packed_into,
                                                      solve_task_priority_compiled)
from hrc_drake.control.task_priority import solve_task_priority, thresholded_pinv

THR = 1e-6


def _jacobian(n, rng):
    J = rng.standard_normal((6, n))
    J[:3] *= 0.5
    return J


def _arm_jacobian(n, rng):
    """A 6 x n Jacobian of an arm away from singularities: singular values in [0.3, 1.5]
    (m/rad and rad/rad scales; the KR6 / Sawyer / iiwa at the cells' configurations)."""
    U, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    S = np.zeros((6, n))
    S[np.arange(6), np.arange(6)] = rng.uniform(0.3, 1.5, 6)
    return U @ S @ V.T


def _paper_stack(n, rows, rng, first_inactive=False, partly_inactive=False):
    """Levels shaped like the papers' (hrc_drake/benchmarks/control.py): unit gradient / selector
    rows times J, the pose level J, the home level I; optionally one-side rows switched off."""
    J = _arm_jacobian(n, rng)
    tasks = []
    for i, m in enumerate(rows):
        if m == n and i == len(rows) - 1 and m != 6:
            A = np.eye(n)
        elif m == 6:
            A = J.copy()
        else:
            H, _ = np.linalg.qr(rng.standard_normal((6, m)))
            A = (H.T * rng.uniform(0.5, 2.0, m)[:, None]) @ J
        if i == 0 and first_inactive:
            A = np.zeros_like(A)
        if partly_inactive and i < 2 and m > 1:
            A[rng.integers(0, m)] = 0.0
        tasks.append((A, rng.standard_normal(m)))
    return tasks


PAPER_SHAPES = [
    (6, [2, 2, 6]),        # 000 sanding, KR6
    (7, [3, 1, 6, 7]),     # 001 guided, Sawyer
    (7, [1, 3, 6, 7]),     # 003 WR, iiwa
    (6, [1, 3, 2]),        # 003 STR, KR6
    (6, [3, 1, 6, 6]),
    (7, [2, 2, 6]),
]


def _compare_exact(tasks, n, tol=1e-12, **kw):
    ref = solve_task_priority(tasks, n, **kw)
    got = solve_task_priority_compiled(tasks, n, **kw)
    assert got.ranks == ref.ranks
    assert got.null_dims == ref.null_dims
    assert np.max(np.abs(got.qdd - ref.qdd), initial=0.0) <= tol
    for a, b in zip(got.contributions, ref.contributions):
        assert np.max(np.abs(a - b), initial=0.0) <= tol
    return ref, got


@pytest.mark.parametrize("n, rows", PAPER_SHAPES)
def test_paper_shapes_equal_reference(n, rows):
    """Same ranks always; q̈ and contributions within 1e-12 absolute whenever the stack is
    conditioned like an arm away from singularities (κ max(1, |x|) ≤ 20, most of these random
    stacks), else within the conditioning bound of ``_tolerance``."""
    rng = np.random.default_rng(n * 100 + len(rows))
    strict = 0
    for trial in range(60):
        variant = trial % 3
        tasks = _paper_stack(n, rows, rng, first_inactive=variant == 1, partly_inactive=variant == 2)
        tol = _tolerance(tasks, n, solve_task_priority(tasks, n).qdd)
        _compare_exact(tasks, n, tol=tol)
        strict += tol == 1e-12
    assert strict >= 30


def _tolerance(tasks, n, x, thr=THR, relative=False):
    """1e-12, or for an ill-conditioned stack 5e-14 κ max(1, |x|∞), κ = max over levels of
    ||A_i||₂ / (smallest kept singular value of A_i N_{i−1}): both the reference and the compiled
    solver compute x to about eps κ |x| (measured ≤ 4.2e-15 κ max(1, |x|) on these stacks), so
    two correct solvers differ by that much, whatever the SVD."""
    N = np.eye(n)
    kappa = 1.0
    for A, _ in tasks:
        A = np.asarray(A, float).reshape(-1, n)
        if A.shape[0] == 0 or not A.any():
            continue
        AN = A @ N
        s = np.linalg.svd(AN, compute_uv=False)
        t = thr * np.linalg.norm(A) if relative else thr
        kept = s[s > t]
        if kept.size:
            kappa = max(kappa, np.linalg.norm(A, 2) / kept.min())
        N = N @ (np.eye(n) - thresholded_pinv(AN, t) @ AN)
    return max(1e-12, 5e-14 * kappa * max(1.0, float(np.max(np.abs(x), initial=0.0))))


def _jacobi_longdouble(G):
    """(U S, s, V) of G by one-sided Jacobi in np.longdouble (x87 extended, 64-bit mantissa)."""
    G = G.copy()
    q = G.shape[1]
    V = np.eye(q, dtype=np.longdouble)
    one = np.longdouble(1)
    for _ in range(80):
        rotated = False
        for i in range(q - 1):
            for j in range(i + 1, q):
                a, b, g = G[:, i] @ G[:, i], G[:, j] @ G[:, j], G[:, i] @ G[:, j]
                if a == 0 or b == 0 or abs(g) <= np.longdouble(1e-19) * np.sqrt(a * b):
                    continue
                rotated = True
                z = (b - a) / (2 * g)
                t = np.copysign(one, z) / (abs(z) + np.sqrt(one + z * z))
                c = one / np.sqrt(one + t * t)
                sn = c * t
                G[:, [i, j]] = np.stack([c * G[:, i] - sn * G[:, j], sn * G[:, i] + c * G[:, j]], 1)
                V[:, [i, j]] = np.stack([c * V[:, i] - sn * V[:, j], sn * V[:, i] + c * V[:, j]], 1)
        if not rotated:
            break
    return G, np.sqrt((G * G).sum(axis=0)), V


def _solve_longdouble(tasks, n, thr=THR):
    """000 Eqs 5-6 literally (projectors N_i), in extended precision: the truth the two float64
    solvers are measured against."""
    x = np.zeros(n, dtype=np.longdouble)
    N = np.eye(n, dtype=np.longdouble)
    for A, b in tasks:
        A = np.asarray(A, dtype=np.longdouble).reshape(-1, n)
        if A.shape[0] == 0 or not A.any():
            continue
        AN = A @ N
        G, s, V = _jacobi_longdouble(AN)
        pinv = np.zeros((n, A.shape[0]), dtype=np.longdouble)
        for j in np.flatnonzero(s > thr):
            pinv += np.outer(V[:, j], G[:, j]) / (s[j] * s[j])
        x = x + pinv @ (np.asarray(b, dtype=np.longdouble) - A @ x)
        N = N @ (np.eye(n, dtype=np.longdouble) - pinv @ AN)
    return x


@pytest.mark.parametrize("n, rows", [(6, [1, 3, 2]), (7, [1, 3, 6, 7])])
def test_as_accurate_as_the_reference(n, rows):
    """Against extended precision, the compiled solver's error is of the reference's size (the
    differences between the two above are the problem's conditioning, not a worse SVD)."""
    rng = np.random.default_rng(5 + n)
    err_ref, err_cmp = [], []
    for _ in range(25):
        tasks = _paper_stack(n, rows, rng)
        exact = _solve_longdouble(tasks, n)
        err_ref.append(float(np.max(np.abs(solve_task_priority(tasks, n).qdd - exact))))
        err_cmp.append(float(np.max(np.abs(solve_task_priority_compiled(tasks, n).qdd - exact))))
    assert max(err_cmp) <= 3.0 * max(err_ref) + 1e-14
    assert np.median(err_cmp) <= 3.0 * np.median(err_ref) + 1e-15


def _random_stack(n, rng):
    M = int(rng.integers(1, 9))
    tasks = []
    for _ in range(M):
        m = int(rng.integers(0, 8))
        A = rng.standard_normal((m, n)) * (10.0 ** rng.uniform(-1, 1))
        if m > 1 and rng.random() < 0.3:
            A[-1] = 2.0 * A[0]                       # rank-deficient level
        if rng.random() < 0.15:
            A[:] = 0.0                               # one-side level, every row inactive
        elif m and rng.random() < 0.2:
            A[rng.integers(0, m)] = 0.0              # one inactive row
        tasks.append((A, rng.standard_normal(m)))
    return tasks


@pytest.mark.parametrize("n", [6, 7, 14])
@pytest.mark.parametrize("relative", [False, True])
def test_random_stacks_equal_reference(n, relative):
    rng = np.random.default_rng(n + 1000 * relative)
    zero_levels = deficient = 0
    for _ in range(150):
        tasks = _random_stack(n, rng)
        ref = solve_task_priority(tasks, n, THR, relative)
        got = solve_task_priority_compiled(tasks, n, THR, relative)
        assert got.ranks == ref.ranks
        assert got.null_dims == ref.null_dims
        tol = _tolerance(tasks, n, ref.qdd, THR, relative)
        assert np.max(np.abs(got.qdd - ref.qdd)) <= tol
        for a, b in zip(got.contributions, ref.contributions):
            assert np.max(np.abs(a - b)) <= tol
        zero_levels += sum(1 for A, _ in tasks if A.shape[0] and not A.any())
        deficient += sum(1 for (A, _), r in zip(tasks, ref.ranks) if 0 < r < min(A.shape))
    assert zero_levels > 0 and deficient > 0


def _with_singular_values(m, k, s, rng):
    U, _ = np.linalg.qr(rng.standard_normal((m, m)))
    V, _ = np.linalg.qr(rng.standard_normal((k, k)))
    S = np.zeros((m, k))
    S[np.arange(len(s)), np.arange(len(s))] = s
    return U @ S @ V.T


@pytest.mark.parametrize("n", [6, 7, 14])
def test_near_threshold_singular_values(n):
    """Singular values 1e-6 relative (1e-12 absolute) on either side of the threshold: the same
    rank decisions as LAPACK, and the same x up to the conditioning (_tolerance)."""
    rng = np.random.default_rng(7 + n)
    for above in (True, False):
        for _ in range(10):
            near = THR * (1.0 + 1e-6) if above else THR * (1.0 - 1e-6)
            A1 = _with_singular_values(3, n, [1.3, 0.4, near], rng)
            A2 = _jacobian(n, rng)
            tasks = [(A1, rng.standard_normal(3)), (A2, rng.standard_normal(6))]
            ref = solve_task_priority(tasks, n, THR)
            got = solve_task_priority_compiled(tasks, n, THR)
            assert ref.ranks[0] == (3 if above else 2)
            assert got.ranks == ref.ranks and got.null_dims == ref.null_dims
            assert np.max(np.abs(got.qdd - ref.qdd)) <= _tolerance(tasks, n, ref.qdd)
    # the relative threshold of a level: THR ||A_i||_F
    A = _with_singular_values(2, n, [2.0, 1.0], rng)
    fro = np.linalg.norm(A)
    for factor, rank in ((0.999999, 2), (1.000001, 1)):
        thr = factor * 1.0 / fro                     # threshold × ||A||_F = factor × s_2
        tasks = [(A, np.ones(2))]
        got = solve_task_priority_compiled(tasks, n, thr, sv_relative=True)
        assert got.ranks == solve_task_priority(tasks, n, thr, sv_relative=True).ranks == [rank]


def test_zero_empty_and_exhausted_levels():
    rng = np.random.default_rng(3)
    n = 7
    J = _jacobian(n, rng)
    tasks = [(np.zeros((0, n)), np.zeros(0)), (np.zeros((2, n)), np.ones(2)), (J, rng.standard_normal(6)),
             (np.eye(n), rng.standard_normal(n)), (J[:2], np.ones(2)), (np.zeros(n), 1.0)]
    ref, got = _compare_exact(tasks, n)
    assert got.ranks == [0, 0, 6, 1, 0, 0] and got.null_dims == [7, 7, 1, 0, 0, 0]
    # n = 0, no levels, a single full-rank level
    assert solve_task_priority_compiled([], 6).qdd.tolist() == [0.0] * 6
    assert solve_task_priority_compiled([(np.zeros((2, 0)), np.ones(2))], 0).ranks == [0]
    _compare_exact([(J, np.ones(6))], n)


def test_kernels_on_packed_arrays_equal_wrapper():
    rng = np.random.default_rng(11)
    n, rows = 7, [3, 1, 6, 7]
    tasks = _paper_stack(n, rows, rng)
    A, b, level_rows = pack_tasks(tasks, n)
    assert A.shape == (17, n) and level_rows.dtype == np.int64
    qdd, ranks = solve_packed(A, b, level_rows, THR, False)
    ref = solve_task_priority(tasks, n)
    assert np.max(np.abs(qdd - ref.qdd)) <= 1e-12 and ranks.tolist() == ref.ranks
    x = np.empty(n)
    rk, nd, contrib = np.empty(4, np.int64), np.empty(4, np.int64), np.empty((4, n))
    assert solve_packed_into(A, b, level_rows, THR, False, x, rk, nd, contrib) == -1
    assert np.allclose(contrib.sum(axis=0), x, atol=1e-12) and nd.tolist() == ref.null_dims
    b[5] = np.nan
    assert solve_packed_into(A, b, level_rows, THR, False, x, rk, nd, contrib) == 2   # level 3
    assert np.all(np.isnan(solve_packed(A, b, level_rows, THR, False)[0]))


def test_value_errors_like_reference():
    n = 6
    good = (np.ones((1, n)), np.ones(1))
    for bad_level in ((np.array([[np.nan] * n]), np.ones(1)), (np.ones((1, n)), np.array([np.inf]))):
        tasks = [good, bad_level]
        with pytest.raises(ValueError, match="level 2: non-finite"):
            solve_task_priority(tasks, n)
        with pytest.raises(ValueError, match="level 2: non-finite"):
            solve_task_priority_compiled(tasks, n)
    for tasks in ([(np.ones((2, n)), np.ones(3))], [(np.ones((2, n + 1)), np.ones(2))]):
        with pytest.raises(ValueError, match="level 1: A must be"):
            solve_task_priority_compiled(tasks, n)
    with pytest.raises(ValueError, match="n must be"):
        solve_task_priority_compiled([], -1)
    with pytest.raises(ValueError, match="sv_threshold"):
        solve_task_priority_compiled([good], n, sv_threshold=float("nan"))


@pytest.mark.parametrize("shape", [(1, 6), (3, 7), (6, 6), (7, 7), (6, 14), (14, 6), (2, 14)])
def test_small_svd_against_numpy(shape):
    rng = np.random.default_rng(sum(shape))
    for rank in range(0, min(shape) + 1):
        A = rng.standard_normal((shape[0], rank)) @ rng.standard_normal((rank, shape[1]))
        U, s, Vt = small_svd(A)
        s_ref = np.linalg.svd(A, compute_uv=False)
        assert np.max(np.abs(s - s_ref), initial=0.0) <= 1e-13 * max(1.0, s_ref.max(initial=0.0))
        assert np.allclose(U @ np.diag(s) @ Vt, A, atol=1e-13)
        assert np.allclose(U.T @ U, np.eye(U.shape[1]), atol=1e-13)
        assert np.allclose(Vt @ Vt.T, np.eye(Vt.shape[0]), atol=1e-13)
