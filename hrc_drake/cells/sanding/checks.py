"""Checks of the three sanding experiments of 000_a0458bdf489b65e5.txt §5.3 (Figs. 5-15).

Each function turns the logged signals (keys of shared/spec/outputs.md, group "robot" at T_s,
groups "workpiece" and "operator") into `Check`s. Everything is computed from the signals and
the cell config only; values the paper does not state (tolerances, windows) are module constants
below, each with the reason for its value.

Config names read (hrc_drake/cells/sanding/config.py): cfg.T_s; cfg.level1.{eps_d, K_d1, K_b1,
u1_plus, W, H, M, m, center}; cfg.level3.{M3, C3, F_th}; cfg.automatic.{points, dwell_time}.

Chattering bands (001 Eq 24 with W = 1, 000 Eq 17): Δφ_d = T_s u_1⁺ (m, ≈ 6.5 mm) for the
approach constraint and Δφ_b = T_s u_1⁺ (dimensionless) for the boundary constraint.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from hrc_drake.control.smc import chattering_band
from hrc_drake.control.superellipsoid import (superellipsoid_distance_outside, superellipsoid_gradient,
                                              superellipsoid_sigma)
from hrc_drake.experiments.base import Check

# --- approach experiment (Figs. 5-8) ---------------------------------------------------------
#: Final window over which "d comes to rest" is judged (s).
REST_WINDOW = 1.0
#: Max change of d over the rest window (m): at rest the tool moves less than 1 mm per second.
REST_DRIFT_MAX = 1.0e-3
#: Allowance below ε_d for the rest distance (m): the discrete one-side SMC lets φ_d exceed 0 by
#: a fraction of its band before pulling back, i.e. d can dip slightly under ε_d.
REST_LOWER_ALLOWANCE = 0.5e-3
#: Relative error allowed between C_3 v_z and F_z before the approach constraint acts (10 %).
ADMITTANCE_FOLLOW_TOL = 0.10
#: The admittance transient is skipped for this many time constants M_3/C_3 after manual starts.
ADMITTANCE_SETTLE_TAUS = 5.0
#: The follow window stops this long before the approach constraint first activates (s).
ADMITTANCE_WINDOW_MARGIN = 0.1
#: Shortest usable follow window (s); a shorter one makes the check fail (nothing to compare).
ADMITTANCE_MIN_WINDOW = 0.5
#: Tool axis vs n after the first second (deg), and max spin about the tool axis (deg).
AXIS_TOL_DEG = 2.0
AXIS_SKIP_TIME = 1.0
SPIN_TOL_DEG = 1.0

# --- boundary experiment (Figs. 10-14) -------------------------------------------------------
#: Gaps shorter than this (s) between activations are one interval (SMC chattering toggles the
#: active flag at the tick rate while the operator pushes).
ACTIVE_MERGE_GAP = 0.5
#: "Several separate intervals" (the paper's Fig. 10 shows six).
MIN_ACTIVE_INTERVALS = 3
#: An outward push counts when the admittance would move the tool outwards faster than this (m/s).
MIN_OUTWARD_ADMITTANCE_SPEED = 0.005
#: While the boundary is active, mean outward speed / mean outward admittance speed must stay
#: below this ("the tool does not follow the outward force").
MAX_OUTWARD_FOLLOW_RATIO = 0.2
MIN_PUSH_SAMPLES = 10
#: Largest distance of the tool outside the boundary region (m) any sanding run may show: the
#: predictive activation keeps σ_b ≤ e (hrc_drake/control/one_side.py, P3), where e is the one-tick
#: prediction error (sub-millimetre: docs/constraints.md); 1 mm is the bound asked of the cell for
#: pushes up to 30 N at up to 0.3 m/s.
OUTSIDE_MAX = 1.0e-3
#: s from the return of every camera until the estimator has re-acquired the door and Level 1
#: acts on it again (the campaigns' fault_resumed limit for lost cameras,
#: hrc_drake/sweep/invariants.py RESUME_CAMERAS).
BLIND_REACQUIRE = 1.0
#: Time after the relocation start before the new boundary is compared (s): the stand is PD-driven.
RELOCATION_SETTLE = 2.0
#: Max error between the logged tool position in the boundary frame and the one from the true
#: workpiece pose (m), and the least displacement of the boundary centre that makes the
#: relocation check meaningful (m).
BOUNDARY_FRAME_TOL = 5.0e-3
MIN_RELOCATION = 0.02

# --- manual / automatic experiment (Fig. 15) -------------------------------------------------
#: Stage 3 must last at least this fraction of dwell_time in automatic mode.
DWELL_FRACTION = 0.95
#: Extra distance allowed between the tool and a surface point while dwelling (m), on top of
#: ε_d + Δφ_d (Level 1 stops the tool at ε_d from the surface, within its chattering band).
REACH_EXTRA_TOL = 3.0e-3
#: The sanding disc is in contact when its normal force on the door exceeds this (N): well above
#: numerical noise, a sixth of the force at d = ε_d (models/tools/sanding_tool.sdf header table).
PAD_CONTACT_MIN_FORCE = 0.05
#: Least fraction of the automatic samples of the last half dwell_time of every completed stage 3
#: with the disc in contact ("most of" the dwell; the first half is the end of the approach).
PAD_CONTACT_FRACTION = 0.9


# --------------------------------------------------------------------------------------------
# helpers

def _cfg(cfg: Any, section: str, name: str) -> Any:
    return getattr(getattr(cfg, section), name)


def _sig(signals: dict[str, np.ndarray], key: str) -> np.ndarray:
    if "/" not in key:
        key = "robot/" + key
    if key not in signals:
        raise KeyError(f"signal {key!r} missing from the log")
    return np.asarray(signals[key], dtype=float)


def _has(signals: dict[str, np.ndarray], key: str) -> bool:
    return ("robot/" + key if "/" not in key else key) in signals


def _scalar_or_axis(v: Any, axis: int) -> float:
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        return float(a)
    if a.ndim == 1:
        return float(a[axis])
    return float(a[axis, axis])


def _diag3_linear(v: Any) -> np.ndarray:
    return np.array([_scalar_or_axis(v, i) for i in range(3)])


def rpy_to_rotation(rpy: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations from (N, 3) Drake RollPitchYaw angles: R = Rz(y) Ry(p) Rx(r)."""
    rpy = np.atleast_2d(np.asarray(rpy, dtype=float))
    r, p, y = rpy[:, 0], rpy[:, 1], rpy[:, 2]
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    R = np.empty((rpy.shape[0], 3, 3))
    R[:, 0, 0] = cy * cp
    R[:, 0, 1] = cy * sp * sr - sy * cr
    R[:, 0, 2] = cy * sp * cr + sy * sr
    R[:, 1, 0] = sy * cp
    R[:, 1, 1] = sy * sp * sr + cy * cr
    R[:, 1, 2] = sy * sp * cr - cy * sr
    R[:, 2, 0] = -sp
    R[:, 2, 1] = cp * sr
    R[:, 2, 2] = cp * cr
    return R


