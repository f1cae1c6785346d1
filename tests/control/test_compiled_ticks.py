"""The compiled controller ticks (hrc_drake/control/compiled/*_tick.py) against the numpy reference
ticks of the cells' benchmarks.py, on recorded closed-loop ticks.

For each controller a sequence of ≥ 200 ticks is driven by the *reference*: its command (q_c,
q̇_c; the guided cell's q̇_c integrated by the robot) becomes the next robot state through the
robot's Drake kinematics (RobotKinematics on the cell's control plant), the "prev" values of the
papers' tables (000 Table 1 lines 35-36, 001 line 25, 003 Table 1 lines 28-31, Table 2 lines
29-35) are updated from the reference's quantities, and the sensor values vary (forces crossing
the thresholds and the switching surfaces, distance / boundary / references that activate and
deactivate the one-side rows). At every tick the compiled tick gets the same inputs; q̈ and the
command must agree to 1e-12 (absolute). The test asserts that both branches of every switching
law and active as well as inactive one-side rows occurred (from the reference's own task rows
where they show it, else from the compiled tick's aux outputs, which equal the reference's
since the outputs do).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hrc_drake.control.task_priority as tp
from hrc_drake.control.orientation import orientation_of_vector, rot_x, rot_y, rot_z

TOL = 1e-12


class _Capture:
    """Wraps tp.solve_task_priority to record the reference's stack and result of each tick."""

    def __init__(self, monkeypatch):
        self.orig = tp.solve_task_priority
        self.tasks = None
        self.result = None
        monkeypatch.setattr(tp, "solve_task_priority", self)

    def __call__(self, tasks, *args, **kw):
        self.tasks = [(np.array(A, float), np.array(b, float)) for A, b in tasks]
        self.result = self.orig(tasks, *args, **kw)
        return self.result


def _smoothstep(k, a, b):
    """0 before tick a, 1 after tick b, 3t² − 2t³ between."""
    t = min(max((k - a) / (b - a), 0.0), 1.0)
    return t * t * (3.0 - 2.0 * t)


def _both_signs(values) -> np.ndarray:
    """Per column: did the values take both signs (> 0 and < 0)?"""
    v = np.asarray(values)
    return (v > 0).any(axis=0) & (v < 0).any(axis=0)


# ------------------------------------------------------------------ 000 sanding (KR6, 3 levels)
@pytest.fixture(scope="module")
def sanding():
    from hrc_drake.cells.sanding import benchmarks as sb

    return sb, sb._setup()


