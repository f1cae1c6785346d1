"""Level 1 of the surface treatment robot (STR): the tool stays on the board (one-side SMC).

003_add137451ab957de.txt §4.6.1, Eqs 45-50, §3.2 (Eq 12), §3.3 (Eq 22), Table 2 lines 3-4, 7,
12-13, 15-16, 31:

    p_sb = [I₂ 0] R_BW (p_WT − p_WB)                                   (Eq 46, line 7)
    σ_s1 = −1 + |x_sb/W|^m + (max(|y_sb| − (H − W), 0)/W)^m ≤ 0        (Eq 45, line 12)
    φ_s1 = σ_s1 + K_s1 (σ_s1 − σ_s1,prev)/T_s                           (Eq 47, line 13)
    A_s1 = pos(φ_s1) K_s1 H_s1 J_v,   b_s1 = −pos(φ_s1) u_s1⁺           (Eqs 48-50, lines 15-16)
    σ_s1,prev = σ_s1                                                    (line 31)

The boundary frame B is attached to the board that the workpiece robot holds: X_WB (input
"X_WB") is read at every tick (Table 2 lines 3-4, GetWRPose / PoseToPositionAndRot; R_BW = R_WBᵀ
is 003's ^bR_s and p_WB its p̄_sc). B's origin is the centre of the modified superellipse on the
board's top face, x and y in the face (half-sides W along x, H along y, 003 assumes H > W), z the
face normal. J_v = Kinematics.J[:3] (linear velocity of the tool point in world; 003's J_s with
the [I₃ O₃] of Eq 49 applied).

Readings chosen:
- H_s1 = ∇σ(p_sb)ᵀ [I₂ 0] R_BW (1×3, 1/m) with the corrected gradient of Eq 49
  (hrc_drake/control/superellipse.py: the printed second entry lacks sign(y_sb) and has H^m for
  W^m). The 1×6 H_s1 of Eq 49 is [this, 0₃], so H_s1 J_s = this · J_v.
- σ̇_s1 is the backward difference of line 13, not ∇σ·J_v q̇: the board moves (§4.6.1, "cannot
  be computed from the STR joint velocity vector alone"). The first valid sample after the start
  or a hold has no σ_prev, and there φ_s1 = σ_s1 (σ̇ = 0: a restart never becomes a spike).
- Hold (hrc_drake/levels/hold.py, flagged on "hold") while the Kinematics is unusable (with
  "predictive" also a non-finite a_bias_W) or X_WB is non-finite; the difference history and
  the switching memory restart afterwards.

Activation (hrc_drake/control/one_side.py): "paper" is Eq 50 as written (the row is active when
φ_s1 > 0 at this tick). "predictive" (default; not in 003) attaches the one-tick prediction of
φ_{k+1} = σ_{k+1} + K_s1 (σ_{k+1} − σ_k)/T_s (line 13 one tick ahead, σ_k the value now):

    tool:   v' = v + T_s (a_bias + J_v q̈_c),  p' = p_WT + T_s v'          (as the integrator,
                                                                           Table 2 lines 26-27)
    board:  Δp = p_WB,k − p_WB,k−1,  ΔR = R_WB,k R_WB,k−1ᵀ   (backward difference over the last
            tick: translation velocity Δp/T_s, angular velocity log(ΔR)/T_s, world frame)
            p_WB,k+1 = p_WB,k + Δp,  R_WB,k+1 = ΔR R_WB,k   (extrapolated one tick; a static
            board while there is no previous pose)
    σ_{k+1} = σ([I₂ 0] R_WB,k+1ᵀ (p' − p_WB,k+1))

linearised in q̈_c at q̈_c = 0 with the gradient g at the predicted point p'₀:

    φ_{k+1} ≈ φ_free + T_s L q̈_c,   φ_free = (1 + K_s1/T_s) σ(p'₀) − (K_s1/T_s) σ_k,
    L = (T_s + K_s1) gᵀ [I₂ 0] R_WB,k+1ᵀ J_v,   reach rate u_s1⁺ (P2 of one_side.py).

The error of φ_free is (1 + K_s1/T_s) times that of σ_{k+1}, which is second order in T_s (the
board's acceleration over one tick, T_s² |p̈_WB|, and its angular analogue); the linearisation
neglects T_s⁴ |∇²σ| |J_v q̈_c|² in σ_{k+1}.

Switching (001_920554ab7f6b80e6.txt §7.4, 003 Eq 12): pos by default (Eq 50 exactly). A one-side
hrc_drake.control.switching.Switching replaces pos(φ_s1): in "paper" mode b_s1 = −s(φ) u_s1⁺ with
the row active where s(φ) > 0; in "predictive" mode a violated row is brought back at the rate
s(φ_k) u_s1⁺. Its memory, if any, is kept in the discrete state and restarts while holding.

Units: p (m), T_s and K_s1 (s), u_s1⁺ (1/s: σ and φ are dimensionless).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context

from hrc_drake.control.one_side import ACTIVATIONS, OneSideRows, predictive_rows, reach_rates
from hrc_drake.control.smc import one_side_smc
from hrc_drake.control.superellipse import (boundary_plane_position,
                                            modified_superellipse_constraint)
from hrc_drake.control.switching import Switching, pos, require_one_side
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

# Discrete state layout.
_SIGMA_PREV = 0
_COUNT = 1
_P_WB_PREV = slice(2, 5)
_R_WB_PREV = slice(5, 14)
_SW = 14            # switching memory from here on (none for pos)


def board_pose(X_WB: RigidTransform) -> tuple[np.ndarray, np.ndarray]:
    """(R_WB (3, 3), p_WB (3,) m) of a board pose (003 Table 2 line 4, PoseToPositionAndRot)."""
    return X_WB.rotation().matrix(), np.asarray(X_WB.translation(), dtype=float)


def extrapolate_board(R_WB: np.ndarray, p_WB: np.ndarray, R_WB_prev: np.ndarray | None,
                      p_WB_prev: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Board pose one tick ahead (module docstring): the translation and the world-frame rotation
    increment of the last tick applied once more; the pose itself without a previous one."""
    if R_WB_prev is None or p_WB_prev is None:
        return R_WB.copy(), p_WB.copy()
    dR = R_WB @ R_WB_prev.T
    return dR @ R_WB, p_WB + (p_WB - p_WB_prev)