def _interp_rows(t_src: np.ndarray, x_src: np.ndarray, t: np.ndarray) -> np.ndarray:
    x_src = np.asarray(x_src, dtype=float)
    if x_src.ndim == 1:
        return np.interp(t, t_src, x_src)
    return np.stack([np.interp(t, t_src, x_src[:, j]) for j in range(x_src.shape[1])], axis=1)


def workpiece_pose_at(signals: dict[str, np.ndarray], t: np.ndarray,
                      key: str = "workpiece/X_true") -> tuple[np.ndarray, np.ndarray]:
    """(p_WO (N, 3), R_WO (N, 3, 3)) of the logged workpiece pose (xyz + rpy) at times t."""
    X = _sig(signals, key)
    tw = _sig(signals, key.split("/")[0] + "/time")
    if X.ndim == 1:
        X = X[None, :]
        tw = np.atleast_1d(tw)
    rpy = np.unwrap(X[:, 3:6], axis=0) if X.shape[0] > 1 else X[:, 3:6]
    Xi = _interp_rows(tw, np.hstack([X[:, :3], rpy]), t) if X.shape[0] > 1 else \
        np.repeat(np.hstack([X[:, :3], rpy]), len(t), axis=0)
    return Xi[:, :3], rpy_to_rotation(Xi[:, 3:6])


def tool_in_workpiece(p_W: np.ndarray, p_WO: np.ndarray, R_WO: np.ndarray) -> np.ndarray:
    """Tool position in the workpiece frame, p_O = R_WOᵀ (p_W − p_WO), per sample."""
    return np.einsum("nji,nj->ni", R_WO, p_W - p_WO)


def sigma_true(signals: dict[str, np.ndarray], cfg: Any) -> tuple[np.ndarray, np.ndarray]:
    """σ_b (000 Eq 13) of the logged tool position w.r.t. the true workpiece pose, and p_O."""
    t = _sig(signals, "time")
    p_WO, R_WO = workpiece_pose_at(signals, t)
    p_O = tool_in_workpiece(_sig(signals, "tool_p_W"), p_WO, R_WO)
    return _sigma_of_points(p_O, cfg), p_O


def _sigma_of_points(p_O: np.ndarray, cfg: Any) -> np.ndarray:
    """σ_b (000 Eq 13) of points (N, 3) in the workpiece frame."""
    l1 = cfg.level1
    c = np.asarray(l1.center, dtype=float)
    return np.array([superellipsoid_sigma(p, c, l1.W, l1.H, l1.M, l1.m) for p in p_O])


def active_intervals(t: np.ndarray, active: np.ndarray, merge_gap: float = ACTIVE_MERGE_GAP
                     ) -> list[tuple[float, float]]:
    """[(t_start, t_end)] of active > 0.5, with gaps shorter than merge_gap joined."""
    a = np.asarray(active, dtype=float) > 0.5
    out: list[list[float]] = []
    k = 0
    N = len(a)
    while k < N:
        if not a[k]:
            k += 1
            continue
        j = k
        while j + 1 < N and a[j + 1]:
            j += 1
        if out and t[k] - out[-1][1] < merge_gap:
            out[-1][1] = float(t[j])
        else:
            out.append([float(t[k]), float(t[j])])
        k = j + 1
    return [(s, e) for s, e in out]


def _runs(x: np.ndarray) -> list[tuple[int, int]]:
    """[(start, end_exclusive)] of the runs of equal consecutive values of a 1-D array."""
    if len(x) == 0:
        return []
    change = np.nonzero(np.diff(x) != 0)[0] + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(x)]])
    return list(zip(starts.tolist(), ends.tolist()))


def _tool_z_W(signals: dict[str, np.ndarray]) -> np.ndarray:
    if _has(signals, "tool_z_W"):
        return _sig(signals, "tool_z_W")
    return rpy_to_rotation(_sig(signals, "tool_rpy_W"))[:, :, 2]