def test_sanding_tick_closed_loop(sanding, monkeypatch):
    from hrc_drake.control.compiled import sanding_tick as st

    sb, (cfg, cp, tcp, R_WN, kin_sys, kin, q0, qd0, X_WO0) = sanding
    cap = _Capture(monkeypatch)
    packer = st.SandingTickPacker(cfg, R_WN.matrix())
    R_NW = R_WN.matrix().T
    l1 = cfg.level1
    T_s = cfg.T_s
    q, qd = q0.copy(), qd0.copy()
    q_c, qd_c = q.copy(), qd.copy()
    normal = lambda k: np.array([0.08 * math.sin(k / 60), 0.06 * math.cos(k / 45) - 0.06, -1.0])
    o_prev, od_prev = np.array(orientation_of_vector(R_NW @ normal(-1))), np.zeros(2)
    p_T0 = kin_sys.compute(q, qd).p_WT.copy()
    act, s2, s3, ranks = [], [], [], []
    for k in range(240):
        kin = kin_sys.compute(q, qd)
        n_W = normal(k) / np.linalg.norm(normal(k))
        d = 0.01 + 0.012 * math.sin(k / 15)                       # crosses ε_d: φ_d on and off
        F = np.array([2.0 * math.sin(k / 7), 1.5 * math.cos(k / 11), 1.7 + 1.5 * math.sin(k / 5),
                      0.1 * math.sin(k / 13), -0.08 * math.cos(k / 8), 0.05 * math.sin(k / 3)])
        # the workpiece moves so that the tool point sits at 0.83-1.07 W from the boundary centre
        R_WO = rot_z(0.1 * math.sin(k / 61)) @ rot_x(0.03 * math.cos(k / 49))
        ratio = 0.95 + 0.12 * math.sin(k / 25)
        p_WO = p_T0 - R_WO @ (np.asarray(l1.center) + np.array([-ratio * l1.W, 0.0, 0.0]))
        X_WO = _Pose(p_WO, R_WO)
        state = dict(n_W=n_W, d=d, F=F, R_NW=R_NW, o_prev=o_prev, od_prev=od_prev, q_c=q_c, qd_c=qd_c)
        q_c_ref = sb.control_math_tick(cfg, kin, X_WO, state)
        qdd_ref = cap.result.qdd
        qd_c_ref = qd_c + qdd_ref * T_s                              # Table 1 line 32, as the reference
        packer.set_inputs(n_W, d, F, o_prev, od_prev, p_WO, R_WO, q_c, qd_c)
        qdd, q_c_cmp = packer.tick(kin)
        assert np.max(np.abs(qdd - qdd_ref)) <= TOL, k
        assert np.max(np.abs(q_c_cmp - q_c_ref)) <= TOL, k
        assert np.max(np.abs(packer.cmd[:6] - qd_c_ref)) <= TOL, k
        A1 = cap.tasks[0][0]
        act.append(np.any(A1 != 0.0, axis=1))
        s2.append(packer.aux[st.AUX_S2:st.AUX_S2 + 2].copy())
        s3.append(packer.aux[st.AUX_S3:st.AUX_S3 + 6].copy())
        ranks.append(cap.result.ranks)
        # lines 35-36 and the robot following the command
        o_ref = np.array(orientation_of_vector(R_NW @ n_W))
        od = (o_ref - o_prev) / T_s
        o_prev, od_prev = o_ref, od
        q, qd, q_c, qd_c = q_c_ref.copy(), qd_c_ref.copy(), q_c_ref.copy(), qd_c_ref.copy()
    act = np.array(act)
    assert act.any(axis=0).all() and (~act).any(axis=0).all()      # φ_d, φ_b each on and off
    assert _both_signs(s2).all() and _both_signs(s3).all()         # sign of Eqs 19, 22
    assert {r[0] for r in ranks} >= {0, 1, 2}


class _Pose:
    """The two methods of RigidTransform the sanding reference reads."""

    def __init__(self, p, R):
        self._p, self._R = np.asarray(p, float), np.asarray(R, float)

    def translation(self):
        return self._p

    def rotation(self):
        return self

    def matrix(self):
        return self._R


def test_sanding_tick_errors(sanding):
    from hrc_drake.control.compiled import sanding_tick as st

    sb, (cfg, cp, tcp, R_WN, kin_sys, kin, q0, qd0, X_WO0) = sanding
    packer = st.SandingTickPacker(cfg, R_WN.matrix())
    base = dict(n_W=np.array([0.0, 0.0, -1.0]), d=0.05, F=np.zeros(6), R_NW=R_WN.matrix().T,
                o_prev=np.zeros(2), od_prev=np.zeros(2), q_c=q0, qd_c=qd0)
    for key, value in (("n_W", np.array([np.nan, 0.0, -1.0])), ("n_W", np.zeros(3)), ("d", np.nan),
                       ("F", np.array([np.inf, 0, 0, 0, 0, 0]))):
        state = dict(base, **{key: value})
        with pytest.raises(ValueError):
            sb.control_math_tick(cfg, kin, X_WO0, state)
        packer.set_inputs(state["n_W"], state["d"], state["F"], state["o_prev"], state["od_prev"],
                          X_WO0.translation(), X_WO0.rotation().matrix(), q0, qd0)
        with pytest.raises(ValueError):
            packer.tick(kin)


