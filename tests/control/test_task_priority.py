"""Task-priority recursion (000 Eqs 4-6, 001 Eqs 5-7) against independent references."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.control.task_priority import (
    null_space_projector,
    solve_task_priority,
    thresholded_pinv,
)

RNG = np.random.default_rng(11)


def _literal_recursion(tasks, n, thr=1e-6):
    """000 Eqs 5-6 written out with n x n projectors."""
    x, N = np.zeros(n), np.eye(n)
    for A, b in tasks:
        A = np.asarray(A, float).reshape(-1, n)
        if A.shape[0] == 0:
            continue
        AN = A @ N
        P = thresholded_pinv(AN, thr)
        x = x + P @ (np.asarray(b, float) - A @ x)
        N = N @ (np.eye(n) - P @ AN)
    return x


def _lexicographic_reference(tasks, n):
    """Hierarchical least squares by equality-constrained LS (KKT), then the minimum-norm point.

    Level i minimises ||A_i x - b_i|| subject to A_j x = c_j (j < i), where c_j is the (unique)
    optimal value A_j x of level j; finally the minimum-norm x satisfying all A_j x = c_j.
    Independent of pseudoinverse recursions and null-space projectors.
    """
    C_rows, c_vals = np.zeros((0, n)), np.zeros(0)
    values = []
    for A, b in tasks:
        A = np.asarray(A, float).reshape(-1, n)
        b = np.asarray(b, float).reshape(-1)
        m, p = A.shape[0], C_rows.shape[0]
        if m == 0:
            values.append(np.zeros(0))
            continue
        # KKT of min 1/2||A x - b||^2 s.t. C x = c
        K = np.block([[A.T @ A, C_rows.T], [C_rows, np.zeros((p, p))]])
        rhs = np.concatenate([A.T @ b, c_vals])
        sol = np.linalg.lstsq(K, rhs, rcond=None)[0]
        val = A @ sol[:n]
        values.append(val)
        C_rows = np.vstack([C_rows, A])
        c_vals = np.concatenate([c_vals, val])
    # minimum-norm x with C x = c (consistent system): x = C^T y, C C^T y = c
    if C_rows.shape[0] == 0:
        return np.zeros(n), values
    y = np.linalg.lstsq(C_rows @ C_rows.T, c_vals, rcond=None)[0]
    return C_rows.T @ y, values


def _random_tasks(n, rows, rng, rank=None):
    tasks = []
    for i, m in enumerate(rows):
        A = rng.standard_normal((m, n))
        if rank is not None and rank[i] is not None and m:
            A = rng.standard_normal((m, rank[i])) @ rng.standard_normal((rank[i], n))
        tasks.append((A, rng.standard_normal(m)))
    return tasks


@pytest.mark.parametrize(
    "n,rows",
    [(6, [2, 2, 6]), (7, [3, 1, 6, 7]), (7, [1, 2, 2]), (6, [6]), (3, [1, 1, 1, 1]), (7, [2, 2, 2, 2, 2])],
)
def test_matches_lexicographic_reference_and_literal_recursion(n, rows):
    for _ in range(10):
        tasks = _random_tasks(n, rows, RNG)
        res = solve_task_priority(tasks, n)
        x_ref, values = _lexicographic_reference(tasks, n)
        np.testing.assert_allclose(res.qdd, x_ref, atol=1e-8)
        for (A, _), v in zip(tasks, values):
            np.testing.assert_allclose(A @ res.qdd, v, atol=1e-8)
        np.testing.assert_allclose(res.qdd, _literal_recursion(tasks, n), atol=1e-9)
        np.testing.assert_allclose(sum(res.contributions), res.qdd, atol=1e-12)
        # ranks: each level gets min(rows, remaining freedom) for generic matrices
        free = n
        for m, r, k in zip(rows, res.ranks, res.null_dims):
            assert r == min(m, free)
            free -= r
            assert k == free


def test_strict_priority_lower_levels_never_change_higher_residuals():
    n = 7
    for _ in range(20):
        tasks = _random_tasks(n, [3, 1, 6, 7], RNG)
        for i in range(1, len(tasks)):
            upper = solve_task_priority(tasks[:i], n).qdd
            full = solve_task_priority(tasks, n).qdd
            for A, b in tasks[:i]:
                np.testing.assert_allclose(A @ full, A @ upper, atol=1e-9)
            # changing a lower level's b by a lot still leaves the higher levels untouched
            perturbed = list(tasks)
            perturbed[i] = (tasks[i][0], tasks[i][1] + 100.0 * RNG.standard_normal(tasks[i][1].shape))
            other = solve_task_priority(perturbed, n).qdd
            for A, b in tasks[:i]:
                np.testing.assert_allclose(A @ other, A @ upper, atol=1e-7)


def test_feasible_stack_is_solved_exactly():
    n = 7
    x_true = RNG.standard_normal(n)
    A1, A2, A3 = RNG.standard_normal((2, n)), RNG.standard_normal((1, n)), RNG.standard_normal((3, n))
    res = solve_task_priority([(A1, A1 @ x_true), (A2, A2 @ x_true), (A3, A3 @ x_true)], n)
    for A in (A1, A2, A3):
        np.testing.assert_allclose(A @ res.qdd, A @ x_true, atol=1e-10)


def test_rank_deficient_levels():
    n = 6
    for _ in range(10):
        tasks = _random_tasks(n, [3, 4, 6], RNG, rank=[1, 2, None])
        res = solve_task_priority(tasks, n)
        assert res.ranks == [1, 2, 3]
        x_ref, values = _lexicographic_reference(tasks, n)
        np.testing.assert_allclose(res.qdd, x_ref, atol=1e-8)
        np.testing.assert_allclose(res.qdd, _literal_recursion(tasks, n), atol=1e-9)
    # a level whose rows lie entirely in the higher levels' row space adds nothing
    A1 = RNG.standard_normal((2, n))
    A2 = RNG.standard_normal((3, 2)) @ A1
    res = solve_task_priority([(A1, RNG.standard_normal(2)), (A2, RNG.standard_normal(3))], n)
    assert res.ranks == [2, 0]
    np.testing.assert_allclose(res.contributions[1], 0.0, atol=1e-12)


def test_empty_and_all_zero_levels():
    n = 7
    A1, b1 = RNG.standard_normal((2, n)), RNG.standard_normal(2)
    A3, b3 = RNG.standard_normal((6, n)), RNG.standard_normal(6)
    base = solve_task_priority([(A1, b1), (A3, b3)], n)
    for filler in [(np.zeros((0, n)), np.zeros(0)), (np.zeros((2, n)), np.zeros(2)), (np.zeros((2, n)), np.ones(2))]:
        res = solve_task_priority([(A1, b1), filler, (A3, b3)], n)
        np.testing.assert_allclose(res.qdd, base.qdd, atol=1e-12)
        assert res.ranks == [2, 0, 5]
        np.testing.assert_array_equal(res.contributions[1], 0.0)
        assert res.null_dims == [5, 5, 0]
    # all levels empty / no levels
    res = solve_task_priority([(np.zeros((0, n)), np.zeros(0))], n)
    np.testing.assert_array_equal(res.qdd, np.zeros(n))
    assert res.ranks == [0]
    res = solve_task_priority([], n)
    assert res.qdd.shape == (n,) and res.ranks == [] and res.contributions == []
    # a level after the freedom is exhausted contributes nothing
    res = solve_task_priority([(np.eye(n), np.ones(n)), (A1, b1)], n)
    assert res.ranks == [n, 0]
    np.testing.assert_allclose(res.qdd, np.ones(n))


def test_single_row_and_scalar_b_accepted():
    n = 4
    a = np.array([1.0, 2.0, 0.0, 0.0])
    res = solve_task_priority([(a, 3.0)], n)
    np.testing.assert_allclose(res.qdd, a * 3.0 / (a @ a))


def test_threshold_keeps_output_bounded_near_singularity():
    n, thr = 6, 1e-6
    A1 = RNG.standard_normal((2, n))
    b1 = RNG.standard_normal(2)
    e = RNG.standard_normal(n)
    e_perp = e - A1.T @ np.linalg.solve(A1 @ A1.T, A1 @ e)
    e_perp /= np.linalg.norm(e_perp)  # unit vector in the null space of A1
    b2 = np.array([1.0])
    x1 = solve_task_priority([(A1, b1)], n).qdd
    for eps in np.logspace(-3, -10, 29):
        a2 = (A1[0] + eps * e_perp).reshape(1, n)  # almost in the row space of level 1
        res = solve_task_priority([(A1, b1), (a2, b2)], n, sv_threshold=thr)
        residual = abs(b2[0] - a2[0] @ x1)
        assert np.all(np.isfinite(res.qdd))
        assert np.linalg.norm(res.contributions[1]) <= residual / thr * (1 + 1e-9)
        if eps < 0.5 * thr:
            assert res.ranks[1] == 0
            np.testing.assert_allclose(res.qdd, x1, atol=1e-12)
        elif eps > 2 * thr:
            assert res.ranks[1] == 1
            # level 2 solved exactly inside the null space of level 1 (round-off grows as 1/eps^2)
            np.testing.assert_allclose(a2 @ res.qdd, b2, atol=1e-9 + 1e-15 / eps**2)
            np.testing.assert_allclose(A1 @ res.qdd, A1 @ x1, atol=1e-9)


def test_relative_threshold_is_scale_invariant():
    n = 6
    A1 = RNG.standard_normal((2, n))
    a2 = (A1[0] + 1e-5 * RNG.standard_normal(n)).reshape(1, n)
    tasks = [(A1, np.ones(2)), (a2, np.ones(1))]
    for scale in (1e-6, 1.0, 1e6):
        scaled = [(A * scale, b * scale) for A, b in tasks]
        res_abs = solve_task_priority(scaled, n, sv_threshold=1e-4)
        res_rel = solve_task_priority(scaled, n, sv_threshold=1e-4, sv_relative=True)
        assert res_rel.ranks == [2, 0]
        if scale == 1e6:
            assert res_abs.ranks == [2, 1]  # absolute threshold depends on the units of A


@pytest.mark.parametrize(
    "tasks",
    [
        [(np.full((1, 3), np.nan), np.zeros(1))],
        [(np.ones((1, 3)), np.array([np.inf]))],
        [(np.ones((2, 3)), np.zeros(3))],
        [(np.ones((2, 4)), np.zeros(2))],
    ],
)
def test_rejects_bad_input(tasks):
    with pytest.raises(ValueError):
        solve_task_priority(tasks, 3)


def test_null_space_projector_matches_solver_null_dims():
    n = 7
    tasks = _random_tasks(n, [3, 1], RNG)
    N = null_space_projector(tasks, n)
    res = solve_task_priority(tasks + [(np.eye(n), RNG.standard_normal(n))], n)
    assert int(round(np.trace(N))) == res.null_dims[1] == 3
    # the last level's contribution lies in the null space of the first two
    np.testing.assert_allclose(N @ res.contributions[2], res.contributions[2], atol=1e-10)
    for A, _ in tasks:
        np.testing.assert_allclose(A @ N, 0.0, atol=1e-10)
