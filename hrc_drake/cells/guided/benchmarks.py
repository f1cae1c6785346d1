"""Bench cases of the guided-treatment controller of 001 (§6 Table), on the cell's Sawyer + tool.

001_920554ab7f6b80e6.txt §6: "The computation time per iteration of the algorithm using compiled
C code [...] was around 15 microseconds for the experiment in Section 7". Parameters: §7.2
(GuidedCellConfig() defaults), the arm at the home configuration q_0 of §7.2 vi. Cases:
  - "guided tick, control math": Table lines 4-23 as plain numpy calls of hrc_drake/control and
    hrc_drake/levels/force_derivative (force differences, φ_1 and φ_2, the four levels: treatment
    force Eq 33, guidance Eq 38, speed reduction Eq 40, home configuration Eq 41, the priority
    solve, the single integration q̇_c = q̇_c,prev + T_s q̈_c) for a precomputed Kinematics and
    fixed, made-up wrenches (F_t,z ≈ −10 N; a 4 N lateral F_g, above F_l,0 = 3 N, so Level 2 is
    active); lines 1-3 (sensors, kinematics), 24 (send) and 25 (the "prev" updates) excluded;
  - "guided kinematics (Drake)": the kinematics of lines 2-3, RobotKinematics.compute on the
    control plant (build_control_plant: Sawyer + tool, frame "tcp_out");
  - "guided tick, Drake systems": one forced discrete update of the controller sub-diagram of
    build_guided_cell (RobotKinematics, TreatmentForceLevel, GuidanceLevel, SpeedReductionLevel,
    HomeConfigurationLevel, TaskPrioritySolver, CommandIntegrator; wrench inputs fixed) after a
    new robot state, i.e. everything a 20 ms tick runs (no sensors, no joint loop, no plant);
  - "guided cell, 0.2 s simulated per call": simulate_cell of build_guided_cell(GuidedCellConfig())
    for 0.2 s from the initial state (the Simulator's construction and initialization and the
    collection of the signals included); simulated s per wall s = 2e5 / (µs per call). The cell is
    built on the first call (a warm-up call of `hrc-drake bench`, not timed).

`control_math_tick` and `GuidedControllerTick` are also used by tests/benchmarks/test_guided_bench.py
to check that the math and the systems compute the same q̈_c and q̇_c for the same inputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.benchmarks.cell_run import CellRun

GROUP = "guided"
#: simulated seconds per call of the cell case
CELL_SECONDS = 0.2


@dataclass
class GuidedTickInputs:
    """What one tick of 001's Table reads: the robot state (q, q̇), the two wrenches (the robot
    side's, in "tcp_out" axes, hrc_drake/levels/treatment_force.py), the previous samples held
    since the last tick (line 25) and the previous commanded velocity (line 23).

    Defaults (made up, plausible for the §7.3 experiment): q = q_0 of §7.2 vi, a slow guiding
    motion, F_t pressing ≈ −10.5 N with small tilting torques, F_g with a 4 N lateral force
    (F_l,0 = 3 N: Level 2 active) rising by ~0.1 N since the last tick.
    """

    q: np.ndarray
    qd: np.ndarray = field(default_factory=lambda: np.array([0.02, -0.03, 0.01, 0.04, -0.02, 0.03, 0.01]))
    F_t: np.ndarray = field(default_factory=lambda: np.array([0.4, -0.3, -10.6, 0.012, -0.008, 0.001]))
    F_t_prev: np.ndarray = field(default_factory=lambda: np.array([0.38, -0.29, -10.5, 0.010, -0.007, 0.001]))
    F_g: np.ndarray = field(default_factory=lambda: np.array([3.2, 2.4, -1.0, 0.05, -0.04, 0.0]))
    F_g_prev: np.ndarray = field(default_factory=lambda: np.array([3.1, 2.35, -1.0, 0.05, -0.04, 0.0]))
    qd_c_prev: np.ndarray | None = None     # None: = qd
    q_c_prev: np.ndarray | None = None      # None: = q

    def __post_init__(self) -> None:
        self.q = np.asarray(self.q, float).copy()
        self.qd = np.asarray(self.qd, float).copy()
        self.qd_c_prev = self.qd.copy() if self.qd_c_prev is None else np.asarray(self.qd_c_prev, float)
        self.q_c_prev = self.q.copy() if self.q_c_prev is None else np.asarray(self.q_c_prev, float)


def default_inputs(cfg=None) -> GuidedTickInputs:
    """GuidedTickInputs at the home configuration q_0 of `cfg` (default GuidedCellConfig())."""
    from hrc_drake.cells.guided.config import GuidedCellConfig

    cfg = cfg or GuidedCellConfig()
    return GuidedTickInputs(q=np.asarray(cfg.robot.q0, float))


def control_math_tick(cfg, kin, inp: GuidedTickInputs) -> tuple[np.ndarray, np.ndarray]:
    """001 Table lines 4-23 with hrc_drake/control (kinematics given): (q̈_c, q̇_c).

    The paper's switching (sign / pos, GuidedCellConfig's default); the levels' hold paths and
    the integrator's safety bounds (|q̈| bound, joint limits) are not part of the Table."""
    from hrc_drake.control.lateral_force import lateral_force_constraint
    from hrc_drake.control.smc import (equality_smc, home_configuration_rhs, modified_constraint,
                                       one_side_smc, speed_reduction_rhs)
    from hrc_drake.control.task_priority import solve_task_priority
    from hrc_drake.levels.force_derivative import force_rate, with_previous

    l1, l2, l3, l4 = cfg.level1, cfg.level2, cfg.level3, cfg.level4
    T_s = cfg.T_s
    n = kin.J.shape[1]
    F_t, F_g = inp.F_t, inp.F_g
    # lines 4-5: Ḟ_t, Ḟ_g by backward differences (a previous sample is held: count = 1)
    Fd_t, _ = force_rate(F_t, with_previous(inp.F_t_prev), T_s)
    Fd_g, _ = force_rate(F_g, with_previous(inp.F_g_prev), T_s)
    # lines 6, 8-9: Level 1, treatment force and orthogonality (Eqs 29-33)
    K1 = np.asarray(l1.K_1, float)
    rows = [2, 3, 4]                                   # H_1: v_z, ω_x, ω_y
    sigma1 = np.array([F_t[2] - l1.F_z_ref, F_t[3], F_t[4]])
    phi1 = modified_constraint(sigma1, Fd_t[rows], K1)
    A1 = K1[:, None] * kin.J_n[rows]
    b1 = equality_smc(phi1, l1.W1_bar, l1.u1_plus)
    # lines 7, 10-11: Level 2, guidance (Eqs 35-38)
    _, phi2, Lg2 = lateral_force_constraint(F_g[:2], Fd_g[:2], kin.J_n[0], kin.J_n[1], l2.F_l0, l2.K_2)
    A2, b2 = one_side_smc(np.array([phi2]), Lg2, l2.W2_bar, l2.u2_plus)
    # lines 12-13: Level 3, speed reduction (Eq 40)
    b3 = speed_reduction_rhs(kin.pd, l3.K_3v, l3.u3_plus)
    # lines 14-15: Level 4, home configuration (Eq 41)
    b4 = home_configuration_rhs(kin.q, kin.qd, cfg.q0(), l4.K_4p, l4.K_4v)
    # lines 16-22: the priority solve (Eqs 5-7)
    res = solve_task_priority([(A1, b1), (A2, b2), (kin.J, b3), (np.eye(n), b4)], n, cfg.sv_threshold)
    # line 23
    return res.qdd, inp.qd_c_prev + T_s * res.qdd


