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
