"""TaskPrioritySolver (hrc_drake/systems/controller/task_priority_solver.py) alone: the priority
recursion, dropped levels, empty levels, the predictive one-side rows."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.common.value import AbstractValue

from hrc_drake.control.task_priority import solve_task_priority
from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver
from hrc_drake.systems.controller.types import TaskEquation


RNG_SEED = 7


def _tasks(rng, n=6, rows=(2, 2, 6)):
    return [TaskEquation(rng.standard_normal((m, n)), rng.standard_normal(m), f"l{i}")
            for i, m in enumerate(rows)]


def _solver_ctx(solver, tasks):
    ctx = solver.CreateDefaultContext()
    for i, t in enumerate(tasks):
        solver.GetInputPort(f"task_{i}").FixValue(ctx, AbstractValue.Make(t))
    return ctx


def test_solver_matches_priority_recursion_and_reports_levels():
    rng = np.random.default_rng(RNG_SEED)
    tasks = _tasks(rng)
    solver = TaskPrioritySolver(6, 3, sv_threshold=1e-6)
    ctx = _solver_ctx(solver, tasks)
    ref = solve_task_priority([(t.A, t.b) for t in tasks], 6, 1e-6)
    qdd = solver.GetOutputPort("qdd_cmd").Eval(ctx)
    np.testing.assert_allclose(qdd, ref.qdd, atol=1e-12)
    levels = [solver.GetOutputPort(f"qdd_level{i + 1}").Eval(ctx) for i in range(3)]
    np.testing.assert_allclose(sum(levels), qdd, atol=1e-12)
    for lv, c in zip(levels, ref.contributions):
        np.testing.assert_allclose(lv, c, atol=1e-12)
    np.testing.assert_array_equal(solver.GetOutputPort("solver_rank").Eval(ctx), [2, 2, 2])
    np.testing.assert_array_equal(solver.GetOutputPort("level_dropped").Eval(ctx), [0, 0, 0])
    # level 1 is satisfied exactly (highest priority, full row rank)
    np.testing.assert_allclose(tasks[0].A @ qdd, tasks[0].b, atol=1e-10)


def test_solver_drops_non_finite_level_and_never_outputs_nan():
    rng = np.random.default_rng(RNG_SEED + 3)
    tasks = _tasks(rng)
    bad = TaskEquation(tasks[1].A.copy(), tasks[1].b.copy(), "bad")
    bad.b[1] = np.nan
    solver = TaskPrioritySolver(6, 3)
    ctx = _solver_ctx(solver, [tasks[0], bad, tasks[2]])
    qdd = solver.GetOutputPort("qdd_cmd").Eval(ctx)
    assert np.all(np.isfinite(qdd))
    np.testing.assert_array_equal(solver.GetOutputPort("level_dropped").Eval(ctx), [0, 1, 0])
    np.testing.assert_array_equal(solver.GetOutputPort("solver_rank").Eval(ctx), [2, 0, 4])
    np.testing.assert_array_equal(solver.GetOutputPort("qdd_level2").Eval(ctx), np.zeros(6))
    ref = solve_task_priority([(tasks[0].A, tasks[0].b), (np.zeros((0, 6)), np.zeros(0)),
                               (tasks[2].A, tasks[2].b)], 6)
    np.testing.assert_allclose(qdd, ref.qdd, atol=1e-12)
    # infinite entry in A of the top level: dropped too
    top = TaskEquation(tasks[0].A.copy(), tasks[0].b.copy())
    top.A[0, 0] = np.inf
    solver.GetInputPort("task_0").FixValue(ctx, AbstractValue.Make(top))
    assert np.all(np.isfinite(solver.GetOutputPort("qdd_cmd").Eval(ctx)))
    np.testing.assert_array_equal(solver.GetOutputPort("level_dropped").Eval(ctx), [1, 1, 0])


def test_solver_empty_levels_and_shape_errors():
    solver = TaskPrioritySolver(6, 2)
    ctx = _solver_ctx(solver, [TaskEquation.empty(6), TaskEquation.empty(6)])
    np.testing.assert_array_equal(solver.GetOutputPort("qdd_cmd").Eval(ctx), np.zeros(6))
    np.testing.assert_array_equal(solver.GetOutputPort("solver_rank").Eval(ctx), [0, 0])
    solver.GetInputPort("task_1").FixValue(ctx, AbstractValue.Make(TaskEquation(np.ones((2, 5)), np.ones(2))))
    with pytest.raises(ValueError, match="task_1"):
        solver.GetOutputPort("qdd_cmd").Eval(ctx)


def test_solver_activates_predictive_one_side_rows_one_step_ahead():
    """A level carrying OneSideRows (hrc_drake/control/one_side.py): the solver adds the row that
    the lower level's command would violate at the next tick, holds it at φ_{k+1} = 0, and says so
    on "one_side_active"; without a prediction, the level's non-zero rows are reported."""
    from hrc_drake.control.one_side import OneSideRows
    from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver
    from hrc_drake.systems.controller.types import TaskEquation

    n, T_s = 2, 0.01
    rows = OneSideRows(phi=np.array([-0.01, -0.5]), phi_free=np.array([-0.01, -0.5]),
                       L=np.array([[1.0, 0.0], [0.0, 1.0]]), T_s=T_s, reach_rate=np.array([0.65, 0.65]))
    level1 = TaskEquation(A=np.zeros((2, n)), b=np.zeros(2), name="l1", one_side=rows)
    level2 = TaskEquation(A=np.eye(n), b=np.array([5.0, 5.0]), name="l2")
    solver = TaskPrioritySolver(n, 2, one_side_rows=(2,))
    ctx = solver.CreateDefaultContext()
    solver.GetInputPort("task_0").FixValue(ctx, level1)
    solver.GetInputPort("task_1").FixValue(ctx, level2)
    qdd = solver.GetOutputPort("qdd_cmd").Eval(ctx)
    assert list(solver.GetOutputPort("one_side_active").Eval(ctx)) == [1.0, 0.0]
    assert rows.predicted(qdd)[0] == pytest.approx(0.0, abs=1e-12)   # held on φ = 0
    assert qdd[1] == pytest.approx(5.0)                               # the free row lets level 2 act
    paper = TaskEquation(A=np.array([[0.0, 0.0], [0.0, 2.0]]), b=np.array([0.0, -0.65]), name="l1")
    solver.GetInputPort("task_0").FixValue(ctx, paper)
    assert list(solver.GetOutputPort("one_side_active").Eval(ctx)) == [0.0, 1.0]
