"""Level 2 of the guided cell: follow the operator's lateral force (one-side SMC).

001_920554ab7f6b80e6.txt §4.5, Eqs 35-39, Table lines 5, 7, 10-11:

    σ_2 = F_l − F_l,0 ≤ 0,   F_l = √(F_g,x² + F_g,y²)                               (Eq 35)
    φ_2 = σ_2 + K_2 (Ḟ_g,x F_g,x + Ḟ_g,y F_g,y)/F_l                                 (line 7)
    v2m(pos(φ_2)) K_2 H_2 J_n q̈_c = −W̄_2 pos(φ_2) u_2⁺,  H_2 = [F̄_g,x F̄_g,y 0 0 0 0]  (Eq 38)

with F̄_g,i = F_g,i/F_l and the guide sensor's lateral stiffness folded into W̄_2 (Eq 39). While
the operator's lateral force stays below F_l,0 the row is 0 = 0 and leaves the tool to the lower
levels; above it the tool accelerates so that F_l comes back to F_l,0, i.e. it moves with the
hand.

Sign convention (as Level 1, hrc_drake/levels/treatment_force.py): F_g is the wrench the robot
side exerts on the operator's hand through the handle (minus the hand's wrench on the handle), in
the tool frame; then Ḟ_g = +K_g,s J_n q̇ for a hand that holds still, K_g,s > 0 (Eq 36), and the
motion of Eq 38 goes with the operator's push (§4.5: "in the same direction as the human
operator's forces").

W̄_2: not in 001 (§7.2 iv gives F_l,0, u_2⁺ and K_2 only); configurable, default 1.
Switching (001 §7.4): pos by default; a one-side hrc_drake.control.switching.Switching replaces
pos(φ_2), its memory (reset while φ_2 ≤ 0) in the level's discrete state.
Hold while F_g is non-finite or the kinematics are invalid. F_l = 0 (no lateral force) gives
φ_2 = −F_l,0 < 0: inactive.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Context

from hrc_drake.control.lateral_force import lateral_force_constraint
from hrc_drake.control.smc import one_side_smc
from hrc_drake.control.switching import Switching, held, make_switching
from hrc_drake.levels import force_derivative
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


class GuidanceLevel(PriorityLevel):
    """Level 2 (001 Eq 38): the one-side constraint F_l ≤ F_l,0 on the guide sensor's force.

    Inputs:  "kinematics", "F_g" (6: the guide wrench, module docstring convention).
    Outputs: "task" (A_2 (1, n), b_2 (1)), "sigma2" (1), "phi2" (1), "active2" (1), "hold" (1).
    Discrete state (period T_s, Table line 25): [F_g,prev (6), count, F_g,prev2 (6), switching
    memory].

    Args: n joints; T_s (s); F_l0 (N, ≥ 0); K_2 (s); W2_bar; u2_plus; switching: a one-side
    Switching (default pos); derivative_ticks: Ḟ_g over 1 tick (Table line 5) or 2
    (hrc_drake/levels/force_derivative.py).
    """

    def __init__(self, n: int, T_s: float, F_l0: float, K_2: float, W2_bar: float, u2_plus: float,
                 hold_gain: float = DEFAULT_HOLD_GAIN, switching: Switching | None = None,
                 derivative_ticks: int = 1) -> None:
        self._ticks = force_derivative.check_window(derivative_ticks)
        self._sw = switching or make_switching(one_side=True)
        if not self._sw.one_side:
            raise ValueError("GuidanceLevel needs a one-side switching (make_switching(..., one_side=True))")
        self._sw0 = self._sw.initial_state(1)
        super().__init__(n, "guidance", hold_gain, T_s,
                         x0=np.concatenate([force_derivative.initial_state(), self._sw0]))
        if not F_l0 >= 0.0:
            raise ValueError(f"F_l0 must be >= 0, got {F_l0}")
        self._F_l0, self._K2, self._W2, self._u2 = float(F_l0), float(K_2), float(W2_bar), float(u2_plus)
        self._F = self.declare_input("F_g", 6)
        self.declare_outputs(("sigma2", 1), ("phi2", 1), ("active2", 1))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        F = np.asarray(self._F.Eval(context), dtype=float)
        if not (all_finite(F) and kinematics_usable(kin)):
            nan = np.array([np.nan])
            return self.hold_result(kin, np.concatenate([force_derivative.initial_state(), self._sw0]),
                                    sigma2=nan, phi2=nan, active2=np.zeros(1))
        x = self.state(context)
        Fd, x_force = force_derivative.force_rate(F, x[:force_derivative.STATE_SIZE], self.T_s, self._ticks)
        sigma, phi, Lg = lateral_force_constraint(F[:2], Fd[:2], kin.J_n[0], kin.J_n[1], self._F_l0, self._K2)
        s, sw_next = self._sw.step(np.array([phi]), x[force_derivative.STATE_SIZE:], self.T_s)
        A, b = one_side_smc(np.array([phi]), Lg, self._W2, self._u2, held(s))
        active = np.array([1.0 if np.any(A != 0.0) else 0.0])
        return LevelResult(TaskEquation(A, b, self.task_name), 0.0,
                           {"sigma2": np.array([sigma]), "phi2": np.array([phi]), "active2": active},
                           np.concatenate([x_force, sw_next]))