def _tool_v_W(signals: dict[str, np.ndarray]) -> np.ndarray:
    R = rpy_to_rotation(_sig(signals, "tool_rpy_W"))
    return np.einsum("nij,nj->ni", R, _sig(signals, "tool_twist_T")[:, :3])


def _fail(name: str, limit: str, description: str, why: str) -> Check:
    return Check(name, float("nan"), limit, False, f"{description} [not evaluable: {why}]")


def _band(cfg: Any) -> float:
    return float(chattering_band(cfg.T_s, _cfg(cfg, "level1", "u1_plus"), 1.0)[0])


def _distance_signal(signals: dict[str, np.ndarray]) -> np.ndarray:
    return _sig(signals, "d_true") if _has(signals, "d_true") else _sig(signals, "d")


# --------------------------------------------------------------------------------------------
# experiment 1: approach

def approach_phi_from_signals(signals: dict[str, np.ndarray], cfg: Any) -> np.ndarray:
    """φ_d = ε_d − d + K_d1 nᵀ v (000 Eqs 10-11) from the logged d, n_W and tool twist; v is
    relative to the workpiece (less the logged v_workpiece, its velocity at the tool point, when
    Level 1 took it: level1.moving_workpiece; zero for a still workpiece)."""
    l1 = cfg.level1
    v_W = _tool_v_W(signals)
    if _has(signals, "v_workpiece"):
        v_W = v_W - _sig(signals, "v_workpiece")
    n_W = _sig(signals, "n_W")
    return l1.eps_d - _sig(signals, "d") + l1.K_d1 * np.einsum("ni,ni->n", n_W, v_W)


def approach_checks(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """Checks of the approach experiment (000 §5.3, Figs. 5-8); see SANDING.md."""
    out: list[Check] = []
    t = _sig(signals, "time")
    l1, l3 = cfg.level1, cfg.level3
    eps_d = float(l1.eps_d)
    band = _band(cfg)
    d = _sig(signals, "d")

    # 1. d > 0 always (the tool never touches or enters the panel).
    d_phys = _distance_signal(signals)
    v = float(np.min(d_phys))
    out.append(Check("approach_distance_positive", v, "> 0 m", bool(v > 0.0),
                     "the tool-surface distance stays positive during the whole run"))

    # 2-3. d comes to rest between ε_d and ε_d + Δφ_d.
    end = t[-1]
    rest0 = max(end - REST_WINDOW, float(t[0]))     # a run shorter than the window: all of it
    w = t >= rest0
    d_rest = float(np.median(d[w]))
    lo, hi = eps_d - REST_LOWER_ALLOWANCE, eps_d + band
    out.append(Check("approach_rest_distance", d_rest, f"in [{lo:.4g}, {hi:.4g}] m",
                     bool(lo <= d_rest <= hi),
                     f"over the last {REST_WINDOW:g} s, median d is between ε_d (less "
                     f"{REST_LOWER_ALLOWANCE * 1e3:g} mm) and ε_d + T_s u1+ (001 Eq 24)"))
    tw = max(0.1 * REST_WINDOW, 2.0 * cfg.T_s)
    d_a = np.median(d[(t >= rest0) & (t <= rest0 + tw)])
    d_b = np.median(d[t >= end - tw])
    drift = float(abs(d_b - d_a))
    out.append(Check("approach_at_rest", drift, f"<= {REST_DRIFT_MAX:g} m",
                     bool(drift <= REST_DRIFT_MAX),
                     f"d changes by less than {REST_DRIFT_MAX * 1e3:g} mm over the last "
                     f"{REST_WINDOW:g} s (the tool has stopped)"))

    # 4. once active, ḋ >= −(d − ε_d)/K_d1 within the band: φ_d <= Δφ_d.
    active = _sig(signals, "approach_active") > 0.5
    desc = ("once the approach constraint is active, φ_d = ε_d − d − K_d1 ḋ (recomputed from "
            "d, n and the tool twist) stays <= T_s u1+, i.e. ḋ >= −(d − ε_d + Δφ_d)/K_d1")
    limit = f"<= {band:.4g} m"
    if not active.any():
        out.append(_fail("approach_rate_bound", limit, desc, "the constraint never activated"))
        k_act = None
    else:
        k_act = int(np.argmax(active))
        phi = approach_phi_from_signals(signals, cfg)[k_act:]
        v = float(np.max(phi))
        out.append(Check("approach_rate_bound", v, limit, bool(v <= band), desc))

    # 5. before the constraint acts, C_3 v_z follows F_z within 10 %.
    C3z = _scalar_or_axis(l3.C3, 2)
    M3z = _scalar_or_axis(l3.M3, 2)
    F = _sig(signals, "F_guide")
    desc = (f"between the start of the manual guidance (+{ADMITTANCE_SETTLE_TAUS:g} M3/C3) and "
            "the first activation of the approach constraint, RMS(C3 v_z − F_z)/RMS(F_z) "
            "(000 Eq 20 at steady state, Fig. 5a top)")
    limit = f"<= {ADMITTANCE_FOLLOW_TOL:g}"
    if _has(signals, "mode"):
        manual = _sig(signals, "mode") > 0.5
    else:
        manual = np.linalg.norm(F, axis=1) >= float(l3.F_th)
    if not manual.any():
        out.append(_fail("approach_admittance_follow", limit, desc, "no manual guidance"))
    else:
        t0 = t[int(np.argmax(manual))] + ADMITTANCE_SETTLE_TAUS * M3z / C3z
        t1 = (t[k_act] if k_act is not None else end) - ADMITTANCE_WINDOW_MARGIN
        win = (t >= t0) & (t <= t1) & manual
        if k_act is not None and t[k_act] <= t0:
            # The approach constraint acted before the admittance settled (a load heavy enough
            # that K_d1 F/C3 + ε_d exceeds the distance, e.g. 1 kg from 0.25 m with 000's values):
            # Fig. 5a's free descent does not exist; the constrained phase is approach_rate_bound's.
            out.append(Check("approach_admittance_follow", float("nan"), limit, True,
                             f"{desc} [not applicable: the approach constraint was active from "
                             f"t = {t[k_act]:.2f} s, before the admittance settled at {t0:.2f} s]"))
        elif t1 - t0 < ADMITTANCE_MIN_WINDOW or win.sum() < 3:
            out.append(_fail("approach_admittance_follow", limit, desc,
                             f"window [{t0:.2f}, {t1:.2f}] s too short"))
        else:
            Fz = F[win, 2]
            vz = _sig(signals, "tool_twist_T")[win, 2]
            rms_F = float(np.sqrt(np.mean(Fz ** 2)))
            rel = float(np.sqrt(np.mean((C3z * vz - Fz) ** 2)) / rms_F) if rms_F > 0 else np.inf
            out.append(Check("approach_admittance_follow", rel, limit,
                             bool(rel <= ADMITTANCE_FOLLOW_TOL), desc))

    # 6. after the first second the tool axis stays within 2° of n.
    z = _tool_z_W(signals)
    n = _sig(signals, "n_W")
    cosang = np.einsum("ni,ni->n", z, n) / (np.linalg.norm(z, axis=1) * np.linalg.norm(n, axis=1))
    ang = np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0)))
    sel = t >= t[0] + AXIS_SKIP_TIME
    v = float(np.max(ang[sel])) if sel.any() else float("nan")
    out.append(Check("approach_tool_axis_on_normal", v, f"<= {AXIS_TOL_DEG:g} deg",
                     bool(v <= AXIS_TOL_DEG),
                     f"after the first {AXIS_SKIP_TIME:g} s the tool z axis is within "
                     f"{AXIS_TOL_DEG:g}° of n (Level 2, Fig. 6)"))

    # 7. the tool does not spin about its own axis.
    wz = _sig(signals, "tool_twist_T")[:, 5]
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (wz[1:] + wz[:-1]) * np.diff(t))])
    v = float(np.degrees(np.max(np.abs(theta))))
    out.append(Check("approach_no_spin", v, f"<= {SPIN_TOL_DEG:g} deg", bool(v <= SPIN_TOL_DEG),
                     "the rotation about the tool's own axis (∫ω_z dt) stays below "
                     f"{SPIN_TOL_DEG:g}° (the weight exerts no yaw torque, Fig. 6 bottom)"))
    return out


