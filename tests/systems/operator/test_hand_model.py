"""The operator's hand (hrc_drake/systems/operator/hand_model.py): its force saturates like a
person's, placed weights add."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.systems.operator.hand_model import (HandModel, HandParameters, HandSegment, HandWaypoint,
                                                   OperatorScript, PlacedWeight)


def _hand_eval(script: OperatorScript, t: float, grip_z: float = 0.0):
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.tree import BodyIndex
    from hrc_drake.cells.sanding.scene import TOOL_SDF

    plant = MultibodyPlant(0.0)
    (tool,) = Parser(plant).AddModels(str(TOOL_SDF))
    plant.Finalize()
    hand = HandModel(plant, plant.GetFrameByName("grip", tool), script, HandParameters())
    ctx = hand.CreateDefaultContext()
    pctx = plant.CreateDefaultContext()
    hand.GetInputPort("body_poses").FixValue(ctx, [plant.EvalBodyPoseInWorld(pctx, plant.get_body(BodyIndex(b)))
                                                   for b in range(plant.num_bodies())])
    from pydrake.multibody.math import SpatialVelocity
    hand.GetInputPort("body_spatial_velocities").FixValue(ctx, [SpatialVelocity.Zero()] * plant.num_bodies())
    # Attach at the grip's current position (state update), then evaluate at t.
    ctx.SetTime(script.segments[0].t_attach if script.segments else 0.0)
    if script.segments:
        state = hand.EvalUniquePeriodicDiscreteUpdate(ctx)
        ctx.SetDiscreteState(state.get_vector(0).CopyToVector())
    ctx.SetTime(t)
    return hand.GetOutputPort("F_hand_W").Eval(ctx)


def test_hand_force_saturates_like_a_person_and_weights_add():
    far = HandSegment(t_attach=0.0, t_detach=10.0,
                      waypoints=[HandWaypoint(t=1.0, p=[0.0, 0.0, 1.0])])
    F = _hand_eval(OperatorScript(segments=[far]), 2.0)
    assert np.linalg.norm(F[:3]) == pytest.approx(50.0, rel=1e-9)  # 300 N/m x 1 m saturated
    np.testing.assert_allclose(F[:3] / np.linalg.norm(F[:3]), [0, 0, 1], atol=1e-9)
    near = HandSegment(t_attach=0.0, t_detach=10.0, waypoints=[HandWaypoint(t=1.0, p=[0.01, 0.0, 0.0])])
    F = _hand_eval(OperatorScript(segments=[near]), 2.0)
    np.testing.assert_allclose(F[:3], [3.0, 0.0, 0.0], atol=1e-9)  # spring 300 N/m x 1 cm
    w = OperatorScript(weights=[PlacedWeight(t_on=2.3, t_off=-1.0, mass=0.175)])
    assert _hand_eval(w, 2.2)[2] == 0.0
    assert _hand_eval(w, 2.4)[2] == pytest.approx(-0.175 * 9.81)


# ---------------------------------------------------------------------------------------------
# The optimized hand (one cached (f, τ, p_h) per context, scalar grip and path arithmetic) against
# the straightforward implementation it replaced, kept here as the reference.

def _ref_grip(hand, context):
    X_WB = hand.GetInputPort("body_poses").Eval(context)[hand._body_i]
    V_WB = hand.GetInputPort("body_spatial_velocities").Eval(context)[hand._body_i]
    R_WB = X_WB.rotation()
    p_BG_W = R_WB.multiply(hand._p_BG)
    return X_WB.translation() + p_BG_W, V_WB.Shift(p_BG_W).translational(), R_WB.multiply(hand._z_BG)


def _ref_hand_position(seg, anchor, t):
    """p_h(t), ṗ_h(t) of a segment with numpy (the implementation the hand had before)."""
    from hrc_drake.control.min_jerk import min_jerk

    anchor = np.asarray(anchor, float)
    t_prev, p_prev = seg.t_attach, anchor
    for w in seg.waypoints:
        p_w = np.asarray(w.p, float) if w.absolute else anchor + np.asarray(w.p, float)
        if t < w.t:
            dur = w.t - t_prev
            if dur <= 0:
                return p_w, np.zeros(3)
            h, hd = ((t - t_prev) / dur, 1.0) if seg.interpolation == "linear" else min_jerk((t - t_prev) / dur)
            return p_prev + (p_w - p_prev) * h, (p_w - p_prev) * hd / dur
        t_prev, p_prev = w.t, p_w
    return p_prev, np.zeros(3)


def _ref_torque(table, t):
    if not table or t < table[0][0] or t > table[-1][0]:
        return 0.0
    return float(np.interp(t, [r[0] for r in table], [r[1] for r in table], left=0.0, right=0.0))


def _ref_hand(hand, context):
    import math

    from hrc_drake.systems.operator.hand_model import GRAVITY

    p, script = hand._p, hand._script
    t = context.get_time()
    x = context.get_discrete_state(0).get_value()
    f, tau, p_h = np.zeros(3), np.zeros(3), None
    k = int(x[0]) - 1
    if k >= 0:
        p_WG, v_WG, z_W = _ref_grip(hand, context)
        seg = script.segments[k]
        p_h, vel = _ref_hand_position(seg, x[1:4], t)
        f_h = p.stiffness * (p_h - p_WG) + p.damping * (vel - v_WG)
        nf = math.sqrt(float(f_h @ f_h))
        if nf > p.max_force:
            f_h *= p.max_force / nf
        tz = min(max(_ref_torque(seg.yaw_torque, t), -p.max_torque), p.max_torque)
        scale = 1.0
        if t >= seg.t_detach:
            scale = max(0.0, 1.0 - (t - seg.t_detach) / p.release_time)
        f += scale * f_h
        tau += scale * tz * z_W
    for w in script.weights:
        if t >= w.t_on and (w.t_off < 0 or t < w.t_off):
            f[2] -= w.mass * GRAVITY
    return f, tau, p_h


def test_optimized_hand_equals_the_reference_implementation():
    """F_hand_W, hand_target_W and applied_forces (min-jerk / linear / absolute / zero-length legs,
    saturation, yaw torque tables, release ramp, weights, detached) equal the reference to 1e-12
    on random poses, velocities, states and times, evaluated on one context whose time, state and
    inputs change between evaluations (the shared cache entry follows all of them)."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.math import SpatialVelocity
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    from hrc_drake.cells.sanding.scene import TOOL_SDF

    plant = MultibodyPlant(0.0)
    (tool,) = Parser(plant).AddModels(str(TOOL_SDF))
    plant.Finalize()
    segs = [
        HandSegment(t_attach=0.0, t_detach=1.0, yaw_torque=[[0.1, 0.0], [0.5, 8.0], [0.9, -2.0]],
                    waypoints=[HandWaypoint(t=0.3, p=[0.05, -0.02, 0.01]), HandWaypoint(t=0.3, p=[0.0, 0.0, 0.3]),
                               HandWaypoint(t=0.8, p=[0.4, 0.1, 0.2], absolute=True)]),
        HandSegment(t_attach=1.5, t_detach=2.5, interpolation="linear", yaw_torque=[[1.6, 1.0], [1.6, 2.0], [1.2, 3.0]],
                    waypoints=[HandWaypoint(t=1.8, p=[0.0, 0.2, 0.0]), HandWaypoint(t=2.2, p=[-0.1, 0.0, 0.05])]),
        HandSegment(t_attach=3.0, t_detach=4.0, yaw_torque=[[3.5, 0.7]]),
    ]
    script = OperatorScript(segments=segs, weights=[PlacedWeight(t_on=0.5, t_off=2.0, mass=0.175),
                                                    PlacedWeight(t_on=1.0, t_off=-1.0, mass=0.3)])
    params = HandParameters(stiffness=400.0, damping=25.0, max_force=30.0, max_torque=3.0, release_time=0.2)
    hand = HandModel(plant, plant.GetFrameByName("grip", tool), script, params)
    ctx = hand.CreateDefaultContext()
    nb = plant.num_bodies()
    rng = np.random.default_rng(5)
    ts = list(np.linspace(-0.1, 4.5, 200)) + [0.0, 0.1, 0.3, 0.5, 0.9, 1.0, 1.2, 1.6, 2.5, 2.6, 3.5, 4.0, 4.2]
    for i, t in enumerate(ts):
        X = RigidTransform(RollPitchYaw(rng.uniform(-np.pi, np.pi, 3)), rng.standard_normal(3) * 0.5)
        V = SpatialVelocity(rng.standard_normal(3) * 2.0, rng.standard_normal(3) * 0.5)
        hand.GetInputPort("body_poses").FixValue(ctx, [X] * nb)
        hand.GetInputPort("body_spatial_velocities").FixValue(ctx, [V] * nb)
        k = hand._segment_at(t) if i % 5 else int(rng.integers(-1, 3))
        ctx.SetDiscreteState(np.concatenate([[k + 1.0], rng.standard_normal(3) * 0.3]))
        ctx.SetTime(t)
        for _ in range(2):   # the second pass reads the cache entry
            f, tau, p_h = _ref_hand(hand, ctx)
            np.testing.assert_allclose(hand.GetOutputPort("F_hand_W").Eval(ctx), np.concatenate([f, tau]),
                                       rtol=0, atol=1e-12)
            target = _ref_grip(hand, ctx)[0] if p_h is None else p_h
            np.testing.assert_allclose(hand.GetOutputPort("hand_target_W").Eval(ctx), target, rtol=0, atol=1e-12)
            (force,) = hand.GetOutputPort("applied_forces").Eval(ctx)
            assert force.body_index == hand._body_index
            np.testing.assert_array_equal(force.p_BoBq_B, hand._p_BG)
            np.testing.assert_allclose(force.F_Bq_W.get_coeffs(), np.concatenate([tau, f]), rtol=0, atol=1e-12)
        # the periodic update (grab: anchor at the grip) as before
        x = ctx.get_discrete_state(0).get_value().copy()
        new = hand.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).CopyToVector()
        kk = hand._segment_at(t)
        ref = x.copy()
        if kk < 0:
            ref[0] = 0.0
        elif int(x[0]) != kk + 1:
            ref[0], ref[1:4] = kk + 1, _ref_grip(hand, ctx)[0]
        np.testing.assert_allclose(new, ref, rtol=0, atol=1e-12)
