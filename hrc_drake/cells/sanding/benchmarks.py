"""Bench cases of the sanding controller of 000 (Table 1), on the cell's KR6 + tool.

000 §4.1: "The computation of one iteration of the algorithm in Table 1 (compiled C code) takes
around 0.015 milliseconds". Cases:
  - "sanding tick, control math": Table 1 lines 2-33 as plain numpy calls of hrc_drake/control
    (orientation of n, φ_d, σ_b/φ_b, the three task equations, the priority solve, the double
    integration) for a precomputed Kinematics (lines 3-4 excluded);
  - "sanding kinematics (Drake)": lines 3-4, RobotKinematics.compute on the control plant;
  - "sanding tick, Drake systems": one forced discrete update of the controller sub-diagram
    (RobotKinematics, SurfaceProximity, the three levels, PositionLatch, TaskPrioritySolver,
    CommandIntegrator) after a new robot state, i.e. everything a 10 ms tick runs, once per
    level1.activation (docs/constraints.md; predictive adds the one-tick prediction and, when a
    row is activated one step ahead, a second solve);
  - "SurfaceProximity query": the open3d nearest-point query on the door-panel mesh;
  - "Drake DoDifferentialInverseKinematics": Drake's QP-based differential IK for a 6-D tool
    velocity on the same control plant (a comparison point, not part of the method).
"""

from __future__ import annotations

import numpy as np

from hrc_drake.benchmarks.base import BenchCase


def _setup():
    from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

    from hrc_drake.cells.sanding.cell import build_control_plant
    from hrc_drake.cells.sanding.config import SandingCellConfig
    from hrc_drake.systems.controller.robot_kinematics import RobotKinematics

    cfg = SandingCellConfig()
    cp, tcp = build_control_plant()
    R_WN = RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy))
    kin_sys = RobotKinematics(cp, tcp, R_WN)
    q = np.asarray(cfg.robot.q0, float)
    qd = np.array([0.01, -0.02, 0.015, 0.0, 0.01, 0.005])
    kin = kin_sys.compute(q, qd)
    X_WO = RigidTransform([0.75, 0.0, 0.28])
    return cfg, cp, tcp, R_WN, kin_sys, kin, q, qd, X_WO


def control_math_tick(cfg, kin, X_WO, state: dict) -> np.ndarray:
    """000 Table 1 lines 2, 5-33 with hrc_drake/control (kinematics given)."""
    from hrc_drake.control.orientation import orientation_of_vector
    from hrc_drake.control.smc import admittance_rhs, hybrid_tracking_rhs, one_side_smc
    from hrc_drake.control.superellipsoid import superellipsoid_constraint
    from hrc_drake.control.task_priority import solve_task_priority

    l1, l2, l3 = cfg.level1, cfg.level2, cfg.level3
    T_s = cfg.T_s
    n_W, d, F = state["n_W"], state["d"], state["F"]
    R_NW = state["R_NW"]
    J, J_n, qd = kin.J, kin.J_n, kin.qd
    J_v = J[:3]
    v_W = J_v @ qd
    # line 2
    o_ref = np.array(orientation_of_vector(R_NW @ n_W))
    # lines 5-7
    phi_d = l1.eps_d - d + l1.K_d1 * float(n_W @ v_W)
    R_WO = X_WO.rotation().matrix()
    c_W = X_WO.translation() + R_WO @ np.asarray(l1.center)
    sigma_b, g_W = superellipsoid_constraint(kin.p_WT, c_W, R_WO.T, l1.W, l1.H, l1.M, l1.m)
    phi_b = sigma_b + l1.K_b1 * float(g_W @ v_W)
    # lines 8-11 (backward differences)
    od = (o_ref - state["o_prev"]) / T_s
    odd = (od - state["od_prev"]) / T_s
    # lines 12-15
    pd = J @ qd
    e_o = o_ref - kin.p[3:5]
    ed_o = od - pd[3:5]
    # lines 16-19
    A1, b1 = one_side_smc(np.array([phi_d, phi_b]),
                          np.vstack([l1.K_d1 * (n_W @ J_v), l1.K_b1 * (g_W @ J_v)]), 1.0, l1.u1_plus)
    A2 = J[3:5]
    b2 = hybrid_tracking_rhs(odd, e_o, ed_o, l2.K_p2, l2.K_d2, l2.u2_plus)
    # lines 20-22 (manual mode: |F| >= F_th)
    A3 = l3.M3 * J_n
    b3 = admittance_rhs(F, l3.C3, J_n @ qd, l3.u3m_plus)
    # lines 27-31
    res = solve_task_priority([(A1, b1), (A2, b2), (A3, b3)], 6, cfg.solver.sv_threshold)
    # lines 32-33
    qd_c = state["qd_c"] + res.qdd * T_s
    q_c = state["q_c"] + qd_c * T_s
    return q_c


