"""ForceTorqueSensor (hrc_drake/systems/sensors/force_torque_sensor.py) on small discrete SAP
plants: the weld's reaction forces give the external wrench on the tool, weight and inertia
compensated; contact forces; filter, noise, bias and faults."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, HalfSpace, ProximityProperties
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    DiscreteContactApproximation,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import FixedOffsetFrame, PrismaticJoint, RevoluteJoint, SpatialInertia, WeldJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Sine, VectorLogSink

from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensor


class _WrenchOnTool(LeafSystem):
    """Applies a constant wrench F_T (tool frame, about p_BP) to the tool, optionally from t_on."""

    def __init__(self, body, p_BP, R_BT, F_T, t_on=0.0):
        super().__init__()
        self._body, self._p, self._R_BT = body, np.asarray(p_BP, float), R_BT
        self._F, self._t_on = np.asarray(F_T, float), t_on
        self.DeclareAbstractInputPort("poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, output):
        X_WB = self.get_input_port(0).Eval(context)[self._body.index()]
        R_WT = (X_WB.rotation() @ self._R_BT).matrix()
        F = self._F if context.get_time() >= self._t_on else np.zeros(6)
        e = ExternallyAppliedSpatialForce()
        e.body_index = self._body.index()
        e.p_BoBq_B = self._p
        e.F_Bq_W = SpatialForce(R_WT @ F[3:], R_WT @ F[:3])
        output.set_value([e])


def _sensor_rig(moving: bool, F_T, sensor_kwargs=None, t_on=0.0):
    """Sensor body on the world (welded, tilted) or on a 2-joint swinging arm; the tool welded to
    it through frames with offsets and rotations; a known wrench on the tool."""
    b = DiagramBuilder()
    plant = b.AddSystem(MultibodyPlant(1e-3))
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    sensor_body = plant.AddRigidBody("sensor", SpatialInertia.SolidBoxWithMass(0.3, .05, .05, .02))
    tool = plant.AddRigidBody("tool", SpatialInertia.SolidBoxWithMass(1.2, .1, .1, .15).Shift([-0.01, 0.02, -0.07]))
    if moving:
        arm = plant.AddRigidBody("arm", SpatialInertia.SolidBoxWithMass(2, .5, .05, .05).Shift([-0.25, 0, 0]))
        j1 = plant.AddJoint(RevoluteJoint("j1", plant.world_frame(), arm.body_frame(), [0, 1, 0]))
        plant.AddJointActuator("a1", j1)
        F = plant.AddFrame(FixedOffsetFrame("Fa", arm.body_frame(), RigidTransform([0.5, 0, 0])))
        j2 = plant.AddJoint(RevoluteJoint("j2", F, sensor_body.body_frame(), [1, 0, 0]))
        plant.AddJointActuator("a2", j2)
    else:
        plant.WeldFrames(plant.world_frame(), sensor_body.body_frame(),
                         RigidTransform(RollPitchYaw(0.3, -0.5, 1.0), [0, 0, 1]))
    Jp = plant.AddFrame(FixedOffsetFrame("Jp", sensor_body.body_frame(),
                                         RigidTransform(RollPitchYaw(0.1, 0.2, 0.3), [0, 0, 0.02])))
    Jc = plant.AddFrame(FixedOffsetFrame("Jc", tool.body_frame(),
                                         RigidTransform(RollPitchYaw(-0.3, 0.1, 0.5), [0.01, 0, -0.03])))
    weld = plant.AddJoint(WeldJoint("ft_weld", Jp, Jc, RigidTransform()))
    plant.Finalize()
    if moving:
        sine = b.AddSystem(Sine([8.0, 0.5], [3.0, 7.0], [0.0, 1.0]))
        b.Connect(sine.get_output_port(0), plant.get_actuation_input_port())
    p_BP = np.array([0.0, 0.0, 0.1])
    R_BT = RotationMatrix(RollPitchYaw(0.2, -0.1, 0.4))
    kw = dict(period=1e-3)
    kw.update(sensor_kwargs or {})
    sensor = b.AddSystem(ForceTorqueSensor(plant, weld, tool, p_BP, R_tool_body_to_tool=R_BT, **kw))
    push = b.AddSystem(_WrenchOnTool(tool, p_BP, R_BT, F_T, t_on))
    b.Connect(plant.get_body_poses_output_port(), push.get_input_port(0))
    b.Connect(push.get_output_port(0), plant.get_applied_spatial_force_input_port())
    return b, plant, sensor


F_KNOWN = np.array([0.5, -2.0, 3.0, 0.1, 0.2, -0.05])


def test_reaction_forces_of_the_weld_give_the_external_wrench_static():
    """Drake 1.51's discrete SAP plant reports weld reaction forces; the sensor turns them into
    the external wrench on the tool, weight compensated, about the tool point, in the tool frame."""
    b, plant, sensor = _sensor_rig(False, F_KNOWN)
    sensor.connect_to_plant(b, plant, compensate_inertia=False)
    d = b.Build()
    sim = Simulator(d)
    sim.AdvanceTo(0.05)
    ctx = sensor.GetMyContextFromRoot(sim.get_context())
    np.testing.assert_allclose(sensor.GetOutputPort("wrench").Eval(ctx), F_KNOWN, atol=1e-9)
    assert sensor.GetOutputPort("valid").Eval(ctx)[0] == 1.0
    # the raw reaction carries the tool weight (12 N) that the reading does not show
    raw = plant.get_reaction_forces_output_port().Eval(plant.GetMyContextFromRoot(sim.get_context()))
    assert np.linalg.norm(raw[sensor._joint_index].translational()) > 8.0


def test_tool_weight_is_compensated_and_push_along_tool_z_reads_positive():
    b, plant, sensor = _sensor_rig(False, [0, 0, 4.0, 0, 0, 0], t_on=0.02)
    sensor.connect_to_plant(b, plant, compensate_inertia=False)
    sim = Simulator(b.Build())
    sim.AdvanceTo(0.015)
    ctx = sensor.GetMyContextFromRoot(sim.get_context())
    np.testing.assert_allclose(sensor.GetOutputPort("wrench").Eval(ctx), np.zeros(6), atol=1e-9)
    sim.AdvanceTo(0.05)
    w = sensor.GetOutputPort("wrench").Eval(ctx)
    assert w[2] == pytest.approx(4.0, abs=1e-9)
    np.testing.assert_allclose(np.delete(w, 2), 0.0, atol=1e-9)


def test_without_weight_compensation_the_reading_carries_the_tool_weight():
    """compensate_weight=False (the guide sensor of 001 §7.3): at rest the reading is the force
    of the tool's weight on the tool, m g (12 N downwards in world), in the tool frame."""
    b, plant, sensor = _sensor_rig(False, np.zeros(6), sensor_kwargs=dict(compensate_weight=False))
    sensor.connect_to_plant(b, plant, compensate_inertia=False)
    sim = Simulator(b.Build())
    sim.AdvanceTo(0.05)
    w = sensor.GetOutputPort("wrench").Eval(sensor.GetMyContextFromRoot(sim.get_context()))
    tool = plant.GetBodyByName("tool")
    X_WB = tool.EvalPoseInWorld(plant.GetMyContextFromRoot(sim.get_context()))
    R_WT = X_WB.rotation() @ RotationMatrix(RollPitchYaw(0.2, -0.1, 0.4))
    weight_T = R_WT.inverse() @ (1.2 * plant.gravity_field().gravity_vector())
    np.testing.assert_allclose(w[:3], weight_T, atol=1e-6)