def surface_boundary_sigma(p_WT: ArrayLike, R_WB: np.ndarray, p_WB: np.ndarray, W: float,
                           H: float, m: float) -> tuple[float, np.ndarray, np.ndarray]:
    """(σ_s1, p_sb (2,) m, g_W (3,) 1/m): 003 Eqs 45-46 and H_s1 of Eq 49 (corrected gradient)
    as a world-frame vector, H_s1 = g_Wᵀ = ∇σ(p_sb)ᵀ [I₂ 0] R_BW."""
    R_BW = np.asarray(R_WB, dtype=float).T
    p_sb = boundary_plane_position(p_WT, p_WB, R_BW)
    sigma, g_W = modified_superellipse_constraint(p_WT, p_WB, R_BW, W, H, m)
    return float(sigma), p_sb, g_W


def backward_phi(sigma: float, sigma_prev: float, count: int, K: float, T_s: float) -> float:
    """φ_s1 = σ_s1 + K_s1 (σ_s1 − σ_s1,prev)/T_s (003 Eq 47, Table 2 line 13); σ̇ = 0 without a
    previous valid sample (count 0)."""
    if count <= 0:
        return float(sigma)
    return float(sigma + K * (sigma - sigma_prev) / T_s)


def surface_boundary_next_tick(p_WT: ArrayLike, v_W: ArrayLike, a0_W: ArrayLike,
                               R_WB1: np.ndarray, p_WB1: np.ndarray, sigma_k: float, W: float,
                               H: float, m: float, K: float, T_s: float) -> tuple[float, np.ndarray]:
    """One-tick prediction of φ_s1 (module docstring) for hrc_drake/control/one_side.py.

    Args:
        p_WT, v_W, a0_W: tool point position (m), velocity J_v q̇ (m/s) and free acceleration
            J̇_v q̇ (m/s²) in world.
        R_WB1, p_WB1: predicted board pose at the next tick (``extrapolate_board``).
        sigma_k: σ_s1 now (the σ_prev of the next tick's line 13).
        W, H, m: modified superellipse (Eq 45). K: K_s1 (s). T_s: controller period (s).

    Returns:
        (φ_free, l_W): φ_{k+1} ≈ φ_free + T_s l_Wᵀ J_v q̈_c, l_W (3,) in world.
    """
    v1 = np.asarray(v_W, dtype=float) + T_s * np.asarray(a0_W, dtype=float)
    p1 = np.asarray(p_WT, dtype=float) + T_s * v1
    sigma1, _, g_W = surface_boundary_sigma(p1, R_WB1, p_WB1, W, H, m)
    c = K / T_s
    return float((1.0 + c) * sigma1 - c * sigma_k), (T_s + K) * g_W


