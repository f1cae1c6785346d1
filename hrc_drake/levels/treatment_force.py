"""Level 1 of the guided cell: treatment force and tool orthogonality (conventional SMC).

001_920554ab7f6b80e6.txt §4.4, Eqs 29-34, Table lines 4, 6, 8-9:

    σ_1 = [F_t,z − F_z,ref,  F_t,α,  F_t,β] = 0                         (Eqs 29-31)
    φ_1 = σ_1 + K_1 σ̇_1,   Ḟ_t = (F_t − F_t,prev)/T_s                   (Eq 22, lines 4, 6)
    K_1 H_1 J_n q̈_c = −W̄_1 sign(φ_1) u_1⁺                               (Eq 33, lines 8-9)

H_1 selects the rows v_z, ω_x, ω_y of the tool twist J_n q̇ (tool frame, linear first); F_t,α,
F_t,β are the torques about the tool x and y axes; the treatment sensor's stiffness is folded
into W̄_1 (Eq 34).

Sign convention (the one that makes the paper's values work unchanged, F_z,ref = −10 N a push):
F_t is the wrench the tool exerts on the workpiece, in the tool frame T whose z axis points from
the surface to the tool. Pressing the tool 1 mm further into a surface of stiffness k then makes
F_t,z more negative by k·1 mm and, for every row, Ḟ_t = +K_t,s J_n q̇ with K_t,s > 0 (Eq 32), so
that the law above drives φ_1 to zero. (A sensor that reports the wrench on the tool, or a tool
frame with z towards the surface, flips these signs; the cell converts, hrc_drake/cells/guided.)

Switching (001 §7.4): sign by default; any hrc_drake.control.switching.Switching (tanh,
quasi-continuous, super-twisting, twisting) replaces sign(φ_1) in b_1, its memory (if any) in the
level's discrete state.

Optional lateral-force row (001 §7.4, the chattering-free experiment: "the following inequality
constraint is also included in Level 1 to adapt the tool position to the surface obstacles ...
fulfilled using the proposed one-side SMC. Details omitted for brevity"): with F_xy_max > 0,

    σ_1,xy = √(F_t,x² + F_t,y²) − F_xy,max ≤ 0,   φ_1,xy = σ_1,xy + K_1,z (F̄_t,x Ḟ_t,x + F̄_t,y Ḟ_t,y)
    v2m(pos(φ_1,xy)) K_1,z (F̄_t,x J_n,x + F̄_t,y J_n,y) q̈_c = −W̄_1,xy pos(φ_1,xy) u_1⁺

built like Level 2's row (Eq 38, F̄ = F/|F|, hrc_drake/control/lateral_force.py; 001 omits the
details, this is the reading here): the
tool yields along its lateral force when it exceeds F_xy,max (e.g. against an obstacle). The row
is appended as a fourth row (0 = 0 while inactive); W̄_1,xy is not in 001. Its switching is the
one-side form of the level's (sign → pos).

Hold (hrc_drake/levels/hold.py) while F_t is non-finite (on_sensor_loss="hold", the default) or
the kinematics are invalid; the differences and the switching memory restart afterwards.

Sensor loss, retreat option (project rule, not in 001 or 003): with on_sensor_loss="retreat",
while F_t is non-finite (sensor lost, or a stale reading the cell's guard turns into NaN) and the
kinematics are usable, the level holds its priority with the 6-row equation

    J_n q̈_c = −K_hold (J_n q̇ − v_target),   v_target = [0, 0, −sign(F_z,ref) v_r, 0, 0, 0]

(tool frame, linear rows first; v_r = retreat_speed, m/s; K_hold the hold gain): the tool twist
converges, time constant 1/K_hold, to a pure translation of speed v_r along the tool z axis
away from the surface, with no rotation. In both conventions F_z,ref is the pressing wrench, and
pressing further moves the tool along sign(F_z,ref) z, so "away" is −sign(F_z,ref) along z: +z in
the 001 convention above (F_z,ref < 0 a push, z from the surface to the tool) and −z in the
bimanual cell's (003 §4.6.2, F_z,ref = +20 N a push, the tool z pointing into the board).
F_z,ref = 0 has no away direction and is rejected with "retreat". Meant for a workpiece that
keeps moving (003's board, held by the other robot): stopping with the brush pressed on it could
crush it or lose contact uncontrolled, so the brush is lifted off instead. The equation is
flagged on "hold" = 1 and the differences and the switching memory restart afterwards, as after
a hold; invalid or non-finite kinematics still give the joint-space hold. on_sensor_loss="hold"
(default) is the hold above, unchanged.

Bias compensation (not in 001; `compensate_bias`): Eq 33 sets the tool-frame twist rate
H_1 J_n q̈_c, but the tool point accelerates by J_v q̈ + J̇_v q̇ (000 Eq 3), and 001 leaves the
J̇ q̇ term to the switching (§4.6: "the time derivative of the robot Jacobian is not required").
Along the tool axis that term grows with the square of the tool speed: a hand guiding at
0.2-0.3 m/s gives +0.06 to +0.12 m/s² along z_T (away from the plate) on the Sawyer, a third of
the force row's whole authority W̄_1,z u_1⁺ / K_1,z = 0.3 m/s², and the treatment force fell
3.4 N short of F_z,ref (beyond Eq 24's band; guided campaign seed 10). With compensate_bias the
force row reads

    K_1,z (H_1 J_n q̈_c)_z = −W̄_1,z sign(φ_1,z) u_1⁺ − K_1,z z_Tᵀ J̇_v q̇

(z_T the tool axis in world, J̇_v q̇ = Kinematics.a_bias_W, which Drake computes), so the
switching is left with the model errors only; the torque rows are unchanged.

Contact loss (project rule, not in 001; `contact_lost_fraction` > 0): 001's Level 1 has no
condition for a tool that has left the surface. In the air F_t = 0, so the force row keeps
accelerating along the tool axis and the torque rows see σ = 0 and leave the tool's rotation to
whatever turns it: a fast hand that rolled the tool off the plate left it spinning at 1.5 rad/s
and the arm ran 3.5 rad from its home (guided campaign). Once the tool has pushed with at least
half of |F_z,ref| (the latch, kept in the level's state and through a hold or retreat, which
restart only the force differences and the switching memory), a reading below contact_lost_fraction
|F_z,ref| (along the push) counts as lost contact and, until the tool pushes with half of
|F_z,ref| again, the level's three rows become

    H_1 J_n q̈_c = −K_hold (H_1 J_n q̇ − [sign(F_z,ref) v_a, 0, 0])

(v_a = reapproach_speed, m/s): the tool stops turning about its x and y axes and comes back
along its axis at v_a; the lateral motion and the yaw stay free for the levels below (the
operator). The mode is reported on "contact_lost"; the switching memory restarts with it.
A hold used to restart the latch as well, and the rule was then off after every sensor gap: a
treatment reading frozen for 0.42 s while a fast hand (2.5x the scripted speed) had lifted the
tool 2 cm off the plate left the force row accelerating along the tool axis in the air once the
readings returned, and the arm ran 3.8 rad from its home in 1 s (guided campaign, seed 144).
contact_lost_fraction = 0 turns the rule off (001 as written).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import Context

from hrc_drake.control.lateral_force import lateral_force_constraint
from hrc_drake.control.smc import equality_smc, modified_constraint, one_side_smc
from hrc_drake.control.switching import Switching, held, make_switching
from hrc_drake.levels import force_derivative
from hrc_drake.levels.base import LevelResult, PriorityLevel
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation

#: rows v_z, ω_x, ω_y of the tool twist (H_1 of Eq 32)
H1_ROWS = (2, 3, 4)
#: what the level outputs while F_t is non-finite (module docstring)
SENSOR_LOSS_MODES = ("hold", "retreat")


class TreatmentForceLevel(PriorityLevel):
    """Level 1 (001 Eq 33): treatment force F_z,ref and zero torques about the tool x, y axes.

    Inputs:  "kinematics", "F_t" (6: the treatment wrench, module docstring convention).
    Outputs: "task" (A_1 (3, n), b_1 (3); 4 rows with the lateral-force row), "sigma1" (3),
    "phi1" (3), "sigma1_xy" (1), "phi1_xy" (1), "active1_xy" (1) (NaN / 0 without the row),
    "contact_lost" (1: the contact-loss rows of the module docstring are output), "hold".
    Discrete state (period T_s, Table line 25): [F_t,prev (6), count, F_t,prev2 (6), switching
    memory, lateral-row switching memory, contact latch (1 once the tool has pushed with
    |F_z,ref|/2, 2 while the contact is lost)].

    Args: n joints; T_s (s); F_z_ref (N); K_1 (s, scalar or (3,)); W1_bar (scalar or (3,));
    u1_plus; switching: the switching of b_1 (001 §7.4; default sign), applied to φ_1,i /
    phi_scale_i (N, N m, N m: gives the rows of different units one width / one set of
    super-twisting gains; sign is unaffected); F_xy_max (N; None or <= 0: no lateral row),
    W1_xy_bar: its weight; on_sensor_loss: "hold" (default, the holding equation while F_t is
    non-finite) or "retreat" (the retreat equation of the module docstring, a project rule);
    retreat_speed (m/s, > 0): v_r of the retreat; contact_lost_fraction (in [0, 0.5), 0 = off)
    and reapproach_speed (m/s, > 0): the contact-loss rule of the module docstring;
    derivative_ticks: Ḟ_t over 1 tick (Table line 4) or 2 (hrc_drake/levels/force_derivative.py);
    compensate_bias: the force row's J̇ q̇ term of the module docstring (False = Eq 33 as written).
    """

    def __init__(self, n: int, T_s: float, F_z_ref: float, K_1: ArrayLike, W1_bar: ArrayLike,
                 u1_plus: float, hold_gain: float = DEFAULT_HOLD_GAIN,
                 switching: Switching | None = None, F_xy_max: float | None = None,
                 W1_xy_bar: float = 1.0, switching_xy: Switching | None = None,
                 phi_scale: ArrayLike = 1.0, on_sensor_loss: str = "hold",
                 retreat_speed: float = 0.02, contact_lost_fraction: float = 0.0,
                 reapproach_speed: float = 0.01, derivative_ticks: int = 1,
                 compensate_bias: bool = False) -> None:
        self._ticks = force_derivative.check_window(derivative_ticks)
        if not isinstance(compensate_bias, (bool, np.bool_)):
            raise ValueError(f"compensate_bias must be true or false, got {compensate_bias!r}")
        self._bias = bool(compensate_bias)
        if on_sensor_loss not in SENSOR_LOSS_MODES:
            raise ValueError(f"on_sensor_loss must be one of {SENSOR_LOSS_MODES}, got {on_sensor_loss!r}")
        try:
            v_r = float(retreat_speed)
        except (TypeError, ValueError):
            raise ValueError(f"retreat_speed must be a finite number > 0, got {retreat_speed!r}") from None
        if not (np.isfinite(v_r) and v_r > 0.0):
            raise ValueError(f"retreat_speed must be a finite number > 0, got {retreat_speed!r}")
        if on_sensor_loss == "retreat" and not (np.isfinite(float(F_z_ref)) and float(F_z_ref) != 0.0):
            raise ValueError(f"on_sensor_loss='retreat' needs a finite F_z_ref != 0 (its sign gives the "
                             f"away direction), got {F_z_ref!r}")
        if not (np.isfinite(contact_lost_fraction) and 0.0 <= contact_lost_fraction < 0.5):
            raise ValueError(f"contact_lost_fraction must be in [0, 0.5), got {contact_lost_fraction!r}")
        if not (np.isfinite(reapproach_speed) and reapproach_speed > 0.0):
            raise ValueError(f"reapproach_speed must be > 0, got {reapproach_speed!r}")
        self._lost_fraction = float(contact_lost_fraction)
        self._v_reapproach = float(reapproach_speed)
        self._on_loss = on_sensor_loss
        self._v_target = np.zeros(6)
        if on_sensor_loss == "retreat":
            self._v_target[2] = -np.sign(float(F_z_ref)) * v_r
        self._sw = switching or make_switching()
        self._sw0 = self._sw.initial_state(3)
        self._scale = np.broadcast_to(np.asarray(phi_scale, float), (3,)).copy()
        if not np.all(self._scale > 0):
            raise ValueError(f"phi_scale must be > 0, got {phi_scale}")
        self._F_xy = float(F_xy_max) if F_xy_max is not None and F_xy_max > 0 else None
        self._W_xy = float(W1_xy_bar)
        self._sw_xy = switching_xy or make_switching(one_side=True)
        if not self._sw_xy.one_side:
            raise ValueError("the lateral-force row needs a one-side switching")
        self._sw_xy0 = self._sw_xy.initial_state(1) if self._F_xy is not None else np.zeros(0)
        super().__init__(n, "treatment_force", hold_gain, T_s,
                         x0=np.concatenate([force_derivative.initial_state(), self._sw0, self._sw_xy0, [0.0]]))
        self._F_ref = float(F_z_ref)
        self._K1 = np.broadcast_to(np.asarray(K_1, float), (3,)).copy()
        self._W1 = np.broadcast_to(np.asarray(W1_bar, float), (3,)).copy()
        self._u1 = float(u1_plus)
        self._F = self.declare_input("F_t", 6)
        self.declare_outputs(("sigma1", 3), ("phi1", 3), ("sigma1_xy", 1), ("phi1_xy", 1), ("active1_xy", 1),
                             ("contact_lost", 1))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        F = np.asarray(self._F.Eval(context), dtype=float)
        nan3, nan1 = np.full(3, np.nan), np.full(1, np.nan)
        x = self.state(context)
        latch = x[-1:]
        # the contact latch is kept through a hold or retreat: a tool that had pushed and finds no
        # force when the readings return has lost contact (guided campaign seed 144, below)
        restart = np.concatenate([force_derivative.initial_state(), self._sw0, self._sw_xy0, latch])
        if self._on_loss == "retreat" and not all_finite(F) and kinematics_usable(kin):
            return LevelResult(self._retreat_equation(kin), 1.0,
                               dict(sigma1=nan3, phi1=nan3, sigma1_xy=nan1, phi1_xy=nan1,
                                    active1_xy=np.zeros(1), contact_lost=np.zeros(1)), restart)
        if not (all_finite(F) and kinematics_usable(kin)):
            return self.hold_result(kin, restart, sigma1=nan3, phi1=nan3, sigma1_xy=nan1, phi1_xy=nan1,
                                    active1_xy=np.zeros(1), contact_lost=np.zeros(1))
        k0 = force_derivative.STATE_SIZE
        k1 = k0 + self._sw0.size
        Fd, x_force = force_derivative.force_rate(F, x[:k0], self.T_s, self._ticks)
        rows = list(H1_ROWS)
        sigma = np.array([F[2] - self._F_ref, F[3], F[4]])
        push = float(np.sign(self._F_ref)) * F[2]          # > 0 while the tool pushes
        pushing = push >= 0.5 * abs(self._F_ref)
        phi = modified_constraint(sigma, Fd[rows], self._K1)
        # latch: 0 before the first push, 1 in contact, 2 lost (until the tool pushes again)
        if (self._lost_fraction > 0.0 and latch[0] > 0.5 and not pushing
                and (push < self._lost_fraction * abs(self._F_ref) or latch[0] > 1.5)):
            return self._contact_lost_result(kin, sigma, phi, x_force)
        latch = np.array([1.0 if (latch[0] > 0.5 or pushing) else 0.0])
        A = self._K1[:, None] * kin.J_n[rows]
        s, sw_next = self._sw.step(phi / self._scale, x[k0:k1], self.T_s)
        b = equality_smc(phi, self._W1, self._u1, held(s))
        if self._bias:      # the force row on the tool point's acceleration (Eq 3 with its J̇ q̇)
            b[0] -= self._K1[0] * float(kin.R_WT[:, 2] @ kin.a_bias_W)
        out = {"sigma1": sigma, "phi1": phi, "sigma1_xy": nan1, "phi1_xy": nan1, "active1_xy": np.zeros(1),
               "contact_lost": np.zeros(1)}
        x_next = np.concatenate([x_force, sw_next])
        if self._F_xy is not None:
            A_xy, b_xy, sig_xy, phi_xy, sw_xy_next = self._lateral_row(kin, F, Fd, x[k1:k1 + self._sw_xy0.size])
            A, b = np.vstack([A, A_xy]), np.concatenate([b, b_xy])
            out.update(sigma1_xy=np.array([sig_xy]), phi1_xy=np.array([phi_xy]),
                       active1_xy=np.array([1.0 if np.any(A_xy != 0.0) else 0.0]))
            x_next = np.concatenate([x_next, sw_xy_next])
        return LevelResult(TaskEquation(A, b, self.task_name), 0.0, out, np.concatenate([x_next, latch]))

    def _contact_lost_result(self, kin: Kinematics, sigma: np.ndarray, phi: np.ndarray,
                             x_force: np.ndarray) -> LevelResult:
        """The contact-loss rows (module docstring); the latch goes to 2 (lost) until the tool
        pushes with half of |F_z,ref| again; the switching memory restarts. σ_1 and φ_1 are
        reported as computed (the readings are valid), though no row uses them."""
        rows = list(H1_ROWS)
        A = np.array(kin.J_n, dtype=float)[rows]
        target = np.array([np.sign(self._F_ref) * self._v_reapproach, 0.0, 0.0])
        b = -self.hold_gain * (A @ np.asarray(kin.qd, dtype=float) - target)
        n = kin.J_n.shape[1]
        if self._F_xy is not None:
            A, b = np.vstack([A, np.zeros((1, n))]), np.concatenate([b, [0.0]])
        nan1 = np.full(1, np.nan)
        out = {"sigma1": sigma, "phi1": phi, "sigma1_xy": nan1, "phi1_xy": nan1,
               "active1_xy": np.zeros(1), "contact_lost": np.ones(1)}
        x_next = np.concatenate([x_force, self._sw0, self._sw_xy0, [2.0]])
        return LevelResult(TaskEquation(A, b, self.task_name), 0.0, out, x_next)

    def _retreat_equation(self, kin: Kinematics) -> TaskEquation:
        """J_n q̈_c = −K_hold (J_n q̇ − v_target) (module docstring, sensor loss), flagged "hold"."""
        A = np.array(kin.J_n, dtype=float, copy=True)
        b = -self.hold_gain * (A @ np.asarray(kin.qd, dtype=float) - self._v_target)
        return TaskEquation(A=A, b=b, name=self.task_name, diagnostics={"hold": 1.0})

    def _lateral_row(self, kin: Kinematics, F: np.ndarray, Fd: np.ndarray, x_sw: np.ndarray):
        """The one-side lateral-force row (module docstring): (A (1, n), b (1,), σ, φ, memory)."""
        sigma, phi, Lg = lateral_force_constraint(F[:2], Fd[:2], kin.J_n[0], kin.J_n[1], self._F_xy,
                                                  float(self._K1[0]))
        s, x_next = self._sw_xy.step(np.array([phi]), x_sw, self.T_s)
        A, b = one_side_smc(np.array([phi]), Lg, self._W_xy, self._u1, held(s))
        return A, b, sigma, phi, x_next
