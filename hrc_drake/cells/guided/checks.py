"""The claims of 001_920554ab7f6b80e6.txt §7.3 (Figs. 6-8) asserted on the logged signals of the
guided cell (shared/spec/outputs.md, groups robot, plate, operator).

Every limit is fixed before the run, from parameters: the paper's (T_s, u1⁺, W̄1, F_z,ref, F_l,0)
and the modelled contact stiffness (cfg.contact, cfg.plate.held_kp), or the scripted
operator (its stroke extent, its release times); none comes from the run's own signals.

Conventions: F_treat is the wrench the tool exerts on the plate in the control frame "tcp_out"
(z from the surface to the tool, hrc_drake/levels/treatment_force.py): F_z < 0 is a push.
"Speed" after a release is the tool speed averaged over SPEED_WINDOW: a sign-switching SMC at
T_s = 20 ms makes the commanded velocity alternate tick to tick by T_s·u⁺ (Level 3: 2.2 cm/s
with u3⁺ = 1.1, a ±0.2 mm motion at 25 Hz), which is the chattering of 001 Eq 24, not motion.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hrc_drake.cells.guided.operator_scripts import STOP_TIME, TreatmentTimeline, stroke_extent
from hrc_drake.cells.common.poses import rpy_matrix
from hrc_drake.experiments.base import Check

#: the tool speed is averaged over this window (s; an even number of 20 ms ticks)
SPEED_WINDOW = 0.5
#: the controller settles into sliding mode within this time after the first contact (s)
SETTLE = 1.0
#: a lateral speed (m/s) above which the direction of motion is compared with the guide force
MOVING_SPEED = 0.005
#: the angle (deg) within which the tool moves along the operator's lateral force (issue limit)
GUIDE_ANGLE_DEG = 20.0
#: the tool axis stays within this angle (deg) of the plate normal
ORTHOGONALITY_DEG = 2.0
#: the treatment force's RMS error (N) and the torques' RMS (N m)
FORCE_RMS_N = 1.0
TORQUE_RMS_NM = 0.05
#: the tool path covers at least this fraction of the hand path's extent in each phase
COVERAGE_FRACTION = 0.8
#: Level 4 keeps ‖q − q0‖ within this bound (rad) and drifts less than HOME_DRIFT (rad) over
#: the last still second
HOME_BOUND = 0.6
HOME_DRIFT = 0.005


def held_stiffness(cfg: Any) -> float:
    """K_t,s,z with the plate held: the contact in series with the holder's z stiffness (N/m)."""
    k, kp = cfg.contact.stiffness()[0], cfg.plate.held_kp[2]
    return 1.0 / (1.0 / k + 1.0 / kp)


def force_band(cfg: Any, K: float | None = None) -> float:
    """001 Eq 24 for φ1,z: Δφ = T_s u1⁺ W1,z with W1,z = W̄1,z K_t,s,z (Eq 34), N."""
    K = cfg.contact.stiffness()[0] if K is None else K
    return cfg.T_s * cfg.level1.u1_plus * cfg.level1.W1_bar[0] * K


def averaged_velocity(t: np.ndarray, p: np.ndarray, window: float = SPEED_WINDOW) -> np.ndarray:
    """(p(t) − p(t − window))/window (NaN for the first window): the motion without the
    tick-to-tick chattering."""
    k = max(1, int(round(window / float(np.median(np.diff(t))))))
    v = np.full_like(p, np.nan)
    v[k:] = (p[k:] - p[:-k]) / (t[k:] - t[:-k])[:, None]
    return v


def plate_pose(signals: dict[str, np.ndarray]) -> np.ndarray:
    """The plate's true pose (xyz + rpy) at the robot group's ticks (both groups log at T_s from
    t = 0; the robot group is one row shorter, its controller outputs being one tick behind)."""
    n = len(signals["robot/time"])
    return signals["plate/X_true"][:n]


def plate_frame_path(signals: dict[str, np.ndarray]) -> np.ndarray:
    """The tool point in the plate's frame O (true pose), (N, 3)."""
    X = plate_pose(signals)
    R = rpy_matrix(X[:, 3:])
    d = signals["robot/tool_p_W"] - X[:, :3]
    return np.einsum("nji,nj->ni", R, d)


