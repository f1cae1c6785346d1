"""Six-axis force/torque sensor modelled from the reaction wrench of a weld joint.

The guidance sensor of 000 (§5.1: an F/T sensor between the robot flange and the sander) is the
weld joint between a flange-side sensor body and the tool body. Drake reports, for every joint,
the reaction spatial force F_CJc_Jc on the joint's child body C at the child frame Jc (plant port
"reaction_forces"); in a discrete (SAP) plant it is computed from the step's inverse dynamics at
the pre-step state, so it contains everything acting on the tool: the hand, added weights,
contact with the workpiece, gravity and inertia.

What the sensor outputs ("wrench"), 000 footnote 4 ("the electronics of the F/T sensor has
filtered the force measurements and all disturbance forces have already been compensated, e.g.
the weight and inertia of the robot tool"), is the *external* wrench applied on the tool,

    F_ext = dH_tool/dt - F_gravity,tool - F_sensor->tool,

about the tool point P (the TCP), expressed in the tool frame T, order [Fx Fy Fz τx τy τz].
Sign convention: pushing the tool along its own +z (towards the surface) gives F_z > 0, so the
admittance of 000 Eq 22 moves the tool that way. The tool weight is compensated unless compensate_weight
is False (the tool body's mass and centre of mass from the plant's default inertia); the tool inertia term dH/dt is
compensated when the inputs "body_spatial_velocities" and "body_spatial_accelerations" are
connected (otherwise the static reading: tool at rest or moving slowly). The plant's sampled
reaction is computed at the *pre-step* state (q0, v0) of the last plant step, while its sampled
body poses and velocities are *post-step*; with the acceleration connected the sensor steps the
pose and velocity back by one plant time step (v0 = v1 - dt a, R0 = exp(-dt ω_mid) R1), which
makes the compensation exact to O(dt²) (verified in tests/systems/sensors/test_force_torque_sensor.py: 0.01 N at
90 m/s² tool acceleration). Without it the weight term carries an O(ω dt) orientation error
(about 0.015 N for a 1.5 kg tool turning at 1 rad/s with a 1 ms plant step).

Then, once per sensor period (discrete, own periodic event):
    measured = F_ext + bias + noise          (noise: seeded white Gaussian, std per axis)
    y       <- y + a (measured - y),  a = 1 - exp(-2π f_c period)   (first-order low-pass,
                                                 the sensor electronics' filter of footnote 4)
    wrench  = y, unless a fault is active.
Faults, list of (t_start, t_end, kind), active for t_start <= t < t_end:
    "nan":    wrench = NaN and valid = 0 (a detected dropout);
    "freeze": wrench and valid keep their last values (a silent stuck sensor: valid stays as it
              was, the sensor itself cannot tell).
The filter keeps running on the true signal during a fault, so the reading resumes cleanly.
A non-finite reaction (diverged simulation) gives wrench = NaN, valid = 0, filter untouched.
Before the plant's first step the sampled reaction port is exactly zero: such a sample is
skipped (the output stays at its initial zero reading) instead of reporting -(tool weight).
"""


# No `from __future__ import annotations`: yaml_load_typed reads the config dataclass's
# annotations as types.
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialForce, SpatialVelocity
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Joint, RigidBody, RotationalInertia, SpatialInertia
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, DiscreteValues, LeafSystem

FAULT_KINDS = ("nan", "freeze")