class GuidedControllerTick:
    """The controller sub-diagram of build_guided_cell (module docstring), built with the same
    GuidedCellConfig values, with the robot state and the two wrenches as fixed inputs.

    `set_inputs(inp)` fixes the inputs and puts the previous samples (Levels 1-2) and the
    previous command (integrator) into the context; `update()` runs one forced discrete update
    and returns (q̈_c of the solver, q̇_c after the update); `tick()` is the bench case.
    """

    def __init__(self, cfg=None) -> None:
        from pydrake.math import RollPitchYaw, RotationMatrix
        from pydrake.systems.framework import DiagramBuilder

        from hrc_drake.cells.guided.cell import build_control_plant
        from hrc_drake.cells.guided.config import GuidedCellConfig
        from hrc_drake.control.switching import make_switching
        from hrc_drake.levels.guidance import GuidanceLevel
        from hrc_drake.levels.home_configuration import HomeConfigurationLevel
        from hrc_drake.levels.speed_reduction import SpeedReductionLevel
        from hrc_drake.levels.treatment_force import TreatmentForceLevel
        from hrc_drake.systems.controller.command_integrator import CommandIntegrator
        from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
        from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver

        self.cfg = cfg = cfg or GuidedCellConfig()
        T_s = cfg.T_s
        cp, tcp_out = build_control_plant()
        self.n = n = cp.num_velocities()
        R_WN = RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy))
        b = DiagramBuilder()
        kin = b.AddSystem(RobotKinematics(cp, tcp_out, R_WN))
        b.ExportInput(kin.GetInputPort("state"), "state")
        l1, l2, l3, l4 = cfg.level1, cfg.level2, cfg.level3, cfg.level4
        self.level1 = b.AddSystem(TreatmentForceLevel(n, T_s, l1.F_z_ref, l1.K_1, l1.W1_bar, l1.u1_plus,
                                                      switching=make_switching(l1.switching)))
        self.level2 = b.AddSystem(GuidanceLevel(n, T_s, l2.F_l0, l2.K_2, l2.W2_bar, l2.u2_plus,
                                                switching=make_switching(l2.switching, one_side=True)))
        level3 = b.AddSystem(SpeedReductionLevel(n, T_s, l3.K_3v, l3.u3_plus,
                                                 switching=make_switching(l3.switching)))
        level4 = b.AddSystem(HomeConfigurationLevel(n, cfg.q0(), l4.K_4p, l4.K_4v))
        levels = (self.level1, self.level2, level3, level4)
        for lv in levels:
            b.Connect(kin.GetOutputPort("kinematics"), lv.GetInputPort("kinematics"))
        b.ExportInput(self.level1.GetInputPort("F_t"), "F_t")
        b.ExportInput(self.level2.GetInputPort("F_g"), "F_g")
        self.solver = b.AddSystem(TaskPrioritySolver(n, len(levels), cfg.sv_threshold))
        for i, lv in enumerate(levels):
            b.Connect(lv.GetOutputPort("task"), self.solver.GetInputPort(f"task_{i}"))
        qdd_max = cfg.robot.qdd_max
        self.integrator = b.AddSystem(CommandIntegrator(
            n, T_s, cfg.robot.q0, qdd_max=(qdd_max if qdd_max is not None and qdd_max > 0 else None),
            q_lower=cp.GetPositionLowerLimits(), q_upper=cp.GetPositionUpperLimits(),
            hold_decel=cfg.robot.hold_decel))
        b.Connect(self.solver.GetOutputPort("qdd_cmd"), self.integrator.GetInputPort("qdd_cmd"))
        self.diagram = b.Build()
        self.context = self.diagram.CreateDefaultContext()
        self._ports = {name: self.diagram.GetInputPort(name) for name in ("state", "F_t", "F_g")}
        self._q = np.asarray(cfg.robot.q0, float)
        self._k = 0

    def _sub(self, system):
        return system.GetMyMutableContextFromRoot(self.context)

    def set_inputs(self, inp: GuidedTickInputs) -> None:
        """Fix (q, q̇), F_t, F_g; hold F_t,prev, F_g,prev in Levels 1-2 and (q_c, q̇_c)_prev in
        the integrator."""
        from hrc_drake.levels import force_derivative

        self._ports["state"].FixValue(self.context, np.concatenate([inp.q, inp.qd]))
        self._ports["F_t"].FixValue(self.context, inp.F_t)
        self._ports["F_g"].FixValue(self.context, inp.F_g)
        for level, prev in ((self.level1, inp.F_t_prev), (self.level2, inp.F_g_prev)):
            ctx = self._sub(level)
            x = level.state(ctx)
            x[:force_derivative.STATE_SIZE] = force_derivative.with_previous(prev)
            ctx.SetDiscreteState(x)
        self.integrator.set_commanded_state(self._sub(self.integrator), inp.q_c_prev, inp.qd_c_prev)
        self._q = inp.q.copy()

    def update(self) -> tuple[np.ndarray, np.ndarray]:
        """One forced discrete update: (q̈_c of the solver, q̇_c after the update)."""
        qdd = np.array(self.solver.GetOutputPort("qdd_cmd").Eval(self._sub(self.solver)))
        self.context.SetDiscreteState(self.diagram.EvalUniquePeriodicDiscreteUpdate(self.context))
        return qdd, np.array(self.integrator.GetOutputPort("qd_cmd").Eval(self._sub(self.integrator)))

    def tick(self) -> None:
        """A new robot state (so that the kinematics and every level are recomputed), then one
        forced discrete update written back into the context (as the sanding bench)."""
        self._k += 1
        x = np.concatenate([self._q + 1e-4 * np.sin(self._k) * np.ones(self.n), 0.01 * np.ones(self.n)])
        self._ports["state"].FixValue(self.context, x)
        self.context.SetDiscreteState(self.diagram.EvalUniquePeriodicDiscreteUpdate(self.context))


