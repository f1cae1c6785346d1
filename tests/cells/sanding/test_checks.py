"""Checks of the sanding experiments (hrc_drake/cells/sanding/checks.py, 000 §5.3) on synthetic
signals (tests/cells/sanding/conftest.py): every check passes on signals that behave as the paper
reports and fails on signals that do not."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from hrc_drake.cells.sanding.checks import (
    active_intervals,
    approach_checks,
    boundary_checks,
    manual_auto_checks,
    rpy_to_rotation,
)


def by_name(checks):
    return {c.name: c for c in checks}


def test_approach_checks_pass_on_paper_like_signals(make_approach):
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
def test_approach_checks_fail_when_behaviour_is_wrong(case, expected_fail, make_approach):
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


def test_active_intervals_merge_chattering():
    t = np.arange(0, 10, 0.01)
    a = np.zeros_like(t)
    a[100:200:2] = 1.0
    a[600:650] = 1.0
    assert len(active_intervals(t, a, 0.5)) == 2
    assert len(active_intervals(t, a, 0.001)) == 51


def test_boundary_checks_pass_on_paper_like_signals(make_boundary):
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
def test_boundary_checks_fail_when_behaviour_is_wrong(kwargs, expected_fail, make_boundary):
    s, cfg = make_boundary(**kwargs)
    c = by_name(boundary_checks(s, cfg, relocation_time=20.0))[expected_fail]
    assert not c.passed, c


def test_boundary_sigma_check_uses_the_true_pose_not_only_the_logged_sigma(make_boundary):
    s, cfg = make_boundary()
    # The controller's σ looks fine, but the physical tool left the region of the true panel.
    s["robot/tool_p_W"][500] += np.array([0.3, 0.0, 0.0])
    assert not by_name(boundary_checks(s, cfg, 20.0))["boundary_sigma_max"].passed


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
def test_manual_auto_checks_fail_when_behaviour_is_wrong(manual_auto, case, expected_fail, make_manual_auto):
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


def test_rpy_to_rotation_matches_drake():
    rng = np.random.default_rng(0)
    rpy = rng.uniform(-3, 3, size=(20, 3))
    R = rpy_to_rotation(rpy)
    for k in range(20):
        np.testing.assert_allclose(R[k], RollPitchYaw(rpy[k]).ToRotationMatrix().matrix(),
                                   atol=1e-14)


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