@dataclass
class ForceTorqueSensorConfig:
    """The configurable numbers of a ForceTorqueSensor. Defaults (none in the papers): the
    guidance sensor of the sanding cell (000 §5.1 Axia80; footnote 4: filtered, compensated):
    sample period 5 ms (200 Hz, twice the controller rate), 30 Hz first-order filter, no noise
    or bias, tool inertia compensated."""

    sensor_period: float = 0.005     # s
    cutoff_hz: float = 30.0          # Hz
    noise_std: list[float] = field(default_factory=lambda: [0.0] * 6)   # N, N m
    bias: list[float] = field(default_factory=lambda: [0.0] * 6)        # N, N m
    compensate_inertia: bool = True
    compensate_weight: bool = True   # False: the reading carries the weight of what hangs below

    def validate(self, prefix: str) -> None:
        """Raises ConfigError("<prefix>.<key>: …") for the first invalid value."""
        from hrc_drake.config import ConfigError, require_positive, require_vector

        require_positive(f"{prefix}.sensor_period", self.sensor_period)
        require_positive(f"{prefix}.cutoff_hz", self.cutoff_hz)
        if np.any(require_vector(f"{prefix}.noise_std", self.noise_std, 6) < 0):
            raise ConfigError(f"{prefix}.noise_std: must be >= 0 (got {self.noise_std})")
        require_vector(f"{prefix}.bias", self.bias, 6)

# State layout: [filter y (6), output wrench (6), valid (1), true wrench (6)]
_Y, _OUT, _VALID, _TRUE = slice(0, 6), slice(6, 12), 12, slice(13, 19)
_NX = 19


