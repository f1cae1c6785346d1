"""The generated robot models (hrc_drake/modelgen: kr6.py, iiwa.py, sawyer.py, reference_inertia.py),
loaded with hrc_drake/robots/loading.py: data limits, masses and inertias, PD gains, reference
positions, named frames, no self collision, a PD-controlled model holding a pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import UnitInertia
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.modelgen import iiwa, kr6, sawyer
from hrc_drake.modelgen.reference_inertia import reference_inertia
from hrc_drake.robots import loading
from hrc_drake.robots.loading import ROBOTS, add_robot
from hrc_drake.robots.robot_data import load_robot_data


GENERATORS = {"kr6": kr6, "iiwa14": iiwa, "sawyer": sawyer}


def _single(robot: str, time_step: float = 0.0, X_WB: RigidTransform | None = None):
    plant = MultibodyPlant(time_step)
    parser = Parser(plant)
    parser.SetStrictParsing()  # any parser warning is an error
    instance = add_robot(plant, parser, robot, X_WB=X_WB)
    plant.Finalize()
    return plant, instance, plant.CreateDefaultContext()


def _set_q(plant, instance, context, robot, q):
    for name, value in zip(ROBOTS[robot].joint_names, q):
        joint = plant.GetJointByName(name, instance)
        joint.set_angle(context, value)


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_model_loads_with_data_limits(robot):
    data = load_robot_data(robot)
    plant, instance, context = _single(robot, time_step=0.001)
    info = ROBOTS[robot]
    assert plant.num_positions() == plant.num_velocities() == plant.num_actuators() == len(data["joints"])
    assert tuple(j["name"] for j in data["joints"]) == info.joint_names
    generator = GENERATORS[robot]
    for j in data["joints"]:
        joint = plant.GetJointByName(j["name"], instance)
        lim = j["limit"]
        assert joint.position_lower_limits()[0] == lim["lower"]
        assert joint.position_upper_limits()[0] == lim["upper"]
        assert joint.velocity_upper_limits()[0] == lim["velocity"]
        assert joint.velocity_lower_limits()[0] == -lim["velocity"]
        np.testing.assert_allclose(joint.revolute_axis(), j["axis"], atol=0)
        actuator = plant.GetJointActuatorByName(f"{j['name']}_motor", instance)
        assert actuator.joint().index() == joint.index()
        expected_effort = kr6.EFFORT_LIMITS[j["name"]] if robot == "kr6" else lim["effort"]
        assert actuator.effort_limit() == expected_effort > 0
        assert actuator.has_controller()
        gains = actuator.get_controller_gains()
        assert gains.p > 0 and gains.d > 0
        if "drake_acceleration" in lim:
            assert joint.acceleration_upper_limits()[0] == lim["drake_acceleration"]
        if "actuator" in j:
            assert actuator.default_rotor_inertia() == j["actuator"]["rotor_inertia"]
            assert actuator.default_gear_ratio() == j["actuator"]["gear_ratio"]
        assert 0 < joint.default_damping() <= 0.5
    # named frames
    for frame in (info.base_frame, info.flange_frame, info.tool_frame):
        assert plant.HasFrameNamed(frame, instance), frame
    assert generator.FILE in info.url


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_masses_and_inertias_physically_valid(robot):
    plant, instance, context = _single(robot)
    data = load_robot_data(robot)
    data_items = {i["name"]: i for i in data["links"].get("items", [])}
    total = 0.0
    for index in plant.GetBodyIndices(instance):
        body = plant.get_body(index)
        M = body.CalcSpatialInertiaInBodyFrame(context)
        mass = M.get_mass()
        if mass == 0.0:
            assert body.name() in {"base", "flange", "tool0", "dh000_end", "dh003_end", "iiwa_link_ee_kuka",
                                   "iiwa_link_ee", "iiwa_adapter_face", "iiwa_adapter_end", "right_hand", "controller_box",
                                   "pedestal_feet"}, body.name()
            continue
        assert mass > 0
        assert M.IsPhysicallyValid(), body.name()
        I = M.CalcRotationalInertia().CopyToFullMatrix3()
        com = M.get_com()
        I_cm = I - mass * (np.dot(com, com) * np.eye(3) - np.outer(com, com))
        ev = np.linalg.eigvalsh(I_cm)
        assert ev.min() > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-12), body.name()
        if body.name() in data_items and data_items[body.name()].get("mass") is not None:
            assert mass == data_items[body.name()]["mass"]
        total += mass
    if robot == "kr6":
        assert total == pytest.approx(kr6.TOTAL_MASS, abs=1e-9)
    if robot == "iiwa14":
        adapter = plant.GetBodyByName("iiwa_adapter", instance).default_mass()
        assert total == pytest.approx(data["links"]["total_mass_computed"] + adapter, abs=1e-9)
        assert 0.05 < adapter < 0.5


def test_kr6_link_inertias_are_solid_envelopes():
    plant, instance, context = _single("kr6")
    # link_2 capsule r 0.09 around the A2->A3 segment, 10.5 kg: inertia about the segment axis (x)
    body = plant.GetBodyByName("link_2", instance)
    M = body.CalcSpatialInertiaInBodyFrame(context)
    np.testing.assert_allclose(M.get_com(), [0.2275, 0, 0], atol=1e-12)
    I_cm = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    expected = 10.5 * UnitInertia.SolidCapsule(0.09, 0.455, [1, 0, 0]).CopyToFullMatrix3()
    np.testing.assert_allclose(I_cm, expected, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_pd_gains_follow_reference_inertia(robot):
    """p = I ω², d = 2ζ I ω with the documented frequency, about inertias that still match the
    model's mass matrix at the reference configuration (so changed masses flag stale gains)."""
    generator = GENERATORS[robot]
    computed = reference_inertia(robot)
    plant, instance, _ = _single(robot, time_step=0.001)
    w = 2 * math.pi * generator.PD_FREQUENCY_HZ
    for name, I_ref in generator.REFERENCE_INERTIA.items():
        assert computed[name] == pytest.approx(I_ref, rel=5e-3), name
        gains = plant.GetJointActuatorByName(f"{name}_motor", instance).get_controller_gains()
        assert gains.p == pytest.approx(I_ref * w * w, rel=0.05)
        assert gains.d == pytest.approx(2 * generator.PD_DAMPING_RATIO * I_ref * w, rel=0.05)


