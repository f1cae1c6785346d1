"""Level 3 of the Workpiece Robot (WR): teleoperation of the workpiece pose.

003_add137451ab957de.txt §4.5.3, Eq 43, Table 1 lines 2, 5-6, 14-15 and 30-31:

    p_ref = GetUserReferenceWR()                                               (line 2)
    ṗ_ref = (p_ref − p_ref,prev)/T_s,   p̈_ref = (ṗ_ref − ṗ_ref,prev)/T_s          (lines 5-6)
    e = p_ref − p,   ė = ṗ_ref − ṗ,   ṗ = J q̇                                   (Eq 43)
    J q̈_c = p̈_ref + K_v ė + K_p e + sign(ė + (K_p/K_v) e) u⁺          (Eq 43, lines 14-15)
    p_ref,prev = p_ref,   ṗ_ref,prev = ṗ_ref                                      (lines 30-31)

the hybrid law of 000 Eq 23 (`hrc_drake.control.smc.teleoperation_rhs`), 6 rows on
p = [x y z α β γ] (the Kinematics' pose, angles R_WT = R_WN Rx(α) Ry(β) Rz(γ); 003 §6.2:
K_v = K_w3,v = 1.5 1/s, K_p = K_w3,p = 1.0 1/s², u⁺ = u_w3⁺ = 0.001). Angle errors and
differences are wrapped to (−π, π].

Reference safety (project rule; not in 003). The reference comes from a human-operated device,
so the level follows a guarded copy of it, p_ref,used, kept in the discrete state:
- a non-finite reference (any component) is not followed: p_ref,used stays at the last good one
  (ṗ_ref = p̈_ref = 0 on that tick, and the differences restart from the held value);
  without any good reference yet the level outputs the holding equation (hrc_drake/levels/
  hold.py) instead;
- a reference that jumps is rate-limited: p_ref,used moves towards the commanded one by at most
  max_ref_speed·T_s per tick in position (Euclidean norm of the step, m) and max_ref_rate·T_s in
  the angles (norm of the wrapped (α, β, γ) step, rad), along the straight line to it; within
  those bounds it equals the command exactly. The first reference is limited from the current
  pose p, so a device that does not start on the robot's pose is joined at the bounded rate.
The differences of lines 5-6 are taken on p_ref,used; a ramp of the limiter therefore starts and
ends with one tick of p̈_ref of at most max_ref_speed/T_s (max_ref_rate/T_s), the acceleration
feedforward of the bounded velocity step. "ref_limited" is 1 on the ticks where the limiter or
the non-finite guard acted.

Start-up and restarts of the differences (as the sanding levels): the first sample gives
ṗ_ref = p̈_ref = 0, the second ṗ_ref by difference and p̈_ref = 0; the history restarts after every
hold (invalid or non-finite Kinematics), which also restarts the switching memory. p_ref,used
is kept through a hold (the limiter continues from it).

Switching (001_920554ab7f6b80e6.txt §7.4): sign by default (Eq 43 exactly); any two-sided
hrc_drake.control.switching.Switching replaces sign(ė + (K_p/K_v) e), its memory (if any)
appended to the discrete state.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.smc import teleoperation_rhs
from hrc_drake.control.switching import Switching, require_two_sided
from hrc_drake.levels.base import LevelResult, PriorityLevel, backward_differences, wrap_angle
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

_ANGULAR = np.array([False, False, False, True, True, True])
# Discrete state layout.
_P_USED = slice(0, 6)      # p_ref,used of the last tick: the limiter's state and p_ref,prev
_PD_PREV = slice(6, 12)    # ṗ_ref,prev
_COUNT, _HAS_REF = 12, 13  # samples in the difference history (0-2); 1 once a good reference
_SW = 14                   # switching memory from here on (none for sign)


def rate_limit_pose(start: np.ndarray, command: np.ndarray, max_step: float,
                    max_angle_step: float) -> tuple[np.ndarray, bool]:
    """(pose moved from `start` towards `command`, limited?) with at most `max_step` (m, norm of
    the position step) and `max_angle_step` (rad, norm of the wrapped angle step); a part within
    its bound is `command`'s exactly."""
    out = np.array(command, dtype=float)
    limited = False
    d = out[:3] - start[:3]
    nd = float(np.linalg.norm(d))
    if nd > max_step:
        out[:3] = start[:3] + d * (max_step / nd)
        limited = True
    a = wrap_angle(out[3:] - start[3:])
    na = float(np.linalg.norm(a))
    if na > max_angle_step:
        out[3:] = wrap_angle(start[3:] + a * (max_angle_step / na))
        limited = True
    return out, limited


def _gain6(G: ArrayLike, name: str) -> np.ndarray:
    try:
        g = np.broadcast_to(np.asarray(G, dtype=float), (6,)).copy()
    except ValueError as exc:
        raise ValueError(f"{name} must be a scalar or 6 values, got {G!r}") from exc
    if not np.all(np.isfinite(g) & (g > 0.0)):
        raise ValueError(f"{name} must be > 0, got {G!r}")
    return g


