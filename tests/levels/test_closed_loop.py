"""The three sanding levels in a closed loop on an ideal Cartesian tool (000 §5.3, first
experiment): task priority + double integration, the weight placed on the tool."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

from hrc_drake.control.orientation import angular_rate_matrix, rotation_from_angles
from hrc_drake.control.task_priority import solve_task_priority
from hrc_drake.levels.approach_and_boundary import ApproachAndBoundaryLevel
from hrc_drake.levels.operation_mode import OperationModeLevel
from hrc_drake.levels.surface_orientation import SurfaceOrientationLevel
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


class CartesianTool(LeafSystem):
    """A 6-DOF 'robot' whose joints are the pose p = [x y z α β γ] itself (J = I), tracking the
    commanded acceleration exactly; solves the task stack (000 Eqs 4-6) and integrates at T_s
    (Table 1 lines 27-33). Outputs the Kinematics the levels read."""

    def __init__(self, p0, N, T_S, R_WN, num_levels=3):
        super().__init__()
        self._N, self._T_S, self._R_WN = N, T_S, R_WN
        self._tasks = [self.DeclareAbstractInputPort(
            f"task_{i}", AbstractValue.Make(TaskEquation.empty(N))) for i in range(num_levels)]
        self._x = self.DeclareDiscreteState(np.concatenate([p0, np.zeros(6)]))
        self.DeclarePeriodicDiscreteUpdateEvent(T_S, 0.0, self._update)
        self.DeclareAbstractOutputPort("kinematics", lambda: AbstractValue.Make(Kinematics.empty(N)),
                                       self._calc_kin, {self.xd_ticket()})
        self.DeclareVectorOutputPort("tool_p_W", 3, lambda c, o: o.SetFromVector(
            c.get_discrete_state(self._x).get_value()[:3]), {self.xd_ticket()})
        self.DeclareVectorOutputPort("qdd_levels", 3 * N, self._calc_contrib)

    def kinematics(self, x):
        p, pd = x[:6], x[6:]
        R_NT = rotation_from_angles(*p[3:])
        R_WT = self._R_WN @ R_NT
        E = angular_rate_matrix(p[3], p[4])
        J_n = np.zeros((6, 6))
        J_n[:3, :3] = R_WT.T
        J_n[3:, 3:] = R_WT.T @ self._R_WN @ E
        return Kinematics(q=p.copy(), qd=pd.copy(), p=p.copy(), pd=pd.copy(), J=np.eye(6),
                          J_n=J_n, R_WT=R_WT, p_WT=p[:3].copy())

    def _calc_kin(self, context, out):
        out.set_value(self.kinematics(context.get_discrete_state(self._x).CopyToVector()))

    def _solve(self, context):
        tasks = [(t.A, t.b) for t in (port.Eval(context) for port in self._tasks)]
        return solve_task_priority(tasks, self._N, sv_threshold=1e-6)

    def _calc_contrib(self, context, out):
        out.SetFromVector(np.concatenate(self._solve(context).contributions))

    def _update(self, context, xd):
        x = context.get_discrete_state(self._x).CopyToVector()
        qdd = self._solve(context).qdd
        qd = x[6:] + qdd * self._T_S
        xd.get_mutable_vector(self._x).SetFromVector(np.concatenate([x[:6] + qd * self._T_S, qd]))


class FlatSurface(LeafSystem):
    """Plane z = 0 of the world: d = z of the tool, n = −e_z; F = weight after t_weight."""

    def __init__(self, weight, t_weight, N):
        super().__init__()
        self._p = self.DeclareVectorInputPort("tool_p_W", 3)
        self._kin = self.DeclareAbstractInputPort("kinematics",
                                                  AbstractValue.Make(Kinematics.empty(N)))
        self.DeclareVectorOutputPort("d", 1, lambda c, o: o.SetAtIndex(0, self._p.Eval(c)[2]))
        self.DeclareVectorOutputPort("n_W", 3, lambda c, o: o.SetFromVector([0.0, 0.0, -1.0]))
        self.DeclareVectorOutputPort("F", 6, self._calc_F)
        self._w, self._tw = weight, t_weight

    def _calc_F(self, context, out):
        f_W = np.array([0.0, 0.0, -self._w * 9.81]) if context.get_time() >= self._tw else np.zeros(3)
        R_WT = self._kin.Eval(context).R_WT
        out.SetFromVector(np.concatenate([R_WT.T @ f_W, np.zeros(3)]))


def run_approach_closed_loop(duration, N, T_S, R_WN, L1, L2, L3, reach_tick):
    p0 = np.array([0.5, 0.0, 0.25, 0.03, -0.02, 0.2])
    b = DiagramBuilder()
    robot = b.AddSystem(CartesianTool(p0, N, T_S, R_WN))
    surf = b.AddSystem(FlatSurface(0.175, 2.3, N))
    l1 = b.AddSystem(ApproachAndBoundaryLevel(N, center_O=[0.0, 0.0, 0.1], **L1))
    l2 = b.AddSystem(SurfaceOrientationLevel(N, T_S, R_WN=R_WN, **L2))
    l3 = b.AddSystem(OperationModeLevel(N, T_S, **L3))
    X = b.AddSystem(ConstantValueSource(AbstractValue.Make(RigidTransform([0.5, 0.0, 0.0]))))
    one = b.AddSystem(ConstantVectorSource([1.0]))
    pref = b.AddSystem(ConstantVectorSource(p0[:3]))
    kin = robot.GetOutputPort("kinematics")
    b.Connect(robot.GetOutputPort("tool_p_W"), surf.GetInputPort("tool_p_W"))
    b.Connect(kin, surf.GetInputPort("kinematics"))
    for lv in (l1, l2, l3):
        b.Connect(kin, lv.GetInputPort("kinematics"))
    b.Connect(surf.GetOutputPort("d"), l1.GetInputPort("d"))
    b.Connect(surf.GetOutputPort("n_W"), l1.GetInputPort("n_W"))
    b.Connect(X.get_output_port(), l1.GetInputPort("X_WO"))
    b.Connect(one.get_output_port(), l1.GetInputPort("vision_valid"))
    b.Connect(surf.GetOutputPort("n_W"), l2.GetInputPort("n_W"))
    b.Connect(surf.GetOutputPort("F"), l3.GetInputPort("F"))
    b.Connect(pref.get_output_port(), l3.GetInputPort("p_ref_position"))
    b.Connect(l2.GetOutputPort("o_ref"), l3.GetInputPort("o_ref"))
    for i, lv in enumerate((l1, l2, l3)):
        b.Connect(lv.GetOutputPort("task"), robot.GetInputPort(f"task_{i}"))
    diagram = b.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    rows = []
    steps = int(round(duration / T_S))
    for k in range(steps + 1):
        reach_tick(sim, k)
        c_r = robot.GetMyContextFromRoot(ctx)
        x = c_r.get_discrete_state(0).CopyToVector()
        kinv = robot.kinematics(x)
        diag = l1.GetOutputPort("diagnostics").Eval(l1.GetMyContextFromRoot(ctx))
        F = surf.GetOutputPort("F").Eval(surf.GetMyContextFromRoot(ctx))
        mode = l3.GetOutputPort("mode").Eval(l3.GetMyContextFromRoot(ctx))[0]
        o_ref = l2.GetOutputPort("o_ref").Eval(l2.GetMyContextFromRoot(ctx))
        contrib = robot.GetOutputPort("qdd_levels").Eval(c_r)
        twist = kinv.J_n @ kinv.qd
        rows.append(dict(t=k * T_S, p=x[:6].copy(), F=F.copy(), diag=diag.copy(), mode=mode,
                         o_ref=o_ref.copy(), twist=twist, R=kinv.R_WT.copy(),
                         contrib=contrib.copy()))
    t = np.array([r["t"] for r in rows])
    P = np.array([r["p"] for r in rows])
    R = np.array([r["R"] for r in rows])
    rpy = np.array([RollPitchYaw(RotationMatrix(Rk)).vector() for Rk in R])
    contrib = np.array([r["contrib"] for r in rows])
    signals = {
        "robot/time": t, "robot/tool_p_W": P[:, :3], "robot/d": P[:, 2], "robot/d_true": P[:, 2],
        "robot/n_W": np.tile([0.0, 0.0, -1.0], (len(t), 1)),
        "robot/F_guide": np.array([r["F"] for r in rows]),
        "robot/tool_twist_T": np.array([r["twist"] for r in rows]),
        "robot/tool_rpy_W": rpy, "robot/tool_z_W": R[:, :, 2],
        "robot/approach_phi": np.array([r["diag"][0] for r in rows]),
        "robot/approach_active": np.array([r["diag"][1] for r in rows]),
        "robot/boundary_sigma": np.array([r["diag"][2] for r in rows]),
        "robot/boundary_phi": np.array([r["diag"][3] for r in rows]),
        "robot/boundary_active": np.array([r["diag"][4] for r in rows]),
        "robot/tool_p_boundary": np.array([r["diag"][5:] for r in rows]),
        "robot/mode": np.array([r["mode"] for r in rows]),
        "robot/o_ref": np.array([r["o_ref"] for r in rows]),
        "robot/q": P, "robot/q_cmd": P, "robot/qd_cmd": np.gradient(P, t, axis=0),
        "robot/qdd_cmd": contrib.reshape(len(t), 3, N).sum(axis=1),
        "robot/qdd_level1": contrib[:, :N], "robot/qdd_level2": contrib[:, N:2 * N],
        "robot/qdd_level3": contrib[:, 2 * N:],
    }
    return signals


@pytest.fixture(scope="session", name="sanding_cfg")
def sanding_cfg_factory(T_S, L1, L3, POINTS, CYCLE):
    def sanding_cfg():
        return SimpleNamespace(
            T_s=T_S,
            level1=SimpleNamespace(center=[0.0, 0.0, 0.1], **L1),
            level3=SimpleNamespace(**L3),
            automatic=SimpleNamespace(points=POINTS, dwell_time=CYCLE["dwell_time"]))

    return sanding_cfg


@pytest.fixture(scope="module")
def approach_signals(N, T_S, R_WN, L1, L2, L3, reach_tick):
    return run_approach_closed_loop(30.0, N, T_S, R_WN, L1, L2, L3, reach_tick)


def test_closed_loop_approach_reproduces_first_experiment(approach_signals, sanding_cfg, L1, T_S, L3):
    """Ideal tool, 000 §5.2 gains: the weight drives the tool down at F/C3, Level 1 takes over,
    the tool stops at ε_d; Level 2 keeps the axis on n; yaw does not move (000 Figs. 5-7)."""
    from hrc_drake.cells.sanding.checks import approach_checks

    s = approach_signals
    d = s["robot/d"]
    t = s["robot/time"]
    assert d.min() > 0.0
    assert L1["eps_d"] - 1e-3 <= d[-1] <= L1["eps_d"] + T_S * L1["u1_plus"]
    # The descent before activation is at the admittance speed m g / C3 (Fig. 5a, 2.3-6.3 s).
    t_act = t[np.argmax(s["robot/approach_active"] > 0.5)]
    assert 6.0 < t_act < 14.0
    mid = (t > 4.0) & (t < t_act - 0.2)
    v = -np.gradient(d, t)[mid]
    np.testing.assert_allclose(v, 0.175 * 9.81 / L3["C3"], rtol=0.03)
    checks = approach_checks(s, sanding_cfg())
    failed = [c for c in checks if not c.passed]
    assert not failed, failed