def test_sensor_inertia_compensation_on_a_swinging_arm():
    """With velocities and accelerations connected, the reading stays at the applied wrench while
    the tool swings at tens of m/s²; without them it is off by the inertial load."""
    errs = {}
    for comp in (True, False):
        b, plant, sensor = _sensor_rig(True, F_KNOWN)
        sensor.connect_to_plant(b, plant, compensate_inertia=comp)
        sim = Simulator(b.Build())
        ctx = sensor.GetMyContextFromRoot(sim.get_context())
        e = 0.0
        for t in np.arange(0.05, 1.0, 0.05):
            sim.AdvanceTo(t)
            e = max(e, np.max(np.abs(sensor.GetOutputPort("wrench").Eval(ctx) - F_KNOWN)))
        errs[comp] = e
    assert errs[True] < 0.02
    assert errs[False] > 10.0


def test_contact_force_on_the_tool_is_measured():
    """A tool resting on the ground below a free-sliding sensor body: the sensor reads the ground
    contact force on the tool = (m_sensor + m_tool) g, with the tool weight compensated."""
    b = DiagramBuilder()
    plant, sg = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"), b)
    m_s, m_t = 0.4, 1.0
    sensor_body = plant.AddRigidBody("sensor", SpatialInertia.SolidBoxWithMass(m_s, .05, .05, .02))
    tool = plant.AddRigidBody("tool", SpatialInertia.SolidBoxWithMass(m_t, .1, .1, .1))
    plant.AddJoint(PrismaticJoint("slide", plant.world_frame(), sensor_body.body_frame(), [0, 0, 1]))
    weld = plant.AddJoint(WeldJoint("ft_weld", sensor_body.body_frame(), tool.body_frame(),
                                    RigidTransform([0, 0, -0.06])))
    props = ProximityProperties()
    from pydrake.geometry import AddContactMaterial
    AddContactMaterial(dissipation=5.0, point_stiffness=1e5, friction=CoulombFriction(0.5, 0.5),
                       properties=props)
    plant.RegisterCollisionGeometry(tool, RigidTransform(), Box(.1, .1, .1), "tool_box", props)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", props)
    plant.Finalize()
    sensor = b.AddSystem(ForceTorqueSensor(plant, weld, tool, [0, 0, -0.05], 1e-3))
    sensor.connect_to_plant(b, plant)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(ctx), [0.115])
    sim = Simulator(d, ctx)
    sim.AdvanceTo(1.0)
    w = sensor.GetOutputPort("wrench").Eval(sensor.GetMyContextFromRoot(ctx))
    g = 9.81
    assert w[2] == pytest.approx((m_s + m_t) * g, rel=2e-3)
    np.testing.assert_allclose(w[[0, 1, 3, 4, 5]], 0.0, atol=1e-6)


