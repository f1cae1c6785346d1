"""The claims of 003_add137451ab957de.txt §6.3 (Experiments 1-7) asserted on the logged signals of
the bimanual cell (shared/spec/outputs.md, groups wr, str, board).

Every limit is fixed before the run from parameters: the chattering bands of 003 Eq 62,
Δφ = T u⁺ W (T_w, u_w1⁺ for the WR boundary; T_w, u_w2⁺ W_w2 for its angles; T_s, u_s1⁺ for the
STR boundary), the paper's reported values (Exp 5's 9.25° / 5.72°, Exp 6's 4 s), or values
stated here (the force tolerance, the perpendicularity bound); none comes from the run's own
signals. Conventions: F (group str) is the wrench the brush exerts on the board in the tool frame
(z into the board): F_z > 0 is a push.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hrc_drake.cells.bimanual.scene import X_W_board_start, X_board_B
from hrc_drake.cells.common.poses import rpy_matrix
from hrc_drake.control.superellipse import modified_superellipse_sigma
from hrc_drake.control.superellipsoid import superellipsoid_sigma
from hrc_drake.experiments.base import Check

#: the brush has reached the board (N): the first tick with F_z above half of F_z,ref
CONTACT_FRACTION = 0.5
#: the force settles within this time after the first contact (s)
SETTLE = 3.0
#: mean |F_z − F_z,ref| over the run after SETTLE (N): "oscillates around the reference"
FORCE_MEAN_TOL = 2.0
#: the tool axis stays within this angle (deg) of the board normal (Exp 6, 7; 003 gives no number:
#: Exp 5's 9.25° peak-to-peak roll is ±4.6°)
PERPENDICULAR_DEG = 5.0
#: no torque sign held longer than this (s; 003 Exp 6: 3 s roll, 4 s pitch "in the worst cases")
TORQUE_SIGN_HOLD = 4.0
#: 003 Exp 5, Fig. 18: peak-to-peak roll and pitch of the STR tool (deg)
EXP5_ROLL_PTP_DEG = 9.25
EXP5_PITCH_PTP_DEG = 5.72
#: the workpiece centre travels at least this far (m) along the boundary while Level 1 is active
SLIDE_LENGTH = 0.05
#: Exp 4: while the boundary pushes the tool, σ_s1 stays below this on average (anticipation)
EXP4_SIGMA_ACTIVE_MEAN = -0.05


def _check(name: str, value: float, limit: str, passed: bool, description: str) -> Check:
    return Check(name, float(value), limit, bool(passed), description)


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if np.size(x) else float("nan")


def wr_boundary_band(cfg: Any) -> float:
    """003 Eq 62 for σ_w1 (W = 1 in Eq 35): T_w u_w1⁺."""
    return cfg.wr.T_w * cfg.wr.level1.u_w1_plus


def wr_angle_band(cfg: Any) -> np.ndarray:
    """003 Eq 62 for φ_w2 (rad): T_w u_w2⁺ W_w2."""
    return cfg.wr.T_w * cfg.wr.level2.u_w2_plus * np.asarray(cfg.wr.level2.W_w2, float)


def str_boundary_band(cfg: Any) -> float:
    """003 Eq 62 for σ_s1 (W = 1 in Eq 50): T_s u_s1⁺."""
    return cfg.str.T_s * cfg.str.level1.u_s1_plus


def intervals(active: np.ndarray, t: np.ndarray, merge: float = 0.5) -> list[tuple[float, float]]:
    """[t_on, t_off) intervals where active > 0.5, gaps shorter than `merge` s joined."""
    a = np.asarray(active, float).reshape(-1) > 0.5
    out: list[list[float]] = []
    for k in np.flatnonzero(a):
        if out and t[k] - out[-1][1] <= merge:
            out[-1][1] = t[k]
        else:
            out.append([t[k], t[k]])
    return [(a0, a1) for a0, a1 in out]


def wr_boundary_frame(cfg: Any) -> tuple[np.ndarray, np.ndarray]:
    """(centre (3,), R_WB) of the WR superellipsoid: the WR tool frame at the start pose (003
    §6.2), i.e. the board's start frame of the scene config (the cell solves the start
    configuration to it within 10 µm)."""
    X = X_W_board_start(cfg.scene)
    return X.translation(), X.rotation().matrix()


def reference_boundary_sigma(signals: dict, cfg: Any) -> np.ndarray:
    """σ_w1 of the WR reference position (003 Eq 30 at p_w,ref): > 0 where the operator
    commands the centre outside the superellipsoid (centred and oriented at the start pose)."""
    c, R = wr_boundary_frame(cfg)
    l1 = cfg.wr.level1
    d = (signals["wr/p_ref"][:, :3] - c) @ R
    return np.array([superellipsoid_sigma(x, np.zeros(3), l1.W, l1.H, l1.M, l1.m) for x in d])


def wr_boundary_checks(signals: dict, cfg: Any, outside_fraction: float = 0.2, min_intervals: int = 2) -> list[Check]:
    """Exp 1 (Figs 5-6): σ_w1 within its band at every tick; the reference outside for a share of
    the run; several activations; the centre slides along the boundary."""
    t, sig = signals["wr/time"], np.ravel(signals["wr/sigma1"])
    band = wr_boundary_band(cfg)
    ref_out = float(np.mean(reference_boundary_sigma(signals, cfg) > 0.0))
    iv = intervals(signals["wr/active1"], t)
    p = signals["wr/p"][:, :3]
    slide = 0.0
    for a, b in iv:
        m = (t >= a) & (t <= b)
        if m.sum() > 1:
            slide += float(np.sum(np.linalg.norm(np.diff(p[m], axis=0), axis=1)))
    return [
        _check("wr_boundary_within_band", _max(sig), f"<= {band:.3f}", _max(sig) <= band,
               f"max sigma_w1 (003 Eq 30) over the run; band of Eq 62, T_w u_w1+ = {cfg.wr.T_w}*{cfg.wr.level1.u_w1_plus}"),
        _check("wr_reference_outside", ref_out, f">= {outside_fraction}", ref_out >= outside_fraction,
               "fraction of the run with the teleoperation reference outside the superellipsoid"),
        _check("wr_boundary_activations", len(iv), f">= {min_intervals}", len(iv) >= min_intervals,
               "intervals with WR Level 1 active (003 Fig. 5: two)"),
        _check("wr_centre_slides", slide, f">= {SLIDE_LENGTH} m", slide >= SLIDE_LENGTH,
               "path length of the workpiece centre while Level 1 is active (003 Fig. 6: it travels along the boundary)"),
    ]


def wr_orientation_checks(signals: dict, cfg: Any, require_each: bool = True) -> list[Check]:
    """Exp 2 (Figs 7-8): |angle − mid| ≤ angle_max + band on α, β, γ while the reference exceeds
    it (mid = 0: the start orientation); each limit activated."""
    ang = signals["wr/p"][:, 3:]
    ref = signals["wr/p_ref"][:, 3:]
    lim = np.radians(cfg.wr.level2.angle_max_deg)
    band = wr_angle_band(cfg)
    act = np.asarray(signals["wr/active2"]).reshape(len(ang), -1)
    out = []
    for i, name in enumerate(("alpha", "beta", "gamma")):
        over = np.abs(ref[:, i]) > lim[i]
        worst = _max(np.abs(ang[over, i])) if over.any() else _max(np.abs(ang[:, i]))
        ok = worst <= lim[i] + band[i]
        out.append(_check(f"wr_{name}_within_limit", math.degrees(worst),
                          f"<= {math.degrees(lim[i] + band[i]):.2f} deg", ok,
                          f"max |{name}_w| (003 Eqs 36-38, mid = start) while the reference exceeds +-"
                          f"{math.degrees(lim[i]):.0f} deg ({int(over.sum())} ticks); band of Eq 62"))
        if require_each:
            n_on = len(intervals(act[:, i], signals["wr/time"]))
            out.append(_check(f"wr_{name}_limit_activated", n_on, ">= 1", n_on >= 1,
                              f"intervals with the {name} row of WR Level 2 active"))
    return out


def board_frame_true(signals: dict) -> tuple[np.ndarray, np.ndarray]:
    """(R_WB (N,3,3), p_WB (N,3)) of the board's treated face from the plant (group board)."""
    X = signals["board/X_true"]
    R = rpy_matrix(X[:, 3:])
    p = X[:, :3] + R @ X_board_B().translation()
    return R, p


