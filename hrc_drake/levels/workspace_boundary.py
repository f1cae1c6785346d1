"""Level 1 of the Workpiece Robot (WR): keep the workpiece centre inside a superellipsoid.

003_add137451ab957de.txt §4.5.1, Eqs 30-35, Table 1 lines 7-8 and 10-11 (one-side SMC of §3.2,
Eq 12; modified constraint of §3.3, Eq 22):

    p_b = [x_b y_b z_b]ᵀ = R_BW (p_WT − c_W)                                   (Eq 31, line 7)
    σ_w1 = −1 + |x_b/W|^m + |y_b/H|^m + |z_b/M|^m ≤ 0                         (Eq 30)
    φ_w1 = σ_w1 + K_w1 H_w1 J q̇                                               (Eq 32, line 8)
    H_w1 = m [sign(x_b)|x_b|^(m−1)/W^m, …/H^m, …/M^m] [R_BW  O_3]              (Eq 33)
    pos(φ_w1) K_w1 H_w1 J q̈_c = −pos(φ_w1) u_w1⁺                    (Eqs 34-35, lines 10-11)

The constrained point is the tool point of the Kinematics, p_WT: the WR's tool frame is placed
at the workpiece centre (003 footnote 3: the WR grasps the workpiece at its centre, so p_w[:3] is
the centre). R_BW = R_WBᵀ is 003's ^bR_w (world → boundary coordinates); c_W is 003's p̄_wc.
003 §6.2 puts the superellipsoid on the initial pose of the workpiece (c_W = p_w(0),
R_WB = R_WT(0)), with W = H = M = 0.06 m, m = 4, K_w1 = 1.0 s, u_w1⁺ = 4.0 s⁻¹; the cell passes
them. W, H, M are the semi-axes (hrc_drake/control/superellipsoid.py).

Paper typo: Eq 32 prints |z_wb/W|^m; Eqs 30 and 33 (and Table 1 line 8) have M, which is used.

Activation (hrc_drake/control/one_side.py): "paper" is Eq 35 as written (the row is active when
φ_w1 > 0 now, b = −u_w1⁺, `one_side_smc` with W = 1). "predictive" (default) attaches the
one-tick prediction of the row (`superellipsoid_next_tick`, with v = J_v q̇ and the free
acceleration a_bias_W = J̇_v q̇, as the sanding cell's boundary row) and the solver activates it
whenever the command of all levels would make φ_w1 > 0 at the next tick; a row violated now is
brought back at the rate u_w1⁺ (rule P2).

Switching (001_920554ab7f6b80e6.txt §7.4): pos by default (Eq 35 exactly; the level is then
stateless). A one-side hrc_drake.control.switching.Switching replaces pos(φ_w1): in "paper" mode
b = −s(φ) u_w1⁺ with the row active where s(φ) > 0, i.e. where φ > 0; in "predictive" mode a
violated row is brought back at the rate s(φ) u_w1⁺. A switching with memory keeps it in the
level's discrete state (period T_s), restarted whenever the level holds.

Hold (hrc_drake/levels/hold.py) when the Kinematics is invalid or non-finite (in "predictive"
mode also when its a_bias_W is non-finite).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.one_side import ACTIVATIONS, OneSideRows, predictive_rows, reach_rates
from hrc_drake.control.smc import one_side_smc
from hrc_drake.control.superellipsoid import superellipsoid_constraint, superellipsoid_next_tick
from hrc_drake.control.switching import Switching, pos, require_one_side
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


def check_rotation(R: ArrayLike, name: str) -> np.ndarray:
    """R as a (3, 3) rotation matrix (orthonormal, det +1, tolerance 1e-6), else ValueError."""
    out = np.asarray(R, dtype=float)
    if out.shape != (3, 3) or not all_finite(out):
        raise ValueError(f"{name} must be a finite (3, 3) rotation matrix, got shape {out.shape}")
    if not (np.allclose(out.T @ out, np.eye(3), atol=1e-6) and np.linalg.det(out) > 0.0):
        raise ValueError(f"{name} is not a rotation matrix")
    return out


class WorkspaceBoundaryLevel(PriorityLevel):
    """WR Level 1 (003 Eqs 30-35, Table 1 lines 7-8, 10-11): one-side SMC keeping the tool
    point (workpiece centre) kin.p_WT inside the superellipsoid of Eq 30.

    Inputs:  "kinematics" (abstract Kinematics).
    Outputs: "task" (abstract TaskEquation, A (1, n), b (1,)), "sigma" (1: σ_w1, Eq 30),
             "phi" (1: φ_w1, Eq 32), "active" (1: pos(φ_w1), 1 when φ_w1 > 0; in "predictive"
             mode the solver may activate the row in addition, reported by the solver), "p_b"
             (3: p_b of Eq 31, m), "hold" (1). While holding: "active" = 0, "sigma" and "p_b"
             from p_WT when it is finite, "phi" NaN.
    Discrete state: only the memory of a switching with memory (none with pos).

    Args:
        n: joints. T_s: controller period (s; 003 §6.2: 0.005).
        center_W: superellipsoid centre in world (3,), m. R_WB: its orientation in world (3, 3).
        W, H, M: semi-axes along the boundary x, y, z axes (m). m: exponent (> 1).
        K_w1: approaching parameter (s). u_w1_plus: switching gain (1/s; φ is dimensionless).
        activation: "predictive" or "paper" (module docstring).
        switching: a one-side Switching replacing pos (default pos).
        hold_gain: K_hold of the holding equation (1/s).
    """

    def __init__(self, n: int, T_s: float, center_W: ArrayLike, R_WB: ArrayLike, W: float,
                 H: float, M: float, m: float, K_w1: float, u_w1_plus: float,
                 activation: str = "predictive", switching: Switching | None = None,
                 hold_gain: float = DEFAULT_HOLD_GAIN) -> None:
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {ACTIVATIONS}, got {activation!r}")
        self._sw = require_one_side(switching, "WorkspaceBoundaryLevel")
        self._sw0 = self._sw.initial_state(1)
        super().__init__(n, "workspace_boundary", hold_gain, T_s,
                         x0=self._sw0 if self._sw0.size else None)
        for name, val in (("W", W), ("H", H), ("M", M), ("K_w1", K_w1),
                          ("u_w1_plus", u_w1_plus)):
            if not (np.isfinite(val) and val > 0.0):
                raise ValueError(f"{name} must be > 0, got {val!r}")
        if not (np.isfinite(m) and m > 1.0):
            raise ValueError(f"m must be > 1, got {m!r}")
        c = np.asarray(center_W, dtype=float).reshape(-1)
        if c.shape != (3,) or not all_finite(c):
            raise ValueError(f"center_W must be a finite 3-vector, got {center_W!r}")
        self._c_W = c
        self._R_BW = check_rotation(R_WB, "R_WB").T
        self._axes = (float(W), float(H), float(M), float(m))
        self._K = float(K_w1)
        self._u = float(u_w1_plus)
        self._activation = activation
        self.declare_outputs("sigma", "phi", "active", ("p_b", 3))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        stateful = self._sw0.size > 0
        if not (kinematics_usable(kin) and (self._activation == "paper"
                                            or all_finite(kin.a_bias_W))):
            return self._holding(kin, self._sw0 if stateful else None)
        p = np.asarray(kin.p_WT, dtype=float)
        J_v = np.asarray(kin.J, dtype=float)[:3]
        v = J_v @ np.asarray(kin.qd, dtype=float)
        p_b = self._R_BW @ (p - self._c_W)                                   # Eq 31, line 7
        sigma, g_W = superellipsoid_constraint(p, self._c_W, self._R_BW, *self._axes)  # Eq 30
        phi = np.array([sigma + self._K * float(g_W @ v)])                   # Eq 32, line 8
        switch, sw_next = self._sw.tick(phi, self.state(context) if stateful else self._sw0, self.T_s)
        rows = None
        if self._activation == "predictive":
            phi_free, l_W = superellipsoid_next_tick(p, v, kin.a_bias_W, self._c_W, self._R_BW,
                                                     *self._axes, self._K, self.T_s)
            rows = OneSideRows(phi=phi, phi_free=np.array([phi_free]), L=(l_W @ J_v)[None, :],
                               T_s=self.T_s,
                               reach_rate=reach_rates(phi, 1.0, self._u, switch))
            A, b = predictive_rows(rows)
        else:
            # Eq 34: L_g φ_w1 = K_w1 H_w1 J, H_w1 J = (R_BWᵀ C)ᵀ J_v = g_Wᵀ J_v; Eq 35, lines 10-11.
            A, b = one_side_smc(phi, self._K * (g_W @ J_v), 1.0, self._u, switch)
        active = pos(phi)
        task = TaskEquation(A=A, b=b, name=self.task_name,
                            diagnostics={"sigma": float(sigma), "phi": float(phi[0]),
                                         "active": float(active[0]), "hold": 0.0},
                            one_side=rows)
        return LevelResult(task, 0.0, {"sigma": [sigma], "phi": phi, "active": active,
                                       "p_b": p_b}, sw_next if stateful else None)

    def _holding(self, kin: Kinematics, x_next: np.ndarray | None) -> LevelResult:
        sigma, p_b = np.nan, np.full(3, np.nan)
        if all_finite(kin.p_WT) and np.shape(kin.p_WT) == (3,):
            p = np.asarray(kin.p_WT, dtype=float)
            p_b = self._R_BW @ (p - self._c_W)
            sigma = superellipsoid_constraint(p, self._c_W, self._R_BW, *self._axes)[0]
        return self.hold_result(kin, x_next, sigma=[sigma], phi=[np.nan], active=[0.0], p_b=p_b)
