"""Checks, metrics and notes of the sanding cell's camera network from the logged signals only
(vision.mode = "cameras"): the workpiece pose the controller used against the truth, the cameras'
believed poses after the calibration, and a camera bumped during the run.

000 §5.1: with three Kinects "the maximum workpiece position error ... is around 1 mm"; the limits
are that 1 mm and, for the rotation, 0.5° (chosen: what the tool's normal tolerates, far above
the 0.06-0.2° measured). A camera bumped on its mount (camera fault kind "bump") must be
re-estimated by the online refinement so that, BUMP_RECOVERY_TIME after the bump, the estimate
and the bumped camera's belief are within 1 mm again; the estimate is not held to 1 mm inside
that window (it is reported). Signals: group "workpiece" pose_error, est_valid (at T_s); group
"vision" extrinsic_error_at_workpiece, camera_status (one row per camera frame).
"""

from __future__ import annotations

import math

import numpy as np

from hrc_drake.experiments.base import Check
from hrc_drake.vision.extrinsic_refinement import CAMERA_DROPPED, CAMERA_RECALIBRATING, STATUS_NAMES

#: 000 §5.1: maximum workpiece position error "around 1 mm".
POSE_ERROR_MAX = 1.0e-3
#: Largest rotation error of the estimate the controller uses (rad; chosen).
POSE_ROTATION_MAX = math.radians(0.5)
#: A bumped camera must be back within POSE_ERROR_MAX this long after the bump (s; the issue's 5 s).
BUMP_RECOVERY_TIME = 5.0


def _bumps(cfg) -> list[tuple[str, float]]:
    """(camera name or "all", t) of the run's bump faults."""
    return [(f.camera, float(f.t_start)) for f in cfg.camera_config().faults if f.kind == "bump"]


def _camera_names(cfg) -> list[str]:
    return [c.name for c in cfg.vision.cameras.camera_list()]


def camera_checks(signals: dict[str, np.ndarray], cfg, **_) -> list[Check]:
    """pose_estimate_error / pose_estimate_rotation (usable ticks outside the bump windows),
    extrinsics_after_calibration (the cameras' beliefs at the start, calibration on), and per
    bump bump_detected_<camera> and bump_recovered_<camera>. [] without the camera network."""
    if cfg.vision.mode != "cameras" or "workpiece/pose_error" not in signals:
        return []
    out: list[Check] = []
    tw = signals["workpiece/time"]
    usable = signals["workpiece/est_valid"] > 0.5
    window = np.zeros(len(tw), bool)
    for _, tb in _bumps(cfg):
        window |= (tw >= tb) & (tw < tb + BUMP_RECOVERY_TIME)
    sel = usable & ~window
    e = signals["workpiece/pose_error"][sel]
    pos = float(np.max(e[:, 0])) if len(e) else float("nan")
    rot = float(np.max(e[:, 1])) if len(e) else float("nan")
    scope = "usable ticks" + (f" outside the {BUMP_RECOVERY_TIME:g} s after each bump" if window.any() else "")
    out.append(Check("pose_estimate_error", pos, f"<= {POSE_ERROR_MAX} m", bool(len(e)) and pos <= POSE_ERROR_MAX,
                     f"max position error of the workpiece pose the controller used ({scope}; 000 §5.1: "
                     f"about 1 mm)"))
    out.append(Check("pose_estimate_rotation", rot, f"<= {POSE_ROTATION_MAX:.6f} rad",
                     bool(len(e)) and rot <= POSE_ROTATION_MAX, f"max rotation error of that pose ({scope})"))
    if "vision/extrinsic_error_at_workpiece" not in signals:
        return out
    tv = signals["vision/time"]
    err = signals["vision/extrinsic_error_at_workpiece"]
    status = signals["vision/camera_status"]
    names = _camera_names(cfg)
    if cfg.vision.cameras.calibration.mode != "none" and len(tv):
        first = float(np.max(err[0]))
        out.append(Check("extrinsics_after_calibration", first, f"<= {POSE_ERROR_MAX} m", first <= POSE_ERROR_MAX,
                         "largest misplacement of the workpiece origin by a camera's believed pose at the start "
                         f"(calibration.mode = {cfg.vision.cameras.calibration.mode})"))
    for cam, tb in _bumps(cfg):
        for k, name in enumerate(names):
            if cam not in ("all", name):
                continue
            after = tv >= tb - 1e-9
            flagged = after & (status[:, k] >= CAMERA_RECALIBRATING)
            delay = float(tv[np.argmax(flagged)] - tb) if flagged.any() else float("inf")
            out.append(Check(f"bump_detected_{name}", delay, f"<= {BUMP_RECOVERY_TIME} s after the bump",
                             delay <= BUMP_RECOVERY_TIME,
                             f"{name} bumped at t = {tb:g} s is taken out of the estimate and re-estimated"))
            late = tv >= tb + BUMP_RECOVERY_TIME
            worst = float(np.max(err[late, k])) if late.any() else float("nan")
            out.append(Check(f"bump_recovered_{name}", worst, f"<= {POSE_ERROR_MAX} m", bool(late.any())
                             and worst <= POSE_ERROR_MAX and not np.any(status[late, k] == CAMERA_DROPPED),
                             f"{name}'s believed pose misplaces the workpiece by at most this from "
                             f"{BUMP_RECOVERY_TIME:g} s after the bump to the end (not dropped)"
                             + ("" if late.any() else "; the run ended before")))
    return out