class SurfaceBoundaryLevel(PriorityLevel):
    """STR Level 1 (003 Eqs 45-50, Table 2 lines 7, 12-13, 15-16, 31): one-side SMC keeping the
    tool point inside the modified superellipse on the moving board (module docstring).

    Inputs:  "kinematics" (abstract Kinematics), "X_WB" (abstract RigidTransform: the boundary
             frame on the board, world).
    Outputs: "task" (abstract TaskEquation, A (1, n), b (1,); with "predictive" it carries the
             row's one-tick prediction), "sigma" (1), "phi" (1), "active" (1: φ_s1 > 0 at this
             tick), "p_sb" (2, m), "hold" (1). While holding: σ and p_sb from the inputs that
             are finite (else NaN), φ NaN, active 0.
    Discrete state (period T_s): [σ_s1,prev, count of valid samples (0..2), p_WB,prev (3),
    R_WB,prev (9, row-major), switching memory (switching.state_size(1); none for pos)].

    Args: n joints; T_s (s); W, H (m): half-sides along x and y of B (003 §4.3; H > W in 003,
    H < W handled by hrc_drake/control/superellipse.py); m (> 1); K_s1 (s, ≥ 0); u_s1_plus
    (1/s, > 0); activation "predictive" | "paper"; switching: one-side Switching
    (make_switching(config, one_side=True)), default pos; hold_gain (1/s).
    """

    def __init__(self, n: int, T_s: float, W: float, H: float, m: float, K_s1: float,
                 u_s1_plus: float, activation: str = "predictive",
                 switching: Switching | None = None,
                 hold_gain: float = DEFAULT_HOLD_GAIN) -> None:
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {ACTIVATIONS}, got {activation!r}")
        for name, val in (("W", W), ("H", H), ("u_s1_plus", u_s1_plus)):
            if not (np.isfinite(val) and val > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {val!r}")
        if not (np.isfinite(m) and m > 1.0):
            raise ValueError(f"m must be > 1, got {m!r}")
        if not (np.isfinite(K_s1) and K_s1 >= 0.0):
            raise ValueError(f"K_s1 must be finite and >= 0, got {K_s1!r}")
        self._sw = require_one_side(switching, "SurfaceBoundaryLevel")
        self._sw0 = self._sw.initial_state(1)
        self._x0 = np.concatenate([np.zeros(_SW), self._sw0])
        self._x0[_R_WB_PREV] = np.eye(3).reshape(-1)
        super().__init__(n, "surface_boundary", hold_gain, T_s, self._x0)
        self.W, self.H, self.m = float(W), float(H), float(m)
        self.K_s1, self.u_s1_plus = float(K_s1), float(u_s1_plus)
        self.activation = activation
        self._X_WB = self.declare_input("X_WB", RigidTransform())
        self.declare_outputs(("sigma", 1), ("phi", 1), ("active", 1), ("p_sb", 2))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        X_WB: RigidTransform = self._X_WB.Eval(context)
        pose_ok = all_finite(X_WB.GetAsMatrix4())
        usable = kinematics_usable(kin) and (self.activation == "paper"
                                             or all_finite(kin.a_bias_W))
        if not (pose_ok and usable):
            return self._hold(kin, X_WB, pose_ok)
        x = self.state(context)
        count = int(round(x[_COUNT]))
        R_WB, p_WB = board_pose(X_WB)
        sigma, p_sb, g_W = surface_boundary_sigma(kin.p_WT, R_WB, p_WB, self.W, self.H, self.m)
        phi = backward_phi(sigma, x[_SIGMA_PREV], count, self.K_s1, self.T_s)   # line 13
        phi_v = np.array([phi])
        switch, sw_next = self._sw.tick(phi_v, x[_SW:], self.T_s)
        J_v = np.asarray(kin.J, dtype=float)[:3]
        rows = None
        if self.activation == "predictive":
            prev = ((x[_R_WB_PREV].reshape(3, 3), x[_P_WB_PREV]) if count >= 1 else (None, None))
            R1, p1 = extrapolate_board(R_WB, p_WB, *prev)
            v = J_v @ np.asarray(kin.qd, dtype=float)
            phi_free, l_W = surface_boundary_next_tick(kin.p_WT, v, kin.a_bias_W, R1, p1, sigma,
                                                       self.W, self.H, self.m, self.K_s1, self.T_s)
            rows = OneSideRows(phi=phi_v, phi_free=np.array([phi_free]),
                               L=(l_W @ J_v).reshape(1, -1), T_s=self.T_s,
                               reach_rate=reach_rates(phi_v, 1.0, self.u_s1_plus, switch))
            A, b = predictive_rows(rows)
        else:
            Lg = self.K_s1 * (g_W @ J_v)                          # Eq 48: K_s1 H_s1 J_s
            A, b = one_side_smc(phi_v, Lg, 1.0, self.u_s1_plus, switch)   # Eq 50, lines 15-16
        active = float(pos(phi_v)[0])
        x_next = np.empty_like(self._x0)
        x_next[_SIGMA_PREV] = sigma                               # line 31
        x_next[_COUNT] = min(count + 1, 2)
        x_next[_P_WB_PREV] = p_WB
        x_next[_R_WB_PREV] = R_WB.reshape(-1)
        x_next[_SW:] = sw_next
        task = TaskEquation(A=A, b=b, name=self.task_name,
                            diagnostics={"sigma": sigma, "phi": phi, "active": active,
                                         "hold": 0.0},
                            one_side=rows)
        return LevelResult(task, 0.0, {"sigma": np.array([sigma]), "phi": phi_v,
                                       "active": np.array([active]), "p_sb": p_sb}, x_next)

    def _hold(self, kin: Kinematics, X_WB: RigidTransform, pose_ok: bool) -> LevelResult:
        """Holding equation; the difference history and the switching memory restart."""
        sigma, p_sb = np.nan, np.full(2, np.nan)
        if pose_ok and all_finite(kin.p_WT):
            R_WB, p_WB = board_pose(X_WB)
            sigma, p_sb, _ = surface_boundary_sigma(kin.p_WT, R_WB, p_WB, self.W, self.H, self.m)
        return self.hold_result(kin, self._x0.copy(), sigma=np.array([sigma]),
                                phi=np.array([np.nan]), active=np.zeros(1), p_sb=p_sb)
