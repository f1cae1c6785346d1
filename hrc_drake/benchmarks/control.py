"""Bench cases of the control core: task-priority solves at the papers' stack sizes, each SMC law,
the boundary functions and the orientation helpers (all pure numpy, per call).

Stack sizes (rows per level):
  000 sanding, KR6 (6 DoF):          Level 1 approach + boundary 2, Level 2 roll/pitch 2, Level 3 pose 6
  001 guided, Sawyer (7 DoF):        Level 1 force/torques 3, Level 2 guidance 1, Level 3 speed 6, Level 4 home 7
  003 bimanual, WR iiwa (7 DoF):     Level 1 boundary 1, Level 2 orientation limits 3, Level 3 teleop 6, Level 4 home 7
  003 bimanual, STR KR6 (6 DoF):     Level 1 boundary 1, Level 2 force/torques 3, Level 3 teleop 2
plus the 4-level stack on 6 DoF and the 3-level one on 7 DoF, and the 000 stack with Level 1
inactive (all-zero rows, the usual case away from the workpiece).
"""

from __future__ import annotations

import numpy as np

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.control.orientation import (
    analytic_jacobian,
    angles_from_rotation,
    orientation_of_vector,
    rot_x,
    rotation_from_angles,
    tool_frame_jacobian,
)
from hrc_drake.control.smc import (
    admittance_rhs,
    chattering_band,
    equality_smc,
    home_configuration_rhs,
    hybrid_tracking_rhs,
    modified_constraint,
    one_side_smc,
    speed_reduction_rhs,
)
from hrc_drake.control.superellipse import modified_superellipse_constraint
from hrc_drake.control.superellipsoid import superellipsoid_constraint
from hrc_drake.control.task_priority import solve_task_priority


def _jacobian(n: int, rng: np.random.Generator) -> np.ndarray:
    """A well-conditioned 6 x n Jacobian-like matrix (m and rad scales)."""
    J = rng.standard_normal((6, n))
    J[:3] *= 0.5
    return J


def _stack(n: int, rows: list[int], rng: np.random.Generator, first_inactive: bool = False):
    """Tasks shaped like the papers' levels: selector/gradient rows times J, then J, then I."""
    J = _jacobian(n, rng)
    tasks = []
    for i, m in enumerate(rows):
        if m == n and i == len(rows) - 1 and m != 6:
            A = np.eye(n)  # home-configuration level (001 Eq 41, 003 Eq 44)
        elif m == 6:
            A = J.copy()  # pose-level tasks (000 Eq 23, 001 Eq 40, 003 Eq 43)
        else:
            A = rng.standard_normal((m, 6)) @ J  # gradient / selector rows times J
        if i == 0 and first_inactive:
            A = np.zeros_like(A)  # one-side level with every constraint inactive
        tasks.append((A, rng.standard_normal(m)))
    return tasks


def _solve_case(name: str, n: int, rows: list[int], seed: int, first_inactive: bool = False) -> BenchCase:
    tasks = _stack(n, rows, np.random.default_rng(seed), first_inactive)
    return BenchCase(name=name, fn=lambda: solve_task_priority(tasks, n), calls=3000)