# ------------------------------------------------------------------ 001 guided (Sawyer, 4 levels)
def test_guided_tick_closed_loop(monkeypatch):
    from pydrake.math import RollPitchYaw, RotationMatrix

    from hrc_drake.cells.guided import benchmarks as gb
    from hrc_drake.cells.guided.cell import build_control_plant
    from hrc_drake.cells.guided.config import GuidedCellConfig
    from hrc_drake.control.compiled import guided_tick as gt
    from hrc_drake.systems.controller.robot_kinematics import RobotKinematics

    cfg = GuidedCellConfig()
    cp, tcp_out = build_control_plant()
    n = cp.num_velocities()
    kin_sys = RobotKinematics(cp, tcp_out, RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy)))
    inp = gb.default_inputs(cfg)
    cap = _Capture(monkeypatch)
    packer = gt.GuidedTickPacker(cfg, n)
    T_s = cfg.T_s
    q, qd = inp.q.copy(), inp.qd.copy()
    F_t_prev, F_g_prev = inp.F_t_prev.copy(), inp.F_g_prev.copy()
    kin0 = kin_sys.compute(q, qd)
    p0, R0 = kin0.p_WT.copy(), kin0.R_WT.copy()
    phi1, phi2, pd, act2, small_lateral, ranks = [], [], [], [], 0, []
    for k in range(220):
        kin = kin_sys.compute(q, qd)
        # the wrenches respond to the motion (robot side, tool axes): a contact of 3300 N/m and
        # 10 N m/rad at the start pose (plus a ripple), the operator's hand pulling through a
        # 90 N/m spring from a point circling 3 cm around the start (|F_g,xy| crosses F_l,0),
        # and every 37th tick no lateral force at all
        dz = (R0.T @ (kin.p_WT - p0))[2]
        R_rel = R0.T @ kin.R_WT
        rx, ry = 0.5 * (R_rel[2, 1] - R_rel[1, 2]), 0.5 * (R_rel[0, 2] - R_rel[2, 0])
        F_t = np.array([0.2, -0.3, -10.0 + 3300.0 * dz + 0.3 * math.sin(k / 3),
                        10.0 * rx + 0.003 * math.sin(k / 4), 10.0 * ry - 0.003 * math.cos(k / 5), 0.001])
        hand = p0 + 0.03 * np.array([math.cos(k / 25) - 1.0, math.sin(k / 25), 0.0])
        lat = 90.0 * (kin.R_WT.T @ (kin.p_WT - hand))[:2]
        lateral = 0.0 if k % 37 == 5 else float(np.hypot(*lat))
        if lateral == 0.0:
            lat = np.zeros(2)
        F_g = np.array([lat[0], lat[1], -1.0, 0.05, -0.04, 0.0])
        tick_in = gb.GuidedTickInputs(q=q, qd=qd, F_t=F_t, F_t_prev=F_t_prev, F_g=F_g, F_g_prev=F_g_prev,
                                      qd_c_prev=qd.copy(), q_c_prev=q.copy())
        qdd_ref, qd_c_ref = gb.control_math_tick(cfg, kin, tick_in)
        packer.set_inputs(F_t, F_t_prev, F_g, F_g_prev, tick_in.qd_c_prev)
        qdd, qd_c = packer.tick(kin)
        assert np.max(np.abs(qdd - qdd_ref)) <= TOL, k
        assert np.max(np.abs(qd_c - qd_c_ref)) <= TOL, k
        phi1.append(packer.aux[gt.AUX_PHI1:gt.AUX_PHI1 + 3].copy())
        phi2.append(packer.aux[gt.AUX_PHI2])
        act2.append(bool(np.any(cap.tasks[1][0] != 0.0)))
        small_lateral += lateral == 0.0
        pd.append(kin.pd.copy())
        ranks.append(cap.result.ranks)
        # line 25 and the robot following the velocity command
        F_t_prev, F_g_prev = F_t, F_g
        qd = qd_c_ref.copy()
        q = q + T_s * qd
    assert _both_signs(phi1).all()                   # sign of Eq 33, each row
    assert _both_signs(phi2) and any(act2) and not all(act2)   # pos of Eq 38, on and off
    assert small_lateral >= 5                        # |F_g,xy| below MIN_FORCE (no direction)
    assert _both_signs(pd).all()                     # sign of Eq 40, each row
    assert {r[1] for r in ranks} == {0, 1}


# ------------------------------------------------------------------ 003 bimanual (WR, STR)
@pytest.fixture(scope="module")
def bimanual():
    from hrc_drake.cells.bimanual import benchmarks as bb

    setup = bb.make_setup()
    return bb, setup, bb.default_inputs(setup)


