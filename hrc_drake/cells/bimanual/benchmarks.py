"""Bench cases of the two controllers of 003 (§5 Tables 1-2) on the bimanual cell's WR and STR.

003_add137451ab957de.txt §5: the WR algorithm (Table 1) runs every T_w = 5 ms, the STR algorithm
(Table 2) every T_s = 1/75 s, and "the computational cost of both algorithms implemented in a
modern computer is around 12 microseconds for the experiments in Section 6". Parameters: §6.2
(BimanualCellConfig() defaults); the start configurations q_w0, q_s0 and the WR's start pose
(centre and orientation of the superellipsoid, R_WN) are the cell's (cell.py start_configurations,
Drake IK). Inputs (made up, `default_inputs`): the WR holds the board 5.5 cm off the
superellipsoid's centre along its x axis and tilted α = 14° (limit 15°), moving outwards at
2 cm/s and tilting further at 0.1 rad/s, so WR Level 1 (boundary) and the α row of Level 2 are
active (β, γ inactive); the STR's brush sits on the board so moved, 6.5 cm off the centre along
its short side (W = 7 cm) and moving outwards, so STR Level 1 is active, and presses with
F_z ≈ 19.4 N (F_z,ref = 20 N). Both operators' references are within the project's reference
rate limits (levels/pose_teleoperation.py, surface_teleoperation.py; not in 003), which then do
nothing. Cases:
  - "WR tick, control math": Table 1 lines 5-26 as plain numpy calls of hrc_drake/control
    (backward differences of p_w,ref; σ_w1 and its gradient, control/superellipsoid.py, and φ_w1;
    σ_w2/φ_w2, control/orientation_limits.py; the four rows: one_side_smc with the paper's pos
    activation (Eqs 35, 42), teleoperation_rhs (Eq 43), home_configuration_rhs (Eq 44),
    control/smc.py; solve_task_priority, control/task_priority.py; the double integration) for a
    precomputed Kinematics; lines 1-4 (sensors, kinematics) and 27-31 (send, "prev" updates)
    excluded;
  - "STR tick, control math": Table 2 lines 5-27 likewise, for a precomputed Kinematics and a
    given board frame B (lines 3-4, GetWRPose / PoseToPositionAndRot, excluded): p̄_sb, the
    backward differences of F, p̄_sb, p̄_sb,ref (lines 7-11); σ_s1 of the modified superellipse
    (control/superellipse.py) and φ_s1 by its backward difference (lines 12-13); φ_s2 (line 14);
    the rows: one_side_smc (Eq 50), the force row as equality_smc on φ_s2 (Eq 56),
    teleoperation_rhs on the board-frame error (Eq 58); the solve; the double integration.
    (Lines 5-6 are the kinematics.) Lines 28-35 (send, "prev" updates) excluded;
  - "WR kinematics (Drake)", "STR kinematics (Drake)": Tables 1-2 lines 3-4 / 5-6,
    RobotKinematics.compute on the cells' control plants (scene.py build_wr_control_plant(
    BimanualCellConfig().scene): iiwa + adapter, frame at the adapter face; build_str_control_plant():
    KR6 + brush, frame "tcp");
  - "WR tick, Drake systems", "STR tick, Drake systems": one forced discrete update of the
    controller sub-diagram built here with the same systems and arguments as build_bimanual_cell
    (WR: RobotKinematics, WorkspaceBoundaryLevel, OrientationLimitsLevel, PoseTeleoperationLevel,
    HomeConfigurationLevel, TaskPrioritySolver, CommandIntegrator; STR: RobotKinematics,
    SurfaceBoundaryLevel, TreatmentForceLevel, SurfaceTeleoperationLevel, TaskPrioritySolver,
    CommandIntegrator) after a new robot state (the made-up one moved by up to 1e-4 rad), i.e.
    everything a tick runs. The update is computed, not written back (unlike the guided bench),
    so every call is a tick of the made-up inputs, with the one-side rows above active. The
    robot state, the references, the STR's wrench and board frame X_WB are fixed inputs (no
    sensors, no teleoperation sources, no FrameFromKinematics (the WR's kinematics → X_WB, which
    the cell evaluates when the WR's kinematics change), no joint servo, no plant step). The
    one-side levels use activation "paper" (Eqs 35, 42, 50 as written: a row is active when its
    φ > 0 now), as the math does; the cell's default, "predictive" (the one-tick prediction of
    hrc_drake/control/one_side.py), is a project addition, not in 003. The levels' safety paths
    (holds, reference limiters) and the integrator's bounds are included but do not act here;
  - "bimanual cell, 0.2 s simulated per call": simulate_cell of
    build_bimanual_cell(BimanualCellConfig()) (defaults: "predictive") for 0.2 s from the initial
    state (the Simulator's construction and initialization and the collection of the signals
    included); simulated s per wall s = 2e5 / (µs per call). The cell is built on the first call
    (a warm-up call of `hrc-drake bench`, not timed).

`wr_control_math_tick`, `str_control_math_tick`, `WRControllerTick` and `STRControllerTick` are also
used by tests/benchmarks/test_bimanual_bench.py to check that the math and the systems (these and
the cell's own) compute the same q̈_c and q̇_c for the same inputs.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.benchmarks.cell_run import CellRun

GROUP = "bimanual"
#: simulated seconds per call of the cell case
CELL_SECONDS = 0.2
#: the one-side levels' activation of the math and Drake-systems ticks (module docstring)
PAPER = "paper"
_ANGULAR = np.array([False, False, False, True, True, True])
#: rows F_z, F_α, F_β of the treatment wrench (H_s2 of 003 Eq 55)
_FORCE_ROWS = [2, 3, 4]


def paper_config(cfg=None):
    """A copy of `cfg` (default BimanualCellConfig()) with the one-side levels' activation "paper"
    (WR Levels 1-2, STR Level 1: 003 Eqs 35, 42, 50 as written)."""
    from hrc_drake.cells.bimanual.config import BimanualCellConfig

    out = copy.deepcopy(cfg) if cfg is not None else BimanualCellConfig()
    for level in (out.wr.level1, out.wr.level2, out.str.level1):
        level.activation = PAPER
    return out


@dataclass
class BimanualSetup:
    """What both ticks need beyond the inputs: the config, the start configurations and the WR's
    start pose X_W0 (superellipsoid centre and orientation, the WR's R_WN), and standalone
    RobotKinematics of the two control plants (for the kinematics given to the math)."""

    cfg: object
    q_w0: np.ndarray
    q_s0: np.ndarray
    X_W0: RigidTransform
    wr_kin: object            # RobotKinematics (WR control plant, adapter face)
    str_kin: object           # RobotKinematics (STR control plant, tcp)
    wr_plant: object
    wr_frame: object
    str_plant: object
    str_frame: object

    @property
    def R_WN_s(self) -> RotationMatrix:
        """The STR's R_WN (tool pointing down, ArmConfig.R_WN_rpy)."""
        return RotationMatrix(RollPitchYaw(np.asarray(self.cfg.str.arm.R_WN_rpy, float)))


def make_setup(cfg=None) -> BimanualSetup:
    """BimanualSetup of `cfg` (default paper_config()): the cell's start configurations (IK)."""
    from hrc_drake.cells.bimanual.cell import start_configurations
    from hrc_drake.cells.bimanual.scene import build_str_control_plant, build_wr_control_plant
    from hrc_drake.systems.controller.robot_kinematics import RobotKinematics

    cfg = cfg if cfg is not None else paper_config()
    cfg.validate()
    wr_cp, wr_frame = build_wr_control_plant(cfg.scene)
    str_cp, tcp = build_str_control_plant()
    q_w0, q_s0 = start_configurations(cfg, (wr_cp, wr_frame), (str_cp, tcp))
    ctx = wr_cp.CreateDefaultContext()
    wr_cp.SetPositions(ctx, q_w0)
    X_W0 = wr_frame.CalcPoseInWorld(ctx)
    setup = BimanualSetup(cfg=cfg, q_w0=np.asarray(q_w0, float), q_s0=np.asarray(q_s0, float), X_W0=X_W0,
                          wr_kin=None, str_kin=None, wr_plant=wr_cp, wr_frame=wr_frame, str_plant=str_cp,
                          str_frame=tcp)
    setup.wr_kin = RobotKinematics(wr_cp, wr_frame, X_W0.rotation())
    setup.str_kin = RobotKinematics(str_cp, tcp, setup.R_WN_s)
    return setup


@dataclass
class WRTickInputs:
    """What one tick of 003 Table 1 reads: the WR state (line 1), the operator's reference
    p_w,ref (line 2, [x y z α β γ]), the previous reference and its difference (lines 30-31) and
    the previous command (lines 28-29)."""

    q: np.ndarray
    qd: np.ndarray
    p_ref: np.ndarray
    p_ref_prev: np.ndarray
    pd_ref_prev: np.ndarray
    qd_c_prev: np.ndarray
    q_c_prev: np.ndarray


@dataclass
class STRTickInputs:
    """What one tick of 003 Table 2 reads: the STR state and the treatment wrench F (line 1, the
    wrench the brush exerts on the board, tool frame, z into the board), the operator's
    reference p̄_sb,ref (line 2), the board frame B (lines 3-4: p̄_sc = p_WB, ^bR_s = R_WBᵀ) and
    the previous values of lines 29-35."""

    q: np.ndarray
    qd: np.ndarray
    F: np.ndarray
    F_prev: np.ndarray
    X_WB: RigidTransform
    p_sb_prev: np.ndarray
    sigma1_prev: float
    p_ref: np.ndarray
    p_ref_prev: np.ndarray
    pd_ref_prev: np.ndarray
    qd_c_prev: np.ndarray
    q_c_prev: np.ndarray


def default_inputs(setup: BimanualSetup, wr_offset=(0.055, 0.01, 0.0), alpha_deg: float = 14.0,
                   str_offset=(0.065, 0.02)) -> tuple[WRTickInputs, STRTickInputs]:
    """The made-up inputs of the module docstring (WR: boundary and α limit active; STR: boundary
    active), the configurations by Drake IK from the start configurations. wr_offset: p_b of the
    WR's tool point (m, boundary frame); alpha_deg: its α; str_offset: p̄_sb of the brush (m)
    (small values: every one-side row inactive)."""
    from hrc_drake.cells.bimanual.scene import X_board_B
    from hrc_drake.cells.common.start_configuration import solve_frame_pose
    from hrc_drake.control.superellipse import boundary_plane_position, modified_superellipse_sigma

    cfg = setup.cfg
    # --- WR: p_b = R_BW (p − c) = wr_offset (default (5.5, 1, 0) cm), α, moving outwards, tilting further
    R_W0 = setup.X_W0.rotation()
    X_WT = RigidTransform(R_W0.multiply(RotationMatrix.MakeXRotation(math.radians(alpha_deg))),
                          setup.X_W0.translation() + R_W0.matrix() @ np.asarray(wr_offset, float))
    q_w = solve_frame_pose(setup.wr_plant, setup.wr_frame, X_WT, setup.q_w0)
    kin_w = setup.wr_kin.compute(q_w, np.zeros(len(q_w)))
    pd_w = np.concatenate([R_W0.matrix() @ np.array([0.02, 0.004, 0.0]), [0.1, 0.01, -0.01]])
    qd_w = np.linalg.pinv(kin_w.J) @ pd_w
    kin_w = setup.wr_kin.compute(q_w, qd_w)
    p_ref = kin_w.p + np.array([0.004, 0.001, 0.0, 0.01, 0.0, 0.0])
    step = np.array([1.0e-3, 2.0e-4, 0.0, 2.0e-3, 0.0, 0.0])     # 1.02 mm, 2 mrad per tick
    wr = WRTickInputs(q=q_w, qd=qd_w, p_ref=p_ref, p_ref_prev=p_ref - step,
                      pd_ref_prev=step / cfg.wr.T_w - np.array([2e-3, 0.0, 0.0, 2e-3, 0.0, 0.0]),
                      qd_c_prev=qd_w + 0.01, q_c_prev=q_w + 1e-4)
    # --- STR: on the board the WR holds, at str_offset (default 6.5 cm off-centre along x), moving outwards
    s = cfg.str
    T_s = s.T_s
    # the board frame as the cell's FrameFromKinematics gets it from the WR's kinematics
    X_WB = RigidTransform(RotationMatrix(kin_w.R_WT), kin_w.p_WT).multiply(X_board_B())
    p_on = X_WB.multiply(np.append(np.asarray(str_offset, float), 0.0))
    X_Wtcp = RigidTransform(X_WB.rotation().multiply(RotationMatrix.MakeXRotation(math.pi)), p_on)
    q_s = solve_frame_pose(setup.str_plant, setup.str_frame, X_Wtcp, setup.q_s0)
    kin_s = setup.str_kin.compute(q_s, np.zeros(len(q_s)))
    qd_s = np.linalg.pinv(kin_s.J_n) @ np.array([0.02, 0.003, 0.0, 0.0, 0.0, 0.01])
    kin_s = setup.str_kin.compute(q_s, qd_s)
    R_BW = X_WB.rotation().matrix().T
    p_sb = boundary_plane_position(kin_s.p_WT, X_WB.translation(), R_BW)
    p_sb_prev = p_sb - T_s * np.array([0.02, 0.003])
    l1 = s.level1
    ref = p_sb + np.array([0.006, 0.002])
    ref_step = np.array([1.5e-3, 2.0e-4])
    st = STRTickInputs(q=q_s, qd=qd_s, F=np.array([0.3, -0.2, 19.4, 0.05, -0.03, 0.001]),
                       F_prev=np.array([0.28, -0.19, 19.1, 0.045, -0.028, 0.001]), X_WB=X_WB,
                       p_sb_prev=p_sb_prev,
                       sigma1_prev=modified_superellipse_sigma(p_sb_prev, l1.W, l1.H, l1.m),
                       p_ref=ref, p_ref_prev=ref - ref_step,
                       pd_ref_prev=ref_step / T_s - np.array([2e-3, 0.0]),
                       qd_c_prev=qd_s - 0.01, q_c_prev=q_s - 1e-4)
    return wr, st


def wr_control_math_tick(setup: BimanualSetup, kin, inp: WRTickInputs
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """003 Table 1 lines 5-26 with hrc_drake/control (kinematics given): (q̈_c, q̇_c, q_c).

    The paper's activation (pos) and switching (sign); the levels' hold paths, the reference
    limiter and the integrator's safety bounds (|q̈| bound, joint limits) are not part of Table 1."""
    from hrc_drake.control.orientation_limits import ANGLES, orientation_phi, orientation_selector
    from hrc_drake.control.smc import home_configuration_rhs, one_side_smc, teleoperation_rhs
    from hrc_drake.control.superellipsoid import superellipsoid_constraint
    from hrc_drake.control.task_priority import solve_task_priority
    from hrc_drake.levels.base import backward_differences, wrap_angle

    w = setup.cfg.wr
    l1, l2, l3, l4 = w.level1, w.level2, w.level3, w.level4
    T = w.T_w
    n = kin.J.shape[1]
    J = kin.J
    J_v = J[:3]
    # lines 5-6: ṗ_w,ref, p̈_w,ref by backward differences (angle differences wrapped)
    pd_ref, pdd_ref = backward_differences(inp.p_ref, inp.p_ref_prev, inp.pd_ref_prev, 2, T, angular=_ANGULAR)
    # lines 7-8: p_wb, σ_w1 and its gradient (Eqs 30-31, 33), φ_w1 (Eq 32)
    c_W = setup.X_W0.translation()
    R_BW = setup.X_W0.rotation().matrix().T
    sigma1, g_W = superellipsoid_constraint(kin.p_WT, c_W, R_BW, l1.W, l1.H, l1.M, l1.m)
    phi1 = np.array([sigma1 + l1.K_w1 * float(g_W @ (J_v @ kin.qd))])
    # line 9: φ_w2 (Eqs 36-39), θ_mid = 0 (the cell's R_WN is the start orientation)
    theta = kin.p[ANGLES]
    mid = np.zeros(3)
    K2 = np.asarray(l2.K_w2, float)
    phi2 = orientation_phi(theta, kin.pd, mid, np.radians(l2.angle_max_deg), K2)
    # lines 10-13: the one-side rows (Eqs 35, 42)
    A1, b1 = one_side_smc(phi1, l1.K_w1 * (g_W @ J_v), 1.0, l1.u_w1_plus)
    A2, b2 = one_side_smc(phi2, K2[:, None] * (orientation_selector(theta, mid) @ J), l2.W_w2, l2.u_w2_plus)
    # lines 14-15: teleoperation (Eq 43)
    e = inp.p_ref - kin.p
    e[3:] = wrap_angle(e[3:])
    b3 = teleoperation_rhs(pdd_ref, e, pd_ref - kin.pd, l3.K_w3p, l3.K_w3v, l3.u_w3_plus)
    # lines 16-17: home configuration (Eq 44)
    b4 = home_configuration_rhs(kin.q, kin.qd, setup.q_w0, l4.K_w4p, l4.K_w4v)
    # lines 18-24: the priority solve (Eqs 5-6)
    res = solve_task_priority([(A1, b1), (A2, b2), (J, b3), (np.eye(n), b4)], n, setup.cfg.sv_threshold)
    # lines 25-26
    qd_c = inp.qd_c_prev + T * res.qdd
    return res.qdd, qd_c, inp.q_c_prev + T * qd_c


def str_control_math_tick(setup: BimanualSetup, kin, inp: STRTickInputs
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """003 Table 2 lines 5-27 with hrc_drake/control (kinematics and board frame given):
    (q̈_c, q̇_c, q_c). The paper's activation (pos) and switching (sign); hold / retreat paths,
    the reference limiter and the integrator's bounds are not part of Table 2."""
    from hrc_drake.control.smc import equality_smc, modified_constraint, one_side_smc, teleoperation_rhs
    from hrc_drake.control.superellipse import (boundary_plane_jacobian, boundary_plane_position,
                                                modified_superellipse_constraint)
    from hrc_drake.control.task_priority import solve_task_priority
    from hrc_drake.levels.base import backward_differences
    from hrc_drake.levels.force_derivative import force_rate, with_previous

    s = setup.cfg.str
    l1, l2, l3 = s.level1, s.level2, s.level3
    T = s.T_s
    n = kin.J.shape[1]
    J_v = kin.J[:3]
    R_BW = inp.X_WB.rotation().matrix().T
    p_WB = np.asarray(inp.X_WB.translation(), float)
    F = inp.F
    # line 7: p̄_sb (Eq 46)
    p_sb = boundary_plane_position(kin.p_WT, p_WB, R_BW)
    # lines 8-11: Ḟ, ṗ_sb, ṗ_sb,ref, p̈_sb,ref by backward differences
    Fd, _ = force_rate(F, with_previous(inp.F_prev), T)
    pd_sb = (p_sb - inp.p_sb_prev) / T
    pd_ref, pdd_ref = backward_differences(inp.p_ref, inp.p_ref_prev, inp.pd_ref_prev, 2, T)
    # lines 12-13: σ_s1 (Eq 45) and its gradient (Eq 49, corrected), φ_s1 by its backward difference
    sigma1, g_W = modified_superellipse_constraint(kin.p_WT, p_WB, R_BW, l1.W, l1.H, l1.m)
    phi1 = np.array([sigma1 + l1.K_s1 * (sigma1 - inp.sigma1_prev) / T])
    # line 14: φ_s2 (Eqs 51-54)
    K2 = np.asarray(l2.K_s2, float)
    phi2 = modified_constraint(np.array([F[2] - l2.F_z_ref, F[3], F[4]]), Fd[_FORCE_ROWS], K2)
    # lines 15-16: boundary (Eq 50)
    A1, b1 = one_side_smc(phi1, l1.K_s1 * (g_W @ J_v), 1.0, l1.u_s1_plus)
    # lines 17-18: force and torques (Eq 56)
    A2 = K2[:, None] * kin.J_n[_FORCE_ROWS]
    b2 = equality_smc(phi2, l2.W_s2_bar, l2.u_s2_plus)
    # lines 19-20: teleoperation in the board frame (Eqs 58-61)
    A3 = boundary_plane_jacobian(J_v, R_BW)
    b3 = teleoperation_rhs(pdd_ref, inp.p_ref - p_sb, pd_ref - pd_sb, l3.K_s3p, l3.K_s3v, l3.u_s3_plus)
    # lines 21-25: the priority solve
    res = solve_task_priority([(A1, b1), (A2, b2), (A3, b3)], n, setup.cfg.sv_threshold)
    # lines 26-27
    qd_c = inp.qd_c_prev + T * res.qdd
    return res.qdd, qd_c, inp.q_c_prev + T * qd_c


# ------------------------------------------------------------------ the Drake systems
def _levels(named) -> list:
    """The level systems of build_bimanual_cell's (name, level) lists."""
    return [level for _, level in named]


class _ControllerTick:
    """Kinematics → levels → TaskPrioritySolver → CommandIntegrator as one small diagram (the
    controller of add_priority_controller without the joint servo and the logs), the robot
    state exported as "state"; `update()` runs one forced discrete update and returns (q̈_c of the
    solver, q̇_c and q_c after the update); `tick()` is the bench case."""

    def _build(self, control_plant, frame, R_WN, levels, T, q0, arm, sv_threshold, one_side_rows) -> None:
        from pydrake.systems.framework import DiagramBuilder

        from hrc_drake.systems.controller.command_integrator import CommandIntegrator
        from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
        from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver

        self.n = n = control_plant.num_velocities()
        b = DiagramBuilder()
        kin = b.AddSystem(RobotKinematics(control_plant, frame, R_WN))
        b.ExportInput(kin.GetInputPort("state"), "state")
        self.levels = [b.AddSystem(lv) for lv in levels]
        for lv in self.levels:
            b.Connect(kin.GetOutputPort("kinematics"), lv.GetInputPort("kinematics"))
        self.solver = b.AddSystem(TaskPrioritySolver(n, len(levels), sv_threshold, one_side_rows=one_side_rows))
        for i, lv in enumerate(self.levels):
            b.Connect(lv.GetOutputPort("task"), self.solver.GetInputPort(f"task_{i}"))
        qdd_max = arm.qdd_max
        self.integrator = b.AddSystem(CommandIntegrator(
            n, T, q0, qdd_max=(qdd_max if qdd_max is not None and qdd_max > 0 else None),
            q_lower=control_plant.GetPositionLowerLimits(), q_upper=control_plant.GetPositionUpperLimits(),
            hold_decel=arm.hold_decel))
        b.Connect(self.solver.GetOutputPort("qdd_cmd"), self.integrator.GetInputPort("qdd_cmd"))
        self._export_inputs(b)
        self.diagram = b.Build()
        self.context = self.diagram.CreateDefaultContext()
        self._state_port = self.diagram.GetInputPort("state")
        self._q = np.asarray(q0, float).copy()
        self._k = 0

    def _export_inputs(self, builder) -> None:
        raise NotImplementedError

    def sub(self, system):
        """`system`'s (mutable) context in the tick's context."""
        return system.GetMyMutableContextFromRoot(self.context)

    def update(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One forced discrete update: (q̈_c of the solver, q̇_c and q_c after the update)."""
        qdd = np.array(self.solver.GetOutputPort("qdd_cmd").Eval(self.sub(self.solver)))
        self.context.SetDiscreteState(self.diagram.EvalUniquePeriodicDiscreteUpdate(self.context))
        ictx = self.sub(self.integrator)
        return (qdd, np.array(self.integrator.GetOutputPort("qd_cmd").Eval(ictx)),
                np.array(self.integrator.GetOutputPort("q_cmd").Eval(ictx)))

    def tick(self):
        """A new robot state (so that the kinematics and every level are recomputed), then one
        forced discrete update (everything the tick computes). Unlike the guided bench the result
        is not written back: every call is the tick of the inputs of `set_inputs` (their "prev"
        values, hence the active one-side rows, kept) at a robot state within 1e-4 rad of theirs."""
        self._k += 1
        x = np.concatenate([self._q + 1e-4 * np.sin(self._k) * np.ones(self.n), self._qd])
        self._state_port.FixValue(self.context, x)
        return self.diagram.EvalUniquePeriodicDiscreteUpdate(self.context)


class WRControllerTick(_ControllerTick):
    """The WR controller of build_bimanual_cell (module docstring) at T_w, with the robot state
    and p_w,ref as fixed inputs; `set_inputs(inp)` also puts p_w,ref,prev, ṗ_w,ref,prev (Level 3)
    and (q_wc, q̇_wc)_prev (integrator) into the context."""

    def __init__(self, setup: BimanualSetup) -> None:
        from hrc_drake.cells.bimanual.cell import wr_levels
        from hrc_drake.cells.bimanual.scene import build_wr_control_plant

        cfg = setup.cfg
        cp, frame = build_wr_control_plant(cfg.scene)
        self._build(cp, frame, setup.X_W0.rotation(), _levels(wr_levels(cfg, setup.q_w0, setup.X_W0)), cfg.wr.T_w,
                    setup.q_w0, cfg.wr.arm, cfg.sv_threshold, (1, 3))
        self._qd = np.zeros(self.n)

    def _export_inputs(self, builder) -> None:
        builder.ExportInput(self.levels[2].GetInputPort("p_ref"), "p_ref")

    def set_inputs(self, inp: WRTickInputs) -> None:
        self._state_port.FixValue(self.context, np.concatenate([inp.q, inp.qd]))
        self.diagram.GetInputPort("p_ref").FixValue(self.context, inp.p_ref)
        write_level_state(self.levels[2], self.sub(self.levels[2]), wr_level3_state(inp))
        self.integrator.set_commanded_state(self.sub(self.integrator), inp.q_c_prev, inp.qd_c_prev)
        self._q, self._qd = inp.q.copy(), inp.qd.copy()


class STRControllerTick(_ControllerTick):
    """The STR controller of build_bimanual_cell (module docstring) at T_s, with the robot state,
    F, X_WB and p̄_sb,ref as fixed inputs; `set_inputs(inp)` also puts σ_s1,prev (Level 1),
    F_prev (Level 2), p̄_sb,prev, p̄_sb,ref,prev and its difference (Level 3) and
    (q_sc, q̇_sc)_prev (integrator) into the context."""

    def __init__(self, setup: BimanualSetup) -> None:
        from hrc_drake.cells.bimanual.cell import str_levels
        from hrc_drake.cells.bimanual.scene import build_str_control_plant

        cfg = setup.cfg
        cp, tcp = build_str_control_plant()
        self._build(cp, tcp, setup.R_WN_s, _levels(str_levels(cfg)), cfg.str.T_s, setup.q_s0,
                    cfg.str.arm, cfg.sv_threshold, (1,))
        self._qd = np.zeros(self.n)

    def _export_inputs(self, builder) -> None:
        boundary, force, teleop = self.levels
        builder.ExportInput(boundary.GetInputPort("X_WB"), "X_WB")
        builder.ConnectInput("X_WB", teleop.GetInputPort("X_WB"))
        builder.ExportInput(force.GetInputPort("F_t"), "F")
        builder.ExportInput(teleop.GetInputPort("p_ref"), "p_ref")

    def set_inputs(self, inp: STRTickInputs) -> None:
        self._state_port.FixValue(self.context, np.concatenate([inp.q, inp.qd]))
        self.diagram.GetInputPort("X_WB").FixValue(self.context, inp.X_WB)
        self.diagram.GetInputPort("F").FixValue(self.context, inp.F)
        self.diagram.GetInputPort("p_ref").FixValue(self.context, inp.p_ref)
        for level, values in zip(self.levels, str_level_states(inp)):
            write_level_state(level, self.sub(level), values)
        self.integrator.set_commanded_state(self.sub(self.integrator), inp.q_c_prev, inp.qd_c_prev)
        self._q, self._qd = inp.q.copy(), inp.qd.copy()


def write_level_state(level, context, values: list[tuple]) -> None:
    """Overwrites entries of `level`'s discrete state in its `context` ([(index or slice, value)])."""
    x = level.state(context)
    for index, value in values:
        x[index] = value
    context.SetDiscreteState(x)


def wr_level3_state(inp: WRTickInputs) -> list[tuple]:
    """PoseTeleoperationLevel's state for `inp`: p_w,ref,prev, ṗ_w,ref,prev, two previous samples."""
    from hrc_drake.levels import pose_teleoperation as pt

    return [(pt._P_USED, inp.p_ref_prev), (pt._PD_PREV, inp.pd_ref_prev), (pt._COUNT, 2.0), (pt._HAS_REF, 1.0)]


def str_level_states(inp: STRTickInputs) -> list[list[tuple]]:
    """The STR levels' states for `inp` (boundary: σ_s1,prev and the board pose; force: F_prev;
    teleoperation: p̄_sb,prev, p̄_sb,ref,prev, ṗ_sb,ref,prev), in level order."""
    from hrc_drake.levels import force_derivative
    from hrc_drake.levels import surface_boundary as sb
    from hrc_drake.levels import surface_teleoperation as st

    return [[(sb._SIGMA_PREV, inp.sigma1_prev), (sb._COUNT, 2.0), (sb._P_WB_PREV, inp.X_WB.translation()),
             (sb._R_WB_PREV, inp.X_WB.rotation().matrix().reshape(-1))],
            [(slice(0, force_derivative.STATE_SIZE), force_derivative.with_previous(inp.F_prev))],
            [(st._P_SB_PREV, inp.p_sb_prev), (st._SB_COUNT, 1.0), (st._REF_PREV, inp.p_ref_prev),
             (st._REF_D_PREV, inp.pd_ref_prev), (st._REF_COUNT, 2.0), (st._HAS_REF, 1.0)]]


def _build_cell():
    from hrc_drake.cells.bimanual.cell import build_bimanual_cell
    from hrc_drake.cells.bimanual.config import BimanualCellConfig

    return build_bimanual_cell(BimanualCellConfig())


def cases(quick: bool) -> list[BenchCase]:
    setup = make_setup()
    wr_in, str_in = default_inputs(setup)
    wr_kin = setup.wr_kin.compute(wr_in.q, wr_in.qd)
    str_kin = setup.str_kin.compute(str_in.q, str_in.qd)
    calls = 300 if quick else 3000
    wr_tick = WRControllerTick(setup)
    wr_tick.set_inputs(wr_in)
    str_tick = STRControllerTick(setup)
    str_tick.set_inputs(str_in)
    cell_run = CellRun(_build_cell, CELL_SECONDS)
    return [
        BenchCase("WR tick, control math (003 Table 1 lines 5-26, 4 levels, iiwa 7 DoF)",
                  lambda: wr_control_math_tick(setup, wr_kin, wr_in), calls=calls, group=GROUP),
        BenchCase("STR tick, control math (003 Table 2 lines 5-27, 3 levels, KR6 6 DoF)",
                  lambda: str_control_math_tick(setup, str_kin, str_in), calls=calls, group=GROUP),
        BenchCase("WR kinematics (Drake), RobotKinematics.compute (003 Table 1 lines 3-4)",
                  lambda: setup.wr_kin.compute(wr_in.q, wr_in.qd), calls=calls, group=GROUP),
        BenchCase("STR kinematics (Drake), RobotKinematics.compute (003 Table 2 lines 5-6)",
                  lambda: setup.str_kin.compute(str_in.q, str_in.qd), calls=calls, group=GROUP),
        BenchCase("WR tick, Drake systems (kinematics+4 levels+solver+integrator, activation paper)",
                  wr_tick.tick, calls=200 if quick else 2000, group=GROUP),
        BenchCase("STR tick, Drake systems (kinematics+3 levels+solver+integrator, activation paper)",
                  str_tick.tick, calls=200 if quick else 2000, group=GROUP),
        # bench.py's time_case times max(20, calls // 10) calls in quick mode (after min(20, calls)
        # warm-up calls): 20 × 0.2 s quick, 10 × 0.2 s = 2 s full.
        BenchCase(f"bimanual cell, {CELL_SECONDS:g} s simulated per call "
                  f"(simulate_cell from the initial state; sim s / wall s = {CELL_SECONDS * 1e6:.0f} / µs)",
                  cell_run, calls=2 if quick else 10, group=GROUP),
    ]


__all__ = ["BimanualSetup", "WRTickInputs", "STRTickInputs", "make_setup", "paper_config", "default_inputs",
           "wr_control_math_tick", "str_control_math_tick", "WRControllerTick",
           "STRControllerTick", "write_level_state", "wr_level3_state",
           "str_level_states", "cases", "CELL_SECONDS", "GROUP"]
