"""Checks and figures of the sanding experiments (000 §5.3) on synthetic signals: every check
passes on signals that behave as the paper reports and fails on signals that do not."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator

from hrc_drake.control.superellipsoid import superellipsoid_sigma
from hrc_drake.cells.sanding.checks import (
    active_intervals,
    approach_checks,
    boundary_checks,
    manual_auto_checks,
    rpy_to_rotation,
)
from hrc_drake.cells.sanding.figures import (
    approach_figures,
    boundary_figures,
    manual_auto_figures,
    superellipsoid_mesh,
)
from hrc_drake.systems.references.automatic_cycle import AutomaticCycle

T_S = 0.01
G = 9.81


def make_cfg(center=(0.0, 0.0, 0.05), points=((0.0, 0.0, 0.0), (0.1, 0.05, 0.0)), dwell=1.0):
    return SimpleNamespace(
        T_s=T_S,
        level1=SimpleNamespace(eps_d=0.002, K_d1=2.5, K_b1=1.6, u1_plus=0.65, m=4.0, W=0.2,
                               H=0.25, M=0.35, center=list(center)),
        level3=SimpleNamespace(M3=10.0, C3=70.0, F_th=1.0),
        automatic=SimpleNamespace(points=[list(p) for p in points], dwell_time=dwell,
                                  approach_distance=0.05),
        robot=SimpleNamespace(R_WN_rpy=[math.pi, 0.0, 0.0]))


def by_name(checks):
    return {c.name: c for c in checks}


def control_filler(n_t):
    z = np.zeros((n_t, 6))
    return {f"robot/{k}": z for k in ("qdd_level1", "qdd_level2", "qdd_level3", "qdd_cmd",
                                      "qd_cmd", "q_cmd")}


# ---------------------------------------------------------------------------------------------
# approach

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


def test_approach_checks_pass_on_paper_like_signals():
    s, cfg = make_approach()
    checks = approach_checks(s, cfg)
    assert {c.name for c in checks} == {
        "approach_distance_positive", "approach_rest_distance", "approach_at_rest",
        "approach_rate_bound", "approach_admittance_follow", "approach_tool_axis_on_normal",
        "approach_no_spin"}
    failed = [c for c in checks if not c.passed]
    assert not failed, failed


@pytest.mark.parametrize("case, expected_fail", [
    ("touch", "approach_distance_positive"),
    ("stops_high", "approach_rest_distance"),
    ("still_moving", "approach_at_rest"),
    ("no_speed_limit", "approach_rate_bound"),
    ("never_active", "approach_rate_bound"),
    ("weak_admittance", "approach_admittance_follow"),
    ("tilted", "approach_tool_axis_on_normal"),
    ("spins", "approach_no_spin"),
])
def test_approach_checks_fail_when_behaviour_is_wrong(case, expected_fail):
    kwargs = {"stops_high": dict(stop_height=0.03), "still_moving": dict(T=14.0),
              "no_speed_limit": dict(limit=False), "weak_admittance": dict(follow=0.5),
              "tilted": dict(tilt_after=1.0), "spins": dict(spin_rate=0.01)}.get(case, {})
    s, cfg = make_approach(**kwargs)
    if case == "touch":
        s["robot/d_true"][-100] = -1e-4
    if case == "never_active":
        s["robot/approach_active"][:] = 0.0
    c = by_name(approach_checks(s, cfg))[expected_fail]
    assert not c.passed, c
    others = [x for x in approach_checks(*make_approach()) if not x.passed]
    assert not others


# ---------------------------------------------------------------------------------------------
# boundary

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


def test_active_intervals_merge_chattering():
    t = np.arange(0, 10, 0.01)
    a = np.zeros_like(t)
    a[100:200:2] = 1.0
    a[600:650] = 1.0
    assert len(active_intervals(t, a, 0.5)) == 2
    assert len(active_intervals(t, a, 0.001)) == 51


def test_boundary_checks_pass_on_paper_like_signals():
    s, cfg = make_boundary()
    checks = boundary_checks(s, cfg, relocation_time=20.0)
    assert {c.name for c in checks} == {
        "boundary_sigma_max", "boundary_outside_region", "boundary_active_intervals",
        "boundary_blocks_outward_force", "boundary_relocated", "boundary_tracks_relocation",
        "boundary_active_after_relocation"}
    failed = [c for c in checks if not c.passed]
    assert not failed, failed
    assert by_name(checks)["boundary_active_intervals"].value == 4


@pytest.mark.parametrize("kwargs, expected_fail", [
    (dict(overshoot=0.01), "boundary_sigma_max"),
    (dict(pushes=(0,)), "boundary_active_intervals"),
    (dict(follow_out=True), "boundary_blocks_outward_force"),
    (dict(relocate=False), "boundary_relocated"),
    (dict(stale_frame=True), "boundary_tracks_relocation"),
    (dict(pushes=(0, 8, 14)), "boundary_active_after_relocation"),
])
def test_boundary_checks_fail_when_behaviour_is_wrong(kwargs, expected_fail):
    s, cfg = make_boundary(**kwargs)
    c = by_name(boundary_checks(s, cfg, relocation_time=20.0))[expected_fail]
    assert not c.passed, c


def test_boundary_sigma_check_uses_the_true_pose_not_only_the_logged_sigma():
    s, cfg = make_boundary()
    # The controller's σ looks fine, but the physical tool left the region of the true panel.
    s["robot/tool_p_W"][500] += np.array([0.3, 0.0, 0.0])
    assert not by_name(boundary_checks(s, cfg, 20.0))["boundary_sigma_max"].passed


# ---------------------------------------------------------------------------------------------
# manual / automatic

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


@pytest.fixture(scope="module")
def manual_auto():
    return make_manual_auto()


def copy_signals(s):
    return {k: np.array(v, copy=True) for k, v in s.items()}


def test_manual_auto_checks_pass_on_the_real_cycle(manual_auto):
    s, cfg = manual_auto
    checks = manual_auto_checks(s, cfg, relocation_time=25.0)
    assert {c.name for c in checks} == {
        "modes_both_occur", "auto_stage_order", "auto_points_treated", "auto_resumes_stage",
        "never_collides", "stays_inside_boundary", "outside_region_max", "auto_points_reached",
        "auto_points_reached_after_relocation", "pad_contact_in_dwell", "rigid_parts_never_touch"}
    failed = [c for c in checks if not c.passed]
    assert not failed, failed
    assert by_name(checks)["modes_both_occur"].value == 4
    assert "auto_points_reached_after_relocation" not in by_name(manual_auto_checks(s, cfg))


def _first_run(mask):
    idx = np.nonzero(mask)[0]
    end = np.nonzero(np.diff(idx) > 1)[0]
    return idx[: end[0] + 1] if end.size else idx


@pytest.mark.parametrize("case, expected_fail", [
    ("no_manual", "modes_both_occur"),
    ("skipped_stage", "auto_stage_order"),
    ("short_run", "auto_points_treated"),
    ("restart_after_interruption", "auto_resumes_stage"),
    ("no_interruption", "auto_resumes_stage"),
    ("collision", "never_collides"),
    ("outside", "stays_inside_boundary"),
    ("dwell_off_point", "auto_points_reached"),
    ("points_not_moved", "auto_points_reached_after_relocation"),
    ("pad_off_the_door", "pad_contact_in_dwell"),
    ("rigid_touch", "rigid_parts_never_touch"),
])
def test_manual_auto_checks_fail_when_behaviour_is_wrong(manual_auto, case, expected_fail):
    s0, cfg = manual_auto
    s = copy_signals(s0)
    st, pt, mode, t = s["robot/auto_stage"], s["robot/auto_point"], s["robot/mode"], s["robot/time"]
    if case == "no_manual":
        mode[:] = 0.0
    elif case == "skipped_stage":
        st[_first_run(st == 2)] = 3.0
    elif case == "short_run":
        keep = t < 12.0
        s = {k: v[keep] if v.shape[0] == len(t) else v for k, v in s.items()}
    elif case == "restart_after_interruption":
        # The cycle restarts another stage instead of the one it was paused in.
        k_res = np.nonzero((t >= 12.0))[0][0]
        st[k_res:k_res + 50] = 1.0 if st[k_res] != 1.0 else 3.0
    elif case == "no_interruption":
        s0b, _ = make_manual_auto(T=20.0, manual=())
        s = s0b
    elif case == "collision":
        s["robot/d_true"][3000] = -1e-3
    elif case == "outside":
        s["robot/boundary_sigma"][2000] = 0.1
    elif case == "dwell_off_point":
        dw = (st == 3) & (mode == 0)
        s["robot/tool_p_W"][dw] += np.array([0.0, 0.0, 0.02])
    elif case == "pad_off_the_door":
        # the disc is off the door in the later dwells (tool held too far from the surface)
        dw = np.nonzero((st == 3) & (mode == 0))[0]
        s["robot/pad_contact_force"][dw[int(0.6 * len(dw)):]] = 0.0
    elif case == "rigid_touch":
        s["robot/rigid_contact"][3000] = 1.0
    elif case == "points_not_moved":
        # A controller that ignores the relocation: the tool keeps the old world positions.
        X = s["workpiece/X_true"]
        late = t >= 25.0
        X0 = RigidTransform(RollPitchYaw(X[0, 3:]), X[0, :3])
        for k in np.nonzero(late)[0]:
            s["robot/tool_p_W"][k] = X0.multiply(s["robot/tool_p_boundary"][k])
    c = by_name(manual_auto_checks(s, cfg, relocation_time=25.0))[expected_fail]
    assert not c.passed, c


# ---------------------------------------------------------------------------------------------
# helpers and figures

def test_rpy_to_rotation_matches_drake():
    rng = np.random.default_rng(0)
    rpy = rng.uniform(-3, 3, size=(20, 3))
    R = rpy_to_rotation(rpy)
    for k in range(20):
        np.testing.assert_allclose(R[k], RollPitchYaw(rpy[k]).ToRotationMatrix().matrix(),
                                   atol=1e-14)


def test_superellipsoid_mesh_lies_on_sigma_zero():
    c = np.array([0.1, -0.2, 0.05])
    X, Y, Z = superellipsoid_mesh(c, 0.2, 0.25, 0.35, 4.0)
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    sig = [superellipsoid_sigma(p, c, 0.2, 0.25, 0.35, 4.0) for p in P]
    np.testing.assert_allclose(sig, 0.0, atol=1e-12)


def test_figures_are_written(tmp_path, manual_auto):
    s, cfg = make_approach()
    paths = approach_figures(s, cfg, tmp_path / "a")
    s, cfg = make_boundary()
    paths += boundary_figures(s, cfg, tmp_path / "b", relocation_time=20.0)
    s, cfg = manual_auto
    paths += manual_auto_figures(s, cfg, tmp_path / "c", relocation_time=25.0)
    names = [p.name for p in paths]
    assert names == ["fig5a_approach.png", "fig5b_approach_phase.png", "fig6_orientation.png",
                     "fig7_trajectory.png", "fig8_control.png", "fig10_boundary.png",
                     "fig11_orientation.png", "fig12_guidance.png", "fig13_trajectory.png",
                     "fig14_control.png", "fig15_timeline.png", "fig15_trajectory.png"]
    for p in paths:
        assert p.exists() and p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sigma_check_limit_is_fixed_by_the_parameters():
    """The σ_b limit is T_s u1⁺ (001 Eq 24, W = 1) whatever the run commanded: a large commanded
    acceleration on the switching ticks does not widen it (a limit from the run's own signals
    could not fail), and the distance outside the region is limited to OUTSIDE_MAX."""
    from hrc_drake.cells.sanding.config import SandingCellConfig
    from hrc_drake.cells.sanding.checks import OUTSIDE_MAX, _outside_check, _sigma_check

    cfg = SandingCellConfig()
    N, n = 200, 6
    band = cfg.T_s * cfg.level1.u1_plus
    active = np.zeros(N)
    active[100:110] = 1.0
    qdd = np.zeros((N, n))
    qdd[110, 0] = 50.0                                      # a violent kick right after release
    sig = {"robot/time": np.arange(N) * cfg.T_s, "robot/boundary_Lg": np.full((N, n), 2.0),
           "robot/qdd_cmd": qdd, "robot/boundary_active": active,
           "robot/boundary_sigma": np.where(active > 0.5, 0.5 * band, -0.2)}
    c = _sigma_check("s", sig, cfg, "")
    assert c.passed and f"{band:.4g}" in c.limit
    sig["robot/boundary_sigma"] = np.where(active > 0.5, 3.0 * band, -0.2)
    assert not _sigma_check("s", sig, cfg, "").passed
    sig.update({"workpiece/time": sig["robot/time"], "workpiece/X_true": np.zeros((N, 6)),
                "robot/tool_p_W": np.zeros((N, 3)), "robot/outside_region": np.zeros(N)})
    assert _outside_check("o", sig, cfg).passed
    sig["robot/outside_region"][50] = 1.5 * OUTSIDE_MAX
    assert not _outside_check("o", sig, cfg).passed


def test_pose_estimate_metrics_and_note():
    from hrc_drake.cells.sanding.experiments import pose_estimate_metrics, pose_estimate_notes

    n = 200
    err = np.zeros((n, 2))
    err[:, 0] = np.linspace(0.0, 2e-3, n)          # up to 2 mm ...
    err[:, 1] = np.radians(0.1)
    valid = np.ones(n)
    valid[150:] = 0.0                               # ... but the last quarter (1.5-2 mm) is stale
    frames = 30
    sig = {"workpiece/time": np.arange(n) * 0.01, "workpiece/pose_error": err, "workpiece/est_valid": valid,
           "vision/time": np.arange(frames) / 30.0, "vision/frame": np.arange(frames, dtype=float),
           "vision/registered": np.r_[np.ones(20), np.zeros(10)], "vision/num_global": np.r_[np.ones(25), 2 * np.ones(5)],
           "vision/render_cloud_ms": np.full(frames, 20.0), "vision/icp_ms": np.r_[np.full(27, 8.0), np.full(3, 20.0)]}
    m = pose_estimate_metrics(sig)
    assert m["pose_usable_fraction"] == pytest.approx(0.75)
    assert m["pose_error_max_mm"] == pytest.approx(1e3 * err[149, 0])
    assert m["pose_error_rot_max_deg"] == pytest.approx(0.1)
    assert m["vision_frames"] == frames - 1                  # row 0 is the start-up acquisition
    assert m["vision_registered_fraction"] == pytest.approx(19 / 29)
    assert m["vision_global_registrations"] == 2
    assert m["vision_update_ms_median"] == pytest.approx(28.0)
    assert m["vision_updates_over_33ms_fraction"] == pytest.approx(3 / 29)
    note = pose_estimate_notes(m)
    assert len(note) == 1 and "1.50 mm" in note[0]
    assert pose_estimate_notes({"pose_error_max_mm": 0.6, "pose_error_median_mm": 0.2}) == []