def _build_cell():
    from hrc_drake.cells.guided.cell import build_guided_cell
    from hrc_drake.cells.guided.config import GuidedCellConfig

    return build_guided_cell(GuidedCellConfig())


def cases(quick: bool) -> list[BenchCase]:
    from pydrake.math import RollPitchYaw, RotationMatrix

    from hrc_drake.cells.guided.cell import build_control_plant
    from hrc_drake.cells.guided.config import GuidedCellConfig
    from hrc_drake.systems.controller.robot_kinematics import RobotKinematics

    cfg = GuidedCellConfig()
    cp, tcp_out = build_control_plant()
    kin_sys = RobotKinematics(cp, tcp_out, RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy)))
    inp = default_inputs(cfg)
    kin = kin_sys.compute(inp.q, inp.qd)
    calls = 300 if quick else 3000
    drake_tick = GuidedControllerTick(cfg)
    drake_tick.set_inputs(inp)
    cell_run = CellRun(_build_cell, CELL_SECONDS)
    return [
        BenchCase("guided tick, control math (001 Table lines 4-23, 4 levels, Sawyer 7 DoF)",
                  lambda: control_math_tick(cfg, kin, inp), calls=calls, group=GROUP),
        BenchCase("guided kinematics (Drake), RobotKinematics.compute (001 Table lines 2-3)",
                  lambda: kin_sys.compute(inp.q, inp.qd), calls=calls, group=GROUP),
        BenchCase("guided tick, Drake systems (kinematics+4 levels+solver+integrator)",
                  drake_tick.tick, calls=200 if quick else 2000, group=GROUP),
        # bench.py's time_case times max(20, calls // 10) calls in quick mode (after min(20, calls)
        # warm-up calls): 20 × 0.2 s quick, 10 × 0.2 s = 2 s full.
        BenchCase(f"guided cell, {CELL_SECONDS:g} s simulated per call "
                  f"(simulate_cell from the initial state; sim s / wall s = {CELL_SECONDS * 1e6:.0f} / µs)",
                  cell_run, calls=2 if quick else 10, group=GROUP),
    ]


__all__ = ["GuidedTickInputs", "default_inputs", "control_math_tick", "GuidedControllerTick", "cases",
           "CELL_SECONDS", "GROUP"]