def _aligned(signals: dict, n: int) -> dict:
    """The board group's rows aligned with the str group's (both log at T_s from t = 0)."""
    return {k: v[:n] for k, v in signals.items() if k.startswith("board/")}


def tool_in_board_true(signals: dict) -> np.ndarray:
    """The tool point in the true board face frame, (N, 3)."""
    n = len(signals["str/time"])
    R, p = board_frame_true(_aligned(signals, n))
    d = signals["str/tool_p_W"] - p
    return np.einsum("nji,nj->ni", R, d)


def str_boundary_checks(signals: dict, cfg: Any) -> list[Check]:
    """Exp 3 (Figs 9-11): σ_s1 within its band; the tool never leaves the region of the true
    board (the region accounts for the brush radius)."""
    sig = np.ravel(signals["str/sigma1"])
    band = str_boundary_band(cfg)
    l1 = cfg.str.level1
    p = tool_in_board_true(signals)
    sig_true = np.array([modified_superellipse_sigma(x[:2], l1.W, l1.H, l1.m) for x in p])
    return [
        _check("str_boundary_within_band", _max(sig), f"<= {band:.3f}", _max(sig) <= band,
               f"max sigma_s1 (003 Eq 45, the board frame the STR reads); band of Eq 62, T_s u_s1+ = "
               f"{cfg.str.T_s:.4f}*{l1.u_s1_plus}"),
        _check("str_tool_on_board", _max(sig_true), f"<= {band:.3f}", _max(sig_true) <= band,
               "max sigma_s1 of the tool in the board's true frame (plant): the brush (r = 7 cm) stays on the "
               "28 x 38 cm board"),
    ]


