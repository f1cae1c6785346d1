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

    The update runs at every plant step in the cells, so it is scalar arithmetic on precomputed
    constants (equal to the numpy formulation kept in tests/systems/sensors/test_force_torque_sensor.py
    to 1e-12). With neither the weight nor the inertia compensated the reading does not depend on
    the tool pose, and "body_poses" is not read (the numpy formulation turned a non-finite pose into
    a NaN reading through 0·NaN; in a plant the tool pose is non-finite only with its reaction).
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

        # the constants of _wrench as Python floats (row-major matrices)
        self._k_sR = tuple(self._sR_TJc.ravel().tolist())
        self._k_pPJc = tuple((R_TB @ (X_BJc.translation() - p_BP)).tolist())    # S_PJc = [p_PJc]x
        self._k_pPcm = tuple((R_TB @ (p_BBcm - p_BP)).tolist())                 # S_PBcm = [p_PBcm]x
        self._k_RTB = tuple(R_TB.ravel().tolist())
        self._k_mg = tuple(self._mg_W.tolist())
        self._k_weight = bool(self._mg_W.any())
        self._k_pBcm = tuple(self._p_BBcm.tolist())
        self._k_I = tuple(self._I_cm_B.ravel().tolist())
        self._k_bias = self._bias.tolist()
        self._g_any = bool(self._g_W.any())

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
        inertia = V_WB is not None and A_WB is not None
        return np.array(self._wrench(
            F_reaction.get_coeffs().tolist(), X_WB.GetAsMatrix34().tolist(),
            V_WB.get_coeffs().tolist() if inertia else None,
            A_WB.get_coeffs().tolist() if inertia else None))

    def _wrench(self, c_F: list, X: list | None, c_V: list | None, c_A: list | None) -> list:
        """external_wrench in scalar arithmetic (the sensor runs at every plant step; a few
        dozen 3-vector numpy operations cost more than the arithmetic itself).

        c_F: the reaction's coefficients [τ f] (6); X: X_WB as its 3x4 matrix rows [R | p] (only
        read for the weight or inertia terms: None when neither is compensated); c_V, c_A: V_WB and
        A_WB coefficients [ω v], [α a] (both None: no inertia term)."""
        tx, ty, tz, fx, fy, fz = c_F
        s00, s01, s02, s10, s11, s12, s20, s21, s22 = self._k_sR
        # Reaction on the tool, shifted from Jc to P, in T: f_r = sR f, t_r = sR τ + p_PJc x f_r.
        frx = s00 * fx + s01 * fy + s02 * fz
        fry = s10 * fx + s11 * fy + s12 * fz
        frz = s20 * fx + s21 * fy + s22 * fz
        d0, d1, d2 = self._k_pPJc
        trx = (s00 * tx + s01 * ty + s02 * tz) + (d1 * frz - d2 * fry)
        tr_y = (s10 * tx + s11 * ty + s12 * tz) + (d2 * frx - d0 * frz)
        trz = (s20 * tx + s21 * ty + s22 * tz) + (d0 * fry - d1 * frx)
        inertia = c_V is not None and c_A is not None
        if not (self._k_weight or inertia):
            # f_g = 0: the reading is the reaction alone (-f_r - 0 = -f_r, also for NaN)
            return [-frx, -fry, -frz, -trx, -tr_y, -trz]
        (r00, r01, r02, _), (r10, r11, r12, _), (r20, r21, r22, _) = X
        if inertia:
            wx, wy, wz = c_V[0], c_V[1], c_V[2]
            ax_, ay_, az_ = c_A[0], c_A[1], c_A[2]
            dt = self._dt
            if dt > 0.0:
                # Back to the pre-step state the reaction was computed at (O(dt^2) accurate):
                # v0 = v1 - dt a, R0 = exp(-dt ω_mid) R1.
                h = 0.5 * dt
                q0, q1, q2 = -dt * (wx - h * ax_), -dt * (wy - h * ay_), -dt * (wz - h * az_)
                a = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
                if not a < 1e-12:
                    k0, k1, k2 = q0 / a, q1 / a, q2 / a
                    sa, ca = math.sin(a), 1.0 - math.cos(a)
                    # E = I + sin(a) K + (1 - cos(a)) K², K = [k]x
                    e00 = 1.0 + ca * (-k2 * k2 - k1 * k1)
                    e11 = 1.0 + ca * (-k2 * k2 - k0 * k0)
                    e22 = 1.0 + ca * (-k1 * k1 - k0 * k0)
                    kk01, kk02, kk12 = ca * (k1 * k0), ca * (k2 * k0), ca * (k2 * k1)
                    e01, e10 = -sa * k2 + kk01, sa * k2 + kk01
                    e02, e20 = sa * k1 + kk02, -sa * k1 + kk02
                    e12, e21 = -sa * k0 + kk12, sa * k0 + kk12
                    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = (
                        (e00 * r00 + e01 * r10 + e02 * r20, e00 * r01 + e01 * r11 + e02 * r21,
                         e00 * r02 + e01 * r12 + e02 * r22),
                        (e10 * r00 + e11 * r10 + e12 * r20, e10 * r01 + e11 * r11 + e12 * r21,
                         e10 * r02 + e11 * r12 + e12 * r22),
                        (e20 * r00 + e21 * r10 + e22 * r20, e20 * r01 + e21 * r11 + e22 * r21,
                         e20 * r02 + e21 * r12 + e22 * r22))
                wx, wy, wz = wx - dt * ax_, wy - dt * ay_, wz - dt * az_
        # f_g = R_TB R_BW m g_W (R_BW = R_WB^T)
        m0, m1, m2 = self._k_mg
        b0 = r00 * m0 + r10 * m1 + r20 * m2
        b1 = r01 * m0 + r11 * m1 + r21 * m2
        b2 = r02 * m0 + r12 * m1 + r22 * m2
        u00, u01, u02, u10, u11, u12, u20, u21, u22 = self._k_RTB
        gx = u00 * b0 + u01 * b1 + u02 * b2
        gy = u10 * b0 + u11 * b1 + u12 * b2
        gz = u20 * b0 + u21 * b1 + u22 * b2
        c0, c1, c2 = self._k_pPcm
        ox, oy, oz = -frx - gx, -fry - gy, -frz - gz
        otx = -trx - (c1 * gz - c2 * gy)
        oty = -tr_y - (c2 * gx - c0 * gz)
        otz = -trz - (c0 * gy - c1 * gx)
        if inertia:
            # body-frame ω, α, a_Bo; a_cm = a_Bo + α x c + ω x (ω x c)
            w0 = r00 * wx + r10 * wy + r20 * wz
            w1 = r01 * wx + r11 * wy + r21 * wz
            w2 = r02 * wx + r12 * wy + r22 * wz
            l0 = r00 * ax_ + r10 * ay_ + r20 * az_
            l1 = r01 * ax_ + r11 * ay_ + r21 * az_
            l2 = r02 * ax_ + r12 * ay_ + r22 * az_
            vx, vy, vz = c_A[3], c_A[4], c_A[5]
            a0 = r00 * vx + r10 * vy + r20 * vz
            a1 = r01 * vx + r11 * vy + r21 * vz
            a2 = r02 * vx + r12 * vy + r22 * vz
            p0, p1, p2 = self._k_pBcm
            x0, x1, x2 = w1 * p2 - w2 * p1, w2 * p0 - w0 * p2, w0 * p1 - w1 * p0      # ω x c
            ac0 = (a0 + (l1 * p2 - l2 * p1)) + (w1 * x2 - w2 * x1)
            ac1 = (a1 + (l2 * p0 - l0 * p2)) + (w2 * x0 - w0 * x2)
            ac2 = (a2 + (l0 * p1 - l1 * p0)) + (w0 * x1 - w1 * x0)
            m = self._mass
            ac0, ac1, ac2 = m * ac0, m * ac1, m * ac2
            fi0 = u00 * ac0 + u01 * ac1 + u02 * ac2
            fi1 = u10 * ac0 + u11 * ac1 + u12 * ac2
            fi2 = u20 * ac0 + u21 * ac1 + u22 * ac2
            i00, i01, i02, i10, i11, i12, i20, i21, i22 = self._k_I
            # I α + ω x (I ω)
            j0, j1, j2 = i00 * w0 + i01 * w1 + i02 * w2, i10 * w0 + i11 * w1 + i12 * w2, \
                i20 * w0 + i21 * w1 + i22 * w2
            n0 = (i00 * l0 + i01 * l1 + i02 * l2) + (w1 * j2 - w2 * j1)
            n1 = (i10 * l0 + i11 * l1 + i12 * l2) + (w2 * j0 - w0 * j2)
            n2 = (i20 * l0 + i21 * l1 + i22 * l2) + (w0 * j1 - w1 * j0)
            ox, oy, oz = ox + fi0, oy + fi1, oz + fi2
            otx += (u00 * n0 + u01 * n1 + u02 * n2) + (c1 * fi2 - c2 * fi1)
            oty += (u10 * n0 + u11 * n1 + u12 * n2) + (c2 * fi0 - c0 * fi2)
            otz += (u20 * n0 + u21 * n1 + u22 * n2) + (c0 * fi1 - c1 * fi0)
        return [ox, oy, oz, otx, oty, otz]

    def _noise(self, k: int) -> np.ndarray:
        """The noise of sample k: standard normals of the Philox generator with counter (k, 0, 0,
        0) and an empty buffer, times noise_std."""
        _set_philox_counter(self._bitgen, k)
        return self._rng.standard_normal(6) * self._noise_std

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        c_F = self._reaction_port.Eval(context)[self._joint_index].get_coeffs().tolist()
        if self._g_any and not (c_F[0] or c_F[1] or c_F[2] or c_F[3] or c_F[4] or c_F[5]):
            return  # the plant has not stepped yet: no sample (see module docstring)
        t = context.get_time()
        c_V = c_A = None
        if self._vel_port.HasValue(context) and self._acc_port.HasValue(context):
            c_V = self._vel_port.Eval(context)[self._body_index].get_coeffs().tolist()
            c_A = self._acc_port.Eval(context)[self._body_index].get_coeffs().tolist()
        X = (self._poses_port.Eval(context)[self._body_index].GetAsMatrix34().tolist()
             if (self._k_weight or c_V is not None) else None)
        w = self._wrench(c_F, X, c_V, c_A)
        kind = None
        for t0, t1, k in self._faults:
            if t0 <= t < t1:
                kind = k
                if k == "nan":
                    break
        x = context.get_discrete_state(self._xi).get_value().tolist()
        w0, w1, w2, w3, w4, w5 = w
        # finite iff numpy's sum of w is (the reference test): below 1e300 each, any order of the
        # sum is finite; otherwise (NaN, inf, huge values) ask numpy
        s = abs(w0) + abs(w1) + abs(w2) + abs(w3) + abs(w4) + abs(w5)
        if not (s < 1e300 or math.isfinite(float(np.array(w).sum()))):
            y = x[:6] + _NAN6 + [0.0] + w
        else:
            b = self._k_bias
            m0, m1, m2, m3, m4, m5 = w0 + b[0], w1 + b[1], w2 + b[2], w3 + b[3], w4 + b[4], w5 + b[5]
            if self._noise_std is not None:
                n0, n1, n2, n3, n4, n5 = self._noise(int(round(t / self._period))).tolist()
                m0, m1, m2, m3, m4, m5 = m0 + n0, m1 + n1, m2 + n2, m3 + n3, m4 + n4, m5 + n5
            a = self._alpha
            y0, y1, y2, y3, y4, y5 = x[0], x[1], x[2], x[3], x[4], x[5]
            filt = [y0 + a * (m0 - y0), y1 + a * (m1 - y1), y2 + a * (m2 - y2),
                    y3 + a * (m3 - y3), y4 + a * (m4 - y4), y5 + a * (m5 - y5)]
            if kind == "nan":
                y = filt + _NAN6 + [0.0] + w
            elif kind == "freeze":
                y = filt + x[6:13] + w   # output and valid keep their last values
            else:
                y = filt + filt + [1.0] + w
        discrete_state.get_mutable_vector(self._xi).SetFromVector(y)

    def _slice(self, sl):
        def calc(context: Context, output: BasicVector) -> None:
            output.SetFromVector(context.get_discrete_state(self._xi).get_value()[sl])
        return calc


_NAN6 = [math.nan] * 6


def _set_philox_counter(bitgen: np.random.Philox, k: int) -> None:
    """Philox state: counter (k, 0, 0, 0), empty buffer (through the state dictionary)."""
    st = bitgen.state
    st["state"]["counter"][:] = (k & 0xFFFFFFFFFFFFFFFF, 0, 0, 0)
    st["buffer_pos"] = 4
    st["has_uint32"] = 0
    bitgen.state = st


def _skew(p: np.ndarray) -> np.ndarray:
    """[p]x, so that [p]x f = p x f."""
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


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
