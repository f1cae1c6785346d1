"""MeshcatHand (the hand on the handle, from the Meshcat page): clicks and slider moves injected
into Drake's Meshcat as the page sends them push the tool along the grip frame's axes, with the
slider's magnitude, for `hold` s after the last click, through the first-order lag; the weight
button toggles 000 §5.3's weight; the hand-over button lets go."""

import math

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.systems.operator.hand_model import GRAVITY
from hrc_drake.systems.operator.meshcat_hand import (FORCE_SLIDER, HANDOVER_BUTTON, PUSH_KEYS, WEIGHT_BUTTON,
                                                     add_meshcat_hand, mapping_text)
from hrc_drake.systems.operator.page_messages import click, move_slider

# the grip frame turned +90 deg about world z: its +x is world +y, its +y world -x
R_WG = RotationMatrix.MakeZRotation(math.pi / 2)
LABEL = {(axis, sign): label for label, _, axis, sign in PUSH_KEYS}


@pytest.fixture
def rig():
    mc = Meshcat()
    b = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.002), b)
    body = plant.AddRigidBody("tool", SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.05)))
    plant.WeldFrames(plant.world_frame(), body.body_frame(), RigidTransform([0.5, 0.0, 0.4]))
    from pydrake.multibody.tree import FixedOffsetFrame
    grip = plant.AddFrame(FixedOffsetFrame("grip", body.body_frame(), RigidTransform(R_WG, [0, 0, 0.02])))
    plant.Finalize()
    hand = add_meshcat_hand(b, plant, grip, mc, force=15.0, weight_mass=0.175, hold=0.7, rise_time=0.15)
    d = b.Build()
    sim = Simulator(d)
    sim.Initialize()

    def wrench(t: float) -> np.ndarray:
        sim.AdvanceTo(t)
        return hand.GetOutputPort("F_hand_W").Eval(hand.GetMyContextFromRoot(sim.get_context()))

    def attached() -> float:
        return hand.GetOutputPort("attached").Eval(hand.GetMyContextFromRoot(sim.get_context()))[0]

    yield mc, wrench, attached, hand
    mc.DeleteAddedControls()


def test_the_page_lists_every_key(rig):
    mc = rig[0]
    names = set(mc.GetButtonNames())
    assert {label for label, _, _, _ in PUSH_KEYS} | {WEIGHT_BUTTON[0], HANDOVER_BUTTON[0]} <= names
    assert set(mc.GetSliderNames()) >= {FORCE_SLIDER}
    assert "push +x (W)" in mapping_text()


def test_a_click_pushes_along_the_grip_axis_for_hold_seconds(rig):
    mc, wrench, attached, _ = rig
    click(mc, LABEL[(0, 1.0)])                         # W: grip +x = world +y
    F = wrench(0.5)
    lag = 1 - math.exp(-0.5 / 0.15)
    assert F[:3] == pytest.approx([0.0, 15.0 * lag, 0.0], abs=0.3)
    assert attached() == 1.0
    F = wrench(0.7 + 0.8)                              # 0.8 s after the hold ended
    assert np.linalg.norm(F[:3]) < 15.0 * math.exp(-0.7 / 0.15) + 0.2
    assert attached() == 0.0


def test_held_keys_add_directions_and_the_slider_sets_the_magnitude(rig):
    mc, wrench, _, _ = rig
    move_slider(mc, FORCE_SLIDER, 30.0)
    t = 0.0
    for _ in range(10):                                 # both keys held (auto-repeat every 0.1 s)
        click(mc, LABEL[(0, 1.0)])
        click(mc, LABEL[(2, 1.0)])                      # E: grip +z = world +z
        t += 0.1
        F = wrench(t)
    assert np.linalg.norm(F[:3]) == pytest.approx(30.0, rel=0.02)
    assert F[:3] / np.linalg.norm(F[:3]) == pytest.approx([0.0, 1 / math.sqrt(2), 1 / math.sqrt(2)], abs=0.01)


def test_weight_toggles_and_handover_lets_go(rig):
    mc, wrench, attached, _ = rig
    click(mc, WEIGHT_BUTTON[0])
    assert wrench(0.05)[:3] == pytest.approx([0, 0, -0.175 * GRAVITY], abs=1e-9)
    click(mc, LABEL[(1, -1.0)])                         # D: grip -y = world +x
    F = wrench(0.6)
    assert F[0] > 14.0 and attached() == 1.0
    click(mc, HANDOVER_BUTTON[0])
    F = wrench(1.4)                                     # let go: the push decays, the weight stays
    assert abs(F[0]) < 0.5 and F[2] == pytest.approx(-0.175 * GRAVITY, abs=1e-6)
    assert attached() == 0.0
    click(mc, WEIGHT_BUTTON[0])
    assert wrench(1.5)[2] == pytest.approx(0.0, abs=1e-9)


def test_a_torque_key_turns_about_the_tool_axis(rig):
    mc, wrench, _, _ = rig
    click(mc, LABEL[(3, 1.0)])
    F = wrench(0.5)
    assert F[3:] == pytest.approx([0, 0, 0.5 * (1 - math.exp(-0.5 / 0.15))], abs=0.01)


def test_bad_parameters_are_refused():
    from pydrake.multibody.plant import MultibodyPlant
    plant = MultibodyPlant(0.001)
    plant.Finalize()
    from hrc_drake.systems.operator.meshcat_hand import MeshcatHand
    with pytest.raises(ValueError, match="hold"):
        MeshcatHand(plant, plant.world_frame(), Meshcat(), hold=0.0)
    with pytest.raises(ValueError, match="force"):
        MeshcatHand(plant, plant.world_frame(), Meshcat(), force=float("nan"))
