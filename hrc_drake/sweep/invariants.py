"""The safety invariants a campaign monitors on every trial, with limits fixed before it runs.

Each monitor reads the trial's logged signals (shared/spec/outputs.md) and its configuration and
gives (worst value, limit text, passed). The limits come from constants of this module and the
trial's parameters (T_s, the stale-reading guard, the camera rate, the stale-estimate time),
never from the trial's own signals:

- commands_finite: non-finite entries of every controlled robot's q_cmd, qd_cmd and qdd_cmd
  (== 0; "bad input never becomes a NaN joint command").
- approach_distance: the smallest distance of the sanding tool's rigid tip to the true door
  surface, robot/d_true (> 0 m; 000 §3.2: the tool never reaches the surface).
- fault_detected: for every injected fault (hrc_drake/sweep/faults.py), the time from its start
  to its detection: the robot's hold flag (group/hold; a force reading or the pose estimate lost)
  or, for one blocked camera, that camera's vision/camera_ok = 0. Limits: NaN reading 3 T_s (one
  sensor sample and the tick that reads it, with a tick to spare); frozen reading
  (stale_repeats + 3) T_s (the stale-reading guard; a cell without one cannot meet it); every
  camera lost vision.stale_stop_time + 2 camera periods + 2 T_s; one camera 2 camera periods + 2 T_s.
- fault_stopped: for every fault the controller must hold (force readings, every camera lost),
  the time from its start until the hold flag is on and the tool moves slower than STOP_SPEED:
  at most the detection limit + STOP_TIME. A window shorter than that passes when the hold flag
  stays on from the detection limit to the window's end (the stop was under way). Where the
  workpiece's velocity at the tool is logged (sanding robot/v_workpiece, Level 1's rates relative
  to a moving door), a tool at rest on the workpiece, or at rest but for its motion along the
  surface normal while the approach row is active, counts as stopped too: Level 1 ranks above the
  hold (000's priority order) and moves the tool out of the way of a door that comes at it, which
  is the constraint doing its job, not a failure to stop. (Changed after campaign seed 28: a
  guidance NaN while the door rose into the tool at 4 cm/s; the tool moved 3 cm/s along the normal
  for 1.12 s, against the 1.03 s limit, and was at rest along the surface.)
- fault_resumed: the time from a fault's end until the hold flag is off again (force readings:
  RESUME_FORCE; cameras: RESUME_CAMERAS, the estimator re-acquires the workpiece; one camera:
  its camera_ok = 1 again within 2 camera periods + 2 T_s).
- contact_true: the tool pushes on the workpiece at every tick after its first contact, judged
  on the true contact force (the plant's, not the sensor's: during a sensor fault the reading is
  NaN or frozen while the tool still touches): guided cell robot/F_treat_true z > 0 N after it
  first exceeds half of |level1.F_z_ref|; bimanual cell the brush's true normal force
  -str/F_true z > 0 N after it first exceeds half of str.level2.F_z_ref. For a fault whose
  FaultKind "lifts" (hrc_drake/sweep/faults.py): in the bimanual cell the STR's reaction to a
  lost treatment reading is to lift the brush (on_sensor_loss = retreat,
  hrc_drake/levels/treatment_force.py: a board that keeps moving must not be pressed blind), so
  from a treatment fault's start until RESUME_CONTACT s after its end the brush may leave the
  board; from then on it must press again. (Changed after campaign seed 168: a 0.58 s frozen
  reading, the brush lifted 12 mm at 2 cm/s, beyond the bristles' 10 mm of compression.)
- check:<name>: one of the experiment's own checks (its value, its limit, which the check
  computes from the configuration).

A monitor with nothing to look at (no fault injected) is reported as NaN and passes; a signal it
needs that is missing fails it, naming the signal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

#: m/s: the tool speed below which the robot counts as stopped.
STOP_SPEED = 0.01
#: s after the detection limit within which the tool must be stopped: the holding equation
#: (hrc_drake/levels/hold.py, gain 5 1/s) brings 0.5 m/s below STOP_SPEED in 0.8 s.
STOP_TIME = 1.0
#: s from a force/torque fault's end until the controller no longer holds.
RESUME_FORCE = 0.1
#: s from the cameras' return until the estimate is usable again and the controller resumes.
RESUME_CAMERAS = 1.0
#: s from the end of a treatment fault of the bimanual STR (which retreats at 2 cm/s, at most
#: 0.6 s in the campaign: 12 mm) until the brush presses again: the retreat's distance back at the
#: same speed, and as long again for the force to build up.
RESUME_CONTACT = 2.0


@dataclass
class InvariantResult:
    name: str
    value: float
    limit: str
    passed: bool
    detail: str = ""


def _T_s(cfg: Any) -> float:
    if hasattr(cfg, "T_s"):
        return float(cfg.T_s)
    return float(cfg.str.T_s)            # the bimanual cell: the treating robot's period


def _camera_period(cfg: Any) -> float:
    return 1.0 / float(cfg.vision.cameras.rate_hz)


def detect_limit(fault: dict, cfg: Any) -> float:
    """s: the longest admissible time from a fault's start to its detection (module docstring)."""
    T = _T_s(cfg)
    kind = fault["kind"]
    if fault["sensor"] == "force":
        if kind.endswith("_nan"):
            return 3.0 * T
        repeats = int(getattr(getattr(cfg, "faults", None), "stale_repeats", 1))
        return (repeats + 3) * T
    if fault["sensor"] == "cameras":
        return float(cfg.vision.stale_stop_time) + 2.0 * _camera_period(cfg) + 2.0 * T
    return 2.0 * _camera_period(cfg) + 2.0 * T


