"""Level 2 of the Workpiece Robot (WR): keep the workpiece angles within limits.

003_add137451ab957de.txt §4.5.2, Eqs 36-42, Table 1 lines 9 and 12-13 (one-side SMC of §3.2,
Eq 12; modified constraints of §3.3, Eq 22); the math is in hrc_drake/control/orientation_limits.py:

    σ_w2 = |θ − θ_mid| − θ_max ≤ 0,   θ = (α, β, γ) = p[3:6]                    (Eqs 36-38)
    φ_w2 = σ_w2 + K_w2 H_w2 J q̇                                               (Eq 39, line 9)
    H_w2 = [0_3  v2dm(sign(θ − θ_mid))]                                         (Eq 40)
    v2dm(pos(φ_w2)) K_w2 H_w2 J q̈_c = −W_w2 pos(φ_w2) u_w2⁺     (Eqs 41-42, lines 12-13)

Angle convention: the angles are those of the Kinematics' p, R_WT = R_WN Rx(α) Ry(β) Rz(γ)
(hrc_drake/control/orientation.py), with R_WN constant. The cell chooses R_WN = the board's
initial orientation R_WT(0), so that the mid values of 003 §6.2 (θ_mid = θ(0)) are 0; α and β
then tilt the board about its own initial x and (once-rotated) y axes, and γ, the last rotation
(about the tool's own z axis), turns it about its normal. This fits Eqs 36-42 as written: each
σ_w2,i depends on one coordinate of p only, so ∂σ_w2/∂p is the selector H_w2 of Eq 40 and
L_g φ_w2 = K_w2 H_w2 J is K_w2 times ± the α, β, γ rows of the analytic Jacobian J (003 Eq 2);
with θ_mid = 0 the representation singularity (cos β = 0) lies 90° from the centre, far beyond
the limits (15° in 003 §6.2). Deviations θ − θ_mid are wrapped to (−π, π]. Eq 40 prints
"β_w,ref", "γ_w,ref" in its signs; the mid values are meant and used.

Activation (hrc_drake/control/one_side.py): "paper" is Eq 42 as written (row i active when
φ_w2,i > 0 now, b_i = −W_w2,i u_w2⁺, `one_side_smc`). "predictive" (default) attaches the one-tick
prediction φ_{k+1} ≈ φ_free + T_s L q̈_c of the three rows: with ṗ' = ṗ + T_s J q̈_c (J̇ q̇
neglected for the angles: the Kinematics carries J̇_v q̇ for the linear rows only) and
θ' = θ + T_s ṗ'_θ, φ_{k+1} = σ_w2(θ') + K_w2 H_w2(θ') ṗ', i.e. φ_free and L = v2dm(T_s + K_w2)
H_w2(θ'_free) J (`orientation_next_tick`); the solver activates a row whenever the command of all
levels would make it positive at the next tick, and a row violated now is brought back at the
rate W_w2 u_w2⁺ (rule P2).

Switching (001_920554ab7f6b80e6.txt §7.4): pos by default (Eq 42 exactly; the level is then
stateless). A one-side hrc_drake.control.switching.Switching replaces pos(φ_w2) row by row (as in
hrc_drake/levels/workspace_boundary.py); its memory (3 rows) is the level's discrete state,
restarted whenever the level holds.

Hold (hrc_drake/levels/hold.py) when the Kinematics is invalid or non-finite (invalid also at the
representation singularity of the angles).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.one_side import ACTIVATIONS, OneSideRows, predictive_rows, reach_rates
from hrc_drake.control.orientation_limits import (ANGLES, orientation_next_tick, orientation_phi,
                                                  orientation_selector, orientation_sigma)
from hrc_drake.control.smc import one_side_smc
from hrc_drake.control.switching import Switching, pos, require_one_side
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


def _three(value: ArrayLike, name: str, low: float = 0.0, high: float = np.inf) -> np.ndarray:
    """value broadcast to (3,), each finite and in (low, high), else ValueError."""
    try:
        v = np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()
    except ValueError as exc:
        raise ValueError(f"{name} must be a scalar or 3 values, got {value!r}") from exc
    if not np.all(np.isfinite(v) & (v > low) & (v < high)):
        raise ValueError(f"{name} must be in ({low}, {high}), got {value!r}")
    return v


class OrientationLimitsLevel(PriorityLevel):
    """WR Level 2 (003 Eqs 36-42, Table 1 lines 9, 12-13): three one-side rows limiting α, β, γ
    of kin.p to |θ − θ_mid| ≤ θ_max.

    Inputs:  "kinematics" (abstract Kinematics).
    Outputs: "task" (abstract TaskEquation, A (3, n), b (3,)), "sigma" (3: σ_w2, Eqs 36-38, rad),
             "phi" (3: φ_w2, Eq 39, rad), "active" (3: pos(φ_w2); in "predictive" mode the solver
             may activate rows in addition, reported by the solver), "hold" (1). While holding:
             "active" = 0, "sigma" from p when it is finite, "phi" NaN.
    Discrete state: only the memory of a switching with memory (none with pos).

    Args:
        n: joints. T_s: controller period (s).
        angles_mid: θ_mid (3,), rad (0 with the cell's R_WN, module docstring).
        angles_max: θ_max (3,), rad, in (0, π) (003 §6.2: 15°).
        K_w2: diagonal of K_w2 (3,), s (003 §6.2: 0.5, 0.5, 2). W_w2: diagonal of W_w2 (3,).
        u_w2_plus: switching gain (rad/s). activation: "predictive" or "paper".
        switching: a one-side Switching replacing pos (default pos).
        hold_gain: K_hold of the holding equation (1/s).
    """

    def __init__(self, n: int, T_s: float, angles_mid: ArrayLike, angles_max: ArrayLike,
                 K_w2: ArrayLike, W_w2: ArrayLike, u_w2_plus: float,
                 activation: str = "predictive", switching: Switching | None = None,
                 hold_gain: float = DEFAULT_HOLD_GAIN) -> None:
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {ACTIVATIONS}, got {activation!r}")
        self._sw = require_one_side(switching, "OrientationLimitsLevel")
        self._sw0 = self._sw.initial_state(3)
        super().__init__(n, "orientation_limits", hold_gain, T_s,
                         x0=self._sw0 if self._sw0.size else None)
        self._mid = _three(angles_mid, "angles_mid", -np.inf)
        self._max = _three(angles_max, "angles_max", 0.0, np.pi)
        self._K = _three(K_w2, "K_w2")
        self._W = _three(W_w2, "W_w2")
        if not (np.isfinite(u_w2_plus) and u_w2_plus > 0.0):
            raise ValueError(f"u_w2_plus must be > 0, got {u_w2_plus!r}")
        self._u = float(u_w2_plus)
        self._activation = activation
        self.declare_outputs(("sigma", 3), ("phi", 3), ("active", 3))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        stateful = self._sw0.size > 0
        if not kinematics_usable(kin):
            return self._holding(kin, self._sw0 if stateful else None)
        theta = np.asarray(kin.p, dtype=float)[ANGLES]
        pd = np.asarray(kin.pd, dtype=float)
        J = np.asarray(kin.J, dtype=float)
        sigma = orientation_sigma(theta, self._mid, self._max)               # Eqs 36-38
        phi = orientation_phi(theta, pd, self._mid, self._max, self._K)      # Eq 39, line 9
        switch, sw_next = self._sw.tick(phi, self.state(context) if stateful else self._sw0, self.T_s)
        rows = None
        if self._activation == "predictive":
            phi_free, l_H = orientation_next_tick(theta, pd, self._mid, self._max, self._K,
                                                  self.T_s)
            rows = OneSideRows(phi=phi, phi_free=phi_free, L=l_H @ J, T_s=self.T_s,
                               reach_rate=reach_rates(phi, self._W, self._u, switch))
            A, b = predictive_rows(rows)
        else:
            # Eq 41: L_g φ_w2 = K_w2 H_w2 J ; Eq 42, lines 12-13.
            Lg = self._K[:, None] * (orientation_selector(theta, self._mid) @ J)
            A, b = one_side_smc(phi, Lg, self._W, self._u, switch)
        active = pos(phi)
        task = TaskEquation(A=A, b=b, name=self.task_name,
                            diagnostics={**{f"phi_{k}": float(v)
                                            for k, v in zip(("alpha", "beta", "gamma"), phi)},
                                         "hold": 0.0},
                            one_side=rows)
        return LevelResult(task, 0.0, {"sigma": sigma, "phi": phi, "active": active},
                           sw_next if stateful else None)

    def _holding(self, kin: Kinematics, x_next: np.ndarray | None) -> LevelResult:
        p = np.asarray(kin.p, dtype=float)
        sigma = (orientation_sigma(p[ANGLES], self._mid, self._max)
                 if p.shape == (6,) and all_finite(p) else np.full(3, np.nan))
        return self.hold_result(kin, x_next, sigma=sigma, phi=np.full(3, np.nan),
                                active=np.zeros(3))