def cases(quick: bool) -> list[BenchCase]:
    """Per-call cases of hrc_drake.control (quick: the runner times fewer calls)."""
    rng = np.random.default_rng(0)
    out = [
        _solve_case("task_priority 000 KR6 3 levels 6-DoF (2+2+6 rows)", 6, [2, 2, 6], 1),
        _solve_case("task_priority 000 KR6, Level 1 inactive (0+2+6)", 6, [2, 2, 6], 1, first_inactive=True),
        _solve_case("task_priority 3 levels 7-DoF (2+2+6 rows)", 7, [2, 2, 6], 2),
        _solve_case("task_priority 4 levels 6-DoF (3+1+6+6 rows)", 6, [3, 1, 6, 6], 3),
        _solve_case("task_priority 001 Sawyer 4 levels 7-DoF (3+1+6+7 rows)", 7, [3, 1, 6, 7], 4),
        _solve_case("task_priority 003 WR iiwa 4 levels 7-DoF (1+3+6+7 rows)", 7, [1, 3, 6, 7], 5),
        _solve_case("task_priority 003 STR KR6 3 levels 6-DoF (1+3+2 rows)", 6, [1, 3, 2], 6),
    ]

    phi3 = rng.standard_normal(3)
    W3 = np.array([1.0, 0.5, 0.5])
    phi2 = np.array([0.01, -0.02])
    Lg2 = rng.standard_normal((2, 7))
    e6, ed6, rdd6 = rng.standard_normal(6), rng.standard_normal(6), rng.standard_normal(6)
    F6, C6, v6 = rng.standard_normal(6) * 10, np.array([50.0, 50, 50, 2, 2, 2]), rng.standard_normal(6)
    q7, qd7, q07 = rng.standard_normal(7), rng.standard_normal(7), rng.standard_normal(7)
    out += [
        BenchCase("equality_smc 3 rows (001 Eq 33)", lambda: equality_smc(phi3, W3, 2.0)),
        BenchCase("one_side_smc 2 rows x 7 (000 Eq 17)", lambda: one_side_smc(phi2, Lg2, 1.0, 1.0)),
        BenchCase("modified_constraint 3 (001 Eq 22)", lambda: modified_constraint(phi3, phi3, W3)),
        BenchCase("chattering_band 3 (001 Eq 24)", lambda: chattering_band(0.02, 2.0, W3)),
        BenchCase(
            "hybrid_tracking_rhs 6 (000 Eq 23)",
            lambda: hybrid_tracking_rhs(rdd6, e6, ed6, 10.0, 5.0, 0.1),
        ),
        BenchCase(
            "hybrid_tracking_rhs 2 (000 Eq 19)",
            lambda: hybrid_tracking_rhs(rdd6[:2], e6[:2], ed6[:2], 10.0, 5.0, 0.1),
        ),
        BenchCase("admittance_rhs 6 (000 Eq 22)", lambda: admittance_rhs(F6, C6, v6, 1.0)),
        BenchCase("speed_reduction_rhs 6 (001 Eq 40)", lambda: speed_reduction_rhs(v6, 2.0, 0.1)),
        BenchCase("home_configuration_rhs 7 (001 Eq 41)", lambda: home_configuration_rhs(q7, qd7, q07, 1.0, 2.0)),
    ]

    R_BF = rotation_from_angles(0.1, -0.2, 0.3)
    p3, c3 = np.array([0.5, 0.1, 0.3]), np.array([0.45, 0.0, 0.25])
    n_N = np.array([0.1, -0.2, 0.97])
    R_WN = rot_x(np.pi)
    J_v, J_w = rng.standard_normal((3, 7)), rng.standard_normal((3, 7))
    R_WT = R_WN @ rotation_from_angles(0.2, 0.1, -0.4)
    out += [
        BenchCase(
            "superellipsoid sigma + gradient (003 Eqs 30-33)",
            lambda: superellipsoid_constraint(p3, c3, R_BF, 0.3, 0.2, 0.15, 4.0),
        ),
        BenchCase(
            "modified superellipse sigma + gradient (003 Eqs 45-49)",
            lambda: modified_superellipse_constraint(p3, c3, R_BF, 0.1, 0.3, 4.0),
        ),
        BenchCase("orientation_of_vector (000 Table 1 line 2)", lambda: orientation_of_vector(n_N)),
        BenchCase("angles_from_rotation", lambda: angles_from_rotation(R_WT)),
        BenchCase("analytic_jacobian 6x7", lambda: analytic_jacobian(J_v, J_w, R_WN, 0.2, 0.1)),
        BenchCase("tool_frame_jacobian 6x7", lambda: tool_frame_jacobian(J_v, J_w, R_WT)),
    ]
    return out