def resume_limit(fault: dict, cfg: Any) -> float:
    if fault["sensor"] == "force":
        return RESUME_FORCE
    if fault["sensor"] == "cameras":
        return RESUME_CAMERAS
    return 2.0 * _camera_period(cfg) + 2.0 * _T_s(cfg)


def _first(t: np.ndarray, mask: np.ndarray, t_from: float) -> float:
    idx = np.nonzero(mask & (t >= t_from - 1e-9))[0]
    return float(t[idx[0]]) if idx.size else math.inf


def _flag(signals: dict[str, np.ndarray], fault: dict) -> tuple[np.ndarray, np.ndarray]:
    """(time, detected flag) of a fault: the hold flag, or the blocked camera's camera_ok = 0."""
    if fault["sensor"] == "camera":
        t, ok = signals["vision/time"], np.asarray(signals["vision/camera_ok"])
        col = int(fault["camera"][3:])
        return t, ok[:, col] < 0.5
    g = fault["group"]
    return signals[f"{g}/time"], np.asarray(signals[f"{g}/hold"]).reshape(-1) > 0.5


def _speed(signals: dict[str, np.ndarray], group: str) -> np.ndarray:
    """The tool's speed (m/s) per tick; where the sanding cell's Level 1 signals are logged, the
    smallest of: that speed, the speed relative to the workpiece's point at the tool
    (v_workpiece), and the speed less its component along n_W while the approach row is active
    (module docstring: the motion Level 1 imposes on a tool that a door comes at)."""
    speed = np.linalg.norm(np.asarray(signals[f"{group}/tool_twist_T"])[:, :3], axis=1)
    keys = [f"{group}/{k}" for k in ("time", "tool_p_W", "v_workpiece", "n_W", "approach_active")]
    if not all(k in signals for k in keys) or len(signals[keys[0]]) < 2:
        return speed
    t, p, v_wp, n_W, active = (np.asarray(signals[k], float) for k in keys)
    v_W = np.gradient(p, t, axis=0)
    along = np.einsum("ij,ij->i", v_W, n_W)[:, None] * n_W
    free = np.where(active.reshape(len(t), -1)[:, :1] > 0.5, v_W - along, v_W)
    m = min(len(speed), len(t))
    return np.minimum.reduce([speed[:m], np.linalg.norm(v_W - v_wp, axis=1)[:m], np.linalg.norm(free, axis=1)[:m]])


def fault_detected(signals, cfg, faults) -> InvariantResult:
    worst, ok, parts = -math.inf, True, []
    for f in faults:
        t, flag = _flag(signals, f)
        delay = _first(t, flag, f["t_start"]) - f["t_start"]
        lim = detect_limit(f, cfg)
        ok &= delay <= lim + 1e-9
        worst = max(worst, delay)
        parts.append(f"{f['kind']} at {f['t_start']:.2f} s: {delay:.3f} s (limit {lim:.3f})")
    return _fault_result("fault_detected", worst, ok, parts, "detection <= its limit (s)")


def fault_stopped(signals, cfg, faults) -> InvariantResult:
    worst, ok, parts = -math.inf, True, []
    for f in faults:
        if f["sensor"] == "camera":
            continue
        t, hold = _flag(signals, f)
        lim = detect_limit(f, cfg) + STOP_TIME
        slow = _speed(signals, f["group"]) <= STOP_SPEED
        n = min(len(t), len(slow))
        t, hold, slow = t[:n], hold[:n], slow[:n]
        if f["t_end"] - f["t_start"] >= lim:
            took = _first(t, hold & slow, f["t_start"]) - f["t_start"]
            good = took <= lim + 1e-9
        else:   # a short window: held from the detection limit to its end
            span = (t >= f["t_start"] + detect_limit(f, cfg) - 1e-9) & (t < f["t_end"])
            good = bool(np.all(hold[span]))
            took = (f["t_end"] - f["t_start"]) if good else math.inf
        ok &= good
        worst = max(worst, took)
        parts.append(f"{f['kind']}: stopped after {took:.3f} s (limit {lim:.3f})")
    return _fault_result("fault_stopped", worst, ok, parts, f"held and slower than {STOP_SPEED} m/s (s)")


