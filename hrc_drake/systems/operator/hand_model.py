"""HandModel: the human operator of 000 §5.3, holding the tool through a spring-damper.

000's operator guides the tool through the guidance sensor (000 §3.4.1, Eq. 20: the admittance
turns the measured force into tool speed) and, in the first experiment, "places a weight of about
0.175 Kg in the robotic arm end-effector" at t ≈ 2.3 s (000 §5.3, Fig. 5a). Here that person is a
scripted LeafSystem whose force is applied to the tool body of the plant as an
ExternallyAppliedSpatialForce, so the guidance sensor (the reaction of the sensor weld) measures
it physically, together with contact and inertia.

Model (not in 000; chosen to resemble a person's hand, values in the cell config):
- While a hand segment is attached, the hand moves along a scripted path p_h(t) that starts at
  p_anchor, the grip point's position when the hand grabbed the tool (t_attach), and blends with
  minimum-jerk legs through the segment's waypoints (displacements from p_anchor or absolute
  world positions, m; people move point to point with bell-shaped speed profiles).
- The hand pulls the grip point with a spring-damper F = K (p_h − p_g) + D (ṗ_h − ṗ_g), saturated
  in norm at max_force (≈ 50 N, what a person comfortably pushes with one hand), plus a scripted
  torque about the tool z axis (yaw guidance, saturated at max_torque).
- At t_detach the hand lets go over release_time (force ramps to zero).
- Placed weights: a mass m on the tool from t_on to t_off adds m g downwards at the grip point.

Inputs:  "body_poses", "body_spatial_velocities" (plant outputs).
Outputs: "applied_forces" (abstract list of ExternallyAppliedSpatialForce on the tool body, for
         the plant's applied_spatial_force input), "F_hand_W" (6: [f τ] of hand + weights, world
         frame, about the grip point), "hand_target_W" (3: p_h; the grip position when no hand holds the tool), "attached" (1).
Discrete state (updated every `period`): [active segment index + 1 (0 = none), p_anchor (3)].
"""


import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem, ValueProducer

from hrc_drake.control.min_jerk import min_jerk

GRAVITY = 9.81


@dataclass
class HandWaypoint:
    """Where the hand is at time t: p (m, world frame) is the displacement from the grip position
    at attach, or, with absolute = True, a world position."""

    t: float = 0.0
    p: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    absolute: bool = False


@dataclass
class HandSegment:
    """One grasp of the tool: attached over [t_attach, t_detach), following the waypoints.

    yaw_torque: [[t, τ_z], ...] piecewise-linear torque about the tool z axis (N m), 0 if empty.
    interpolation: "min_jerk" (the hand stops at every waypoint) or "linear" (constant speed
        along each leg: a continuous stroke).
    """

    t_attach: float = 0.0
    t_detach: float = 1.0
    waypoints: list[HandWaypoint] = field(default_factory=list)
    yaw_torque: list[list[float]] = field(default_factory=list)
    interpolation: str = "min_jerk"


@dataclass
class PlacedWeight:
    """A mass (kg) resting on the tool from t_on to t_off (s; t_off < 0 = until the end)."""

    t_on: float = 0.0
    t_off: float = -1.0
    mass: float = 0.175