def _drake_tick_case(cfg, quick: bool, activation: str):
    from pydrake.common.value import AbstractValue
    from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

    from hrc_drake.cells.sanding.cell import PositionLatch, build_control_plant
    from hrc_drake.levels.approach_and_boundary import ApproachAndBoundaryLevel
    from hrc_drake.levels.operation_mode import OperationModeLevel
    from hrc_drake.levels.surface_orientation import SurfaceOrientationLevel
    from hrc_drake.systems.controller.command_integrator import CommandIntegrator
    from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
    from hrc_drake.systems.sensors.surface_proximity import SurfaceProximity
    from hrc_drake.systems.controller.task_priority_solver import TaskPrioritySolver
    from hrc_drake.workpieces.door_panel import door_panel

    n = 6
    T_s = cfg.T_s
    cp, tcp = build_control_plant()
    R_WN = RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy))
    b = DiagramBuilder()
    kin = b.AddSystem(RobotKinematics(cp, tcp, R_WN))
    b.ExportInput(kin.GetInputPort("state"), "state")
    X = b.AddSystem(ConstantValueSource(AbstractValue.Make(RigidTransform([0.75, 0.0, 0.28]))))
    F = b.AddSystem(ConstantVectorSource(np.array([0.0, 0.0, 1.7, 0.0, 0.0, 0.0])))
    one = b.AddSystem(ConstantVectorSource(np.array([1.0])))
    mesh = door_panel()
    prox = b.AddSystem(SurfaceProximity(mesh.vertices, mesh.triangles))
    b.Connect(X.get_output_port(), prox.GetInputPort("X_WO"))
    b.Connect(kin.GetOutputPort("tool_p_W"), prox.GetInputPort("tool_p_W"))
    l1c, l2c, l3c = cfg.level1, cfg.level2, cfg.level3
    l1 = b.AddSystem(ApproachAndBoundaryLevel(n, l1c.eps_d, l1c.K_d1, l1c.K_b1, l1c.u1_plus,
                                              l1c.W, l1c.H, l1c.M, l1c.m, l1c.center,
                                              activation=activation, T_s=T_s))
    l2 = b.AddSystem(SurfaceOrientationLevel(n, T_s, l2c.K_p2, l2c.K_d2, l2c.u2_plus, R_WN))
    l3 = b.AddSystem(OperationModeLevel(n, T_s, l3c.M3, l3c.C3, l3c.F_th, l3c.u3m_plus,
                                        l3c.u3a_plus, l3c.K_p3, l3c.K_d3))
    latch = b.AddSystem(PositionLatch(T_s))
    for lv in (l1, l2, l3):
        b.Connect(kin.GetOutputPort("kinematics"), lv.GetInputPort("kinematics"))
    b.Connect(prox.GetOutputPort("d"), l1.GetInputPort("d"))
    b.Connect(prox.GetOutputPort("n_W"), l1.GetInputPort("n_W"))
    b.Connect(X.get_output_port(), l1.GetInputPort("X_WO"))
    b.Connect(one.get_output_port(), l1.GetInputPort("vision_valid"))
    b.Connect(prox.GetOutputPort("n_W"), l2.GetInputPort("n_W"))
    b.Connect(F.get_output_port(), l3.GetInputPort("F"))
    b.Connect(l2.GetOutputPort("o_ref"), l3.GetInputPort("o_ref"))
    b.Connect(l3.GetOutputPort("mode"), latch.GetInputPort("mode"))
    b.Connect(kin.GetOutputPort("tool_p_W"), latch.GetInputPort("tool_p_W"))
    b.Connect(latch.GetOutputPort("p_ref_position"), l3.GetInputPort("p_ref_position"))
    solver = b.AddSystem(TaskPrioritySolver(n, 3, cfg.solver.sv_threshold, one_side_rows=(2,)))
    for i, lv in enumerate((l1, l2, l3)):
        b.Connect(lv.GetOutputPort("task"), solver.GetInputPort(f"task_{i}"))
    integ = b.AddSystem(CommandIntegrator(n, T_s, cfg.robot.q0))
    b.Connect(solver.GetOutputPort("qdd_cmd"), integ.GetInputPort("qdd_cmd"))
    diagram = b.Build()
    ctx = diagram.CreateDefaultContext()
    port = diagram.get_input_port(0)
    q0 = np.asarray(cfg.robot.q0, float)
    k = [0]

    def tick():
        k[0] += 1
        x = np.concatenate([q0 + 1e-4 * np.sin(k[0]) * np.ones(n), 0.01 * np.ones(n)])
        port.FixValue(ctx, x)
        values = diagram.EvalUniquePeriodicDiscreteUpdate(ctx)
        ctx.SetDiscreteState(values)

    return BenchCase("sanding tick, Drake systems (kinematics+proximity+3 levels+solver+integrator; "
                     f"level1.activation={activation})",
                     tick, calls=200 if quick else 2000, group="sanding")