def test_sensor_filter_noise_bias_and_faults():
    cutoff, period = 20.0, 1e-3
    std = np.array([0.1, 0.1, 0.2, 0.01, 0.01, 0.01])
    bias = np.array([0.3, 0, 0, 0, 0, 0.02])
    faults = [(0.20, 0.25, "nan"), (0.30, 0.35, "freeze")]
    F = np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0])

    def run(seed, noise):
        kw = dict(period=period, cutoff_hz=cutoff, seed=seed, faults=faults,
                  noise_std=std if noise else None, bias=bias if noise else None)
        b, plant, sensor = _sensor_rig(False, F, kw, t_on=0.1)
        sensor.connect_to_plant(b, plant, compensate_inertia=False)
        log = b.AddSystem(VectorLogSink(6, period))
        b.Connect(sensor.GetOutputPort("wrench"), log.get_input_port())
        vlog = b.AddSystem(VectorLogSink(1, period))
        b.Connect(sensor.GetOutputPort("valid"), vlog.get_input_port())
        sim = Simulator(b.Build())
        sim.AdvanceTo(0.6)
        L = log.FindLog(sim.get_context())
        return L.sample_times(), L.data().T, vlog.FindLog(sim.get_context()).data()[0]

    t, w, valid = run(1, noise=False)
    a = 1.0 - math.exp(-2 * math.pi * cutoff * period)
    # first-order step response: the force is applied by the plant step starting at t = 0.1, the
    # sensor sees it from the sample at 0.101 on.
    k = np.round((t - 0.1) / period).astype(int)
    sel = (k >= 1) & (t < 0.2)
    np.testing.assert_allclose(w[sel, 2], 5.0 * (1 - (1 - a) ** k[sel]), atol=1e-8)
    nan_sel = (t > 0.2005) & (t < 0.2495)
    assert np.all(np.isnan(w[nan_sel])) and np.all(valid[nan_sel] == 0.0)
    after = (t > 0.251) & (t < 0.3)
    assert np.all(np.isfinite(w[after])) and np.all(valid[after] == 1.0)
    frz = (t > 0.3005) & (t < 0.3495)
    assert np.all(w[frz] == w[np.argmin(np.abs(t - 0.3))])
    assert np.all(valid[frz] == 1.0)

    t1, w1, _ = run(1, noise=True)
    t2, w2, _ = run(1, noise=True)
    t3, w3, _ = run(2, noise=True)
    np.testing.assert_array_equal(w1[np.isfinite(w1)], w2[np.isfinite(w2)])  # same seed: same noise
    steady = (t1 > 0.4)
    assert not np.allclose(w1[steady], w3[steady])
    # steady mean = F + bias; std of the filtered noise = std sqrt(a / (2 - a))
    sd = std * math.sqrt(a / (2 - a))  # std of first-order-filtered white noise
    # ~200 samples, correlated over ~1/a = 8 samples: ~25 independent ones
    assert np.all(np.abs(w1[steady].mean(0) - (F + bias)) < 4 * sd / math.sqrt(25))
    ratio = w1[steady].std(0) / sd
    assert np.all((ratio > 0.6) & (ratio < 1.4))