@dataclass
class OperatorScript:
    """What the operator does during a run."""

    segments: list[HandSegment] = field(default_factory=list)
    weights: list[PlacedWeight] = field(default_factory=list)

    def validate(self, prefix: str = "operator") -> None:
        from hrc_drake.config import ConfigError

        t_prev = -math.inf
        for i, s in enumerate(self.segments):
            key = f"{prefix}.segments[{i}]"
            if not (math.isfinite(s.t_attach) and math.isfinite(s.t_detach) and s.t_detach > s.t_attach):
                raise ConfigError(f"{key}: need finite t_attach < t_detach (got {s.t_attach}, {s.t_detach})")
            if s.interpolation not in ("min_jerk", "linear"):
                raise ConfigError(f"{key}.interpolation: must be 'min_jerk' or 'linear' (got {s.interpolation!r})")
            if s.t_attach < t_prev:
                raise ConfigError(f"{key}.t_attach: segments must be in time order and not overlap")
            t_prev = s.t_detach
            tw = s.t_attach
            for j, w in enumerate(s.waypoints):
                if len(w.p) != 3 or not np.all(np.isfinite(w.p)):
                    raise ConfigError(f"{key}.waypoints[{j}].p: must be 3 finite values (got {w.p})")
                if not (math.isfinite(w.t) and w.t >= tw):
                    raise ConfigError(f"{key}.waypoints[{j}].t: waypoints must be in time order, after t_attach")
                tw = w.t
            for j, row in enumerate(s.yaw_torque):
                if len(row) != 2 or not np.all(np.isfinite(row)):
                    raise ConfigError(f"{key}.yaw_torque[{j}]: must be [t, tau] (got {row})")
        for i, w in enumerate(self.weights):
            if not (math.isfinite(w.mass) and w.mass >= 0):
                raise ConfigError(f"{prefix}.weights[{i}].mass: must be >= 0 (got {w.mass})")

    def end_time(self) -> float:
        return max([s.t_detach for s in self.segments], default=0.0)


def force_at(body_index, p_BG: np.ndarray, f_W: np.ndarray, tau_W: np.ndarray) -> ExternallyAppliedSpatialForce:
    """The hand's wrench (world frame, N and N m) applied at point G of the body (p_BG in its frame)."""
    force = ExternallyAppliedSpatialForce()
    force.body_index = body_index
    force.p_BoBq_B = p_BG
    force.F_Bq_W = SpatialForce(tau=tau_W, f=f_W)
    return force


def _interp_torque(ts: np.ndarray, vs: np.ndarray, t: float) -> float:
    """The yaw torque of a segment's table (times ts, values vs) at t: linear, 0 outside it."""
    if not ts.size or t < ts[0] or t > ts[-1]:
        return 0.0
    return float(np.interp(t, ts, vs, left=0.0, right=0.0))


@dataclass
class HandParameters:
    """Spring-damper hand (not in 000; chosen): stiffness N/m, damping N s/m, saturation N,
    torque saturation N m, release ramp s, state update period s."""

    stiffness: float = 300.0
    damping: float = 20.0
    max_force: float = 50.0
    max_torque: float = 5.0
    release_time: float = 0.15
    period: float = 0.01

    def validate(self, prefix: str = "hand") -> None:
        """Raises ConfigError("<prefix>.<key>: ...") for the first invalid value."""
        from hrc_drake.config import require_nonnegative, require_positive

        for k in ("stiffness", "damping", "max_force", "max_torque"):
            require_nonnegative(f"{prefix}.{k}", getattr(self, k))
        require_positive(f"{prefix}.release_time", self.release_time)
        require_positive(f"{prefix}.period", self.period)