def cases(quick: bool) -> list[BenchCase]:
    from pydrake.multibody.inverse_kinematics import (DifferentialInverseKinematicsParameters,
                                                      DoDifferentialInverseKinematics)

    from hrc_drake.systems.sensors.surface_proximity import MeshProximityQuery
    from hrc_drake.workpieces.door_panel import door_panel

    cfg, cp, tcp, R_WN, kin_sys, kin, q, qd, X_WO = _setup()
    calls = 300 if quick else 3000
    state = dict(n_W=np.array([0.0, 0.0, -1.0]), d=0.05, F=np.array([0.0, 0.0, 1.7, 0.0, 0.0, 0.0]),
                 R_NW=R_WN.matrix().T, o_prev=np.zeros(2), od_prev=np.zeros(2),
                 q_c=q.copy(), qd_c=qd.copy())
    out = [
        BenchCase("sanding tick, control math (Table 1 lines 2, 5-33)",
                  lambda: control_math_tick(cfg, kin, X_WO, state), calls=calls, group="sanding"),
        BenchCase("sanding kinematics, Drake (Table 1 lines 3-4)",
                  lambda: kin_sys.compute(q, qd), calls=calls, group="sanding"),
    ]
    mesh = door_panel()
    query = MeshProximityQuery(mesh.vertices, mesh.triangles)
    p = np.array([[-0.1, -0.1, 0.05]])
    out.append(BenchCase("SurfaceProximity nearest-point query (door panel, open3d)",
                         lambda: query.query(p), calls=calls, group="sanding"))
    from hrc_drake.control.one_side import ACTIVATIONS

    out.extend(_drake_tick_case(cfg, quick, a) for a in ACTIVATIONS)

    ctx = cp.CreateDefaultContext()
    cp.SetPositions(ctx, q)
    params = DifferentialInverseKinematicsParameters(cp.num_positions(), cp.num_velocities())
    params.set_time_step(cfg.T_s)
    V = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -0.0245])
    out.append(BenchCase("Drake DoDifferentialInverseKinematics, KR6 + tool, 6-D twist",
                         lambda: DoDifferentialInverseKinematics(cp, ctx, V, tcp, params),
                         calls=200 if quick else 2000, group="sanding"))
    return out