def test_sensor_rejects_bad_arguments():
    b, plant, _ = _sensor_rig(False, F_KNOWN)
    weld = plant.GetJointByName("ft_weld")
    tool = plant.GetBodyByName("tool")
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, tool, [0, 0, 0], period=0.0)
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, tool, [0, 0, 0], 1e-3, faults=[(0.2, 0.1, "nan")])
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, tool, [0, 0, 0], 1e-3, faults=[(0.1, 0.2, "spike")])
    with pytest.raises(ValueError):
        ForceTorqueSensor(plant, weld, plant.world_body(), [0, 0, 0], 1e-3)  # not on the weld


# ---------------------------------------------------------------------------------------------
# The optimized sensor (scalar arithmetic, constants precomputed) against
# the straightforward implementation it replaced, kept here as the reference.

def _ref_rotation_exp(theta):
    a = float(np.sqrt(theta @ theta))
    if a < 1e-12:
        return np.eye(3)
    k = theta / a
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(a) * K + (1.0 - math.cos(a)) * (K @ K)


def _ref_external_wrench(s, F_reaction, X_WB, V_WB=None, A_WB=None):
    f_r = s._sR_TJc @ F_reaction.translational()
    t_r = s._sR_TJc @ F_reaction.rotational() + s._S_PJc @ f_r
    R_WB = X_WB.rotation().matrix()
    inertia = V_WB is not None and A_WB is not None
    if inertia:
        dt = s._dt
        w_W = V_WB.rotational()
        al_W = A_WB.rotational()
        if dt > 0.0:
            R_WB = _ref_rotation_exp(-dt * (w_W - 0.5 * dt * al_W)) @ R_WB
            w_W = w_W - dt * al_W
    R_BW = R_WB.T
    f_g = s._R_TB @ (R_BW @ s._mg_W)
    out = np.empty(6)
    out[:3] = -f_r - f_g
    out[3:] = -t_r - s._S_PBcm @ f_g
    if inertia:
        w = R_BW @ w_W
        al = R_BW @ al_W
        a_Bo = R_BW @ A_WB.translational()
        c = s._p_BBcm
        a_cm = a_Bo + np.cross(al, c) + np.cross(w, np.cross(w, c))
        I = s._I_cm_B
        f_in = s._R_TB @ (s._mass * a_cm)
        out[:3] += f_in
        out[3:] += s._R_TB @ (I @ al + np.cross(w, I @ w)) + s._S_PBcm @ f_in
    return out


