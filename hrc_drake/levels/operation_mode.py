"""Level 3 of the sanding cell: manual (admittance) or automatic (pose tracking) operation.

000_a0458bdf489b65e5.txt §3.4, Eqs 20-23, Table 1 lines 10-11, 14-15, 20-26, 37-38:

  manual, |F| ≥ F_th (Eq 22, lines 21-22):
      M_3 J_n q̈_c = F − C_3 J_n q̇ − sign(C_3 J_n q̇ − F) u_3m⁺
  automatic, otherwise (Eq 23, lines 24-25):
      J q̈_c = p̈_ref + K_d3 ė + K_p3 e + sign(ė + (K_p3/K_d3) e) u_3a⁺,
      e = p_ref − p, ė = ṗ_ref − ṗ,  ṗ_ref, p̈_ref by backward differences at T_s (lines 10-11)

J_n is the geometric Jacobian in the tool frame and F the 6-D guidance wrench [F τ] in the tool
frame, so the manual mode has six rows. Their ω_x, ω_y rows (tilt of the tool axis) span the
same row space as Level 2's M_2 J (both are invertible linear maps of the tool-axis rate), so
they only act where Level 2 leaves freedom; position and yaw are what the operator guides.

Readings chosen:
- "|F| ≥ F_th" (§3.4; Table 1 line 20 writes "F ≥ F_th"): the Euclidean norm of the 6-vector
  [F_x F_y F_z τ_x τ_y τ_z] (N and N·m mixed, as the paper's single threshold implies), with
  no hysteresis (none in the paper). mode = 1 manual, 0 automatic.
- Automatic reference p_ref = [p̄_ref, α_ref, β_ref, γ_ref]: p̄_ref from the AutomaticCycle
  ("p_ref_position"); γ_ref = the yaw at the tick the automatic mode was (re)activated (§3.4.2);
  α_ref, β_ref = Level 2's references o_ref when the optional input "o_ref" is connected
  (SurfaceOrientationLevel "o_ref"), else the current α, β (zero error, "don't care"). Level 3
  cannot fight Level 2 either way: the α, β rows of A_3 = J equal the rows of A_2 = M_2 J, so
  their projection on Level 2's null space is zero and their b components are ignored while
  Level 2 has full rank; with o_ref connected the two levels also agree where Level 2 lost rank.
- The backward-difference history of p_ref restarts (ṗ_ref = p̈_ref = 0 on the first automatic
  tick, p̈_ref = 0 on the second) each time automatic mode starts, so the jump between the manual
  reference and the automatic one never becomes a derivative spike. In manual mode p_ref
  (logged) is [p̄_ref, α_ref, β_ref, γ] with the current yaw.
- Yaw and the α, β errors are wrapped to (−π, π].
- Hold (hrc_drake/levels/hold.py) when an input used by the active mode is non-finite or the
  Kinematics is invalid. A non-finite F also forces mode = 1 (manual), so the automatic cycle
  pauses while the guidance sensor is not trustworthy.

Switching (001_920554ab7f6b80e6.txt §7.4): sign by default (Eqs 22-23 exactly); any two-sided
hrc_drake.control.switching.Switching (sat, tanh, quasi-continuous, super-twisting, twisting)
replaces sign(C_3 J_n q̇ − F) in the manual law and sign(ė + (K_p3/K_d3) e) in the automatic law
(one switching for both, six rows). Its memory (if any) is appended to the level's discrete
state; it restarts at every change of mode (the two laws have different sliding variables) and
whenever the level holds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import BasicVector, Context

from hrc_drake.control.smc import admittance_rhs, hybrid_tracking_rhs
from hrc_drake.control.switching import Switching, require_two_sided
from hrc_drake.levels.base import LevelResult, PriorityLevel, backward_differences, wrap_angle
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

MANUAL = 1.0
AUTOMATIC = 0.0
_ANGULAR = np.array([False, False, False, True, True, True])
# Discrete state layout.
_P_PREV = slice(0, 6)
_PD_PREV = slice(6, 12)
_COUNT, _GAMMA, _MODE_PREV = 12, 13, 14
_SW = 15          # switching memory from here on (none for sign)
_NO_MODE = -1.0


def _diag6(G: ArrayLike, name: str) -> np.ndarray:
    g = np.asarray(G, dtype=float)
    if g.ndim == 0:
        return np.full(6, float(g))
    if g.shape == (6,):
        return g.copy()
    if g.shape == (6, 6):
        return np.diag(g).copy()
    raise ValueError(f"{name} must be a scalar, (6,) or (6, 6) diagonal, got {g.shape}")


def mode_of_wrench(F: ArrayLike, F_th: float) -> float:
    """1 (manual) if |F| ≥ F_th or F is non-finite, else 0 (automatic); §3.4, Table 1 line 20."""
    f = np.asarray(F, dtype=float)
    if not np.all(np.isfinite(f)):
        return MANUAL
    return MANUAL if float(np.linalg.norm(f)) >= F_th else AUTOMATIC


class OperationModeLevel(PriorityLevel):
    """Level 3 (000 Eqs 22-23): manual admittance guidance or automatic pose tracking.

    Inputs:  "kinematics" (abstract Kinematics), "F" (6, tool-frame wrench),
             "p_ref_position" (3, world, from AutomaticCycle), and the optional "o_ref" (2,
             Level 2's α_ref, β_ref; see module docstring; may be left unconnected).
    Outputs: "task" (abstract TaskEquation, (6, n)), "mode" (1: 1 manual, 0 automatic; depends on
             "F" only), "p_ref" (6), "hold" (1).
    Discrete state (period T_s): [p_ref,prev (6), ṗ_ref,prev (6), count, γ_held, mode_prev,
    switching memory (switching.state_size(6); none for sign)].

    Args: n joints; T_s (s); M3 (kg), C3 (N s/m): scalars, (6,) or (6, 6) diagonal; F_th (N);
    u3m_plus (N), u3a_plus (m/s², rad/s²); K_p3 (1/s²); K_d3 (1/s); hold_gain (1/s);
    switching: the two-sided switching of Eqs 22-23 (001 §7.4; default sign).
    """

    def __init__(self, n: int, T_s: float, M3: ArrayLike, C3: ArrayLike, F_th: float,
                 u3m_plus: float, u3a_plus: float, K_p3: float, K_d3: float,
                 hold_gain: float = DEFAULT_HOLD_GAIN, switching: Switching | None = None) -> None:
        self._sw = require_two_sided(switching, "OperationModeLevel")
        self._sw0 = self._sw.initial_state(6)
        x0 = np.concatenate([np.zeros(_SW), self._sw0])
        x0[_MODE_PREV] = _NO_MODE
        super().__init__(n, "operation_mode", hold_gain, T_s, x0)
        self._M3 = _diag6(M3, "M3")
        self._C3 = _diag6(C3, "C3")
        self._F_th = float(F_th)
        self._u3m = float(u3m_plus)
        self._u3a = float(u3a_plus)
        self._K_p3 = float(K_p3)
        self._K_d3 = float(K_d3)
        self._F = self.declare_input("F", 6)
        self._p_ref_pos = self.declare_input("p_ref_position", 3)
        self._o_ref = self.declare_input("o_ref", 2)
        self.DeclareVectorOutputPort("mode", 1, self._calc_mode, {self._F.ticket()})
        self.declare_outputs(("p_ref", 6))

    def _calc_mode(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, mode_of_wrench(self._F.Eval(context), self._F_th))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        F = np.asarray(self._F.Eval(context), dtype=float)
        pbar = np.asarray(self._p_ref_pos.Eval(context), dtype=float)
        o_ref = (np.asarray(self._o_ref.Eval(context), dtype=float)
                 if self._o_ref.HasValue(context) else None)
        x = self.state(context)
        mode = mode_of_wrench(F, self._F_th)
        kin_ok = kinematics_usable(kin)
        p = np.asarray(kin.p, dtype=float)
        entering_auto = mode == AUTOMATIC and x[_MODE_PREV] != AUTOMATIC
        gamma_held = p[5] if entering_auto else x[_GAMMA]
        ab_ref = o_ref if o_ref is not None else p[3:5]
        gamma_ref = gamma_held if mode == AUTOMATIC else p[5]
        p_ref = np.concatenate([pbar, ab_ref, [gamma_ref]])
        if mode == AUTOMATIC:
            ok = kin_ok and all_finite(p_ref)
        else:
            ok = kin_ok and all_finite(F)
        if not ok:
            nxt = x.copy()
            nxt[_COUNT] = 0.0
            nxt[_MODE_PREV] = _NO_MODE
            nxt[_SW:] = self._sw0
            return self.hold_result(kin, nxt, p_ref=p_ref)
        ref_ok = all_finite(p_ref)
        count = 0 if entering_auto else int(round(x[_COUNT]))
        if ref_ok:
            # Table 1 lines 10-11.
            pd_ref, pdd_ref = backward_differences(p_ref, x[_P_PREV], x[_PD_PREV], count,
                                                   self.T_s, angular=_ANGULAR)
        else:  # manual mode with an unusable automatic reference: not needed now.
            pd_ref = pdd_ref = np.zeros(6)
        J = np.asarray(kin.J, dtype=float)
        # The switching memory restarts at a change of mode (module docstring).
        memory = x[_SW:] if x[_MODE_PREV] == mode else self._sw0
        if mode == AUTOMATIC:
            e = p_ref - p                                  # line 14
            e[3:] = wrap_angle(e[3:])
            ed = pd_ref - np.asarray(kin.pd, dtype=float)  # line 15
            A = J.copy()                                   # line 24
            switch, sw_next = self._sw.tick(
                lambda: ed + (np.full(6, self._K_p3) / np.full(6, self._K_d3)) * e, memory, self.T_s)
            b = hybrid_tracking_rhs(pdd_ref, e, ed, self._K_p3, self._K_d3, self._u3a,
                                    switch)                # line 25
        else:
            J_n = np.asarray(kin.J_n, dtype=float)
            v_n = J_n @ np.asarray(kin.qd, dtype=float)
            A = self._M3[:, None] * J_n                    # line 21
            switch, sw_next = self._sw.tick(lambda: self._C3 * v_n - F, memory, self.T_s)
            b = admittance_rhs(F, self._C3, v_n, self._u3m, switch)  # line 22
        nxt = np.empty(_SW + self._sw0.size)
        if ref_ok:
            nxt[_P_PREV] = p_ref                           # lines 37-38
            nxt[_PD_PREV] = pd_ref
            nxt[_COUNT] = min(count + 1, 2)
        else:
            nxt[_P_PREV] = x[_P_PREV]
            nxt[_PD_PREV] = x[_PD_PREV]
            nxt[_COUNT] = 0.0
        nxt[_GAMMA] = gamma_held
        nxt[_MODE_PREV] = mode
        nxt[_SW:] = sw_next
        task = TaskEquation(A=A, b=b, name=self.task_name,
                            diagnostics={"mode": mode, "hold": 0.0})
        return LevelResult(task, 0.0, {"p_ref": p_ref}, nxt)