def first_contact(signals: dict, cfg: Any) -> float:
    t, F = signals["str/time"], signals["str/F"][:, 2]
    hit = np.flatnonzero(F > CONTACT_FRACTION * cfg.str.level2.F_z_ref)
    return float(t[hit[0]]) if hit.size else math.inf


def contact_signal(signals: dict) -> np.ndarray:
    """1 where the brush touches the board: the true exerted normal force above 0.5 N."""
    from hrc_drake.cells.bimanual.cell import CONTACT_FORCE

    return (-signals["str/F_true"][:, 2] > CONTACT_FORCE).astype(float)


def force_checks(signals: dict, cfg: Any) -> list[Check]:
    """Exps 3, 5 (Figs 12, 17): contact never lost once made; F_z oscillates around F_z,ref."""
    t, F = signals["str/time"], signals["str/F"]
    t_c = first_contact(signals, cfg)
    if not math.isfinite(t_c):
        return [_check("contact_kept", float("nan"), "> 0 N", False, "the brush never pressed the board"),
                _check("force_mean_near_reference", float("nan"), f"<= {FORCE_MEAN_TOL} N", False,
                       "the brush never pressed the board")]
    after = t >= t_c
    Fz_min = float(np.min(F[after, 2]))
    contact = contact_signal(signals)[after]
    settled = t >= t_c + SETTLE
    err = float(np.mean(F[settled, 2]) - cfg.str.level2.F_z_ref) if settled.any() else float("nan")
    return [
        _check("contact_kept", Fz_min, "> 0 N", Fz_min > 0.0 and bool(np.all(contact > 0.5)),
               f"min F_z (003 Exp 5: 2.33 N, never 0) after the first contact (t = {t_c:.2f} s) and the "
               f"true contact force above 0.5 N at every tick"),
        _check("force_mean_near_reference", abs(err), f"<= {FORCE_MEAN_TOL} N", abs(err) <= FORCE_MEAN_TOL,
               f"|mean(F_z) - F_z,ref| from {SETTLE} s after contact (003: F_z switches around 20 N)"),
    ]


def sign_runs(x: np.ndarray, t: np.ndarray) -> float:
    """The longest time (s) x keeps one sign."""
    s = np.sign(np.asarray(x, float))
    best, start = 0.0, 0
    for k in range(1, len(s) + 1):
        if k == len(s) or s[k] != s[start]:
            best = max(best, float(t[k - 1] - t[start]))
            start = k
    return best


def torque_checks(signals: dict, cfg: Any) -> list[Check]:
    """Exp 6 (Fig. 21): torques oscillate around 0, no sign held longer than 4 s."""
    t, F = signals["str/time"], signals["str/F"]
    t_c = first_contact(signals, cfg)
    m = t >= t_c + SETTLE
    out = []
    for i, name in ((3, "alpha"), (4, "beta")):
        run = sign_runs(F[m, i], t[m]) if m.any() else float("nan")
        out.append(_check(f"torque_{name}_sign_changes", run, f"<= {TORQUE_SIGN_HOLD} s", run <= TORQUE_SIGN_HOLD,
                          f"longest interval of one sign of F_{name} (003 Exp 6: 3 s roll, 4 s pitch at worst)"))
    return out


