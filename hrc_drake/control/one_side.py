"""One-side (inequality) constraints φ ≤ 0 of a priority level, in discrete time.

Two activation laws for the rows of the one-side SMC (001 Eq 13, 000 Eq 9 / Eq 17, 003 Eqs 35,
42, 50), selectable per cell ("activation"):

paper       000 Eq 17 exactly: a row is active at tick k when φ_k > 0, with L_g φ q̈_c = −W u⁺
            (``hrc_drake.control.smc.one_side_smc``). On every tick with φ_k ≤ 0 the row is the
            empty 0 = 0, so the lower levels may accelerate towards the constraint for a whole
            period T_s: an admittance pushed by F gives a kick of K F T_s / M_3 ∇σ·u in φ (the
            approach experiment with 1 kg on the tool: 25 mm in φ_d against the band T_s u⁺ =
            6.5 mm), which the one-side SMC then removes at the rate u⁺ only. Pushed tools
            therefore settle past the constraint, by an amount that grows with the push.

predictive  (this project's default; not in the papers) the controller is discrete, so "φ ≤ 0"
            is asked of the state the robot will be in at the next tick, under the command that
            all levels are about to give. Each row carries the one-tick prediction

                φ_{k+1}(q̈_c) ≈ φ_free + T_s L q̈_c                                      (P1)

            (φ_free: φ at the next tick with q̈_c = 0; L = ∂φ_{k+1}/∂q̈_c / T_s, the discrete
            counterpart of L_g φ). The solver (``solve_with_one_side_rows``) first solves the
            stack with the rows that are active now (φ_k > 0), then adds every row whose
            prediction under the resulting q̈_c is positive, and solves again, until no row is
            added (at most one pass per row). An active row imposes

                φ_{k+1} = target_k,   target_k = max(0, φ_k − T_s W u⁺) if φ_k > 0, else 0   (P2)

            i.e. L q̈_c = (target_k − φ_free)/T_s: a row that is satisfied is held exactly on
            φ = 0 (no chattering, no kick), and a violated one (φ_k > 0: a relocated workpiece, a
            pose estimate that jumped) is brought back at the paper's reaching rate W u⁺ (001
            Eq 14) and then held, never in one violent step.

Guarantee (predictive; derivation in docs/constraints.md): if the plant follows the command as
the integrator predicts it (000 Table 1 lines 32-33, the inner loop's error d_c of 000 §3.1
bounded by δ_q per tick) and the lower levels can only act in the null space of the active rows
(000 Eqs 5-6), then for every tick after the first with φ ≤ 0

    φ_{k+1} ≤ e_k,      e_k = |φ_{k+1} − (φ_free + T_s L q̈_c)|                          (P3)

whatever the lower levels command: the push force, the admittance and the hand speed do not
enter (P3); they enter only through the prediction error e_k, which is second order in T_s
(curvature of σ over one tick, T_s² |a|), plus the tracking error of the inner loop and the
error of the measured d, n, workpiece pose. Once φ ≤ e, σ̇ ≤ (e − σ)/K, so σ stays ≤ e as well.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from hrc_drake.control.task_priority import TaskPriorityResult, solve_task_priority

#: Values of a cell's "activation" key.
ACTIVATIONS: tuple[str, ...] = ("predictive", "paper")


@dataclass
class OneSideRows:
    """The one-tick prediction (P1) of m inequality rows φ ≤ 0 of one level.

    Attributes:
        phi: φ_k now (m,).
        phi_free: φ_{k+1} with q̈_c = 0 (m,).
        L: (m, n) with φ_{k+1}(q̈_c) ≈ phi_free + T_s L q̈_c (units of φ per (rad/s²)·s).
        T_s: controller period (s).
        reach_rate: W u⁺ per row (m,): the rate at which a violated row is brought back (P2).
    """

    phi: np.ndarray
    phi_free: np.ndarray
    L: np.ndarray
    T_s: float
    reach_rate: np.ndarray

    def predicted(self, qdd: ArrayLike) -> np.ndarray:
        """φ_{k+1} under the command q̈_c (P1)."""
        return self.phi_free + self.T_s * (self.L @ np.asarray(qdd, dtype=float))

    def rhs(self) -> np.ndarray:
        """b of the active rows L q̈_c = b (P2): (target − φ_free)/T_s."""
        target = np.where(self.phi > 0.0, np.maximum(self.phi - self.T_s * self.reach_rate, 0.0), 0.0)
        return (target - self.phi_free) / self.T_s

    def initially_active(self) -> np.ndarray:
        """Rows active whatever the lower levels do: those violated now (φ_k > 0)."""
        return self.phi > 0.0


def reach_rates(phi: ArrayLike, weights: ArrayLike, u_plus: float,
                switch: Callable[[ArrayLike], np.ndarray] | None = None) -> np.ndarray:
    """OneSideRows.reach_rate W s(φ) u⁺ per row (rule P2 with the switching s of the level in
    place of pos, 001 §7.4; s = pos gives the paper's W u⁺): rows not violated now (φ ≤ 0) keep
    W u⁺ (unused by P2 there)."""
    p = np.atleast_1d(np.asarray(phi, dtype=float))
    s = np.ones_like(p) if switch is None else np.where(p > 0.0, switch(p), 1.0)
    return np.broadcast_to(np.asarray(weights, dtype=float), p.shape) * float(u_plus) * s


def predictive_rows(rows: OneSideRows, active: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) of the level for the given active mask (default: ``initially_active``); inactive
    rows are the trivial 0 = 0 of 001 Eq 13."""
    a = rows.initially_active() if active is None else np.asarray(active, dtype=bool)
    A = rows.L * a[:, None]
    b = np.where(a, rows.rhs(), 0.0)
    return A, b


def solve_with_one_side_rows(
    tasks: Sequence[tuple[np.ndarray, np.ndarray]],
    one_side: Sequence[OneSideRows | None],
    n: int,
    sv_threshold: float = 1e-6,
    sv_relative: bool = False,
    solve: Callable[..., TaskPriorityResult] = solve_task_priority,
) -> tuple[TaskPriorityResult, list[np.ndarray]]:
    """The priority stack (000 Eqs 4-6) with predictive activation of the one-side rows.

    Args:
        tasks: (A_i, b_i) per level, highest priority first. For a level with ``one_side[i]``
            the first m_i rows of A_i are its inequality rows (replaced here by
            ``predictive_rows``); any further rows are kept as given.
        one_side: per level, its OneSideRows or None.
        n, sv_threshold, sv_relative: as ``solve_task_priority``.
        solve: the stack solver (default the numpy reference, solve_task_priority; the Drake
            system passes the compiled one, hrc_drake/control/compiled/task_priority.py).

    Returns:
        (result, active): the solution and, per level, the boolean mask of its one-side rows
        that were active in the final solve (empty for levels without rows).
    """
    tasks = [(np.asarray(A, dtype=float), np.asarray(b, dtype=float).reshape(-1)) for A, b in tasks]
    active = [np.zeros(0, dtype=bool) if r is None else r.initially_active().copy() for r in one_side]

    def assemble() -> list[tuple[np.ndarray, np.ndarray]]:
        out = []
        for (A, b), rows, act in zip(tasks, one_side, active):
            if rows is None:
                out.append((A, b))
                continue
            m = rows.phi.shape[0]
            A1, b1 = predictive_rows(rows, act)
            A_rest = A.reshape(-1, n)[m:]
            out.append((np.vstack([A1, A_rest]), np.concatenate([b1, b[m:]])))
        return out

    total = sum(0 if r is None else r.phi.shape[0] for r in one_side)
    result = solve(assemble(), n, sv_threshold, sv_relative)
    for _ in range(total):
        added = False
        for i, rows in enumerate(one_side):
            if rows is None:
                continue
            new = (~active[i]) & (rows.predicted(result.qdd) > 0.0)
            if new.any():
                active[i] = active[i] | new
                added = True
        if not added:
            break
        result = solve(assemble(), n, sv_threshold, sv_relative)
    return result, active