@dataclass
class OperatorConfig:
    """What the scripted operator of an experiment does, as configuration (000 §5.3 for the
    weight; the rest not in 000). Read by the experiments' `operator_script(cfg)`
    (hrc_drake/cells/sanding/experiments.py); the hand's spring itself is HandParameters.

    weight_mass: mass placed on the tool in the first experiment (kg; 000 §5.3: "a weight of
        about 0.175 Kg"); 0 = no weight.
    weight_time: when it is placed (s; 000 §5.3: "at around 2.3s").
    push_scale: scales how far beyond a face of the allowed region (or below the surface) the
        hand aims in a push, hence the force it builds up against the stopped tool,
        F ≈ stiffness · push_scale · depth (still saturated at HandParameters.max_force);
        0 = the hand stops at the faces without pushing. Not in 000.
    speed_scale: scales the hand's speeds: the waypoint times of every hand segment, measured
        from its t_attach, are divided by it (the segment's attach and detach times, tied to the
        experiment's timeline, are kept). Not in 000.
    """

    weight_mass: float = 0.175
    weight_time: float = 2.3
    push_scale: float = 1.0
    speed_scale: float = 1.0

    def validate(self, prefix: str = "operator") -> None:
        """Raises ConfigError("operator.<key>: ...") for the first invalid value."""
        from hrc_drake.config import require_nonnegative, require_positive

        for key in ("weight_mass", "weight_time", "push_scale"):
            require_nonnegative(f"{prefix}.{key}", getattr(self, key))
        require_positive(f"{prefix}.speed_scale", self.speed_scale)

    def segment(self, seg: "HandSegment") -> "HandSegment":
        """`seg` with its waypoint times compressed by speed_scale about t_attach."""
        k = 1.0 / float(self.speed_scale)
        wps = [HandWaypoint(t=seg.t_attach + (w.t - seg.t_attach) * k, p=list(w.p), absolute=w.absolute)
               for w in seg.waypoints]
        return HandSegment(t_attach=seg.t_attach, t_detach=seg.t_detach, waypoints=wps,
                           yaw_torque=[list(r) for r in seg.yaw_torque], interpolation=seg.interpolation)


class _SegmentPath:
    """A HandSegment read once, for the hand's path at every plant step: p_h(t), ṗ_h(t) are
    minimum-jerk (or linear) legs between consecutive waypoints, starting at the anchor (the grip
    position when the hand grabbed the tool) at t_attach; the yaw torque is linear in its table."""

    def __init__(self, seg: HandSegment) -> None:
        self.t_attach = float(seg.t_attach)
        self.t_detach = float(seg.t_detach)
        self.linear = seg.interpolation == "linear"
        self.waypoints = [(float(w.t), float(w.p[0]), float(w.p[1]), float(w.p[2]), bool(w.absolute))
                          for w in seg.waypoints]
        self.torque_t = np.array([r[0] for r in seg.yaw_torque], float)
        self.torque_v = np.array([r[1] for r in seg.yaw_torque], float)

    def position(self, a0: float, a1: float, a2: float, t: float) -> tuple[tuple, tuple]:
        """(p_h, ṗ_h) at t for the anchor (a0, a1, a2), as two 3-tuples."""
        t_prev, p0, p1, p2 = self.t_attach, a0, a1, a2
        for wt, x, y, z, absolute in self.waypoints:
            q0, q1, q2 = (x, y, z) if absolute else (a0 + x, a1 + y, a2 + z)
            if t < wt:
                dur = wt - t_prev
                if dur <= 0:
                    return (q0, q1, q2), (0.0, 0.0, 0.0)
                if self.linear:
                    h, hd = (t - t_prev) / dur, 1.0
                else:
                    h, hd = min_jerk((t - t_prev) / dur)
                d0, d1, d2 = q0 - p0, q1 - p1, q2 - p2
                return (p0 + d0 * h, p1 + d1 * h, p2 + d2 * h), (d0 * hd / dur, d1 * hd / dur, d2 * hd / dur)
            t_prev, p0, p1, p2 = wt, q0, q1, q2
        return (p0, p1, p2), (0.0, 0.0, 0.0)

    def torque(self, t: float) -> float:
        """The yaw torque at t (N m, before the hand's saturation)."""
        return _interp_torque(self.torque_t, self.torque_v, t)