def test_wr_tick_closed_loop(bimanual, monkeypatch):
    from hrc_drake.control.compiled import wr_tick as wt
    from hrc_drake.levels.base import backward_differences

    bb, setup, (wr_in, _) = bimanual
    cap = _Capture(monkeypatch)
    packer = wt.WRTickPacker(setup.cfg, setup.q_w0, setup.X_W0.translation(), setup.X_W0.rotation().matrix())
    T = setup.cfg.wr.T_w
    angular = np.array([False, False, False, True, True, True])
    q, qd = wr_in.q.copy(), wr_in.qd.copy()
    q_c, qd_c = wr_in.q_c_prev.copy(), wr_in.qd_c_prev.copy()
    p_ref_prev, pd_ref_prev = wr_in.p_ref_prev.copy(), wr_in.pd_ref_prev.copy()
    p0 = wr_in.p_ref.copy()
    R_W0 = setup.X_W0.rotation().matrix()
    act, s3, ranks = [], [], []
    # the operator's reference: smooth moves (smoothstep ramps, 0.3 s) inwards, tilting α back
    # and β, γ past their 15° limits, then outwards, α past its limit, β, γ to the other side
    A1 = np.array([-0.04, -0.02, 0.0, -0.12, 0.3, -0.3])
    A2 = np.array([0.05, 0.03, 0.01, 0.15, -0.3, 0.3])
    for k in range(300):
        kin = setup.wr_kin.compute(q, qd)
        off = A1 * _smoothstep(k, 0, 60) + (A2 - A1) * _smoothstep(k, 150, 210)
        p_ref = p0 + np.concatenate([R_W0 @ off[:3], off[3:]])
        tick_in = bb.WRTickInputs(q=q, qd=qd, p_ref=p_ref, p_ref_prev=p_ref_prev, pd_ref_prev=pd_ref_prev,
                                  qd_c_prev=qd_c, q_c_prev=q_c)
        qdd_ref, qd_c_ref, q_c_ref = bb.wr_control_math_tick(setup, kin, tick_in)
        packer.set_inputs(p_ref, p_ref_prev, pd_ref_prev, qd_c, q_c)
        qdd, qd_c_cmp, q_c_cmp = packer.tick(kin)
        assert np.max(np.abs(qdd - qdd_ref)) <= TOL, k
        assert np.max(np.abs(qd_c_cmp - qd_c_ref)) <= TOL, k
        assert np.max(np.abs(q_c_cmp - q_c_ref)) <= TOL, k
        act.append(np.concatenate([np.any(cap.tasks[0][0] != 0.0, axis=1), np.any(cap.tasks[1][0] != 0.0, axis=1)]))
        s3.append(packer.aux[wt.AUX_S3:wt.AUX_S3 + 6].copy())
        ranks.append(cap.result.ranks)
        # lines 28-31 and the robot following the command
        pd_ref, _ = backward_differences(p_ref, p_ref_prev, pd_ref_prev, 2, T, angular=angular)
        p_ref_prev, pd_ref_prev = p_ref, pd_ref
        q, qd, q_c, qd_c = q_c_ref.copy(), qd_c_ref.copy(), q_c_ref.copy(), qd_c_ref.copy()
    act = np.array(act)
    assert act.any(axis=0).all() and (~act).any(axis=0).all()   # boundary, α, β, γ rows on and off
    assert _both_signs(s3).all()                                # sign of Eq 43, each row
    assert len({tuple(r) for r in ranks}) >= 3