def camera_metrics(signals: dict[str, np.ndarray], cfg) -> dict[str, float]:
    """The cameras' believed-pose errors at the start (after the calibration: per camera the
    position, rotation and misplacement of the workpiece) and the end (mm at the workpiece), the
    pose error inside the bump windows, and the status changes."""
    m: dict[str, float] = {}
    if "vision/extrinsic_error_at_workpiece" not in signals or not len(signals["vision/time"]):
        return m
    err = signals["vision/extrinsic_error_at_workpiece"]
    m["extrinsic_error_start_max_mm"] = float(1e3 * np.max(err[0]))
    m["extrinsic_error_end_max_mm"] = float(1e3 * np.max(err[-1]))
    m["extrinsic_error_rot_start_max_deg"] = float(np.degrees(np.max(signals["vision/extrinsic_error_rot"][0])))
    pos, rot = signals["vision/extrinsic_error"], signals["vision/extrinsic_error_rot"]
    for k, name in enumerate(_camera_names(cfg)[:err.shape[1]]):     # believed minus true, per camera
        m[f"extrinsic_error_start_{name}_mm"] = float(1e3 * pos[0, k])
        m[f"extrinsic_error_start_{name}_deg"] = float(np.degrees(rot[0, k]))
        m[f"extrinsic_error_start_{name}_at_workpiece_mm"] = float(1e3 * err[0, k])
    status = signals["vision/camera_status"]
    m["cameras_dropped"] = float(np.sum(status[-1] == CAMERA_DROPPED))
    m["camera_status_changes"] = float(np.sum(np.diff(status, axis=0) != 0))
    tw = signals["workpiece/time"]
    usable = signals["workpiece/est_valid"] > 0.5
    for _, tb in _bumps(cfg):
        w = usable & (tw >= tb) & (tw < tb + BUMP_RECOVERY_TIME)
        if w.any():
            m["pose_error_in_bump_window_max_mm"] = max(m.get("pose_error_in_bump_window_max_mm", 0.0),
                                                        float(1e3 * np.max(signals["workpiece/pose_error"][w, 0])))
    return m


def camera_notes(signals: dict[str, np.ndarray], cfg) -> list[str]:
    """One note per camera status change (bumped, trusted again, dropped)."""
    if "vision/camera_status" not in signals:
        return []
    tv, status = signals["vision/time"], signals["vision/camera_status"]
    names = _camera_names(cfg)
    notes = []
    for k, name in enumerate(names[:status.shape[1]]):
        ch = np.flatnonzero(np.diff(status[:, k]) != 0) + 1
        for i in ch:
            s = int(round(status[i, k]))
            notes.append(f"camera {name}: {STATUS_NAMES.get(s, s)} at t = {tv[i]:.2f} s"
                         + (" (its pose is no longer trusted: out of the estimate until re-estimated)"
                            if s == CAMERA_RECALIBRATING else "")
                         + (" (dropped for the rest of the run)" if s == CAMERA_DROPPED else ""))
    return notes