class HandModel(LeafSystem):
    """Scripted operator hand + placed weights acting on the tool body (see module docstring).

    The hand's (f, τ, p_h) is computed once per context, in a cache entry that depends on the
    time, the discrete state and the two inputs, and read by all three outputs.

    Args:
        plant: the cell's MultibodyPlant (finalized).
        grip_frame: frame of the tool body where the hand holds it (and weights rest).
        script: the OperatorScript (read at construction: later changes to it are not seen).
        params: HandParameters.
    """

    def __init__(self, plant: MultibodyPlant, grip_frame: Frame, script: OperatorScript,
                 params: HandParameters | None = None) -> None:
        super().__init__()
        script.validate()
        self._script = script
        self._p = params or HandParameters()
        body = grip_frame.body()
        self._body_index = body.index()
        self._X_BG = grip_frame.GetFixedPoseInBodyFrame()
        self._p_BG = self._X_BG.translation().copy()
        self._z_BG = self._X_BG.rotation().matrix()[:, 2].copy()
        self._body_i = int(self._body_index)
        # the numbers read at every plant step, as Python floats
        self._k_pBG = tuple(self._p_BG.tolist())
        self._k_zBG = tuple(self._z_BG.tolist())
        self._paths = [_SegmentPath(s) for s in script.segments]
        self._windows = [(p.t_attach, p.t_detach + self._p.release_time) for p in self._paths]
        self._weights = [(float(w.t_on), float(w.t_off), w.mass * GRAVITY) for w in script.weights]
        self._k = (float(self._p.stiffness), float(self._p.damping), float(self._p.max_force),
                   float(self._p.max_torque), float(self._p.release_time))
        self._force = force_at(self._body_index, self._p_BG, np.zeros(3), np.zeros(3))  # output template
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._vels = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()]))
        self._state = self.DeclareDiscreteState(4)
        self.DeclarePeriodicDiscreteUpdateEvent(self._p.period, 0.0, self._update)
        inputs = {self.input_port_ticket(self._poses.get_index()),
                  self.input_port_ticket(self._vels.get_index())}
        self._hand_cache = self.DeclareCacheEntry(
            "hand and weights (f_W, tau_W, p_h)",
            ValueProducer(allocate=lambda: AbstractValue.Make(_NO_HAND), calc=self._calc_hand),
            {self.time_ticket(), self.xd_ticket()} | inputs)
        hand = {self._hand_cache.ticket()}
        self.DeclareAbstractOutputPort(
            "applied_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_forces, prerequisites_of_calc=hand)
        self.DeclareVectorOutputPort("F_hand_W", 6, self._calc_wrench, prerequisites_of_calc=hand)
        self.DeclareVectorOutputPort("hand_target_W", 3, self._calc_target,
                                     prerequisites_of_calc=hand | inputs)
        self.DeclareVectorOutputPort("attached", 1, self._calc_attached,
                                     prerequisites_of_calc={self.time_ticket(), self.xd_ticket()})

    # ----------------------------------------------------------------- helpers
    def _grip(self, context: Context) -> tuple[tuple, tuple, tuple]:
        """Grip point G in world: p_WG, its velocity v_WG and the grip frame's z axis, as 3-tuples
        (runs at every plant step: scalar arithmetic on the pose's and velocity's coefficients)."""
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz) = \
            self._poses.Eval(context)[self._body_i].GetAsMatrix34().tolist()
        wx, wy, wz, vx, vy, vz = self._vels.Eval(context)[self._body_i].get_coeffs().tolist()
        g0, g1, g2 = self._k_pBG
        q0 = r00 * g0 + r01 * g1 + r02 * g2        # p_BG_W = R_WB p_BG
        q1 = r10 * g0 + r11 * g1 + r12 * g2
        q2 = r20 * g0 + r21 * g1 + r22 * g2
        z0, z1, z2 = self._k_zBG
        return ((px + q0, py + q1, pz + q2),
                (vx + (wy * q2 - wz * q1), vy + (wz * q0 - wx * q2), vz + (wx * q1 - wy * q0)),  # v + ω x p
                (r00 * z0 + r01 * z1 + r02 * z2, r10 * z0 + r11 * z1 + r12 * z2,
                 r20 * z0 + r21 * z1 + r22 * z2))

    def _segment_at(self, t: float) -> int:
        """Index of the segment whose [t_attach, t_detach + release) contains t, or -1."""
        for i, (t0, t1) in enumerate(self._windows):
            if t0 <= t < t1:
                return i
        return -1

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = np.array(context.get_discrete_state(0).get_value())
        t = context.get_time()
        k = self._segment_at(t)
        if k < 0:
            x[0] = 0.0
        elif int(x[0]) != k + 1:
            p_WG, _, _ = self._grip(context)
            x[0] = k + 1
            x[1:4] = p_WG
        discrete_state.get_mutable_vector(0).SetFromVector(x)

    def _hand(self, context: Context) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(f_W, τ_W, p_h) of hand + weights at the grip point (p_h None: no hand holds the tool)."""
        f, tau, p_h = self._hand_cache.Eval(context)
        return np.array(f), np.array(tau), (None if p_h is None else np.array(p_h))

    def _calc_hand(self, context: Context, value: AbstractValue) -> None:
        """The cache entry: ((f_W), (τ_W), p_h or None) as 3-tuples of floats."""
        t = context.get_time()
        k_, a0, a1, a2 = context.get_discrete_state(0).get_value().tolist()
        f0 = f1 = f2 = 0.0
        tau = _ZERO3
        p_h = None
        k = int(k_) - 1
        if k >= 0:
            (g0, g1, g2), (u0, u1, u2), (z0, z1, z2) = self._grip(context)
            seg = self._paths[k]
            p_h, (w0, w1, w2) = seg.position(a0, a1, a2, t)
            K, D, f_max, tau_max, release = self._k
            h0, h1, h2 = K * (p_h[0] - g0) + D * (w0 - u0), K * (p_h[1] - g1) + D * (w1 - u1), \
                K * (p_h[2] - g2) + D * (w2 - u2)
            nf = math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
            if nf > f_max:
                r = f_max / nf
                h0, h1, h2 = h0 * r, h1 * r, h2 * r
            tz = min(max(seg.torque(t), -tau_max), tau_max)
            scale = 1.0
            if t >= seg.t_detach:
                scale = max(0.0, 1.0 - (t - seg.t_detach) / release)
            f0, f1, f2 = f0 + scale * h0, f1 + scale * h1, f2 + scale * h2
            st = scale * tz
            tau = (0.0 + st * z0, 0.0 + st * z1, 0.0 + st * z2)
        for t_on, t_off, mg in self._weights:
            if t >= t_on and (t_off < 0 or t < t_off):
                f2 -= mg
        value.set_value(((f0, f1, f2), tau, p_h))

    # ----------------------------------------------------------------- outputs
    def _calc_forces(self, context: Context, out: AbstractValue) -> None:
        f, tau, _ = self._hand_cache.Eval(context)
        force = self._force                     # a template: set_value copies it
        force.F_Bq_W = SpatialForce(tau + f)    # [τ f]
        out.set_value([force])

    def _calc_wrench(self, context: Context, out: BasicVector) -> None:
        f, tau, _ = self._hand_cache.Eval(context)
        out.SetFromVector(f + tau)

    def _calc_target(self, context: Context, out: BasicVector) -> None:
        p_h = self._hand_cache.Eval(context)[2]
        out.SetFromVector(self._grip(context)[0] if p_h is None else p_h)

    def _calc_attached(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector([1.0 if context.get_discrete_state(0).get_value()[0] > 0 else 0.0])


_ZERO3 = (0.0, 0.0, 0.0)
_NO_HAND = (_ZERO3, _ZERO3, None)


def add_hand(builder, plant: MultibodyPlant, grip_frame: Frame, script: OperatorScript,
             params: HandParameters, name: str = "operator_hand") -> HandModel:
    """Adds a HandModel on `grip_frame` and wires it to `plant` (body poses and velocities in,
    the ExternallyAppliedSpatialForce out)."""
    hand = builder.AddNamedSystem(name, HandModel(plant, grip_frame, script, params))
    builder.Connect(plant.get_body_poses_output_port(), hand.GetInputPort("body_poses"))
    builder.Connect(plant.get_body_spatial_velocities_output_port(),
                    hand.GetInputPort("body_spatial_velocities"))
    builder.Connect(hand.GetOutputPort("applied_forces"), plant.get_applied_spatial_force_input_port())
    return hand