def tool_board_angle_deg(signals: dict) -> np.ndarray:
    """Angle between the tool axis and the true board normal (deg)."""
    n = len(signals["str/time"])
    R, _ = board_frame_true(_aligned(signals, n))
    z = signals["str/tool_z_W"]
    c = -np.sum(R[:, :, 2] * z, axis=1) / np.linalg.norm(z, axis=1)
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def perpendicular_checks(signals: dict, cfg: Any) -> list[Check]:
    """Exps 6, 7: the tool stays perpendicular to the board."""
    t = signals["str/time"]
    m = t >= first_contact(signals, cfg) + SETTLE
    a = _max(tool_board_angle_deg(signals)[m])
    return [_check("tool_perpendicular", a, f"<= {PERPENDICULAR_DEG} deg", a <= PERPENDICULAR_DEG,
                   "max angle between the tool axis and the board normal (true pose) after contact")]


def tool_angles_checks(signals: dict, cfg: Any) -> list[Check]:
    """Exp 5 (Fig. 18): the STR tool's roll and pitch peak-to-peak no more than the paper's."""
    t = signals["str/time"]
    m = t >= first_contact(signals, cfg) + SETTLE
    ang = np.degrees(signals["str/pose"][m, 3:5])
    ptp = np.ptp(ang, axis=0) if m.any() else np.full(2, np.nan)
    return [
        _check("tool_roll_ptp", ptp[0], f"<= {EXP5_ROLL_PTP_DEG} deg", ptp[0] <= EXP5_ROLL_PTP_DEG,
               "peak-to-peak roll of the STR tool (003 Exp 5, Fig. 18: 9.25 deg)"),
        _check("tool_pitch_ptp", ptp[1], f"<= {EXP5_PITCH_PTP_DEG} deg", ptp[1] <= EXP5_PITCH_PTP_DEG,
               "peak-to-peak pitch of the STR tool (003 Exp 5, Fig. 18: 5.72 deg)"),
    ]


def anticipation_checks(signals: dict, cfg: Any) -> list[Check]:
    """Exp 4 (Figs 13-15): the moving boundary activates Level 1 before σ_s1 nears 0 and keeps the
    tool farther inside than a static approach (which settles at σ ≈ 0)."""
    t = signals["str/time"]
    sig = np.ravel(signals["str/sigma1"])
    act = np.ravel(signals["str/active1"]) > 0.5
    iv = intervals(act, t)
    onsets = [float(sig[np.searchsorted(t, a)]) for a, _ in iv]
    worst_onset = max(onsets) if onsets else float("nan")
    mean_active = float(np.mean(sig[act])) if act.any() else float("nan")
    return [
        _check("str_boundary_anticipates", worst_onset, "< -0.1", bool(onsets) and worst_onset < -0.1,
               f"largest sigma_s1 at the start of an activation of STR Level 1 ({len(onsets)} activations): "
               f"phi_s1 = sigma + K_s1 sigma_dot crosses 0 first (003 Fig. 14)"),
        _check("str_tool_kept_inside", mean_active, f"<= {EXP4_SIGMA_ACTIVE_MEAN}",
               act.any() and mean_active <= EXP4_SIGMA_ACTIVE_MEAN,
               "mean sigma_s1 while STR Level 1 is active (003 Fig. 15: farther from the limit than the static "
               "Exp 3, whose approach settles at sigma = 0)"),
    ]


def finite_checks(signals: dict, cfg: Any) -> list[Check]:
    bad = int(sum(int(np.sum(~np.isfinite(v))) for k, v in signals.items()
                  if k.endswith(("q_cmd", "qd_cmd", "qdd_cmd"))))
    return [_check("commands_finite", bad, "== 0", bad == 0, "non-finite joint commands of both arms")]


def free_teleop_checks(signals: dict, cfg: Any) -> list[Check]:
    """What holds whatever the person at the page commands (`--interactive`): the WR boundary
    within its band (003 Eq 30), the WR angles within their limits plus band (Eqs 36-38), the
    brush on the board (Eq 45), finite commands; the limits of the scripted experiments."""
    return ([c for c in wr_boundary_checks(signals, cfg) if c.name == "wr_boundary_within_band"]
            + wr_orientation_checks(signals, cfg, require_each=False)
            + str_boundary_checks(signals, cfg) + finite_checks(signals, cfg))