def axis_angle_deg(signals: dict[str, np.ndarray]) -> np.ndarray:
    """Angle between the tool axis and the plate normal (true pose), deg."""
    n = rpy_matrix(plate_pose(signals)[:, 3:])[:, :, 2]
    z = signals["robot/tool_z_W"]
    c = np.abs(np.sum(n * z, axis=1)) / np.linalg.norm(z, axis=1)
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def first_contact_time(signals: dict[str, np.ndarray], cfg: Any) -> float:
    """The first tick at which the tool pushes with half the reference force (s; inf if never)."""
    t, Fz = signals["robot/time"], signals["robot/F_treat"][:, 2]
    hit = np.nonzero(Fz < 0.5 * cfg.level1.F_z_ref)[0]
    return float(t[hit[0]]) if hit.size else math.inf


def max_or_nan(x: np.ndarray) -> float:
    """max of x, NaN when x is empty (a run too short for the window)."""
    return float(np.max(x)) if np.size(x) else float("nan")



def readings_settled(signals: dict[str, np.ndarray], t: np.ndarray) -> np.ndarray:
    """Ticks at which the treatment reading is valid (finite, not stale) and has been for SETTLE s
    (all of them in a run without a sensor fault)."""
    F = signals["robot/F_treat"]
    bad = ~np.all(np.isfinite(F), axis=1)
    if "robot/F_treat_stale" in signals:
        bad |= np.asarray(signals["robot/F_treat_stale"], float).reshape(len(t), -1)[:, 0] > 0.5
    if not bad.any():
        return np.ones(len(t), dtype=bool)
    last_bad = np.maximum.accumulate(np.where(bad, t, -np.inf))
    return ~bad & (t - last_bad >= SETTLE)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else float("nan")


def _check(name: str, value: float, limit: str, passed: bool, description: str) -> Check:
    return Check(name, float(value), limit, bool(passed), description)