def _ref_noise(s, k):
    bg = np.random.Philox(key=s._seed)
    st = bg.state
    st["state"]["counter"][:] = (k & 0xFFFFFFFFFFFFFFFF, 0, 0, 0)
    st["buffer_pos"] = 4
    st["has_uint32"] = 0
    bg.state = st
    return np.random.Generator(bg).standard_normal(6) * s._noise_std


def _ref_update(s, context):
    """The new discrete state (19,) of the reference _update."""
    x = context.get_discrete_state(s._xi).get_value()
    y = x.copy()
    t = context.get_time()
    F_r = s.GetInputPort("reaction_forces").Eval(context)[s._joint_index]
    if not (F_r.translational().any() or F_r.rotational().any()) and s._g_W.any():
        return y
    X_WB = s.GetInputPort("body_poses").Eval(context)[s._body_index]
    V = A = None
    vp, ap = s.GetInputPort("body_spatial_velocities"), s.GetInputPort("body_spatial_accelerations")
    if vp.HasValue(context) and ap.HasValue(context):
        V, A = vp.Eval(context)[s._body_index], ap.Eval(context)[s._body_index]
    w_true = _ref_external_wrench(s, F_r, X_WB, V, A)
    kind = None
    for t0, t1, k in s._faults:
        if t0 <= t < t1:
            kind = k
            if k == "nan":
                break
    if not math.isfinite(float(w_true.sum())):
        y[13:19], y[6:12], y[12] = w_true, np.nan, 0.0
    else:
        meas = w_true + s._bias
        if s._noise_std is not None:
            meas = meas + _ref_noise(s, int(round(t / s._period)))
        filt = x[:6] + s._alpha * (meas - x[:6])
        y[:6], y[13:19] = filt, w_true
        if kind == "nan":
            y[6:12], y[12] = np.nan, 0.0
        elif kind != "freeze":
            y[6:12], y[12] = filt, 1.0
    return y


def _random_pose(rng, scale=1.0):
    return RigidTransform(RollPitchYaw(rng.uniform(-np.pi, np.pi, 3)), scale * rng.standard_normal(3))