class ForceTorqueSensor(LeafSystem):
    """External wrench on the tool from the weld reaction, tool frame, weight compensated.

    Input ports (connect from the plant; `connect_to_plant` does it):
        "reaction_forces" (abstract list[SpatialForce], plant.get_reaction_forces_output_port()),
        "body_poses" (abstract list[RigidTransform], plant.get_body_poses_output_port()),
        "body_spatial_velocities", "body_spatial_accelerations" (abstract, optional: both
        connected -> tool inertia compensated too).
    Output ports:
        "wrench" (6): [Fx Fy Fz τx τy τz], N and N·m, about the tool point, tool frame.
        "valid" (1): 0 during a "nan" fault or a non-finite reaction.
        "wrench_true" (6): the compensated external wrench of the last sample without bias,
            noise, filter or faults (ground truth for tests and logs).
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        weld_joint: Joint,
        tool_body: RigidBody,
        tool_point_in_tool_body: ArrayLike,
        period: float,
        cutoff_hz: float | None = None,
        noise_std: ArrayLike | None = None,
        bias: ArrayLike | None = None,
        seed: int = 0,
        faults: Sequence[tuple[float, float, str]] = (),
        R_tool_body_to_tool: RotationMatrix | np.ndarray | None = None,
        compensate_weight: bool = True,
        carried_bodies: Sequence[RigidBody] = (),
    ) -> None:
        """
        Args:
            plant: the simulation plant (finalized), owner of ``weld_joint`` and ``tool_body``.
            weld_joint: the sensor weld between the flange-side sensor body and the tool body
                (the tool may be its child or its parent).
            tool_body: the tool body.
            tool_point_in_tool_body: p_BP (3,), the tool point about which torques are reported.
            period: sensor sample period (s), > 0.
            cutoff_hz: first-order low-pass cut-off (Hz); None or inf = unfiltered. 000 gives no
                value (the Axia80 filter is not reported).
            noise_std: (6,) white-noise standard deviation per axis (N, N·m); None = no noise.
            bias: (6,) constant offset per axis; None = zero.
            seed: noise seed; the noise of sample k is a pure function of (seed, k).
            faults: list of (t_start, t_end, kind) with kind "nan" or "freeze".
            R_tool_body_to_tool: R_BT, orientation of the tool (sensor) frame in the tool body
                frame; default identity (tool body frame = tool frame orientation).
            compensate_weight: subtract the tool body's weight (000 footnote 4); False = the raw
                reaction, weight included (001 §7.3 reports the guide sensor reading the weight
                of what hangs below it).
            carried_bodies: bodies the tool body carries through soft joints (e.g. a brush on its
                bristle spring): their mass and inertia, at the default context's relative
                pose, are added to the tool body's for the weight and inertia compensation.
        """
        super().__init__()
        if not plant.is_finalized():
            raise ValueError("plant must be finalized")
        if not (period > 0.0 and math.isfinite(period)):
            raise ValueError(f"period must be > 0, got {period}")
        B = tool_body
        if weld_joint.child_body().index() == B.index():
            self._sign = 1.0
        elif weld_joint.parent_body().index() == B.index():
            self._sign = -1.0  # reaction is on the sensor body: the tool gets the opposite
        else:
            raise ValueError(f"weld joint {weld_joint.name()!r} does not attach tool body {B.name()!r}")
        self._joint_index = int(weld_joint.index())
        self._body_index = int(B.index())
        self._period = float(period)

        ctx = plant.CreateDefaultContext()
        X_BJc = weld_joint.frame_on_child().CalcPose(ctx, B.body_frame())
        R_BT = (np.eye(3) if R_tool_body_to_tool is None else
                (R_tool_body_to_tool.matrix() if isinstance(R_tool_body_to_tool, RotationMatrix)
                 else np.asarray(R_tool_body_to_tool, dtype=float)))
        if R_BT.shape != (3, 3) or not np.allclose(R_BT.T @ R_BT, np.eye(3), atol=1e-9):
            raise ValueError("R_tool_body_to_tool must be a rotation matrix")
        p_BP = np.asarray(tool_point_in_tool_body, dtype=float).reshape(3)
        R_TB = R_BT.T
        self._R_TB = R_TB
        self._sR_TJc = self._sign * (R_TB @ X_BJc.rotation().matrix())
        self._S_PJc = _skew(R_TB @ (X_BJc.translation() - p_BP))
        M = B.default_spatial_inertia()  # about Bo, in B
        if carried_bodies:
            M = _composite_inertia(M, [C.default_spatial_inertia().ReExpress(
                C.body_frame().CalcPose(ctx, B.body_frame()).rotation()).Shift(
                -C.body_frame().CalcPose(ctx, B.body_frame()).translation()) for C in carried_bodies])
        self._mass = float(M.get_mass())
        p_BBcm = M.get_com()
        self._p_BBcm = p_BBcm.copy()
        self._S_PBcm = _skew(R_TB @ (p_BBcm - p_BP))
        self._I_cm_B = M.Shift(p_BBcm).CalcRotationalInertia().CopyToFullMatrix3()
        self._g_W = plant.gravity_field().gravity_vector().copy()
        self._mg_W = self._mass * self._g_W if compensate_weight else np.zeros(3)
        self._dt = float(plant.time_step())

        self._alpha = 1.0 if (cutoff_hz is None or math.isinf(cutoff_hz)) else \
            1.0 - math.exp(-2.0 * math.pi * float(cutoff_hz) * self._period)
        if cutoff_hz is not None and not cutoff_hz > 0.0:
            raise ValueError(f"cutoff_hz must be > 0, got {cutoff_hz}")
        self._noise_std = None
        if noise_std is not None:
            std = _vec6(noise_std, "noise_std")
            if np.any(std < 0.0):
                raise ValueError(f"noise_std must be >= 0, got {noise_std!r}")
            self._noise_std = std if std.any() else None
        self._bias = np.zeros(6) if bias is None else _vec6(bias, "bias")
        self._seed = int(seed)
        self._faults = []
        for f in faults:
            t0, t1, kind = float(f[0]), float(f[1]), str(f[2])
            if kind not in FAULT_KINDS or not t1 >= t0:
                raise ValueError(f"bad fault {f!r}: need (t_start <= t_end, kind in {FAULT_KINDS})")
            self._faults.append((t0, t1, kind))
        # Counter-based generator: the state of this Philox is overwritten from (seed, k) before
        # every draw, so it carries no simulation state.
        self._bitgen = np.random.Philox(key=self._seed)
        self._rng = np.random.Generator(self._bitgen)

        self._reaction_port = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._vel_port = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()]))
        self._acc_port = self.DeclareAbstractInputPort(
            "body_spatial_accelerations", AbstractValue.Make([SpatialAcceleration()]))
        x0 = np.zeros(_NX)
        x0[_VALID] = 1.0
        self._xi = self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        dep = {self.xd_ticket()}
        self.DeclareVectorOutputPort("wrench", 6, self._slice(_OUT), dep)
        self.DeclareVectorOutputPort("valid", 1, self._slice(slice(_VALID, _VALID + 1)), dep)
        self.DeclareVectorOutputPort("wrench_true", 6, self._slice(_TRUE), dep)

    # ------------------------------------------------------------------ wiring
    def connect_to_plant(self, builder: DiagramBuilder, plant: MultibodyPlant,
                         compensate_inertia: bool = True) -> None:
        """Connect the plant's reaction/pose (and, for inertia compensation, velocity and
        acceleration) output ports to this sensor."""
        builder.Connect(plant.get_reaction_forces_output_port(), self._reaction_port)
        builder.Connect(plant.get_body_poses_output_port(), self._poses_port)
        if compensate_inertia:
            builder.Connect(plant.get_body_spatial_velocities_output_port(), self._vel_port)
            builder.Connect(plant.get_body_spatial_accelerations_output_port(), self._acc_port)

    # ------------------------------------------------------------------ physics
    def external_wrench(self, F_reaction: SpatialForce, X_WB: RigidTransform,
                        V_WB: SpatialVelocity | None = None,
                        A_WB: SpatialAcceleration | None = None) -> np.ndarray:
        """F_ext (6,) on the tool about P in T from the weld reaction (pure function)."""
        # Reaction on the tool, shifted from Jc to P, in T: f_r, t_r = R f + p_PJc x R f.
        f_r = self._sR_TJc @ F_reaction.translational()
        t_r = self._sR_TJc @ F_reaction.rotational() + self._S_PJc @ f_r
        R_WB = X_WB.rotation().matrix()
        inertia = V_WB is not None and A_WB is not None
        if inertia:
            dt = self._dt
            w_W = V_WB.rotational()
            al_W = A_WB.rotational()
            if dt > 0.0:
                # Back to the pre-step state the reaction was computed at (O(dt^2) accurate):
                # v0 = v1 - dt a, R0 = exp(-dt ω_mid) R1.
                R_WB = _rotation_exp(-dt * (w_W - 0.5 * dt * al_W)) @ R_WB
                w_W = w_W - dt * al_W
        R_BW = R_WB.T
        f_g = self._R_TB @ (R_BW @ self._mg_W)
        out = np.empty(6)
        out[:3] = -f_r - f_g
        out[3:] = -t_r - self._S_PBcm @ f_g
        if inertia:
            w = R_BW @ w_W
            al = R_BW @ al_W
            a_Bo = R_BW @ A_WB.translational()
            c = self._p_BBcm
            a_cm = a_Bo + _cross(al, c) + _cross(w, _cross(w, c))
            I = self._I_cm_B
            f_in = self._R_TB @ (self._mass * a_cm)
            out[:3] += f_in
            out[3:] += self._R_TB @ (I @ al + _cross(w, I @ w)) + self._S_PBcm @ f_in
        return out

    def _noise(self, k: int) -> np.ndarray:
        bg = self._bitgen
        st = bg.state
        st["state"]["counter"][:] = (k & 0xFFFFFFFFFFFFFFFF, 0, 0, 0)
        st["buffer_pos"] = 4
        st["has_uint32"] = 0
        bg.state = st
        return self._rng.standard_normal(6) * self._noise_std

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._xi).get_value()
        y = x.copy()
        t = context.get_time()
        reactions = self._reaction_port.Eval(context)
        F_r = reactions[self._joint_index]
        f_raw = F_r.translational()
        t_raw = F_r.rotational()
        if not (f_raw.any() or t_raw.any()) and self._g_W.any():
            return  # the plant has not stepped yet: no sample (see module docstring)
        X_WB = self._poses_port.Eval(context)[self._body_index]
        V = A = None
        if self._vel_port.HasValue(context) and self._acc_port.HasValue(context):
            V = self._vel_port.Eval(context)[self._body_index]
            A = self._acc_port.Eval(context)[self._body_index]
        w_true = self.external_wrench(F_r, X_WB, V, A)
        kind = None
        for t0, t1, k in self._faults:
            if t0 <= t < t1:
                kind = k
                if k == "nan":
                    break
        if not math.isfinite(float(w_true.sum())):
            y[_TRUE] = w_true
            y[_OUT] = np.nan
            y[_VALID] = 0.0
        else:
            meas = w_true + self._bias
            if self._noise_std is not None:
                meas = meas + self._noise(int(round(t / self._period)))
            filt = x[_Y] + self._alpha * (meas - x[_Y])
            y[_Y] = filt
            y[_TRUE] = w_true
            if kind == "nan":
                y[_OUT] = np.nan
                y[_VALID] = 0.0
            elif kind == "freeze":
                pass  # output and valid keep their last values
            else:
                y[_OUT] = filt
                y[_VALID] = 1.0
        discrete_state.get_mutable_vector(self._xi).SetFromVector(y)

    def _slice(self, sl):
        def calc(context: Context, output: BasicVector) -> None:
            output.SetFromVector(context.get_discrete_state(self._xi).get_value()[sl])
        return calc


def _skew(p: np.ndarray) -> np.ndarray:
    """[p]x, so that [p]x f = p x f."""
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors (np.cross is ~10x slower on 3-vectors)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _rotation_exp(theta: np.ndarray) -> np.ndarray:
    """Rotation matrix exp([θ]x) (Rodrigues)."""
    a = float(np.sqrt(theta @ theta))
    if a < 1e-12:
        return np.eye(3)
    k = theta / a
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(a) * K + (1.0 - math.cos(a)) * (K @ K)


def _vec6(v: ArrayLike, name: str) -> np.ndarray:
    a = np.broadcast_to(np.asarray(v, dtype=float), (6,)).copy()
    if not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite, got {v!r}")
    return a


def _composite_inertia(M: SpatialInertia, others: Sequence[SpatialInertia]) -> SpatialInertia:
    """The spatial inertia of several bodies, all about the same point Bo and in the same frame B."""
    mass = M.get_mass() + sum(o.get_mass() for o in others)
    com = (M.get_mass() * M.get_com() + sum(o.get_mass() * o.get_com() for o in others)) / mass
    I_Bo = M.CalcRotationalInertia().CopyToFullMatrix3() + sum(
        o.CalcRotationalInertia().CopyToFullMatrix3() for o in others)
    I_cm = I_Bo - mass * (float(com @ com) * np.eye(3) - np.outer(com, com))
    return SpatialInertia.MakeFromCentralInertia(mass, com, RotationalInertia(
        I_cm[0, 0], I_cm[1, 1], I_cm[2, 2], I_cm[0, 1], I_cm[0, 2], I_cm[1, 2]))


def add_force_torque_sensor(builder: DiagramBuilder, plant: MultibodyPlant, name: str, weld_joint: Joint,
                            tool_body: RigidBody, tool_point_in_tool_body: ArrayLike,
                            cfg: ForceTorqueSensorConfig, seed: int = 0,
                            faults: Sequence[tuple[float, float, str]] = (),
                            R_tool_body_to_tool: RotationMatrix | np.ndarray | None = None,
                            carried_bodies: Sequence[RigidBody] = ()) -> ForceTorqueSensor:
    """A ForceTorqueSensor with the numbers of `cfg`, added to `builder` as `name` and connected to
    `plant` (inertia compensation as cfg.compensate_inertia)."""
    sensor = builder.AddNamedSystem(name, ForceTorqueSensor(
        plant, weld_joint, tool_body, tool_point_in_tool_body, period=cfg.sensor_period,
        cutoff_hz=cfg.cutoff_hz, noise_std=cfg.noise_std, bias=cfg.bias, seed=seed, faults=faults,
        R_tool_body_to_tool=R_tool_body_to_tool, compensate_weight=cfg.compensate_weight,
        carried_bodies=carried_bodies))
    sensor.connect_to_plant(builder, plant, compensate_inertia=cfg.compensate_inertia)
    return sensor