def contact_checks(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """Contact kept, F_z within Eq 24's band around F_z,ref, force and torque RMS, orthogonality."""
    t, F = signals["robot/time"], signals["robot/F_treat"]
    t_c = first_contact_time(signals, cfg)
    band = force_band(cfg)
    if not math.isfinite(t_c):
        return [_check("contact_kept", float("nan"), "< 0 N", False, "the tool never pushed on the plate")]
    # Eq 24's band is a property of the sliding mode on valid readings: ticks with a lost
    # treatment reading (NaN, or stale: faults.*) and the SETTLE s after it returns are left out
    # (the levels hold meanwhile; the true force during a fault is the campaigns' contact_true).
    usable = readings_settled(signals, t)
    after, sliding = (t >= t_c) & usable, (t >= t_c + SETTLE) & usable
    err = F[sliding, 2] - cfg.level1.F_z_ref
    ang = axis_angle_deg(signals)[sliding]
    return [
        _check("contact_kept", max_or_nan(F[after, 2]), "< 0 N",
               max_or_nan(F[after, 2]) < 0.0, f"F_t,z < 0 (pushing) at every tick after the first contact "
               f"(t = {t_c:.2f} s) until the run ends"),
        _check("force_within_band", max_or_nan(np.abs(err)), f"<= {band:.2f} N",
               max_or_nan(np.abs(err)) <= band,
               f"max |F_t,z - F_z,ref| from {SETTLE} s after contact; the band of 001 Eq 24, "
               f"T_s u1+ W1bar_z K_t,s,z = {cfg.T_s}*{cfg.level1.u1_plus}*{cfg.level1.W1_bar[0]}*"
               f"{cfg.contact.stiffness()[0]:.0f} N/m (the stiffness on the table; held: {held_stiffness(cfg):.0f} N/m)"),
        _check("force_rms", _rms(err), f"<= {FORCE_RMS_N} N", _rms(err) <= FORCE_RMS_N,
               "RMS(F_t,z - F_z,ref) in sliding mode"),
        _check("torque_alpha_rms", _rms(F[sliding, 3]), f"<= {TORQUE_RMS_NM} N m",
               _rms(F[sliding, 3]) <= TORQUE_RMS_NM, "RMS of F_t,alpha (torque about the tool x axis)"),
        _check("torque_beta_rms", _rms(F[sliding, 4]), f"<= {TORQUE_RMS_NM} N m",
               _rms(F[sliding, 4]) <= TORQUE_RMS_NM, "RMS of F_t,beta (torque about the tool y axis)"),
        _check("tool_normal_to_plate", max_or_nan(ang), f"<= {ORTHOGONALITY_DEG} deg",
               max_or_nan(ang) <= ORTHOGONALITY_DEG, "max angle between the tool axis and the plate normal "
               "(the plate's true pose), in sliding mode"),
    ]


def _still_ticks(signals: dict[str, np.ndarray], tl: TreatmentTimeline, t_c: float) -> tuple[np.ndarray, np.ndarray]:
    """(on the table, held): ticks at which nobody guides and the tool has come to rest."""
    t = signals["robot/time"]
    free = signals["operator/attached"][:len(t)] < 0.5
    r1, r2 = tl.releases
    table = free & (t >= t_c + SETTLE) & (((t < tl.table.t_attach)) | ((t >= r1 + STOP_TIME) & (t < tl.lift_start)))
    held = free & (((t >= tl.held_from + 0.5) & (t < tl.held.t_attach)) | (t >= r2 + STOP_TIME))
    return table, held


def chattering_ratio_check(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """001 §7.3: φ1,z chatters less with the plate held above the table (lower K_t,s,z, Eq 24)."""
    tl = TreatmentTimeline(cfg)
    t_c = first_contact_time(signals, cfg)
    predicted = held_stiffness(cfg) / cfg.contact.stiffness()[0]
    limit = 0.5 * (1.0 + predicted)
    table, held = _still_ticks(signals, tl, t_c)
    phi = signals["robot/phi1"][:, 0]
    if table.sum() < 10 or held.sum() < 10:
        return [_check("held_chattering_smaller", float("nan"), f"<= {limit:.2f}", False,
                       "needs still phases on the table and held (run too short)")]
    ratio = float(np.std(phi[held]) / np.std(phi[table]))
    return [_check("held_chattering_smaller", ratio, f"<= {limit:.2f}", ratio <= limit,
                   f"std(phi1,z) held / on the table, nobody guiding (001 Fig. 6: reduced); Eq 24 predicts "
                   f"K_held/K_table = {predicted:.2f}; limit halfway between it and 1")]


def guidance_checks(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """Level 2: active only where φ2 > 0 and only when a hand holds the handle; the tool moves
    along the operator's lateral force; the tool path covers the hand's strokes."""
    t = signals["robot/time"]
    active = signals["robot/active2"] > 0.5
    phi2 = signals["robot/phi2"]
    attached = signals["operator/attached"][:len(t)] > 0.5
    bad_phi = int(np.sum(active & ~(phi2 > 0.0)))
    unguided = int(np.sum(active & ~attached))
    p = signals["robot/tool_p_W"]
    v = averaged_velocity(t, p, 2 * cfg.T_s)
    R_WT = rpy_matrix(signals["robot/tool_rpy_W"])
    v_T = np.einsum("nji,nj->ni", R_WT, v)[:, :2]
    F = -signals["robot/F_level2"][:, :2]           # the operator's push (F_g is the robot's reaction)
    moving = active & (np.linalg.norm(v_T, axis=1) > MOVING_SPEED) & np.all(np.isfinite(v_T), axis=1)
    cosang = np.sum(v_T[moving] * F[moving], 1) / (np.linalg.norm(v_T[moving], axis=1) *
                                                   np.linalg.norm(F[moving], axis=1) + 1e-12)
    ang = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
    ang95 = float(np.percentile(ang, 95)) if ang.size else float("nan")
    checks = [
        _check("level2_active_only_if_phi2_positive", bad_phi, "== 0 ticks", bad_phi == 0,
               "ticks with Level 2 active while phi2 <= 0 (001 Eq 38: the row acts only above F_l,0)"),
        _check("level2_inactive_without_operator", unguided, "== 0 ticks", unguided == 0,
               "ticks with Level 2 active while no hand holds the handle (no lateral operator force)"),
        _check("guided_along_force", ang95, f"<= {GUIDE_ANGLE_DEG} deg", ang.size > 0 and ang95 <= GUIDE_ANGLE_DEG,
               f"95th percentile of the angle between the tool's lateral velocity (over 2 ticks, above "
               f"{MOVING_SPEED * 1e3:.0f} mm/s) and the operator's lateral force while Level 2 is active "
               f"({ang.size} ticks)"),
    ]
    tl = TreatmentTimeline(cfg)
    p_O = plate_frame_path(signals)
    for name, seg, strokes in (("table", tl.table, cfg.operator.table_strokes),
                               ("held", tl.held, cfg.operator.held_strokes)):
        m = (t >= seg.t_attach) & (t < seg.t_detach + STOP_TIME)
        ex, ey = stroke_extent(strokes)
        if not m.any():
            checks.append(_check(f"coverage_{name}", float("nan"), f">= {COVERAGE_FRACTION}", False,
                                 f"the {name} phase is not in the run"))
            continue
        cx, cy = np.ptp(p_O[m, 0]), np.ptp(p_O[m, 1])
        frac = min(cx / ex if ex > 0 else 1.0, cy / ey if ey > 0 else 1.0)
        checks.append(_check(f"coverage_{name}", frac, f">= {COVERAGE_FRACTION}", frac >= COVERAGE_FRACTION,
                             f"tool path extent on the plate {1e3 * cx:.0f} x {1e3 * cy:.0f} mm over the hand's "
                             f"{1e3 * ex:.0f} x {1e3 * ey:.0f} mm (smaller of the two ratios)"))
    return checks


def stop_checks(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """After each release the tool speed (SPEED_WINDOW average) falls below 1 mm/s within
    STOP_TIME s and the tool never moves back against its motion at the release."""
    t = signals["robot/time"]
    v = averaged_velocity(t, signals["robot/tool_p_W"])
    speed = np.linalg.norm(v, axis=1)
    checks = []
    for i, r in enumerate(TreatmentTimeline(cfg).releases, start=1):
        if r + STOP_TIME > t[-1]:
            checks.append(_check(f"stop_after_release{i}", float("nan"), "<= 1 mm/s", False,
                                 f"release {i} at {r:.2f} s: the run ends before {r + STOP_TIME:.2f} s"))
            checks.append(_check(f"no_reversal_after_release{i}", float("nan"), ">= -1 mm/s", False,
                                 f"release {i} at {r:.2f} s: the run ends before {r + STOP_TIME:.2f} s"))
            continue
        k_r = int(np.searchsorted(t, r))
        at = (t >= r + STOP_TIME) & (t < r + STOP_TIME + SPEED_WINDOW)
        s_end = max_or_nan(speed[at])
        v0 = v[k_r]
        d = v0 / np.linalg.norm(v0) if np.linalg.norm(v0) > 1e-6 else np.zeros(3)
        after = (t >= r) & (t < r + STOP_TIME + SPEED_WINDOW)
        back = float(np.min(v[after] @ d)) if np.any(d) else 0.0
        checks.append(_check(f"stop_after_release{i}", 1e3 * s_end, "<= 1 mm/s", s_end <= 1e-3,
                             f"tool speed ({SPEED_WINDOW} s average) {STOP_TIME} s after release {i} (t = {r:.2f} s)"))
        checks.append(_check(f"no_reversal_after_release{i}", 1e3 * back, ">= -1 mm/s", back >= -1e-3,
                             "smallest velocity component along the motion at the release, until stopped"))
    return checks


def level_checks(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """Level 4 keeps ‖q − q0‖ bounded without drift; its contribution is the smallest (Fig. 8)."""
    t = signals["robot/time"]
    dq = np.linalg.norm(signals["robot/q"] - signals["robot/q0"], axis=1)
    last = t >= t[-1] - 1.0
    drift = float(np.ptp(dq[last]))
    rms = [_rms(signals[f"robot/qdd_level{i}"]) for i in (1, 2, 3, 4)]
    return [
        _check("home_bounded", float(np.max(dq)), f"<= {HOME_BOUND} rad", np.max(dq) <= HOME_BOUND,
               "max ||q - q0|| over the run"),
        _check("home_no_drift", drift, f"<= {HOME_DRIFT} rad", drift <= HOME_DRIFT,
               "change of ||q - q0|| over the last second (the tool at rest)"),
        _check("level4_smallest", rms[3] / min(rms[:3]) if min(rms[:3]) > 0 else float("nan"), "< 1",
               rms[3] < min(rms[:3]),
               "RMS of Level 4's contribution over the smallest of Levels 1-3 (001 Fig. 8); RMS = "
               + ", ".join(f"{r:.3g}" for r in rms) + " rad/s^2"),
    ]


def free_guidance_checks(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """What holds whatever the person at the page does (`--interactive`): Level 2 (001 Eqs
    35-39) acts only above F_l,0 and only while a hand pushes; the two Level 2 checks of the
    scripted run, with the same limits."""
    return [c for c in guidance_checks(signals, cfg)
            if c.name in ("level2_active_only_if_phi2_positive", "level2_inactive_without_operator")]
