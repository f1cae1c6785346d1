"""Level 3 of the surface treatment robot (STR): teleoperation of the tool on the board.

003_add137451ab957de.txt §4.6.3, Eqs 58-61, Table 2 lines 2-4, 7, 9-11, 19-20, 33-35:

    J_sb q̈_c = p̈_sb,ref + K_s3,v ė_sb + K_s3,p e_sb + sign(ė_sb + (K_s3,p/K_s3,v) e_sb) u_s3⁺
                                                                        (Eq 58, lines 19-20)
    J_sb = [I₂ 0] R_BW J_v                                              (Eq 59, line 19)
    e_sb = p_sb,ref − p_sb,   ė_sb = ṗ_sb,ref − ṗ_sb                   (Eqs 60-61)
    p_sb = [I₂ 0] R_BW (p_WT − p_WB)                                    (Eq 46, line 7)
    ṗ_sb = (p_sb − p_sb,prev)/T_s                                       (line 9)
    ṗ_sb,ref = (p_sb,ref − p_sb,ref,prev)/T_s,
    p̈_sb,ref = (ṗ_sb,ref − ṗ_sb,ref,prev)/T_s                          (lines 10-11)

The law is hrc_drake.control.smc.teleoperation_rhs (= hybrid_tracking_rhs, the form of 000 Eq 23):
the switching term replaces −J̇_sb q̇. B is the boundary frame on the board held by the workpiece
robot (input "X_WB", Table 2 lines 3-4; see hrc_drake/levels/surface_boundary.py); p_ref is the
operator's 2-D reference in B (Table 2 line 2, GetUserReferenceSTR), m. J_v = Kinematics.J[:3].

Readings chosen:
- Line 10 of the printed Table 2 writes p̄_sb,ref on its left-hand side; it is the derivative
  ṗ_sb,ref (its right-hand side and line 11 say so). Lines 34-35 repeat one assignment; both
  histories, p_sb,ref,prev and ṗ_sb,ref,prev, are kept.
- ṗ_sb is the backward difference of line 9, not J_sb q̇: the board moves (§4.6.3). Without a
  previous valid p_sb (start, after a hold) ṗ_sb = 0; without previous references ṗ_sb,ref and
  p̈_sb,ref are 0 (hrc_drake/levels/base.py backward_differences): a restart never becomes a
  derivative spike.
- Reference safety (project rule; not in 003): a non-finite p_ref is not followed, the last
  good (used) reference is kept instead; with none yet the level holds. A finite p_ref that
  moves more than max_ref_speed·T_s from the last used reference in one tick is rate-limited:
  the used reference moves towards it by max_ref_speed·T_s (Euclidean norm, direction kept).
  The first good reference is used as it is (there is nothing to limit it against). The
  differences of lines 10-11 are taken of the used reference; on a tick where it is kept
  because p_ref is non-finite, ṗ_sb,ref = p̈_sb,ref = 0 and the history restarts from the kept
  value (so the stop is not differenced into a deceleration spike). "ref_limited" is 1 when the used
  reference is not this tick's p_ref (rate-limited or kept because p_ref is non-finite).
- Hold (hrc_drake/levels/hold.py, flagged on "hold") while the Kinematics is unusable, X_WB is
  non-finite or there is no good reference yet. The p_sb history and the switching memory
  restart; the reference (which does not depend on the robot) keeps being limited and
  differenced.

Switching (001_920554ab7f6b80e6.txt §7.4): sign by default (Eq 58 exactly); any two-sided
hrc_drake.control.switching.Switching replaces sign(ė_sb + (K_s3,p/K_s3,v) e_sb), its memory (if
any) appended to the discrete state.

Units: p (m), T_s (s), K_s3,v (1/s), K_s3,p (1/s²), u_s3⁺ (m/s²), max_ref_speed (m/s).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context

from hrc_drake.control.smc import teleoperation_rhs
from hrc_drake.control.superellipse import boundary_plane_jacobian, boundary_plane_position
from hrc_drake.control.switching import Switching, require_two_sided
from hrc_drake.levels.base import LevelResult, PriorityLevel, backward_differences
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

# Discrete state layout.
_P_SB_PREV = slice(0, 2)
_SB_COUNT = 2
_REF_PREV = slice(3, 5)
_REF_D_PREV = slice(5, 7)
_REF_COUNT = 7
_HAS_REF = 8
_SW = 9             # switching memory from here on (none for sign)


def _gain2(G: ArrayLike, name: str, positive: bool) -> np.ndarray:
    g = np.broadcast_to(np.asarray(G, dtype=float), (2,)).copy()
    if not np.all(np.isfinite(g)) or not np.all(g > 0.0 if positive else g >= 0.0):
        raise ValueError(f"{name} must be finite and {'> 0' if positive else '>= 0'}, got {G!r}")
    return g


def rate_limited_reference(p_ref: np.ndarray, p_used_prev: np.ndarray | None,
                           max_step: float) -> tuple[np.ndarray, bool]:
    """(used reference, limited?) for a finite p_ref: p_ref itself when it is within max_step
    (m) of the last used reference (or there is none), else the last used one moved by max_step
    towards p_ref (module docstring; project rule, not in 003)."""
    if p_used_prev is None:
        return p_ref.copy(), False
    step = p_ref - p_used_prev
    dist = float(np.linalg.norm(step))
    if dist <= max_step:
        return p_ref.copy(), False
    return p_used_prev + step * (max_step / dist), True


class SurfaceTeleoperationLevel(PriorityLevel):
    """STR Level 3 (003 Eqs 58-61, Table 2 lines 9-11, 19-20, 33-35): hybrid tracking of the
    operator's reference for the tool position in the board frame (module docstring).

    Inputs:  "kinematics" (abstract Kinematics), "X_WB" (abstract RigidTransform, the boundary
             frame on the board), "p_ref" (2, m: the operator's reference in B).
    Outputs: "task" (abstract TaskEquation, A = J_sb (2, n), b (2,)), "p_sb" (2, m),
             "p_ref_used" (2, m: the reference followed, after the reference safety),
             "e" (2, m: e_sb = p_ref_used − p_sb), "ref_limited" (1), "hold" (1). While holding:
             p_sb and e from the finite inputs (else NaN).
    Discrete state (period T_s): [p_sb,prev (2), p_sb count (0..1), p_sb,ref,prev (2: the used
    reference), ṗ_sb,ref,prev (2), reference count (0..2), has reference (0/1), switching
    memory (switching.state_size(2); none for sign)].

    Args: n joints; T_s (s); K_v = K_s3,v (1/s, > 0), K_p = K_s3,p (1/s², ≥ 0), scalars or (2,);
    u_plus = u_s3⁺ (m/s², ≥ 0); max_ref_speed (m/s, > 0; inf disables the limit); switching:
    two-sided Switching (make_switching(config)), default sign; hold_gain (1/s).
    """

    def __init__(self, n: int, T_s: float, K_v: ArrayLike, K_p: ArrayLike, u_plus: float,
                 max_ref_speed: float = 0.3, switching: Switching | None = None,
                 hold_gain: float = DEFAULT_HOLD_GAIN) -> None:
        self.K_v = _gain2(K_v, "K_v", positive=True)
        self.K_p = _gain2(K_p, "K_p", positive=False)
        if not (np.isfinite(u_plus) and u_plus >= 0.0):
            raise ValueError(f"u_plus must be finite and >= 0, got {u_plus!r}")
        if not (max_ref_speed > 0.0):     # NaN fails too; inf: no limit
            raise ValueError(f"max_ref_speed must be > 0, got {max_ref_speed!r}")
        self._sw = require_two_sided(switching, "SurfaceTeleoperationLevel")
        self._sw0 = self._sw.initial_state(2)
        self._x0 = np.concatenate([np.zeros(_SW), self._sw0])
        super().__init__(n, "surface_teleoperation", hold_gain, T_s, self._x0)
        self.u_plus = float(u_plus)
        self.max_ref_speed = float(max_ref_speed)
        self._X_WB = self.declare_input("X_WB", RigidTransform())
        self._p_ref = self.declare_input("p_ref", 2)
        self.declare_outputs(("p_sb", 2), ("p_ref_used", 2), ("e", 2), ("ref_limited", 1))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        X_WB: RigidTransform = self._X_WB.Eval(context)
        p_ref_in = np.asarray(self._p_ref.Eval(context), dtype=float)
        x = self.state(context)
        x_next = x.copy()

        # Reference safety (project rule), then lines 10-11 on the used reference.
        has_ref = x[_HAS_REF] > 0.5
        ref_count = int(round(x[_REF_COUNT]))
        if all_finite(p_ref_in):
            p_used, limited = rate_limited_reference(
                p_ref_in, x[_REF_PREV] if has_ref else None, self.max_ref_speed * self.T_s)
            pd_ref, pdd_ref = backward_differences(p_used, x[_REF_PREV], x[_REF_D_PREV],
                                                   ref_count if has_ref else 0, self.T_s)
            x_next[_REF_PREV] = p_used                          # lines 34-35
            x_next[_REF_D_PREV] = pd_ref
            x_next[_REF_COUNT] = min((ref_count if has_ref else 0) + 1, 2)
            x_next[_HAS_REF] = 1.0
            has_ref = True
        elif has_ref:   # kept at rest: a restart of the differences, not a deceleration spike
            p_used, limited = x[_REF_PREV].copy(), True
            pd_ref = pdd_ref = np.zeros(2)
            x_next[_REF_D_PREV] = 0.0
            x_next[_REF_COUNT] = 1.0
        else:
            p_used, limited = np.full(2, np.nan), True
        limited_v = np.array([1.0 if limited else 0.0])

        pose_ok = all_finite(X_WB.GetAsMatrix4())
        R_BW = X_WB.rotation().matrix().T
        p_WB = np.asarray(X_WB.translation(), dtype=float)
        if not (pose_ok and kinematics_usable(kin) and has_ref):
            p_sb = (boundary_plane_position(kin.p_WT, p_WB, R_BW)
                    if pose_ok and all_finite(kin.p_WT) else np.full(2, np.nan))
            x_next[_SB_COUNT] = 0.0
            x_next[_SW:] = self._sw0
            return self.hold_result(kin, x_next, p_sb=p_sb, p_ref_used=p_used, e=p_used - p_sb,
                                    ref_limited=limited_v)

        p_sb = boundary_plane_position(kin.p_WT, p_WB, R_BW)   # line 7, Eq 46
        sb_count = int(round(x[_SB_COUNT]))
        pd_sb = (p_sb - x[_P_SB_PREV]) / self.T_s if sb_count >= 1 else np.zeros(2)   # line 9
        e = p_used - p_sb                                       # Eq 60
        ed = pd_ref - pd_sb                                     # Eq 61
        A = boundary_plane_jacobian(np.asarray(kin.J, dtype=float)[:3], R_BW)    # Eq 59, line 19
        switch, sw_next = self._sw.tick(ed + (self.K_p / self.K_v) * e, x[_SW:], self.T_s)
        b = teleoperation_rhs(pdd_ref, e, ed, self.K_p, self.K_v, self.u_plus, switch)  # line 20
        x_next[_P_SB_PREV] = p_sb                               # line 33
        x_next[_SB_COUNT] = 1.0
        x_next[_SW:] = sw_next
        task = TaskEquation(A=A, b=b, name=self.task_name,
                            diagnostics={"ref_limited": float(limited_v[0]), "hold": 0.0})
        return LevelResult(task, 0.0, {"p_sb": p_sb, "p_ref_used": p_used, "e": e,
                                       "ref_limited": limited_v}, x_next)
