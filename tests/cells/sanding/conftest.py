"""Shared by the sanding cell tests: its configuration without the automatic cycle
(`manual_cfg`), and synthetic signals of the three experiments of 000 §5.3 that the checks and
figures are tried on (`make_approach`, `make_boundary`, `make_manual_auto`, and `manual_auto`,
one run of the real AutomaticCycle shared by the tests of a session)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.sanding.checks import rpy_to_rotation
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.control.superellipsoid import superellipsoid_sigma
from hrc_drake.systems.references.automatic_cycle import AutomaticCycle


T_S = 0.01
G = 9.81


def manual_cfg() -> SandingCellConfig:
    cfg = SandingCellConfig()
    cfg.automatic.enabled = False
    return cfg


def make_cfg(center=(0.0, 0.0, 0.05), points=((0.0, 0.0, 0.0), (0.1, 0.05, 0.0)), dwell=1.0):
    return SimpleNamespace(
        T_s=T_S,
        level1=SimpleNamespace(eps_d=0.002, K_d1=2.5, K_b1=1.6, u1_plus=0.65, m=4.0, W=0.2,
                               H=0.25, M=0.35, center=list(center)),
        level3=SimpleNamespace(M3=10.0, C3=70.0, F_th=1.0),
        automatic=SimpleNamespace(points=[list(p) for p in points], dwell_time=dwell,
                                  approach_distance=0.05),
        robot=SimpleNamespace(R_WN_rpy=[math.pi, 0.0, 0.0]))


def control_filler(n_t):
    z = np.zeros((n_t, 6))
    return {f"robot/{k}": z for k in ("qdd_level1", "qdd_level2", "qdd_level3", "qdd_cmd",
                                      "qd_cmd", "q_cmd")}


def make_approach(T=30.0, stop_height=None, limit=True, follow=1.0, tilt_after=None,
                  spin_rate=0.0, d0=0.25):
    """1-D model of the first experiment: weight at 2.3 s → admittance descent at F/C3 with
    the M3/C3 lag, speed limited by the approach constraint (d − ε_d)/K_d1 (000 Eq 10)."""
    cfg = make_cfg()
    eps, K, C3, M3 = cfg.level1.eps_d, cfg.level1.K_d1, cfg.level3.C3, cfg.level3.M3
    stop = eps if stop_height is None else stop_height
    t = np.arange(0.0, T + T_S / 2, T_S)
    F = np.where(t >= 2.3, 0.175 * G, 0.0)
    d = np.empty_like(t)
    v = np.zeros_like(t)
    act = np.zeros_like(t)
    d[0], v_adm = d0, 0.0
    for k in range(len(t)):
        if k:
            d[k] = d[k - 1] - v[k - 1] * T_S
        v_adm += T_S / (M3 / C3) * (follow * F[k] / C3 - v_adm)
        v_lim = (d[k] - stop) / K
        if limit and v_adm > v_lim:
            v[k], act[k] = v_lim, 1.0
        else:
            v[k] = v_adm if d[k] > stop + 1e-3 else 0.0
            act[k] = float(eps - d[k] + K * v[k] > 0)
    rpy = np.tile([math.pi, 0.0, 0.0], (len(t), 1))
    if tilt_after is not None:
        rpy[t >= tilt_after, 0] += math.radians(5.0)
    twist = np.zeros((len(t), 6))
    twist[:, 2] = v
    twist[:, 5] = spin_rate
    Fg = np.zeros((len(t), 6))
    Fg[:, 2] = F
    s = {"robot/time": t, "robot/d": d, "robot/d_true": d.copy(),
         "robot/n_W": np.tile([0.0, 0.0, -1.0], (len(t), 1)), "robot/tool_rpy_W": rpy,
         "robot/tool_twist_T": twist, "robot/F_guide": Fg, "robot/approach_active": act,
         "robot/approach_phi": eps - d + K * v, "robot/mode": (F >= 1.0).astype(float),
         "robot/tool_p_W": np.stack([np.full_like(t, 0.6), np.zeros_like(t), d], axis=1),
         "robot/o_ref": np.zeros((len(t), 2))}
    s.update(control_filler(len(t)))
    return s, cfg


def make_boundary(T=40.0, t_rel=20.0, overshoot=0.0, pushes=(0, 8, 24, 32), follow_out=False,
                  relocate=True, stale_frame=False):
    """Operator pushes the tool along O's x out of the allowed region four times; the boundary
    stops it (active, chattering flag); the panel is relocated at t_rel (PD move of 1 s)."""
    cfg = make_cfg()
    l1, C3 = cfg.level1, cfg.level3.C3
    c = np.array(l1.center)
    t = np.arange(0.0, T + T_S / 2, T_S)
    x = np.zeros_like(t)
    Fx = np.zeros_like(t)
    act = np.zeros_like(t)
    x_b = l1.W * 0.995 + overshoot            # boundary along x (σ = 0 at W)
    for t0 in pushes:
        ph = t - t0
        out = (ph >= 0) & (ph < 2)
        hold = (ph >= 2) & (ph < 4)
        back = (ph >= 4) & (ph < 6)
        x[out] = x_b * ph[out] / 2
        Fx[out] = C3 * x_b / 2
        if follow_out:
            x[hold] = x_b + 10.0 / C3 * (ph[hold] - 2)
        else:
            x[hold] = x_b
        Fx[hold] = 10.0
        act[hold] = (np.arange(len(t))[hold] % 3 != 0).astype(float)   # SMC chattering
        x[back] = x_b * (1 - (ph[back] - 4) / 2) + (x[hold][-1] - x_b if follow_out else 0)
        Fx[back] = -C3 * x_b / 2
    p_O = c + np.stack([x, np.zeros_like(t), np.zeros_like(t)], axis=1)
    # Workpiece pose.
    s_rel = np.clip(t - t_rel, 0.0, 1.0) if relocate else np.zeros_like(t)
    p_WO = np.array([0.7, 0.0, 0.1]) + s_rel[:, None] * np.array([0.10, 0.05, 0.0])
    yaw = 0.2 * s_rel
    X_true = np.hstack([p_WO, np.zeros((len(t), 2)), yaw[:, None]])
    R_WO = rpy_to_rotation(X_true[:, 3:])
    tool_W = p_WO + np.einsum("nij,nj->ni", R_WO, p_O)
    v_W = np.gradient(tool_W, t, axis=0)
    rpy_T = np.stack([np.full_like(t, math.pi), np.zeros_like(t), yaw], axis=1)
    R_WT = rpy_to_rotation(rpy_T)
    twist = np.zeros((len(t), 6))
    twist[:, :3] = np.einsum("nji,nj->ni", R_WT, v_W)
    F = np.zeros((len(t), 6))
    F[:, 0] = Fx                   # tool x = O x for this tool orientation
    sigma = np.array([superellipsoid_sigma(p, c, l1.W, l1.H, l1.M, l1.m) for p in p_O])
    tool_p_boundary = p_O.copy()
    if stale_frame:
        late = t >= t_rel
        tool_p_boundary[late] = tool_W[late] - p_WO[0]
    s = {"robot/time": t, "robot/tool_p_W": tool_W, "robot/tool_rpy_W": rpy_T,
         "robot/tool_twist_T": twist, "robot/F_guide": F, "robot/boundary_active": act,
         "robot/boundary_sigma": sigma, "robot/boundary_phi": sigma + l1.K_b1 * np.gradient(sigma, t),
         "robot/tool_p_boundary": tool_p_boundary, "robot/o_ref": np.zeros((len(t), 2)),
         "workpiece/time": t, "workpiece/X_true": X_true}
    s.update(control_filler(len(t)))
    return s, cfg


def make_manual_auto(T=60.0, manual=((8.0, 12.0), (40.0, 44.0)), t_rel=25.0, relocate=True):
    """The real AutomaticCycle with scripted modes; the tool follows its reference but stays at
    least 3 mm above the flat panel z_O = 0 (Level 1 at ε_d); in manual the operator moves it
    towards another region of the panel."""
    cfg = make_cfg(center=(0.05, 0.0, 0.05))
    cyc = AutomaticCycle(cfg.automatic.points, None, approach_distance=0.05, fast_speed=0.1,
                         slow_speed=0.05, dwell_time=cfg.automatic.dwell_time, T_s=T_S)
    sim = Simulator(cyc)
    ctx = sim.get_mutable_context()
    X0 = RigidTransform([0.6, 0.0, 0.1])
    X1 = RigidTransform(RotationMatrix.MakeZRotation(0.1), [0.65, 0.03, 0.1])
    manual_spot = np.array([-0.05, -0.06, 0.004])
    steps = int(round(T / T_S))
    tool_O = np.array([0.0, 0.0, 0.2])
    rows = []
    sim.Initialize()
    for k in range(steps + 1):
        t = k * T_S
        a = np.clip(t - t_rel, 0.0, 1.0) if relocate else 0.0
        X = X0 if a == 0.0 else (X1 if a == 1.0 else RigidTransform(
            RotationMatrix.MakeZRotation(0.1 * a), (1 - a) * X0.translation() + a * X1.translation()))
        is_manual = any(t0 <= t < t1 for t0, t1 in manual)
        cyc.GetInputPort("mode").FixValue(ctx, [float(is_manual)])
        cyc.GetInputPort("X_WO").FixValue(ctx, X)
        tool_W = X.multiply(tool_O)
        cyc.GetInputPort("tool_p_W").FixValue(ctx, tool_W)
        if k:
            sim.AdvanceTo(t)
        p_ref = cyc.GetOutputPort("p_ref_position").Eval(ctx)
        stage = cyc.GetOutputPort("auto_stage").Eval(ctx)[0]
        point = cyc.GetOutputPort("auto_point").Eval(ctx)[0]
        rpy = RollPitchYaw(X.rotation()).vector()
        rows.append((t, float(is_manual), stage, point, tool_W, np.r_[X.translation(), rpy],
                     tool_O.copy()))
        sim.AdvanceTo(t)                           # this tick's update, with these inputs
        if is_manual:
            step = manual_spot - tool_O
            tool_O = tool_O + step * min(1.0, 0.05 * T_S / max(np.linalg.norm(step), 1e-9))
        else:
            tool_O = X.inverse().multiply(p_ref)
        tool_O[2] = max(tool_O[2], 0.003)
    t = np.array([r[0] for r in rows])
    tool_O = np.array([r[6] for r in rows])
    l1 = cfg.level1
    sigma = np.array([superellipsoid_sigma(p, l1.center, l1.W, l1.H, l1.M, l1.m) for p in tool_O])
    s = {"robot/time": t, "robot/mode": np.array([r[1] for r in rows]),
         "robot/auto_stage": np.array([r[2] for r in rows]),
         "robot/auto_point": np.array([r[3] for r in rows]),
         "robot/tool_p_W": np.array([r[4] for r in rows]),
         "robot/d": tool_O[:, 2], "robot/d_true": tool_O[:, 2].copy(),
         # the disc's force vs d of models/tools/sanding_tool.sdf (contact below 10 mm)
         "robot/pad_contact_force": np.interp(tool_O[:, 2], [0.0, 0.002, 0.006, 0.0095, 0.010],
                                              [0.33, 0.34, 0.26, 0.05, 0.0]),
         "robot/rigid_contact": np.zeros(len(rows)),
         "robot/boundary_sigma": sigma, "robot/tool_p_boundary": tool_O,
         "workpiece/time": t, "workpiece/X_true": np.array([r[5] for r in rows])}
    return s, cfg


@pytest.fixture(scope="session", name="manual_cfg")
def manual_cfg_fixture():
    return manual_cfg


@pytest.fixture(scope="session", name="make_approach")
def make_approach_fixture():
    return make_approach


@pytest.fixture(scope="session", name="make_boundary")
def make_boundary_fixture():
    return make_boundary


@pytest.fixture(scope="session", name="make_manual_auto")
def make_manual_auto_fixture():
    return make_manual_auto


@pytest.fixture(scope="session")
def manual_auto():
    return make_manual_auto()