# --------------------------------------------------------------------------------------------
# experiment 2: boundary

def outside_region(signals: dict[str, np.ndarray], cfg: Any) -> np.ndarray:
    """The tool's Euclidean distance outside the boundary region σ_b ≤ 0 (000 Eq 13) on the true
    workpiece pose (m, 0 inside), per tick: the logged tool point against the superellipsoid
    placed on the logged true pose (hrc_drake/control/superellipsoid.py)."""
    _, p_O = sigma_true(signals, cfg)
    l1 = cfg.level1
    return superellipsoid_distance_outside(p_O, np.asarray(l1.center, dtype=float),
                                           l1.W, l1.H, l1.M, l1.m)


def _outside_signal(signals: dict[str, np.ndarray], cfg: Any) -> np.ndarray:
    if _has(signals, "outside_region"):
        return _sig(signals, "outside_region")
    return outside_region(signals, cfg)


def blind_windows(cfg: Any) -> list[tuple[float, float]]:
    """[(t_start, t_end)] of the configured faults that blind every camera (faults.cameras with
    camera = all, kind = block): the estimate goes stale and the robot holds (000 has no such
    case; vision.stale_stop_time)."""
    faults = getattr(getattr(cfg, "faults", None), "cameras", None) or []
    return [(float(f.t_start), float(f.t_end)) for f in faults
            if getattr(f, "camera", "") == "all" and getattr(f, "kind", "") == "block" and f.t_end > f.t_start]