def test_str_tick_closed_loop(bimanual, monkeypatch):
    from hrc_drake.control.compiled import str_tick as stt
    from hrc_drake.control.superellipse import boundary_plane_position, modified_superellipse_constraint

    bb, setup, (_, st_in) = bimanual
    cap = _Capture(monkeypatch)
    packer = stt.STRTickPacker(setup.cfg)
    s = setup.cfg.str
    T = s.T_s
    q, qd = st_in.q.copy(), st_in.qd.copy()
    q_c, qd_c = st_in.q_c_prev.copy(), st_in.qd_c_prev.copy()
    F_prev = st_in.F_prev.copy()
    p_sb_prev, sigma1_prev = st_in.p_sb_prev.copy(), float(st_in.sigma1_prev)
    p_ref_prev, pd_ref_prev = st_in.p_ref_prev.copy(), st_in.pd_ref_prev.copy()
    X_WB0 = st_in.X_WB
    act, phi2, s3, ranks = [], [], [], []
    for k in range(240):
        kin = setup.str_kin.compute(q, qd)
        # the board moves a little (the WR's motion), the operator's reference sweeps past the edges
        R_WB = X_WB0.rotation().matrix() @ rot_y(0.03 * math.sin(k / 25))
        p_WB = X_WB0.translation() + np.array([0.004 * math.sin(k / 20), 0.003 * math.cos(k / 17), 0.0])
        X_WB = _Pose(p_WB, R_WB)
        F = np.array([0.3, -0.2, 20.0 + 2.0 * math.sin(k / 5), 0.1 * math.sin(k / 4), -0.08 * math.cos(k / 6), 0.001])
        p_ref = st_in.p_ref + np.array([-0.07 * math.sin(k / 35), 0.05 * math.sin(k / 45)])
        tick_in = bb.STRTickInputs(q=q, qd=qd, F=F, F_prev=F_prev, X_WB=X_WB, p_sb_prev=p_sb_prev,
                                   sigma1_prev=sigma1_prev, p_ref=p_ref, p_ref_prev=p_ref_prev,
                                   pd_ref_prev=pd_ref_prev, qd_c_prev=qd_c, q_c_prev=q_c)
        qdd_ref, qd_c_ref, q_c_ref = bb.str_control_math_tick(setup, kin, tick_in)
        packer.set_inputs(F, F_prev, p_WB, R_WB, p_sb_prev, sigma1_prev, p_ref, p_ref_prev, pd_ref_prev, qd_c, q_c)
        qdd, qd_c_cmp, q_c_cmp = packer.tick(kin)
        assert np.max(np.abs(qdd - qdd_ref)) <= TOL, k
        assert np.max(np.abs(qd_c_cmp - qd_c_ref)) <= TOL, k
        assert np.max(np.abs(q_c_cmp - q_c_ref)) <= TOL, k
        act.append(bool(np.any(cap.tasks[0][0] != 0.0)))
        phi2.append(packer.aux[stt.AUX_PHI2:stt.AUX_PHI2 + 3].copy())
        s3.append(packer.aux[stt.AUX_S3:stt.AUX_S3 + 2].copy())
        ranks.append(cap.result.ranks)
        # lines 29-35 (from the reference's functions) and the robot following the command
        R_BW = R_WB.T
        p_sb_prev = boundary_plane_position(kin.p_WT, p_WB, R_BW)
        sigma1_prev = modified_superellipse_constraint(kin.p_WT, p_WB, R_BW, s.level1.W, s.level1.H, s.level1.m)[0]
        pd_ref_prev = (p_ref - p_ref_prev) / T
        p_ref_prev, F_prev = p_ref, F
        q, qd, q_c, qd_c = q_c_ref.copy(), qd_c_ref.copy(), q_c_ref.copy(), qd_c_ref.copy()
    assert any(act) and not all(act)                      # boundary row (Eq 50) on and off
    assert _both_signs(phi2).all() and _both_signs(s3).all()   # sign of Eqs 56, 58
    assert {r[0] for r in ranks} == {0, 1}


@pytest.mark.parametrize("x", [-7.0, -math.pi - 1e-9, -math.pi, -3.0, -1e-12, 0.0, 1e-12, 3.0, math.pi,
                               math.pi + 1e-9, 7.0, 2 * math.pi, -2 * math.pi, 100.0])
def test_angle_wraps_match_the_reference(x):
    from hrc_drake.control.compiled.laws import wrap_deviation, wrap_pi_closed
    from hrc_drake.control.orientation_limits import wrap_deviation as wrap_dev_ref
    from hrc_drake.levels.base import wrap_angle

    assert wrap_pi_closed(x) == float(wrap_angle(np.array([x]))[0])
    assert wrap_deviation(x) == float(wrap_dev_ref(np.array([x]), np.zeros(1))[0])


def test_goal_rows_of_bench_results():
    """hrc_drake/benchmarks/compiled.py goal_rows: pass iff compiled ≤ 15 µs and ≥ 3× diff IK."""
    from hrc_drake.benchmarks.compiled import CONTROLLERS, case_name, goal_rows

    times = {"sanding": (4.0, 200.0, 36.0), "guided": (14.0, 250.0, 36.0), "wr": (16.0, 300.0, 90.0)}
    results = [{"name": case_name(c, kind), "median_us": t}
               for c, ts in times.items() for kind, t in zip(("compiled", "reference", "diff_ik"), ts)]
    rows = {r["controller"]: r for r in goal_rows(results)}
    assert set(rows) == set(CONTROLLERS)
    assert rows["sanding"]["verdict"] == "pass" and rows["sanding"]["speedup_vs_diff_ik"] == 9.0
    assert rows["guided"]["verdict"] == "fail"        # 14 µs but only 2.6× faster than diff IK
    assert rows["wr"]["verdict"] == "fail"            # 16 µs > 15 µs
    assert rows["str"]["verdict"] == "missing" and rows["str"]["goal_us"] == 15.0