def test_optimized_sensor_equals_the_reference_implementation():
    """external_wrench and _update (weight on/off, inertia on/off, continuous plant, faults,
    noise, bias, NaN and not-yet-stepped reactions) equal the straightforward numpy version to
    1e-12 on random inputs; flags and NaN patterns identical; the noise identical bit for bit."""
    from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

    rng = np.random.default_rng(7)
    _, plant, _ = _sensor_rig(True, F_KNOWN)
    weld, tool = plant.GetJointByName("ft_weld"), plant.GetBodyByName("tool")
    cont = MultibodyPlant(0.0)   # dt = 0: no step back in the inertia term
    s_body = cont.AddRigidBody("sensor", SpatialInertia.SolidBoxWithMass(0.3, .05, .05, .02))
    c_tool = cont.AddRigidBody("tool", SpatialInertia.SolidBoxWithMass(0.8, .1, .1, .15).Shift([0.01, 0, -0.05]))
    c_weld = cont.AddJoint(WeldJoint("w", s_body.body_frame(), c_tool.body_frame(), RigidTransform([0, 0, -0.02])))
    cont.Finalize()
    R_BT = RotationMatrix(RollPitchYaw(0.2, -0.1, 0.4))
    faults = [(0.010, 0.020, "nan"), (0.015, 0.030, "freeze"), (0.040, 0.050, "freeze")]
    common = dict(period=1e-3, R_tool_body_to_tool=R_BT, faults=faults)
    sensors = [
        ForceTorqueSensor(plant, weld, tool, [0.0, 0.0, 0.1], **common),
        ForceTorqueSensor(plant, weld, tool, [0.01, -0.02, 0.1], compensate_weight=False, cutoff_hz=30.0,
                          **common),
        ForceTorqueSensor(plant, weld, tool, [0.0, 0.0, 0.1], cutoff_hz=50.0, seed=3, bias=[0.3, 0, -1, 0, 0.02, 0],
                          noise_std=[0.1, 0.1, 0.2, 0.01, 0.01, 0.03], **common),
        ForceTorqueSensor(cont, c_weld, c_tool, [0.0, 0.01, -0.05], 2e-3, cutoff_hz=20.0, seed=11,
                          noise_std=0.05),
    ]
    for s in sensors:
        nb, nj = s._body_index + 1, s._joint_index + 1
        for inertia in (False, True):
            ctx = s.CreateDefaultContext()
            for i in range(150):
                scale = 10.0 ** rng.uniform(-3, 2)
                F = SpatialForce(scale * rng.standard_normal(3), scale * rng.standard_normal(3))
                if i % 37 == 5:
                    F = SpatialForce(np.zeros(3), np.zeros(3))            # the plant has not stepped
                elif i % 41 == 7:
                    F = SpatialForce([0.0, np.nan, 0.0], [1.0, 2.0, 3.0])  # diverged
                X = _random_pose(rng)
                V = SpatialVelocity(rng.standard_normal(3) * 3, rng.standard_normal(3))
                A = SpatialAcceleration(rng.standard_normal(3) * 50, rng.standard_normal(3) * 50)
                if i % 10 == 3:
                    V, A = SpatialVelocity.Zero(), SpatialAcceleration.Zero()   # exp(0) = I
                s.GetInputPort("reaction_forces").FixValue(ctx, [F] * nj)
                s.GetInputPort("body_poses").FixValue(ctx, [X] * nb)
                if inertia:
                    s.GetInputPort("body_spatial_velocities").FixValue(ctx, [V] * nb)
                    s.GetInputPort("body_spatial_accelerations").FixValue(ctx, [A] * nb)
                ctx.SetTime(1e-3 * i)
                x = rng.standard_normal(19)
                x[12] = float(i % 2)
                ctx.SetDiscreteState(x)
                ref = _ref_update(s, ctx)
                new = s.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).CopyToVector()
                np.testing.assert_allclose(new, ref, rtol=0, atol=1e-12)
                assert np.array_equal(np.isnan(new), np.isnan(ref)) and new[12] == ref[12]
                args = (V, A) if inertia else ()
                np.testing.assert_allclose(s.external_wrench(F, X, *args), _ref_external_wrench(s, F, X, *args),
                                           rtol=0, atol=1e-12)
        if s._noise_std is not None:
            for k in [0, 1, 2, 3, 999, 10**6, 2**64 - 1, 2**64 + 2] + list(rng.integers(0, 2**62, 50)):
                assert s._noise(int(k)).tobytes() == _ref_noise(s, int(k)).tobytes()


def test_sensor_wired_for_inertia_but_evaluated_alone_reads_without_inertia():
    """Wired for inertia compensation, a context of the sensor alone (no velocities and
    accelerations given) still reads the static wrench."""
    b, plant, sensor = _sensor_rig(True, F_KNOWN)
    sensor.connect_to_plant(b, plant, compensate_inertia=True)
    rng = np.random.default_rng(3)
    ctx = sensor.CreateDefaultContext()
    F, X = SpatialForce(rng.standard_normal(3), rng.standard_normal(3)), _random_pose(rng)
    sensor.GetInputPort("reaction_forces").FixValue(ctx, [F] * plant.num_joints())
    sensor.GetInputPort("body_poses").FixValue(ctx, [X] * plant.num_bodies())
    new = sensor.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).CopyToVector()
    np.testing.assert_allclose(new, _ref_update(sensor, ctx), rtol=0, atol=1e-12)
