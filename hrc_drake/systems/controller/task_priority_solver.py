"""Task-priority solver system: ordered task equations -> commanded joint accelerations.

Resolves the stack A_i q̈_c = b_i, i = 1..K (level 1 = highest priority) with the recursion of
000 Eqs 4-6 (Table 1 lines 27-31; 001 Eqs 5-7), by the compiled kernel
hrc_drake.control.compiled.task_priority.solve_task_priority_compiled (numba; equal to the numpy
reference hrc_drake.control.task_priority.solve_task_priority to rounding, tests/control/
test_compiled_task_priority.py). The system knows nothing about robots: it
reads K abstract `TaskEquation` inputs and outputs q̈_c and each level's contribution.

One-side rows (hrc_drake/control/one_side.py): a TaskEquation that carries `one_side` (the
predictive activation) has its inequality rows activated here, one-step-ahead, by
`solve_with_one_side_rows`; the "one_side_active" output reports, for the levels declared with
one-side rows, which rows were active in the final solve (for a level without a prediction: its
non-zero rows, i.e. the paper's pos(φ) activation).

Robustness (COMMON.md: bad input never becomes NaN joint commands): a level whose A or b has a
non-finite entry is *dropped* for that evaluation (treated as an empty task, A of shape (0, n)),
its "level_dropped" flag is 1 and its rank is reported as 0; the remaining levels are solved as
usual, so q̈_c stays finite. A TaskEquation of the wrong shape is a wiring/programming error and
raises ValueError.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem, ValueProducer

from hrc_drake.control.one_side import solve_with_one_side_rows
from hrc_drake.control.compiled.task_priority import solve_task_priority_compiled
from hrc_drake.control.task_priority import TaskPriorityResult
from hrc_drake.systems.controller.types import TaskEquation


class TaskPrioritySolver(LeafSystem):
    """K prioritized TaskEquation inputs -> q̈_c (000 Eqs 4-6).

    Input ports: "task_0" .. "task_{K-1}" (abstract `TaskEquation`, "task_0" highest priority).
    Output ports:
        "qdd_cmd" (n): q̈_c = x_K of 000 Eq 5.
        "qdd_level1" .. "qdd_level{K}" (n each): contribution x_i - x_{i-1} of level i (they sum
            to q̈_c; a dropped or fully inactive level contributes zeros).
        "solver_rank" (K): rank of A_i N_{i-1} after the singular-value threshold.
        "level_dropped" (K): 1.0 where the level's equation was non-finite and was dropped.
        "one_side_active" (sum of one_side_rows): 1.0 per active one-side row, levels in order.
    The result is computed once per change of any task input (cached) and shared by all outputs.
    """

    def __init__(self, n: int, num_levels: int, sv_threshold: float = 1e-6,
                 sv_relative: bool = False, one_side_rows: Sequence[int] = ()) -> None:
        """
        Args:
            n: number of joints (unknowns).
            num_levels: K, number of priority levels (task inputs).
            sv_threshold: singular values of A_i N_{i-1} at or below this are neglected (000 §2.3
                allows a threshold; the paper gives no value, 1e-6 is the control core's default).
            sv_relative: scale the threshold by ||A_i||_F (see solve_task_priority).
            one_side_rows: per level (first levels; missing = 0), how many of its first rows are
                one-side rows to report on "one_side_active".
        """
        super().__init__()
        if n <= 0 or num_levels <= 0:
            raise ValueError(f"n and num_levels must be positive, got {n}, {num_levels}")
        if not sv_threshold >= 0.0:
            raise ValueError(f"sv_threshold must be >= 0, got {sv_threshold}")
        self._n = int(n)
        self._K = int(num_levels)
        self._thr = float(sv_threshold)
        self._rel = bool(sv_relative)
        self._empty = TaskEquation.empty(self._n)
        rows = [int(r) for r in one_side_rows] + [0] * (self._K - len(one_side_rows))
        if len(rows) != self._K or any(r < 0 for r in rows):
            raise ValueError(f"one_side_rows must give >= 0 rows for at most {self._K} levels")
        self._one_side_rows = rows
        self._task_ports = [
            self.DeclareAbstractInputPort(f"task_{i}", AbstractValue.Make(TaskEquation.empty(n)))
            for i in range(self._K)
        ]
        tickets = {self.input_port_ticket(p.get_index()) for p in self._task_ports}
        zero = _SolverOutput(
            TaskPriorityResult(np.zeros(n), [np.zeros(n)] * self._K, [0] * self._K),
            np.zeros(self._K), np.zeros(sum(rows)))
        self._result_entry = self.DeclareCacheEntry(
            "task priority solution",
            _value_producer(zero, self._calc_result),
            tickets,
        )
        dep = {self._result_entry.ticket()}
        self.DeclareVectorOutputPort("qdd_cmd", n, self._calc_qdd, dep)
        for i in range(self._K):
            self.DeclareVectorOutputPort(f"qdd_level{i + 1}", n, self._make_level_calc(i), dep)
        self.DeclareVectorOutputPort("solver_rank", self._K, self._calc_rank, dep)
        self.DeclareVectorOutputPort("level_dropped", self._K, self._calc_dropped, dep)
        self.DeclareVectorOutputPort(
            "one_side_active", sum(rows),
            lambda c, out: out.SetFromVector(self._result(c).one_side_active), dep)

    @property
    def num_levels(self) -> int:
        return self._K

    def solve(self, tasks: list[TaskEquation]) -> tuple[TaskPriorityResult, np.ndarray]:
        """(result, dropped flags) for the given equations (the calculation behind the ports)."""
        result, dropped, _ = self.solve_with_activity(tasks)
        return result, dropped

    def solve_with_activity(self, tasks: list[TaskEquation]
                            ) -> tuple[TaskPriorityResult, np.ndarray, np.ndarray]:
        """(result, dropped flags, one-side row activity) for the given equations."""
        n = self._n
        pairs = []
        one_side = []
        dropped = np.zeros(self._K)
        for i, task in enumerate(tasks):
            A = np.asarray(task.A, dtype=float)
            b = np.asarray(task.b, dtype=float).reshape(-1)
            if A.ndim == 1:
                A = A.reshape(1, -1) if A.size else A.reshape(0, n)
            if A.ndim != 2 or A.shape[1] != n or b.shape[0] != A.shape[0]:
                raise ValueError(
                    f"task_{i} ({task.name!r}): A must be (m, {n}) and b (m,), "
                    f"got A {A.shape}, b {b.shape}")
            rows = task.one_side
            if A.shape[0] and not math.isfinite(A.sum() + b.sum()):
                dropped[i] = 1.0
                A, b = self._empty.A, self._empty.b
                rows = None
            if rows is not None and not math.isfinite(float(np.sum(rows.L) + np.sum(rows.phi_free))):
                dropped[i] = 1.0
                A, b, rows = self._empty.A, self._empty.b, None
            pairs.append((A, b))
            one_side.append(rows)
        if any(r is not None for r in one_side):
            result, active = solve_with_one_side_rows(pairs, one_side, n, self._thr, self._rel,
                                                      solve=solve_task_priority_compiled)
        else:
            result = solve_task_priority_compiled(pairs, n, self._thr, self._rel)
            active = [np.zeros(0, dtype=bool)] * self._K
        flags = []
        for i, k in enumerate(self._one_side_rows):
            if not k:
                continue
            if one_side[i] is not None:
                flags.append(np.asarray(active[i][:k], dtype=float))
            else:
                A = pairs[i][0]
                f = np.zeros(k)
                m = min(k, A.shape[0])
                f[:m] = np.any(A[:m] != 0.0, axis=1)
                flags.append(f)
        act = np.concatenate(flags) if flags else np.zeros(0)
        return result, dropped, act

    def _calc_result(self, context: Context, value: AbstractValue) -> None:
        tasks = [port.Eval(context) for port in self._task_ports]
        result, dropped, active = self.solve_with_activity(tasks)
        value.set_value(_SolverOutput(result, dropped, active))

    def _result(self, context: Context) -> "_SolverOutput":
        return self._result_entry.Eval(context)

    def _calc_qdd(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._result(context).result.qdd)

    def _make_level_calc(self, i: int):
        def calc(context: Context, output: BasicVector) -> None:
            output.SetFromVector(self._result(context).result.contributions[i])
        return calc

    def _calc_rank(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(np.asarray(self._result(context).result.ranks, dtype=float))

    def _calc_dropped(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._result(context).dropped)


class _SolverOutput:
    """Cached value: the solver result plus the per-level dropped flags."""

    __slots__ = ("result", "dropped", "one_side_active")

    def __init__(self, result: TaskPriorityResult, dropped: np.ndarray,
                 one_side_active: np.ndarray) -> None:
        self.result = result
        self.dropped = dropped
        self.one_side_active = one_side_active


def _value_producer(model: object, calc) -> ValueProducer:
    return ValueProducer(allocate=lambda: AbstractValue.Make(model), calc=calc)
