"""Level 1 of the sanding cell: smooth approach and boundary constraints.

000_a0458bdf489b65e5.txt §3.2, Eqs 10-18, Table 1 lines 5-7 and 16-17:

    φ_d = ε_d − d − K_d1 ḋ ≤ 0,       ḋ = −nᵀ J_v q̇                          (Eqs 10, 11)
    φ_b = σ_b + K_b1 σ̇_b ≤ 0,          σ̇_b = Cᵀ R_wᵀ J_v q̇                     (Eqs 12-15)
    σ_b = −1 + |(x_w−x_c)/W|^m + |(y_w−y_c)/H|^m + |(z_w−z_c)/M|^m             (Eq 13)
    L_g φ_1 = [K_d1 nᵀ ; K_b1 Cᵀ R_wᵀ] J_v                                    (Eq 18)
    A_1 = diag(pos(φ_d), pos(φ_b)) L_g φ_1,   b_1 = −[pos(φ_d), pos(φ_b)]ᵀ u_1⁺   (Eq 17, 000 Eq 9)

The one-side SMC is `hrc_drake.control.smc.one_side_smc` with W = 1 (000 Eq 9 has no weight).
A_1 always has two rows (approach, boundary); an inactive constraint is a zero row (the trivial
0 = 0 of Eq 9 / 001 Eq 13), which uses no degree of freedom in the task-priority solver.

Activation (hrc_drake/control/one_side.py): "paper" is Eq 17 as written (rows active when φ > 0
now, b = −u_1⁺). "predictive" (default) attaches the one-tick prediction of both rows to the
TaskEquation and lets the solver activate a row whenever the command of all levels would make
φ > 0 at the next tick; the row then holds φ_{k+1} = 0 (or, when already violated, brings φ back
at the rate u_1⁺). Predictions: for φ_b, `superellipsoid_next_tick` (σ, ∇σ and the Hessian at the
predicted position); for φ_d the surface is taken as its tangent plane over one tick,
d' = d − n·T_s v', so φ_d' = ε_d − d + (T_s + K_d1) n·v' with v' = v + T_s (J̇_v q̇ + J_v q̈_c)
(the surface curvature over one tick, T_s² v_t²/(2R), is neglected).

Switching (001_920554ab7f6b80e6.txt §7.4, 001 Eq 13): pos by default (000 Eq 17 / Eq 9 exactly;
the level is then stateless). A one-side hrc_drake.control.switching.Switching (tanh, sat,
quasi-continuous, super-twisting, twisting made one-side) replaces pos(φ) row by row: in "paper"
mode b_1 = −W s(φ) u_1⁺ with the rows active where s(φ) > 0, i.e. where φ > 0 (one_side_smc);
in "predictive" mode a violated row (φ_k > 0) is brought back at the rate W s(φ_k) u_1⁺ instead
of W u_1⁺ (rule P2 of hrc_drake/control/one_side.py with s in place of pos; this reading is not in
000/001). A switching with memory keeps it in the level's discrete state (2 rows); the memory of a
row is reset while φ ≤ 0 (hrc_drake/control/super_twisting.py) and the whole memory restarts
whenever the level holds.

Frames: n (from the tool point towards the nearest surface point, 000 Fig. 2) and J_v are in the
world frame W (the robot base frame of the paper); R_w = R_WO is the workpiece rotation, and the
superellipsoid is expressed in the workpiece frame O with centre `center_O` (000 footnote 3: the
superellipsoid axes are the workpiece axes). W, H, M are the semi-axes, as Eq 13 makes them
(see hrc_drake/control/superellipsoid.py).

Readings chosen:
- ḋ is the robot-velocity estimate of Eq 11, not a backward difference of the measured d. 000
  assumes the workpiece still while the constraints act; here both rates are taken relative to
  the workpiece (not in 000): v = J_v q̇ − v_O(p), with v_O(p) = v_WO + ω_WO × (p − p_WO) the
  velocity of the workpiece's material point at the tool point, from the input "V_WO"
  (hrc_drake/systems/signals/pose_velocity.py explains why: without it a moving door is trailed
  by K_b1 |v| and approached K_d1 |v| closer than ε_d). V_WO = 0 (or the input unconnected) is
  000 Eqs 11 and 14 exactly. The one-tick predictions take the workpiece as moving at V_WO over
  the tick.
- `vision_valid` < 0.5, non-finite d / n / X_WO, or an invalid Kinematics make the level output
  the holding equation of hrc_drake/levels/hold.py (stop), flagged on the "hold" port; the
  paper does not say what to do with missing vision data.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context

from hrc_drake.control.one_side import ACTIVATIONS, OneSideRows, predictive_rows, reach_rates
from hrc_drake.control.smc import one_side_smc
from hrc_drake.control.superellipsoid import superellipsoid_constraint, superellipsoid_next_tick
from hrc_drake.control.switching import Switching, SwitchingFunction, make_switching, pos, require_one_side
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

#: Order of the "diagnostics" output (11; the last three: v_O(p) at the tool point, world, m/s).
DIAGNOSTICS = ("approach_phi", "approach_active", "boundary_sigma", "boundary_phi",
               "boundary_active", "tool_p_boundary_x", "tool_p_boundary_y", "tool_p_boundary_z",
               "workpiece_v_x", "workpiece_v_y", "workpiece_v_z")


def tool_velocity_relative(kin: Kinematics, v_workpiece_W: ArrayLike | None = None) -> np.ndarray:
    """v = J_v q̇ − v_O(p): the tool point's velocity relative to the workpiece (world frame;
    module docstring); v_workpiece_W = v_O(p), None for a still workpiece (000 Eq 11)."""
    v_W = np.asarray(kin.J, dtype=float)[:3] @ np.asarray(kin.qd, dtype=float)
    return v_W if v_workpiece_W is None else v_W - np.asarray(v_workpiece_W, dtype=float)


def workpiece_point_velocity(V_WO: ArrayLike, X_WO: RigidTransform, p_W: ArrayLike) -> np.ndarray:
    """v_O(p) = v_WO + ω_WO × (p − p_WO): the velocity of the workpiece-fixed point at p (world),
    from V_WO = [ω_WO, v_WO] (world frame, the origin's velocity)."""
    V = np.asarray(V_WO, dtype=float).reshape(6)
    return V[3:] + np.cross(V[:3], np.asarray(p_W, dtype=float) - X_WO.translation())


def approach_phi(kin: Kinematics, d: float, n_W: np.ndarray, eps_d: float, K_d1: float,
                 v_workpiece_W: ArrayLike | None = None) -> float:
    """000 Eqs 10-11: φ_d = ε_d − d − K_d1 ḋ with ḋ = −nᵀ v (Table 1 line 5), v the tool's
    velocity relative to the workpiece (`tool_velocity_relative`; J_v q̇ for a still one)."""
    v_W = tool_velocity_relative(kin, v_workpiece_W)
    return float(eps_d - d + K_d1 * float(np.asarray(n_W, dtype=float) @ v_W))


def boundary_values(kin: Kinematics, X_WO: RigidTransform, K_b1: float, W: float, H: float, M: float,
                    m: float, center_O: np.ndarray, v_workpiece_W: ArrayLike | None = None,
                    ) -> tuple[float, float, np.ndarray, np.ndarray]:
    """(σ_b, φ_b, g_W, p_w): 000 Eqs 12-15 for the tool point kin.p_WT — σ_b of Eq 13, φ_b = σ_b +
    K_b1 Cᵀ R_wᵀ J_v q̇ (Table 1 line 7), the gradient of σ_b w.r.t. the world position g_W = R_w C,
    and the tool position in the workpiece frame. The rate is relative to the workpiece
    (`tool_velocity_relative`)."""
    R_WO = X_WO.rotation().matrix()
    p_WO = X_WO.translation()
    center_W = p_WO + R_WO @ np.asarray(center_O, dtype=float)
    sigma_b, g_W = superellipsoid_constraint(kin.p_WT, center_W, R_WO.T, W, H, M, m)
    v_W = tool_velocity_relative(kin, v_workpiece_W)
    phi_b = sigma_b + K_b1 * float(g_W @ v_W)
    p_w = R_WO.T @ (np.asarray(kin.p_WT, dtype=float) - p_WO)
    return float(sigma_b), float(phi_b), g_W, p_w


def approach_and_boundary_task(kin: Kinematics, d: float, n_W: np.ndarray, X_WO: RigidTransform,
                               eps_d: float, K_d1: float, K_b1: float, u1_plus: float,
                               W: float, H: float, M: float, m: float,
                               center_O: np.ndarray, weights: ArrayLike = 1.0,
                               activation: str = "paper", T_s: float = 0.01,
                               switching: Switching | None = None,
                               switching_state: ArrayLike | None = None,
                               v_workpiece_W: ArrayLike | None = None,
                               follow_acceleration: float = 0.0,
                               ) -> tuple[TaskEquation, np.ndarray, np.ndarray, np.ndarray]:
    """(A_1, b_1) of 000 Eq 17, the 11 diagnostics, L_g φ_1 (2, n) and the next switching memory,
    for valid, finite inputs.

    Args:
        kin: robot kinematics (J_v = kin.J[:3], tool point kin.p_WT, q̇ = kin.qd).
        d: distance tool point → nearest surface point (m). n_W: unit vector along it (world).
        X_WO: workpiece (boundary) frame pose in world.
        eps_d (m), K_d1 (s), K_b1 (s): Eqs 10, 12. u1_plus: switching gain of Eq 17 (units of
            φ̇: m/s for φ_d, 1/s for the dimensionless φ_b; the paper uses one value, 0.65).
        W, H, M (m), m: superellipsoid semi-axes and exponent (Eq 13). center_O: its centre in O.
        weights: switching-gain weights W_in of 001 Eq 13 for the (approach, boundary) rows;
            1 reproduces 000 Eq 17, which has none.
        activation: "paper" (Eq 17) or "predictive" (module docstring). T_s: controller period
            (s), for the predictive rows and the switching.
        switching: a one-side Switching replacing pos(φ) (001 §7.4, module docstring); None:
            pos, 000 Eq 17. switching_state: its memory at this tick (size
            switching.state_size(2); None: its initial state).
        v_workpiece_W: velocity of the workpiece's point at the tool point (world, m/s;
            `workpiece_point_velocity`); None: a still workpiece (000 Eqs 11, 14).
        follow_acceleration: predictive rows only (`next_tick_rows`): a violated row is brought
            back at least as fast as a tool acceleration of this much (m/s²) changes it; 0: at
            000's W u_1⁺ alone.

    Returns:
        (task, diagnostics (11,), L_g φ_1 (2, n), next switching memory (empty without memory)).
    """
    J_v = np.asarray(kin.J, dtype=float)[:3]
    n = np.asarray(n_W, dtype=float)
    phi_d = approach_phi(kin, d, n, eps_d, K_d1, v_workpiece_W)
    sigma_b, phi_b, g_W, p_w = boundary_values(kin, X_WO, K_b1, W, H, M, m, center_O, v_workpiece_W)
    # Eq 18: L_g φ_1 = [K_d1 nᵀ ; K_b1 Cᵀ R_wᵀ] J_v ; Eq 17 / Table 1 lines 16-17.
    Lg = np.vstack([K_d1 * (n @ J_v), K_b1 * (g_W @ J_v)])
    phi = np.array([phi_d, phi_b])
    sw = require_one_side(switching, "ApproachAndBoundaryLevel")
    switch, sw_next = sw.tick(phi, sw.initial_state(2) if switching_state is None else switching_state, T_s)
    rows = None
    if activation == "predictive":
        rows = next_tick_rows(kin, d, n, X_WO, eps_d, K_d1, K_b1, u1_plus, W, H, M, m, center_O,
                              weights, T_s, phi, switch, v_workpiece_W, follow_acceleration)
        A, b = predictive_rows(rows)
    else:
        A, b = one_side_smc(phi, Lg, weights, u1_plus, switch)
    active = pos(phi)
    v_wp = np.zeros(3) if v_workpiece_W is None else np.asarray(v_workpiece_W, dtype=float)
    diag = np.array([phi_d, float(active[0]), sigma_b, phi_b, float(active[1]), *p_w, *v_wp])
    task = TaskEquation(A=A, b=b, name="approach_and_boundary",
                        diagnostics=dict(zip(DIAGNOSTICS, diag.tolist()), hold=0.0), one_side=rows)
    return task, diag, Lg, sw_next


def next_tick_rows(kin: Kinematics, d: float, n_W: np.ndarray, X_WO: RigidTransform,
                   eps_d: float, K_d1: float, K_b1: float, u1_plus: float,
                   W: float, H: float, M: float, m: float, center_O: np.ndarray,
                   weights: ArrayLike, T_s: float, phi: np.ndarray,
                   switch: SwitchingFunction = pos,
                   v_workpiece_W: ArrayLike | None = None,
                   follow_acceleration: float = 0.0) -> OneSideRows:
    """The one-tick prediction (hrc_drake/control/one_side.py, P1) of the approach and boundary
    rows (module docstring): φ_{k+1} ≈ φ_free + T_s L q̈_c.

    Relative to the workpiece, which moves on at v_workpiece_W over the tick (its acceleration
    and the turn of its axes over T_s neglected): the tool's relative velocity is
    v = J_v q̇ − v_workpiece_W and the relative displacement over the tick T_s (v + T_s a).

    The reaching rate of a violated row (φ > 0) is W switch(φ) u_1⁺ (module docstring; with
    ``pos`` the paper's W u_1⁺, 001 Eq 14), or, if larger, follow_acceleration |l| with l the
    row's gradient in the tool's acceleration (φ_{k+1} = φ_free + T_s l·a): the rate at which a
    tool acceleration of follow_acceleration (m/s²) reduces φ. Not in 000: a workpiece that
    speeds up (a door being moved) violates a held row by K |∇σ| a_wp T_s per tick, which the
    paper's rate u_1⁺ (0.0065 per tick) cannot remove once K |∇σ| a_wp > u_1⁺ (about 2 cm/s² for
    the boundary): the violation then builds up and the tool falls behind. A jump of the pose is
    still removed without a violent step: at most follow_acceleration. Rows with φ ≤ 0 keep
    W u_1⁺ (unused there, P2)."""
    J_v = np.asarray(kin.J, dtype=float)[:3]
    v = tool_velocity_relative(kin, v_workpiece_W)
    a0 = np.asarray(kin.a_bias_W, dtype=float)
    n = np.asarray(n_W, dtype=float)
    phi_d_free = eps_d - d + (T_s + K_d1) * float(n @ (v + T_s * a0))
    l_d = (T_s + K_d1) * n
    R_WO = X_WO.rotation().matrix()
    center_W = X_WO.translation() + R_WO @ np.asarray(center_O, dtype=float)
    phi_b_free, l_b = superellipsoid_next_tick(kin.p_WT, v, a0, center_W, R_WO.T, W, H, M, m,
                                               K_b1, T_s)
    p = np.asarray(phi, dtype=float)
    follow = float(follow_acceleration) * np.array([np.linalg.norm(l_d), np.linalg.norm(l_b)])
    return OneSideRows(phi=p, phi_free=np.array([phi_d_free, phi_b_free]),
                       L=np.vstack([l_d @ J_v, l_b @ J_v]), T_s=float(T_s),
                       reach_rate=np.maximum(reach_rates(p, weights, u1_plus, switch), follow))


class ApproachAndBoundaryLevel(PriorityLevel):
    """Level 1 (000 Eqs 10-18): one-side SMC on the approach (φ_d) and boundary (φ_b) constraints.

    Inputs:  "kinematics" (abstract Kinematics), "d" (1, m), "n_W" (3), "X_WO" (abstract
             RigidTransform: boundary frame = workpiece frame), "vision_valid" (1, > 0.5 valid),
             "V_WO" (6: the workpiece's [ω, v] in the world frame, rad/s and m/s of its origin;
             may be left unconnected: a still workpiece, 000 Eqs 11 and 14; non-finite: hold).
    Outputs: "task" (abstract TaskEquation, A (2, n), b (2,)),
             "diagnostics" (11: approach_phi, approach_active, boundary_sigma, boundary_phi,
             boundary_active, tool_p_boundary xyz, workpiece_v xyz = v_O(p) at the tool point), "hold" (1: 1 while the holding equation is
             output because an input was non-finite or invalid), "Lg_phi" (2n: the rows
             L_g φ_d and L_g φ_b of Eq 18, zero while holding; with the applied q̈_c they give
             the chattering band of 001 Eq 24, Δφ = T_s |L_g φ q̈_c|).
    No state with the default switching: Level 1 has no backward differences (Table 1 lines 5-7
    use ṗ = J q̇). The output is evaluated by the command integrator at its period T_s, which
    samples the whole chain. A `switching` with memory (001 §7.4) is the level's discrete state
    (period T_s): its memory for the (approach, boundary) rows, restarted while holding.

    `switching_weights` (approach, boundary): the W_in of 001 Eq 13, b_1 = −W pos(φ) u_1⁺.
    The default (1, 1) is 000 Eq 17 exactly. `activation`, `T_s`: see the module docstring;
    with "predictive" the "task" carries the rows' one-tick prediction and the solver decides
    which rows are active (its "one_side_active" output; the "approach_active",
    "boundary_active" diagnostics here are then the rows violated at this tick). In "paper"
    mode the sliding mode on φ_b needs
    W u_1⁺ > L_f φ_b ≈ σ̇_b + K_b1 vᵀ∇²σ_b v (001 Eq 14), which with 000's u_1⁺ = 0.65,
    K_b1 = 1.6, m = 4 only holds for slow outward motion near the boundary (a few cm/s).
    `switching`: a one-side Switching (make_switching(config, one_side=True)) replacing pos(φ);
    default pos (000 Eq 17). `follow_acceleration` (m/s², predictive only): a violated row comes
    back at least at the rate a tool acceleration of this much gives (`next_tick_rows`); 0: 000's
    W u_1⁺ alone.
    """

    def __init__(self, n: int, eps_d: float, K_d1: float, K_b1: float, u1_plus: float,
                 W: float, H: float, M: float, m: float, center_O: Sequence[float],
                 hold_gain: float = DEFAULT_HOLD_GAIN,
                 switching_weights: Sequence[float] = (1.0, 1.0),
                 activation: str = "paper", T_s: float = 0.01,
                 switching: Switching | None = None, follow_acceleration: float = 0.0) -> None:
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {ACTIVATIONS}, got {activation!r}")
        self._sw = switching or make_switching(one_side=True)
        if not self._sw.one_side:
            raise ValueError("ApproachAndBoundaryLevel needs a one-side switching "
                             "(make_switching(..., one_side=True))")
        self._sw0 = self._sw.initial_state(2)
        super().__init__(n, "approach_and_boundary", hold_gain, T_s,
                         x0=self._sw0 if self._sw0.size else None)
        for name, val in (("W", W), ("H", H), ("M", M)):
            if not (np.isfinite(val) and val > 0.0):
                raise ValueError(f"{name} must be > 0, got {val!r}")
        if not (np.isfinite(m) and m > 1.0):
            raise ValueError(f"m must be > 1, got {m!r}")
        w = np.asarray(switching_weights, dtype=float).reshape(2)
        if not np.all(np.isfinite(w) & (w > 0.0)):
            raise ValueError(f"switching_weights must be two values > 0, got {switching_weights!r}")
        if not (np.isfinite(follow_acceleration) and follow_acceleration >= 0.0):
            raise ValueError(f"follow_acceleration must be >= 0, got {follow_acceleration!r}")
        self._params = dict(eps_d=float(eps_d), K_d1=float(K_d1), K_b1=float(K_b1),
                            u1_plus=float(u1_plus), W=float(W), H=float(H), M=float(M),
                            m=float(m), center_O=np.asarray(center_O, dtype=float).reshape(3),
                            weights=w, activation=activation, T_s=self.T_s,
                            switching=self._sw, follow_acceleration=float(follow_acceleration))
        self._d = self.declare_input("d", 1)
        self._n_W = self.declare_input("n_W", 3)
        self._X_WO = self.declare_input("X_WO", RigidTransform())
        self._valid = self.declare_input("vision_valid", 1)
        self._V_WO = self.declare_input("V_WO", 6)
        self.declare_outputs(("diagnostics", len(DIAGNOSTICS)), "hold", ("Lg_phi", 2 * self.n))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        d = float(self._d.Eval(context)[0])
        n_W = np.asarray(self._n_W.Eval(context), dtype=float)
        X_WO: RigidTransform = self._X_WO.Eval(context)
        valid = float(self._valid.Eval(context)[0])
        V_WO = np.asarray(self._V_WO.Eval(context), dtype=float) if self._V_WO.HasValue(context) else None
        pose_ok = all_finite(X_WO.GetAsMatrix4())
        ok = (kinematics_usable(kin) and all_finite(d, n_W) and pose_ok and valid > 0.5
              and float(np.linalg.norm(n_W)) > 0.5 and (V_WO is None or all_finite(V_WO)))
        stateful = self._sw0.size > 0
        if ok:
            v_wp = None if V_WO is None else workpiece_point_velocity(V_WO, X_WO, kin.p_WT)
            task, diag, Lg, sw_next = approach_and_boundary_task(
                kin, d, n_W, X_WO, **self._params,
                switching_state=self.state(context) if stateful else None, v_workpiece_W=v_wp)
            return LevelResult(task, 0.0, {"diagnostics": diag, "Lg_phi": Lg.reshape(-1)},
                               sw_next if stateful else None)
        diag = self._holding_diagnostics(kin, d, n_W, X_WO, pose_ok)
        return self.hold_result(kin, self._sw0 if stateful else None,
                                diagnostics=diag, Lg_phi=np.zeros(2 * self.n))

    def _holding_diagnostics(self, kin: Kinematics, d: float, n_W: np.ndarray, X_WO: RigidTransform,
                             pose_ok: bool) -> np.ndarray:
        """Diagnostics while the level holds: φ_d, σ_b, φ_b and the tool position from the inputs
        that are still finite (with stale vision: on the last pose estimate), both constraints
        flagged inactive; NaN only for what a non-finite input makes incomputable."""
        P = self._params
        diag = np.full(len(DIAGNOSTICS), np.nan)
        if kinematics_usable(kin) and pose_ok:
            diag[2], diag[3], _, diag[5:8] = boundary_values(kin, X_WO, P["K_b1"], P["W"], P["H"], P["M"],
                                                            P["m"], P["center_O"])
            if all_finite(d, n_W) and float(np.linalg.norm(n_W)) > 0.5:
                diag[0] = approach_phi(kin, d, n_W, P["eps_d"], P["K_d1"])
        elif pose_ok and all_finite(kin.p_WT):
            diag[5:8] = X_WO.inverse().multiply(np.asarray(kin.p_WT, dtype=float))
        diag[[1, 4]] = 0.0
        diag[8:] = 0.0      # holding: the rates are not used
        return diag
