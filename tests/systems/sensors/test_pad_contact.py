"""PadContact (hrc_drake/systems/sensors/pad_contact.py) on the sanding tool of models/tools/sanding_tool.sdf
pressed onto a flat rigid-hydroelastic box: the disc force follows the table of the SDF header, the
rigid tip touches only when the tcp reaches the surface."""

from __future__ import annotations

import math

import pytest
from pydrake.geometry import AddContactMaterial, AddRigidHydroelasticProperties, Box, ProximityProperties
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.cells.sanding.scene import TOOL_SDF
from hrc_drake.systems.sensors.pad_contact import PadContact

#: Tool point (rigid tip) from the sensor mounting face, and the disc's protrusion beyond it (m).
FLANGE_TO_TCP = 0.080
PROTRUSION = 0.010
#: The SDF header's force table: d of the tcp (m) -> disc force (N).
FORCE_TABLE = {0.0095: 0.048, 0.009: 0.092, 0.006: 0.255, 0.003: 0.306, 0.002: 0.307, 0.001: 0.324}


def _pressed(d_tcp: float) -> tuple[float, float, int]:
    """(pad force, rigid contact, hydroelastic surfaces) after one 2 ms step of a floating tool,
    axis down, its tcp at height d_tcp above the top face of a box fixed in the world (no
    gravity, so only the contact acts)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.002, discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback"), builder)
    (tool,) = Parser(plant).AddModels(str(TOOL_SDF))
    props = ProximityProperties()
    AddRigidHydroelasticProperties(0.005, props)
    AddContactMaterial(5.0, None, CoulombFriction(0.6, 0.5), props)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, -0.05]),
                                          Box(0.3, 0.3, 0.1), "box", props)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    pad = builder.AddSystem(PadContact.for_tool(plant, scene_graph, tool))
    builder.Connect(plant.get_contact_results_output_port(), pad.get_input_port(0))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(ctx), plant.GetBodyByName("ft_sensor", tool),
                          RigidTransform(RotationMatrix.MakeXRotation(math.pi),
                                         [0.0, 0.0, d_tcp + FLANGE_TO_TCP]))
    sim = Simulator(diagram, ctx)
    sim.AdvanceTo(0.002)
    pc = pad.GetMyContextFromRoot(sim.get_context())
    cr = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(sim.get_context()))
    return (float(pad.GetOutputPort("pad_contact_force").Eval(pc)[0]),
            float(pad.GetOutputPort("rigid_contact").Eval(pc)[0]), cr.num_hydroelastic_contacts())


@pytest.mark.parametrize("d_tcp, expected", sorted(FORCE_TABLE.items()))
def test_disc_force_follows_the_documented_table(d_tcp, expected):
    force, rigid, n = _pressed(d_tcp)
    assert n == 1 and rigid == 0.0
    assert force == pytest.approx(expected, rel=0.1)


def test_disc_force_at_eps_d_is_clearly_below_the_mode_threshold():
    """At ε_d = 2 mm ± 1 mm the disc presses with 0.25-0.4 N, well below F_th = 1 N (000 §3.4)."""
    forces = [_pressed(d)[0] for d in (0.001, 0.0015, 0.002, 0.0025, 0.003)]
    assert all(0.25 < f < 0.4 for f in forces), forces


def test_no_contact_beyond_the_protrusion():
    force, rigid, n = _pressed(PROTRUSION + 0.002)
    assert (force, rigid, n) == (0.0, 0.0, 0)


def test_rigid_tip_on_the_surface_is_detected():
    force, rigid, _ = _pressed(-0.0005)
    assert rigid == 1.0
    assert force > 0.25


def test_pad_geometry_must_exist():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.002), builder)
    (tool,) = Parser(plant).AddModels(str(TOOL_SDF))
    plant.Finalize()
    with pytest.raises(ValueError):
        PadContact.for_tool(plant, scene_graph, tool, pad_name="no_such_geometry")