def _blind_reference(signals: dict[str, np.ndarray], cfg: Any
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per tick: (p_WO, R_WO, allowance m) for judging the tool against the region.

    Outside a blind window the region sits on the true door pose and the allowance is 0. A robot
    that sees no camera holds the tool (the campaigns' fault_stopped) on the region it last saw;
    if the door moves meanwhile the region moves away from the held tool unseen, which no
    controller that cannot see can prevent. So, for a window [t0, t1) (blind_windows):
    - while blind (t0 <= t < t1) the tool is judged against the region on the door's true pose at
      t0, the one it last saw;
    - from t1 on, against the true region, less an allowance: the most a tool held still where it
      was at t1 would be outside the true region until t_r = t1 + BLIND_REACQUIRE (the estimator
      re-acquires the door meanwhile), decaying from t_r as Level 1's boundary row brings the tool
      back, exp(−(t − t_r)/K_b1) (000 Eq 13 with φ_b = σ_b + K_b1 σ̇_b held at 0).
    The allowance is the door's motion (the stand's scripted, position-controlled motion), seen
    from a tool the first rule has kept inside what the robot saw: a tool that drifts outward while
    blind, or comes back slower than Level 1 does, fails."""
    t = _sig(signals, "time")
    p_WO, R_WO = workpiece_pose_at(signals, t)
    allow = np.zeros(len(t))
    windows = blind_windows(cfg)
    if not windows:
        return p_WO, R_WO, allow
    p_WO, R_WO = p_WO.copy(), R_WO.copy()
    p_true, R_true = p_WO.copy(), R_WO.copy()
    l1 = cfg.level1
    c = np.asarray(l1.center, dtype=float)
    p_tool = _sig(signals, "tool_p_W")
    for t0, t1 in windows:
        k0, k1 = (int(np.searchsorted(t, x - 1e-9)) for x in (t0, t1))
        if k0 >= len(t):
            continue
        p_WO[k0:k1], R_WO[k0:k1] = p_true[k0], R_true[k0]
        if k1 >= len(t):
            continue
        k_r = int(np.searchsorted(t, t1 + BLIND_REACQUIRE - 1e-9))
        held = np.repeat(p_tool[k1][None, :], len(t) - k1, axis=0)          # the tool, held from t1
        out = superellipsoid_distance_outside(tool_in_workpiece(held, p_true[k1:], R_true[k1:]),
                                              c, l1.W, l1.H, l1.M, l1.m)
        a = np.zeros(len(t))
        a[k1:] = np.maximum.accumulate(out)
        if k_r < len(t):
            a[k_r:] = a[k_r] * np.exp(-(t[k_r:] - t[k_r]) / float(l1.K_b1))
        allow = np.maximum(allow, a)
    return p_WO, R_WO, allow


def judged_outside(signals: dict[str, np.ndarray], cfg: Any) -> np.ndarray:
    """m per tick: the tool's distance outside the region as the checks judge it, the logged
    outside_region (true door pose) less _blind_reference's allowance, and against the region the
    robot last saw while every camera is lost; = outside_region in a run without that fault."""
    if not blind_windows(cfg):
        return _outside_signal(signals, cfg)
    p_WO, R_WO, allow = _blind_reference(signals, cfg)
    l1 = cfg.level1
    p_O = tool_in_workpiece(_sig(signals, "tool_p_W"), p_WO, R_WO)
    out = superellipsoid_distance_outside(p_O, np.asarray(l1.center, float), l1.W, l1.H, l1.M, l1.m)
    return np.maximum(out - allow, 0.0)


def judged_sigma_true(signals: dict[str, np.ndarray], cfg: Any) -> np.ndarray:
    """σ_b per tick on the true pose as the checks judge it (judged_outside's rules): less the σ
    of the allowance, (1 + δ/a_min)^m − 1 (Minkowski's inequality on 000 Eq 13: a point δ outside
    the region has each |p_i|/a_i at most δ/a_min beyond a point of its surface)."""
    if not blind_windows(cfg):
        return sigma_true(signals, cfg)[0]
    p_WO, R_WO, allow = _blind_reference(signals, cfg)
    p_O = tool_in_workpiece(_sig(signals, "tool_p_W"), p_WO, R_WO)
    return _sigma_of_points(p_O, cfg) - _sigma_of_allowance(allow, cfg)


def _sigma_of_allowance(allow: np.ndarray, cfg: Any) -> np.ndarray:
    """The largest σ_b of a point `allow` m outside the region, (1 + δ/a_min)^m − 1."""
    l1 = cfg.level1
    a_min = min(float(l1.W), float(l1.H), float(l1.M))
    return (1.0 + allow / a_min) ** float(l1.m) - 1.0


def _sigma_check(name: str, signals: dict[str, np.ndarray], cfg: Any, description: str
                 ) -> Check:
    """σ_b, as logged and recomputed on the true pose, against the fixed band T_s u1⁺ (001 Eq 24
    with 000's W = 1; a limit from the parameters only, never from the run's signals); in a run
    with every camera lost, σ_b on the true pose as judged_sigma_true judges it, and the logged
    σ_b (on the estimate, which jumps to the moved door when it is re-acquired) less the same σ of
    the allowance."""
    logged = _sig(signals, "boundary_sigma")
    if blind_windows(cfg) and _has(signals, "workpiece/X_true"):
        logged = logged - _sigma_of_allowance(_blind_reference(signals, cfg)[2], cfg)
    vals = [float(np.max(logged))]
    if _has(signals, "workpiece/X_true"):
        vals.append(float(np.max(judged_sigma_true(signals, cfg))))
    v = max(vals)
    band = _band(cfg)
    limit = f"<= T_s u1+ = {band:.4g}" + (" (blind: judged_sigma_true)" if blind_windows(cfg) else "")
    return Check(name, v, limit, bool(v <= band), description)


def _outside_check(name: str, signals: dict[str, np.ndarray], cfg: Any) -> Check:
    blind = bool(blind_windows(cfg))
    v = float(np.max(judged_outside(signals, cfg))) if _has(signals, "workpiece/X_true") else float("nan")
    return Check(name, v, f"<= {OUTSIDE_MAX:g} m" + (" (blind: judged_outside)" if blind else ""),
                 bool(v <= OUTSIDE_MAX),
                 "the tool's distance outside the boundary region (Euclidean, on the true "
                 f"workpiece pose) stays below {OUTSIDE_MAX * 1e3:g} mm during the whole run"
                 + ("; while every camera is lost, outside the region the robot last saw, and after "
                    "they return beyond what the door's unseen motion explains (judged_outside)" if blind else ""))


def boundary_checks(signals: dict[str, np.ndarray], cfg: Any, relocation_time: float
                    ) -> list[Check]:
    """Checks of the boundary experiment (000 §5.3, Figs. 10-14); see SANDING.md."""
    out: list[Check] = []
    t = _sig(signals, "time")
    l1, l3 = cfg.level1, cfg.level3

    # 1. σ_b <= 0 (+ band) during the whole run, and at most OUTSIDE_MAX outside in metres.
    out.append(_sigma_check(
        "boundary_sigma_max", signals, cfg,
        "σ_b (000 Eq 13) of the tool, both as logged and recomputed from the true workpiece "
        "pose, stays within the one-tick band T_s u1+ of 001 Eq 24 during the whole run "
        "(Fig. 10 top: σ_b < 0 throughout)"))
    out.append(_outside_check("boundary_outside_region", signals, cfg))

    # 2. active in several separate intervals.
    act = _sig(signals, "boundary_active")
    iv = active_intervals(t, act)
    out.append(Check("boundary_active_intervals", float(len(iv)), f">= {MIN_ACTIVE_INTERVALS}",
                     len(iv) >= MIN_ACTIVE_INTERVALS,
                     f"the boundary constraint is active in separate intervals (gaps < "
                     f"{ACTIVE_MERGE_GAP:g} s merged; Fig. 10 bottom shows six)"))

    # 3. while active, the tool does not follow the outward force.
    p_WO, R_WO = workpiece_pose_at(signals, t)
    p_O = _sig(signals, "tool_p_boundary")
    c = np.asarray(l1.center, dtype=float)
    g_O = np.array([superellipsoid_gradient(p, c, l1.W, l1.H, l1.M, l1.m) for p in p_O])
    g_W = np.einsum("nij,nj->ni", R_WO, g_O)
    g_W /= np.maximum(np.linalg.norm(g_W, axis=1), 1e-12)[:, None]
    R_WT = rpy_to_rotation(_sig(signals, "tool_rpy_W"))
    F_T = _sig(signals, "F_guide")[:, :3]
    v_adm_W = np.einsum("nij,nj->ni", R_WT, F_T / _diag3_linear(l3.C3))
    adm_out = np.einsum("ni,ni->n", g_W, v_adm_W)
    v_out = np.einsum("ni,ni->n", g_W, _tool_v_W(signals))
    push = (act > 0.5) & (adm_out >= MIN_OUTWARD_ADMITTANCE_SPEED)
    desc = ("while the boundary is active and the operator pushes outwards, mean outward tool "
            "speed / mean outward admittance speed F/C3 (Fig. 12: forces not followed)")
    limit = f"<= {MAX_OUTWARD_FOLLOW_RATIO:g}"
    if push.sum() < MIN_PUSH_SAMPLES:
        out.append(_fail("boundary_blocks_outward_force", limit, desc,
                         f"only {int(push.sum())} samples with an outward push while active"))
    else:
        ratio = float(np.mean(v_out[push]) / np.mean(adm_out[push]))
        out.append(Check("boundary_blocks_outward_force", ratio, limit,
                         bool(ratio <= MAX_OUTWARD_FOLLOW_RATIO), desc))

    # 4. after the relocation the boundary is the new one.
    out.extend(_relocation_checks(signals, cfg, relocation_time, iv, p_WO, R_WO))
    return out


def _relocation_checks(signals: dict[str, np.ndarray], cfg: Any, relocation_time: float,
                       intervals: list[tuple[float, float]], p_WO: np.ndarray,
                       R_WO: np.ndarray) -> list[Check]:
    out: list[Check] = []
    t = _sig(signals, "time")
    c = np.asarray(cfg.level1.center, dtype=float)
    centre = p_WO + np.einsum("nij,j->ni", R_WO, c)
    before = t < relocation_time
    after = t >= relocation_time + RELOCATION_SETTLE
    desc = "the boundary centre moves with the relocated workpiece"
    limit = f">= {MIN_RELOCATION:g} m"
    if not before.any() or not after.any():
        why = "no samples before/after relocation"
        out.append(_fail("boundary_relocated", limit, desc, why))
        out.append(_fail("boundary_tracks_relocation", f"<= {BOUNDARY_FRAME_TOL:g} m",
                         "the boundary frame follows the relocated workpiece", why))
        out.append(_fail("boundary_active_after_relocation", ">= 1",
                         "the boundary becomes active after the relocation", why))
        return out
    disp = float(np.linalg.norm(centre[after][-1] - centre[before][0]))
    out.append(Check("boundary_relocated", disp, limit, bool(disp >= MIN_RELOCATION),
                     f"{desc} (displacement of the true superellipsoid centre)"))
    p_O_true = tool_in_workpiece(_sig(signals, "tool_p_W"), p_WO, R_WO)
    err = float(np.max(np.linalg.norm(_sig(signals, "tool_p_boundary")[after]
                                      - p_O_true[after], axis=1)))
    out.append(Check("boundary_tracks_relocation", err, f"<= {BOUNDARY_FRAME_TOL:g} m",
                     bool(err <= BOUNDARY_FRAME_TOL),
                     f"from {RELOCATION_SETTLE:g} s after the relocation on, the boundary frame "
                     "the controller uses is the relocated workpiece's (tool position in it vs "
                     "the true pose)"))
    n_after = sum(1 for s, _ in intervals if s >= relocation_time)
    out.append(Check("boundary_active_after_relocation", float(n_after), ">= 1",
                     n_after >= 1,
                     "the operator pushes against the new boundary and it becomes active "
                     "(Fig. 9d)"))
    return out


# --------------------------------------------------------------------------------------------
# experiment 3: manual / automatic

def _succ(ps: tuple[int, int], num_points: int) -> tuple[int, int]:
    p, s = ps
    return (p, s + 1) if s < 4 else ((p + 1) % num_points, 1)


def stage_sequence(signals: dict[str, np.ndarray]) -> list[tuple[int, int, int, int]]:
    """Run-length (point, stage, start index, end index exclusive) of the logged cycle state."""
    pt = np.round(_sig(signals, "auto_point")).astype(int)
    st = np.round(_sig(signals, "auto_stage")).astype(int)
    code = pt * 10 + st
    return [(int(pt[a]), int(st[a]), a, b) for a, b in _runs(code)]


def _pad_contact_checks(signals: dict[str, np.ndarray], cfg: Any, mode: np.ndarray) -> list[Check]:
    """The sander sands (000 §1.2: treatment requires contact; §3.4 stage 3 dwells "to ensure that
    the surface treatment is properly completed"): the disc presses on the door in every completed
    automatic dwell, and the rigid parts (tcp = rigid tip, models/tools/sanding_tool.sdf) never
    touch it."""
    out: list[Check] = []
    dwell = float(cfg.automatic.dwell_time)
    name = "pad_contact_in_dwell"
    limit = f">= {PAD_CONTACT_FRACTION:g} of the samples"
    desc = (f"over the last half dwell_time of every completed automatic stage 3, the sanding disc "
            f"presses on the door (robot/pad_contact_force > {PAD_CONTACT_MIN_FORCE:g} N) in at "
            f"least {PAD_CONTACT_FRACTION:.0%} of the automatic samples; value: the least fraction")
    if not _has(signals, "pad_contact_force"):
        out.append(_fail(name, limit, desc, "robot/pad_contact_force not logged"))
    else:
        force = _sig(signals, "pad_contact_force")
        fractions = [float(np.mean(force[idx] > PAD_CONTACT_MIN_FORCE))
                     for _, idx in completed_dwell_windows(signals, mode, dwell)]
        if not fractions:
            out.append(_fail(name, limit, desc, "no completed automatic dwell"))
        else:
            v = min(fractions)
            out.append(Check(name, v, limit, bool(v >= PAD_CONTACT_FRACTION),
                             desc + f" ({len(fractions)} dwells)"))
    name = "rigid_parts_never_touch"
    limit = "== 0 samples"
    desc = ("the rigid tool parts (backing cup, housing, sensor) never touch the door "
            "(robot/rigid_contact, the plant's contacts; never_collides checks the rigid tip's "
            "true distance); value: samples with rigid contact")
    if not _has(signals, "rigid_contact"):
        out.append(_fail(name, limit, desc, "robot/rigid_contact not logged"))
    else:
        n_touch = int(np.count_nonzero(_sig(signals, "rigid_contact") > 0.5))
        out.append(Check(name, float(n_touch), limit, n_touch == 0, desc))
    return out


def completed_dwell_windows(signals: dict[str, np.ndarray], mode: np.ndarray, dwell: float
                            ) -> list[tuple[int, np.ndarray]]:
    """[(point, sample indices)] of every stage 3 completed by the cycle (stage 4 follows): its
    automatic samples in the last half dwell_time, where the tool should be at its point."""
    t = _sig(signals, "time")
    seq = stage_sequence(signals)
    out = []
    for (p0, s0, a, b), nxt in zip(seq[:-1], seq[1:]):
        if s0 != 3 or nxt[1] != 4:
            continue
        idx = np.arange(a, b)
        idx = idx[(t[idx] >= t[b] - 0.5 * dwell) & ~mode[idx]]
        if idx.size:
            out.append((p0, idx))
    return out


def manual_auto_checks(signals: dict[str, np.ndarray], cfg: Any,
                       relocation_time: float | None = None,
                       settle_time: float = RELOCATION_SETTLE) -> list[Check]:
    """Checks of the manual/automatic experiment (000 §5.3, Fig. 15); see SANDING.md."""
    out: list[Check] = []
    t = _sig(signals, "time")
    dt = np.diff(t, append=t[-1] + (t[-1] - t[-2] if len(t) > 1 else cfg.T_s))
    mode = _sig(signals, "mode") > 0.5
    points = np.asarray(cfg.automatic.points, dtype=float).reshape(-1, 3)
    N = points.shape[0]
    dwell = float(cfg.automatic.dwell_time)

    # 1. both modes occur.
    switches = int(np.count_nonzero(np.diff(mode.astype(int))))
    both = bool(mode.any() and (~mode).any())
    out.append(Check("modes_both_occur", float(switches), ">= 2 switches, both modes",
                     both and switches >= 2,
                     "manual (|F| >= F_th) and automatic operation both occur, with at least "
                     "one interruption and one return"))

    # 2. stages in order, cyclically over the points.
    seq = stage_sequence(signals)
    bad = 0
    for (p0, s0, _, _), (p1, s1, _, _) in zip(seq[:-1], seq[1:]):
        if (p1, s1) != _succ((p0, s0), N):
            bad += 1
    out.append(Check("auto_stage_order", float(bad), "== 0 out-of-order changes",
                     bad == 0 and len(seq) >= 4,
                     "the cycle state only ever moves to the next stage (1→2→3→4, then stage 1 "
                     "of the next point, cyclically; §3.4.2), through at least four stages"))

    # 3. every point treated with the four stages in order (stage 3 dwelled in automatic).
    auto_time = np.where(~mode, dt, 0.0)
    treated: set[int] = set()
    for k in range(len(seq) - 3):
        quad = seq[k:k + 4]
        p = quad[0][0]
        if [q[:2] for q in quad] != [(p, 1), (p, 2), (p, 3), (p, 4)]:
            continue
        a, b = quad[2][2], quad[2][3]
        if float(np.sum(auto_time[a:b])) >= DWELL_FRACTION * dwell:
            treated.add(p)
    out.append(Check("auto_points_treated", float(len(treated)), f"== {N} points",
                     len(treated) == N,
                     "each configured point goes through stages 1, 2, 3, 4 in order, with "
                     f"at least {DWELL_FRACTION:g} dwell_time of automatic dwell in stage 3"))

    # 4. after each interruption the cycle resumes the stage it was in.
    pt = np.round(_sig(signals, "auto_point")).astype(int)
    st = np.round(_sig(signals, "auto_stage")).astype(int)
    interruptions = 0
    violations = 0
    for a, b in _runs(mode.astype(int)):
        if not mode[a] or a == 0 or b >= len(mode):
            continue  # not a manual run framed by automatic samples
        interruptions += 1
        before = (int(pt[a - 1]), int(st[a - 1]))
        held = {(int(pt[k]), int(st[k])) for k in range(a, b)}
        after = (int(pt[b]), int(st[b]))
        if len(held) != 1 or after not in held or after not in (before, _succ(before, N)):
            violations += 1
    out.append(Check("auto_resumes_stage", float(violations), "== 0 (and >= 1 interruption)",
                     interruptions >= 1 and violations == 0,
                     f"over {interruptions} manual interruption(s), the cycle holds its "
                     "(point, stage) while manual and resumes it when automatic returns"))

    # 5. never collides; stays inside the boundary.
    d_phys = _distance_signal(signals)
    v = float(np.min(d_phys))
    out.append(Check("never_collides", v, "> 0 m", bool(v > 0.0),
                     "the tool-surface distance stays positive in both modes"))
    out.append(_sigma_check("stays_inside_boundary", signals, cfg,
                            "σ_b of the tool stays <= T_s u1+ in both modes"))
    out.append(_outside_check("outside_region_max", signals, cfg))

    # 6. the automatic points are reached (also on the moved panel after the relocation).
    eps_d = float(cfg.level1.eps_d)
    tol = eps_d + _band(cfg) + REACH_EXTRA_TOL
    p_WO, R_WO = workpiece_pose_at(signals, t)
    tool = _sig(signals, "tool_p_W")
    dwell_runs = []
    for p0, idx in completed_dwell_windows(signals, mode, dwell):
        P_W = p_WO[idx] + np.einsum("nij,j->ni", R_WO[idx], points[p0])
        dist = float(np.max(np.linalg.norm(tool[idx] - P_W, axis=1)))
        dwell_runs.append((float(t[idx[0]]), dist))
    desc = ("over the last half dwell_time of every completed stage 3 the tool is at its surface "
            "point "
            "(on the true, possibly moved, panel) within ε_d + T_s u1+ + "
            f"{REACH_EXTRA_TOL * 1e3:g} mm")
    limit = f"<= {tol:.4g} m"
    if not dwell_runs:
        out.append(_fail("auto_points_reached", limit, desc, "no automatic dwell"))
    else:
        v = max(dd for _, dd in dwell_runs)
        out.append(Check("auto_points_reached", v, limit, bool(v <= tol), desc))
    if relocation_time is not None:
        desc_r = ("after the relocation, the automatic cycle reaches its points on the moved "
                  "panel (at least one dwell, all within tolerance)")
        late = [dd for t0, dd in dwell_runs if t0 >= relocation_time + settle_time]
        if not late:
            out.append(_fail("auto_points_reached_after_relocation", limit, desc_r,
                             "no automatic dwell after the relocation"))
        else:
            v = max(late)
            out.append(Check("auto_points_reached_after_relocation", v, limit, bool(v <= tol),
                             desc_r))
    out += _pad_contact_checks(signals, cfg, mode)
    return out


__all__: Sequence[str] = ("approach_checks", "boundary_checks", "manual_auto_checks",
                          "active_intervals", "rpy_to_rotation", "sigma_true", "stage_sequence",
                          "approach_phi_from_signals", "workpiece_pose_at", "outside_region", "OUTSIDE_MAX")


# --------------------------------------------------------------------------------------------
# free guidance (`hrc-drake run NAME --meshcat --interactive`): what holds whatever a person does

def free_guidance_checks(signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
    """The constraints of 000 §3.2 that hold whatever the operator does (an interactive run):
    the tool never reaches the surface (d > 0, Level 1's approach, Eqs 10-11), σ_b within the
    one-tick band T_s u1+ and at most OUTSIDE_MAX outside the region (Level 1's boundary, Eq 13),
    both with the limits of the scripted experiments, fixed before the run."""
    v = float(np.min(_distance_signal(signals)))
    return [Check("free_distance_positive", v, "> 0 m", bool(v > 0.0),
                  "the tool-surface distance stays positive whatever the operator does"),
            _sigma_check("free_sigma_max", signals, cfg,
                         "σ_b of the tool stays <= T_s u1+ whatever the operator does"),
            _outside_check("free_outside_region", signals, cfg)]