@pytest.mark.parametrize(
    "robot, frame, q, expected",
    [
        # robot-data derived_checks and README (computed there from the YAML numbers)
        ("kr6", "flange", None, [0.98, 0, 0.435]),
        ("iiwa14", "iiwa_link_ee_kuka", None, [0, 0, 1.306]),
        ("sawyer", "right_hand", None, [1.0155, 0.1603, 0.3170]),
        ("sawyer", "right_hand", "neutral", [0.4496, 0.1603, 0.2158]),
    ],
)
def test_reference_positions(robot, frame, q, expected):
    plant, instance, context = _single(robot)
    if q is not None:
        _set_q(plant, instance, context, robot, load_robot_data(robot)["named_poses"][q])
    p = plant.CalcRelativeTransform(context, plant.world_frame(), plant.GetFrameByName(frame, instance)).translation()
    np.testing.assert_allclose(p, expected, atol=1e-4 if robot == "sawyer" else 1e-12)


def test_named_frames():
    plant, instance, context = _single("kr6")
    X = lambda a, b: plant.CalcRelativeTransform(  # noqa: E731
        context, plant.GetFrameByName(a, instance), plant.GetFrameByName(b, instance)
    )
    # tool0 z axis = flange x axis (KUKA $TOOL)
    np.testing.assert_allclose(X("flange", "tool0").rotation().matrix()[:, 2], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(X("tool0", "dh000_end").translation(), [0, 0, 0.08], atol=1e-15)
    np.testing.assert_allclose(X("tool0", "dh003_end").translation(), [0, 0, 0.06], atol=1e-15)
    plant, instance, context = _single("iiwa14")
    X_FA = plant.CalcRelativeTransform(
        context, plant.GetFrameByName(loading.IIWA_FLANGE, instance), plant.GetFrameByName(loading.IIWA_ADAPTER_END, instance)
    )
    np.testing.assert_allclose(X_FA.translation(), [0, 0, 0.026], atol=1e-15)  # along the joint-7 axis
    X_FT = plant.CalcRelativeTransform(
        context, plant.GetFrameByName(loading.IIWA_FLANGE, instance), plant.GetFrameByName(loading.IIWA_ADAPTER_FACE, instance)
    )
    np.testing.assert_allclose(X_FT.GetAsMatrix4(), RigidTransform([0, 0, 0.026]).GetAsMatrix4(), atol=1e-15)
    # every robot's tool frame has its z axis along the flange's tool axis
    for robot, axis in (("kr6", [1, 0, 0]), ("iiwa14", [0, 0, 1]), ("sawyer", [0, 0, 1])):
        plant, instance, context = _single(robot)
        info = ROBOTS[robot]
        X = plant.CalcRelativeTransform(
            context, plant.GetFrameByName(info.flange_frame, instance), plant.GetFrameByName(info.tool_frame, instance)
        )
        np.testing.assert_allclose(X.rotation().matrix()[:, 2], axis, atol=1e-6)
        for table, frame in info.dh_end_frames.items():
            assert plant.HasFrameNamed(frame, instance) and table.startswith(robot[:4])


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_no_self_collision_at_zero_and_reference(robot):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.001)
    instance = add_robot(plant, Parser(plant), robot)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pc = plant.GetMyContextFromRoot(context)
    sc = scene_graph.GetMyContextFromRoot(context)
    inspector = scene_graph.model_inspector()
    assert len(inspector.GetCollisionCandidates()) > 0  # collision geometry exists and is not all filtered
    for q in (np.zeros(plant.num_positions()), GENERATORS[robot].REFERENCE_CONFIGURATION):
        _set_q(plant, instance, pc, robot, q)
        query = scene_graph.get_query_output_port().Eval(sc)
        pairs = [(inspector.GetName(p.id_A), inspector.GetName(p.id_B)) for p in query.ComputePointPairPenetration()]
        assert pairs == [], pairs


def test_pd_controlled_model_simulates_and_holds(robot="iiwa14"):
    """A discrete (SAP) plant with the PD actuators holds a commanded pose against gravity with
    gravity-compensating feed-forward (actuation input), without NaN."""
    from pydrake.systems.analysis import Simulator

    plant, instance, context = _single(robot, time_step=0.001)
    q_ref = np.array(iiwa.REFERENCE_CONFIGURATION)
    plant.SetPositions(context, q_ref)
    plant.get_desired_state_input_port(instance).FixValue(context, np.concatenate([q_ref, np.zeros(7)]))
    tau_g = -plant.CalcGravityGeneralizedForces(context)
    plant.get_actuation_input_port(instance).FixValue(context, tau_g)
    simulator = Simulator(plant, context)
    simulator.AdvanceTo(0.5)
    q = plant.GetPositions(context)
    assert np.all(np.isfinite(q))
    assert np.max(np.abs(q - q_ref)) < 1e-3