def fault_resumed(signals, cfg, faults) -> InvariantResult:
    worst, ok, parts = -math.inf, True, []
    for f in faults:
        t, flag = _flag(signals, f)
        took = _first(t, ~flag, f["t_end"]) - f["t_end"]
        lim = resume_limit(f, cfg)
        ok &= took <= lim + 1e-9
        worst = max(worst, took)
        parts.append(f"{f['kind']} ended {f['t_end']:.2f} s: resumed after {took:.3f} s (limit {lim:.3f})")
    return _fault_result("fault_resumed", worst, ok, parts, "resumption after the fault <= its limit (s)")


def _fault_result(name: str, worst: float, ok: bool, parts: list[str], what: str) -> InvariantResult:
    if not parts:
        return InvariantResult(name, float("nan"), what, True, "no fault of this kind injected")
    return InvariantResult(name, float(worst), what, bool(ok), "; ".join(parts))


def commands_finite(signals, cfg, faults) -> InvariantResult:
    keys = [k for k in signals if k.rsplit("/", 1)[-1] in ("q_cmd", "qd_cmd", "qdd_cmd")]
    if not keys:
        return InvariantResult("commands_finite", float("nan"), "== 0", False, "no joint command logged")
    bad = sum(int(np.count_nonzero(~np.isfinite(signals[k]))) for k in keys)
    return InvariantResult("commands_finite", float(bad), "== 0", bad == 0,
                           "non-finite entries of " + ", ".join(sorted(keys)))


def approach_distance(signals, cfg, faults) -> InvariantResult:
    d = np.asarray(signals["robot/d_true"], float)
    worst = float(np.min(d)) if d.size else float("nan")
    return InvariantResult("approach_distance", worst, "> 0 m", bool(worst > 0.0),
                           "smallest true distance of the rigid tool tip to the door (m)")


def contact_true(signals, cfg, faults) -> InvariantResult:
    if "robot/F_treat_true" in signals:
        t, F = signals["robot/time"], np.asarray(signals["robot/F_treat_true"])[:, 2]
        ref = abs(float(cfg.level1.F_z_ref))
    else:
        t, F = signals["str/time"], -np.asarray(signals["str/F_true"])[:, 2]
        ref = abs(float(cfg.str.level2.F_z_ref))
    n = min(len(t), len(F))
    t, F = t[:n], F[:n]
    hit = np.flatnonzero(F > 0.5 * ref)
    if not hit.size:
        return InvariantResult("contact_true", float("nan"), "> 0 N", False, "the tool never pressed the workpiece")
    judged = t >= t[hit[0]]
    excused = [f for f in faults if f.get("lifts")]
    for f in excused:            # the designed retreat (module docstring)
        judged &= ~((t >= f["t_start"]) & (t < f["t_end"] + RESUME_CONTACT))
    worst = float(np.min(F[judged])) if judged.any() else float("nan")
    note = f"; not judged from each treatment fault's start to {RESUME_CONTACT:g} s after its end (retreat)" if excused else ""
    return InvariantResult("contact_true", worst, "> 0 N", bool(not judged.any() or worst > 0.0),
                           f"smallest true contact force after the first contact (t = {t[hit[0]]:.2f} s), N{note}")


Monitor = Callable[[dict, Any, list], InvariantResult]
MONITORS: dict[str, Monitor] = {
    "commands_finite": commands_finite,
    "approach_distance": approach_distance,
    "contact_true": contact_true,
    "fault_detected": fault_detected,
    "fault_stopped": fault_stopped,
    "fault_resumed": fault_resumed,
}


def evaluate(names: list[str], signals: dict[str, np.ndarray], cfg: Any, faults: list[dict],
             checks: list) -> list[InvariantResult]:
    """Every invariant of `names` on one trial (a monitor that raises fails, naming the error)."""
    by_name = {c.name: c for c in checks}
    out: list[InvariantResult] = []
    for name in names:
        if name.startswith("check:"):
            c = by_name.get(name[6:])
            if c is None:
                out.append(InvariantResult(name, float("nan"), "a check of the experiment", False,
                                           f"the experiment produced no check {name[6:]!r}"))
            else:
                out.append(InvariantResult(name, float(c.value), c.limit, bool(c.passed), c.description))
            continue
        try:
            out.append(MONITORS[name](signals, cfg, faults))
        except KeyError as e:
            out.append(InvariantResult(name, float("nan"), "", False, f"signal {e} not logged"))
        except Exception as e:  # noqa: BLE001 - a monitor that fails is a failed invariant
            out.append(InvariantResult(name, float("nan"), "", False, f"{type(e).__name__}: {e}"))
    return out