class PoseTeleoperationLevel(PriorityLevel):
    """WR Level 3 (003 Eq 43, Table 1 lines 2, 5-6, 14-15, 30-31): hybrid PD + SMC tracking of
    the teleoperated pose reference, with the reference guard of the module docstring.

    Inputs:  "kinematics" (abstract Kinematics), "p_ref" (6: [x y z α β γ], m and rad).
    Outputs: "task" (abstract TaskEquation, A = J (6, n), b (6,)), "p_ref_used" (6: the guarded
             reference followed this tick; NaN before the first good one), "e" (6: p_ref,used − p,
             angles wrapped; NaN where not computable), "ref_limited" (1), "hold" (1).
    Discrete state (period T_s): [p_ref,used (6), ṗ_ref,prev (6), count, has_ref, switching
    memory (switching.state_size(6); none for sign)].

    Args:
        n: joints. T_s: controller period (s; 003 §6.2: 0.005).
        K_v (1/s), K_p (1/s²): K_w3,v, K_w3,p, scalars or (6,). u_plus: u_w3⁺ (m/s², rad/s²).
        max_ref_speed (m/s), max_ref_rate (rad/s): the reference rate limits (> 0; inf: none).
        switching: the two-sided switching of Eq 43 (default sign).
        hold_gain: K_hold of the holding equation (1/s).
    """

    def __init__(self, n: int, T_s: float, K_v: ArrayLike, K_p: ArrayLike, u_plus: float,
                 max_ref_speed: float = 0.5, max_ref_rate: float = 1.0,
                 switching: Switching | None = None,
                 hold_gain: float = DEFAULT_HOLD_GAIN) -> None:
        self._sw = require_two_sided(switching, "PoseTeleoperationLevel")
        self._sw0 = self._sw.initial_state(6)
        super().__init__(n, "pose_teleoperation", hold_gain, T_s,
                         x0=np.concatenate([np.zeros(_SW), self._sw0]))
        self._K_v = _gain6(K_v, "K_v")
        self._K_p = _gain6(K_p, "K_p")
        for name, val in (("u_plus", u_plus), ("max_ref_speed", max_ref_speed),
                          ("max_ref_rate", max_ref_rate)):
            if not (val > 0.0):          # also rejects NaN; inf disables a limit
                raise ValueError(f"{name} must be > 0, got {val!r}")
        if not np.isfinite(u_plus):
            raise ValueError(f"u_plus must be finite, got {u_plus!r}")
        self._u = float(u_plus)
        self._max_step = float(max_ref_speed) * self.T_s
        self._max_angle_step = float(max_ref_rate) * self.T_s
        self._p_ref = self.declare_input("p_ref", 6)
        self.declare_outputs(("p_ref_used", 6), ("e", 6), ("ref_limited", 1))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        command = np.asarray(self._p_ref.Eval(context), dtype=float)
        x = self.state(context)
        has_ref = x[_HAS_REF] > 0.5
        ref_ok = all_finite(command)
        if not (kinematics_usable(kin) and (ref_ok or has_ref)):
            return self._holding(kin, x, has_ref, ref_ok)
        p = np.asarray(kin.p, dtype=float)
        count = int(round(x[_COUNT]))
        if ref_ok:
            p_used, limited = rate_limit_pose(x[_P_USED] if has_ref else p, command,
                                              self._max_step, self._max_angle_step)
            # Table 1 lines 5-6 on the guarded reference.
            pd_ref, pdd_ref = backward_differences(p_used, x[_P_USED], x[_PD_PREV], count,
                                                   self.T_s, angular=_ANGULAR)
            count_next = min(count + 1, 2)
        else:
            # Non-finite reference: the last good one is held (module docstring).
            p_used, limited = x[_P_USED].copy(), True
            pd_ref = pdd_ref = np.zeros(6)
            count_next = 1
        e = p_used - p
        e[3:] = wrap_angle(e[3:])
        ed = pd_ref - np.asarray(kin.pd, dtype=float)
        switch, sw_next = self._sw.tick(ed + (self._K_p / self._K_v) * e, x[_SW:], self.T_s)
        b = teleoperation_rhs(pdd_ref, e, ed, self._K_p, self._K_v, self._u, switch)  # line 15
        task = TaskEquation(A=np.array(kin.J, dtype=float, copy=True), b=b,     # line 14
                            name=self.task_name,
                            diagnostics={"ref_limited": float(limited), "hold": 0.0})
        nxt = np.concatenate([p_used, pd_ref, [count_next, 1.0], sw_next])   # lines 30-31
        return LevelResult(task, 0.0, {"p_ref_used": p_used, "e": e,
                                       "ref_limited": [float(limited)]}, nxt)

    def _holding(self, kin: Kinematics, x: np.ndarray, has_ref: bool,
                 ref_ok: bool) -> LevelResult:
        """Holding equation; p_ref,used kept, the differences and the switching restart."""
        nxt = x.copy()
        nxt[_COUNT] = 0.0
        nxt[_SW:] = self._sw0
        p_used = x[_P_USED].copy() if has_ref else np.full(6, np.nan)
        p = np.asarray(kin.p, dtype=float)
        e = np.full(6, np.nan)
        if has_ref and p.shape == (6,) and all_finite(p):
            e = p_used - p
            e[3:] = wrap_angle(e[3:])
        return self.hold_result(kin, nxt, p_ref_used=p_used, e=e,
                                ref_limited=[0.0 if ref_ok else 1.0])
