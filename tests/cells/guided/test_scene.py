"""The guided cell's scene (hrc_drake/cells/guided/scene.py; 001_920554ab7f6b80e6.txt §7.1-7.3):
the models build, the Sawyer matches its data, the tool's frames and sensor welds, the compliant
head (the tool on the prismatic head_spring joint; welded in the controller's model, whose tcp
at q0 is the simulation's with the spring at 0), the tool above the plate at the 001 §7.2 vi home
configuration q0, 10 N of treatment force compress the tool face (~0.35 mm, 10 N / K_face,z) and
the head spring (~3 mm, 10 N / 3300 N/m) in series (and both sensor welds carry it), and the
plate support's two phases."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import ForceElementIndex, PrismaticSpring
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.cells.guided import scene as S
from hrc_drake.robots.loading import ROBOTS, SAWYER_RIGHT_HAND
from hrc_drake.robots.robot_data import load_robot_data

SHARED_SAWYER = Path("/work/shared/robot-data/sawyer.yaml")
G = 9.81


def _scene(time_step: float = 0.001, support_gains=None):
    """Diagram with the full scene in a discrete SAP plant (as the sanding cell configures it)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=time_step, discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback"), builder)
    scene = S.add_guided_scene(plant, scene_graph)
    plant.Finalize()
    if support_gains is not None:
        S.set_support_gains(plant, scene.support, *support_gains)
    return builder, plant, scene_graph, scene


def _lock_robot(plant, context, robot, q):
    plant.SetPositions(context, robot, np.asarray(q, float))
    for name in ROBOTS["sawyer"].joint_names:
        plant.GetJointByName(name, robot).Lock(context)


def _X(plant, context, frame_name, instance):
    return plant.GetFrameByName(frame_name, instance).CalcPoseInWorld(context)


def test_scene_builds_with_instances_joints_and_filters():
    builder, plant, scene_graph, scene = _scene()
    names = [plant.GetModelInstanceName(i) for i in (scene.robot, scene.tool, scene.table, scene.support, scene.plate)]
    assert names == list(S.INSTANCE_NAMES)
    assert plant.num_positions(scene.robot) == plant.num_actuators(scene.robot) == 7
    robot_joints = [plant.get_joint(j).name() for j in plant.GetJointIndices(scene.robot)
                    if plant.get_joint(j).num_velocities() == 1]
    assert tuple(robot_joints) == ROBOTS["sawyer"].joint_names
    assert plant.num_positions(scene.table) == plant.num_positions(scene.plate) == 0
    # tool: one DoF, the compliant head's prismatic joint (head -> tool, along the tool's z axis,
    # ±8 mm, 8 N s/m) with its PrismaticSpring (GuidedSceneParams.head_stiffness, nominal 0)
    assert plant.num_positions(scene.tool) == plant.num_velocities(scene.tool) == 1
    assert plant.num_actuators(scene.tool) == 0
    spring_joint = plant.GetJointByName(S.HEAD_SPRING, scene.tool)
    assert spring_joint.type_name() == "prismatic" and spring_joint.num_velocities() == 1
    assert (spring_joint.parent_body().name(), spring_joint.child_body().name()) == (S.HEAD_BODY, S.TOOL_BODY)
    np.testing.assert_array_equal(spring_joint.translation_axis(), [0.0, 0.0, 1.0])
    assert spring_joint.frame_on_child().GetFixedPoseInBodyFrame().IsExactlyIdentity()   # axis = tool z
    assert spring_joint.position_lower_limits()[0] == -0.008 and spring_joint.position_upper_limits()[0] == 0.008
    assert spring_joint.default_damping() == 8.0
    springs = [f for f in (plant.get_force_element(ForceElementIndex(i)) for i in range(plant.num_force_elements()))
               if isinstance(f, PrismaticSpring)]
    assert len(springs) == 1 and springs[0].joint().index() == spring_joint.index()
    assert springs[0].stiffness() == S.GuidedSceneParams().head_stiffness == 3300.0
    assert springs[0].nominal_position() == 0.0
    # support: six 1-DoF PD-actuated joints, instance positions in SUPPORT_JOINTS order
    joints = S.support_joints(plant, scene.support)
    start = joints[0].position_start()
    assert [j.position_start() for j in joints] == list(range(start, start + 6))
    assert plant.num_actuators(scene.support) == 6
    assert all(plant.get_joint_actuator(a).has_controller() for a in plant.GetJointActuatorIndices(scene.support))
    # collision candidates: the tool with the plate/table/floor only; nothing of the robot or the plate
    # with the table, nothing of the robot with the tool, nothing within the tool assembly (the
    # tool slides into the treatment sensor's volume as the head spring compresses: 3 mm at 10 N)
    inspector = scene_graph.model_inspector()
    pairs = {tuple(sorted((inspector.GetName(a), inspector.GetName(b)))) for a, b in inspector.GetCollisionCandidates()}
    assert ("guided_plate::plate_collision", "guided_tool::tool_collision") in pairs
    for a, b in pairs:
        models = {a.split("::")[0], b.split("::")[0]}
        assert models != {"guided_plate", "guided_table"}, (a, b)
        assert (a.split("::")[0], b.split("::")[0]) != ("guided_tool", "guided_tool"), (a, b)
        if "sawyer" in models:
            assert models == {"sawyer"}, (a, b)


def test_sawyer_model_matches_robot_data():
    data = load_robot_data("sawyer")
    if SHARED_SAWYER.is_file():
        assert yaml.safe_load(SHARED_SAWYER.read_text()) == data
    plant, _ = S.build_control_plant()
    robot = plant.GetModelInstanceByName(S.ROBOT_NAME)
    context = plant.CreateDefaultContext()
    for j in data["joints"]:
        joint = plant.GetJointByName(j["name"], robot)
        assert (joint.parent_body().name(), joint.child_body().name()) == (j["parent"], j["child"])
        X = joint.frame_on_parent().GetFixedPoseInBodyFrame()
        X_data = RigidTransform(RollPitchYaw(j["origin"]["rpy"]), j["origin"]["xyz"])
        assert X.IsNearlyEqualTo(X_data, 1e-12), j["name"]
        np.testing.assert_array_equal(joint.revolute_axis(), j["axis"])
        assert joint.position_lower_limits()[0] == j["limit"]["lower"]
        assert joint.position_upper_limits()[0] == j["limit"]["upper"]
        assert joint.velocity_upper_limits()[0] == j["limit"]["velocity"]
        assert plant.GetJointActuatorByName(f"{j['name']}_motor", robot).effort_limit() == j["limit"]["effort"]
    for item in data["links"]["items"]:
        if item["name"] == "right_hand":
            continue  # massless frame in the model (the source's 1e-8 placeholder is not valid)
        M = plant.GetBodyByName(item["name"], robot).CalcSpatialInertiaInBodyFrame(context)
        assert M.get_mass() == item["mass"]
        np.testing.assert_allclose(M.get_com(), item["inertial_origin"]["xyz"], atol=1e-15)
        i = item["inertia"]
        I_data = np.array([[i["ixx"], i["ixy"], i["ixz"]],
                           [i["ixy"], i["iyy"], i["iyz"]],
                           [i["ixz"], i["iyz"], i["izz"]]])
        I = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
        np.testing.assert_allclose(I, I_data, rtol=1e-9, atol=1e-14)
    # q0 of 001 §7.2 vi is inside the limits (right_j6 only with the gazebo:=false ±4.7124)
    for value, j in zip(S.Q0, data["joints"]):
        assert j["limit"]["lower"] < value < j["limit"]["upper"]
    assert S.Q0[6] > 3.14


def test_tool_frames_welds_and_masses():
    plant, tcp = S.build_control_plant()
    assert plant.time_step() == 0.0 and plant.num_positions() == 7
    tool = plant.GetModelInstanceByName(S.TOOL_NAME)
    context = plant.CreateDefaultContext()
    hand = plant.GetFrameByName(SAWYER_RIGHT_HAND)
    assert tcp.name() == S.TCP_FRAME and tcp.body().name() == S.TOOL_BODY
    expected_z = {"guide_sensor": 0.0, S.GUIDE_FT_FRAME: S.Z_GUIDE_FT, S.GRIP_FRAME: S.Z_GRIP,
                  S.TREATMENT_FT_FRAME: S.Z_TREATMENT_FT, S.TCP_FRAME: S.Z_TCP}
    for name, z in expected_z.items():
        X = plant.GetFrameByName(name, tool).CalcPose(context, hand)
        np.testing.assert_allclose(X.GetAsMatrix4(), RigidTransform([0, 0, z]).GetAsMatrix4(), atol=1e-15, err_msg=name)
    assert plant.GetFrameByName(S.GRIP_FRAME, tool).body().name() == S.HANDLE_BODY
    assert plant.GetFrameByName(S.GUIDE_FT_FRAME, tool).body().name() == S.HANDLE_BODY
    assert plant.GetFrameByName(S.TREATMENT_FT_FRAME, tool).body().name() == S.HEAD_BODY
    for weld, parent, child, frame in ((S.GUIDE_SENSOR_WELD, "guide_sensor", "handle", S.GUIDE_FT_FRAME),
                                       (S.TREATMENT_SENSOR_WELD, "treatment_sensor", S.HEAD_BODY, S.TREATMENT_FT_FRAME)):
        joint = plant.GetJointByName(weld, tool)
        assert joint.type_name() == "weld"
        assert (joint.parent_body().name(), joint.child_body().name()) == (parent, child)
        # the reaction is reported at the child's joint frame = the sensor's measuring face
        X = joint.frame_on_child().CalcPose(context, plant.GetFrameByName(frame, tool))
        np.testing.assert_allclose(X.GetAsMatrix4(), np.eye(4), atol=1e-15)
    # the controller's model: the head's prismatic joint welded (the tool rigid on the head)
    assert plant.GetJointByName(S.HEAD_SPRING, tool).type_name() == "weld"
    assert {plant.get_body(b).name() for b in plant.GetBodyIndices(tool)} == set(S.TOOL_BODIES) | {S.HEAD_BODY}
    masses = {name: plant.GetBodyByName(name, tool).default_mass() for name in (*S.TOOL_BODIES, S.HEAD_BODY)}
    assert masses == pytest.approx({"guide_sensor": 0.0634, "handle": 0.039744, "treatment_sensor": 0.0634,
                                    "head": 0.002, "tool": 0.017426})
    # handle = 148x30x6 + 30x36x6 mm at 1.2 g/cm³; tool = Ø43 x 10 mm at 1.2 g/cm³
    assert masses["handle"] == pytest.approx(1200 * (0.148 * 0.030 + 0.030 * 0.036) * 0.006)
    assert masses["tool"] == pytest.approx(1200 * math.pi * 0.0215 ** 2 * 0.010, rel=1e-4)


def test_control_plant_welds_the_head_and_matches_the_simulation_tcp_at_q0():
    """build_control_plant: the head_spring joint welded (7 velocities, the arm's); its tcp at q0
    is the simulation plant's with head_spring at 0 (1e-12); head_spring moves the simulation's
    tcp along the tool's z axis."""
    cp, tcp = S.build_control_plant()
    assert cp.num_positions() == cp.num_velocities() == 7
    assert cp.num_velocities(cp.GetModelInstanceByName(S.TOOL_NAME)) == 0
    cc = cp.CreateDefaultContext()
    cp.SetPositions(cc, np.array(S.Q0))
    X_W_tcp_control = tcp.CalcPoseInWorld(cc)

    builder, plant, scene_graph, scene = _scene()
    assert plant.num_velocities() == 7 + 1 + 6       # arm, head_spring, plate support
    pc = plant.CreateDefaultContext()
    plant.SetPositions(pc, scene.robot, np.array(S.Q0))
    spring = plant.GetJointByName(S.HEAD_SPRING, scene.tool)
    spring.set_translation(pc, 0.0)
    X_W_tcp = _X(plant, pc, S.TCP_FRAME, scene.tool)
    assert X_W_tcp_control.IsNearlyEqualTo(X_W_tcp, 1e-12)
    # compressed by 3 mm: the tcp (and the tool) 3 mm back along its z, same orientation
    spring.set_translation(pc, -0.003)
    X_W_tcp_pressed = _X(plant, pc, S.TCP_FRAME, scene.tool)
    assert X_W_tcp_pressed.IsNearlyEqualTo(X_W_tcp_control @ RigidTransform([0.0, 0.0, -0.003]), 1e-12)


def test_tool_above_plate_pointing_down_at_q0():
    builder, plant, scene_graph, scene = _scene()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pc = plant.GetMyContextFromRoot(context)
    plant.SetPositions(pc, scene.robot, np.array(S.Q0))
    X_WT = _X(plant, pc, S.TCP_FRAME, scene.tool)
    X_WO = _X(plant, pc, S.PLATE_FRAME, scene.plate)
    np.testing.assert_allclose(X_WT.translation(), [0.6142, 0.1614, 0.0218], atol=1e-4)
    z_T = X_WT.rotation().col(2)
    assert math.degrees(math.acos(-z_T[2])) < 1.1        # 1.0° from straight down
    np.testing.assert_allclose(X_WO.translation(), [0.615, 0.16, 0.018], atol=1e-12)   # resting, q_support = 0
    np.testing.assert_allclose(X_WO.rotation().matrix(), np.eye(3), atol=1e-12)
    p_OT = X_WO.inverse() @ X_WT.translation()
    assert 0.003 < p_OT[2] < 0.005                         # 3.8 mm above the plate
    assert abs(p_OT[0]) < 0.095 - 0.0215 and abs(p_OT[1]) < 0.0475 - 0.0215   # the face is over the plate
    # the controller's model puts the tcp at the same place (W = Sawyer base in both)
    cp, tcp = S.build_control_plant()
    cc = cp.CreateDefaultContext()
    cp.SetPositions(cc, np.array(S.Q0))
    assert tcp.CalcPoseInWorld(cc).IsNearlyEqualTo(X_WT, 1e-12)
    # no contact at q0 (tool 3.4 mm clear of the plate at its lowest rim point; no arm self-contact)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    assert query.ComputePointPairPenetration() == []
    contact = plant.get_contact_results_output_port().Eval(pc)
    assert contact.num_hydroelastic_contacts() == contact.num_point_pair_contacts() == 0


def test_pressing_10N_compresses_face_and_head_spring_and_both_sensors_carry_it():
    """Robot locked at q0; the plate pushed up against the tool with 10 N (support z: damper only
    plus feed-forward = lifted weight + 10 N; pitch and roll free so the plate seats flat; x, y,
    yaw locked). After 0.3 s: the face penetrates 0.354 mm (10 N / K_face,z = 0.344 mm,
    K_face,z = 2.9e4 N/m), the head spring is compressed by 2.97 mm (10 N less the tool's weight,
    9.83 N, over 3300 N/m; 10 N / 3300 N/m = 3.03 mm), and the tcp of the rigid-head model has
    approached the plate by their sum, 3.33 mm (10 N / K_t,s,z = 3.37 mm, K_t,s,z = 2963 N/m).
    The treatment sensor carries the contact and the weight of head + tool, the guide sensor
    also that of the handle and the treatment sensor."""
    kp = [1500.0, 1500.0, 0.0, 20.0, 0.0, 0.0]
    kd = [40.0, 40.0, 40.0, 0.1, 0.01, 0.01]
    builder, plant, scene_graph, scene = _scene(support_gains=(kp, kd))
    push = S.support_gravity_feedforward(plant, scene) + np.array([0, 0, 10.0, 0, 0, 0])
    ff = builder.AddSystem(ConstantVectorSource(push))
    builder.Connect(ff.get_output_port(), plant.get_actuation_input_port(scene.support))
    xd = builder.AddSystem(ConstantVectorSource(np.zeros(12)))
    builder.Connect(xd.get_output_port(), plant.get_desired_state_input_port(scene.support))
    simulator = Simulator(builder.Build())
    pc = plant.GetMyContextFromRoot(simulator.get_mutable_context())
    _lock_robot(plant, pc, scene.robot, S.Q0)
    for name in ("support_x_joint", "support_y_joint", "support_yaw_joint"):
        plant.GetJointByName(name, scene.support).Lock(pc)
    simulator.AdvanceTo(0.3)

    # one contact: the tool face on the plate (none of the tool with the treatment sensor it slides towards)
    contact = plant.get_contact_results_output_port().Eval(pc)
    inspector = scene_graph.model_inspector()
    surfaces = [contact.hydroelastic_contact_info(i).contact_surface() for i in range(contact.num_hydroelastic_contacts())]
    assert contact.num_point_pair_contacts() == 0
    assert [{inspector.GetName(c.id_M()), inspector.GetName(c.id_N())} for c in surfaces] == [
        {"guided_tool::tool_collision", "guided_plate::plate_collision"}]
    info = contact.hydroelastic_contact_info(0)
    on_tool = inspector.GetName(surfaces[0].id_M()) == "guided_tool::tool_collision"
    X_WO = _X(plant, pc, S.PLATE_FRAME, scene.plate)
    X_WT = _X(plant, pc, S.TCP_FRAME, scene.tool)
    z_O = X_WO.rotation().col(2)
    k_head = S.GuidedSceneParams().head_stiffness
    k_face = S.face_stiffness(1.0e5)[0]
    k_series = S.contact_stiffness(1.0e5, k_head)[0]
    assert k_face == pytest.approx(2.9e4, rel=0.01) and k_series == pytest.approx(2963.0, abs=1.0)
    # the face: tcp (on the tool) below the plate's top face
    penetration = float((X_WO.translation() - X_WT.translation()) @ z_O)
    assert penetration == pytest.approx(10.0 / k_face, rel=0.15)
    assert penetration == pytest.approx(0.000354, abs=0.00002)      # the docstring's number
    # the head spring: the tool pushed back into the head (q < 0), well inside its ±8 mm travel
    compression = -plant.GetJointByName(S.HEAD_SPRING, scene.tool).get_translation(pc)
    assert 0.0 < compression < 0.008
    assert compression == pytest.approx(10.0 / k_head, rel=0.10)
    assert compression == pytest.approx(0.00297, abs=0.00003)       # the docstring's number
    # in series: the rigid-head tcp (the controller's model at q0) has approached the plate by both
    cp, tcp_control = S.build_control_plant()
    cc = cp.CreateDefaultContext()
    cp.SetPositions(cc, np.array(S.Q0))
    approach = float((X_WO.translation() - tcp_control.CalcPoseInWorld(cc).translation()) @ z_O)
    assert approach == pytest.approx(10.0 / k_series, rel=0.10)
    assert approach == pytest.approx(penetration + compression, abs=2e-6)
    F_tool_W = np.asarray(info.F_Ac_W().translational()) * (1.0 if on_tool else -1.0)   # force on the tool
    assert float(F_tool_W @ X_WO.rotation().col(2)) == pytest.approx(10.0, abs=0.05)
    # sensor welds (reaction on the child, head resp. handle, at the measuring face, in its axes =
    # the tool's): static balance of the contact and the weight hanging below each sensor
    R_TW = X_WT.rotation().inverse()
    F_T = R_TW @ F_tool_W
    assert F_T[2] == pytest.approx(-10.0, abs=0.1)              # 001's F_t,z = F_z,ref = -10 N
    g_T = R_TW @ np.array([0.0, 0.0, -G])
    tool = scene.tool
    m_tool = plant.GetBodyByName(S.TOOL_BODY, tool).default_mass()
    # the spring holds the tool against the contact less the tool's weight (static, damper idle)
    assert k_head * compression == pytest.approx(-F_T[2] - m_tool * g_T[2], rel=0.01)
    reactions = plant.get_reaction_forces_output_port().Eval(pc)
    m_below_treatment = m_tool + plant.GetBodyByName(S.HEAD_BODY, tool).default_mass()
    m_below_guide = m_below_treatment + sum(plant.GetBodyByName(n, tool).default_mass()
                                            for n in ("handle", "treatment_sensor"))
    for weld, mass in ((S.TREATMENT_SENSOR_WELD, m_below_treatment), (S.GUIDE_SENSOR_WELD, m_below_guide)):
        joint = plant.GetJointByName(weld, tool)
        F_reaction = np.asarray(reactions[int(joint.index())].translational())
        np.testing.assert_allclose(F_reaction, -(F_T + mass * g_T), atol=0.05, err_msg=weld)


def test_support_on_table_locked_and_held_above_soft():
    builder, plant, scene_graph, scene = _scene(time_step=0.002)
    ff0 = S.support_gravity_feedforward(plant, scene)
    ff = builder.AddSystem(ConstantVectorSource(ff0))
    builder.Connect(ff.get_output_port(), plant.get_actuation_input_port(scene.support))
    target = builder.AddSystem(ConstantVectorSource(np.r_[S.HELD_ABOVE.q, np.zeros(6)]))
    builder.Connect(target.get_output_port(), plant.get_desired_state_input_port(scene.support))
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    pc = plant.GetMyContextFromRoot(root)
    # the tool out of the way: the Sawyer's named pose "neutral" (tcp ~0.14 m above the table)
    _lock_robot(plant, pc, scene.robot, load_robot_data("sawyer")["named_poses"]["neutral"])
    X_WO_table = _X(plant, pc, S.PLATE_FRAME, scene.plate)

    # resting on the table: locked at 0, the plate stays put whatever the PD target says
    S.lock_support(plant, pc, scene.support, True, q=S.ON_TABLE.q)
    assert S.ON_TABLE.locked and all(j.is_locked(pc) for j in S.support_joints(plant, scene.support))
    simulator.AdvanceTo(0.1)
    assert _X(plant, pc, S.PLATE_FRAME, scene.plate).IsNearlyEqualTo(X_WO_table, 1e-12)

    # held above the table: unlocked, soft PD towards HELD_ABOVE.q
    S.lock_support(plant, pc, scene.support, False)
    simulator.AdvanceTo(0.6)
    X_WO = _X(plant, pc, S.PLATE_FRAME, scene.plate)
    X_S_O = S.X_S_O(S.HELD_ABOVE.q)
    X_W_S = X_WO_table @ S.X_S_O(S.ON_TABLE.q).inverse()
    assert X_WO.IsNearlyEqualTo(X_W_S @ X_S_O, 5e-4)
    shift = np.linalg.norm(X_WO.translation() - X_WO_table.translation())
    tilt = math.degrees(math.acos(float(X_WO.rotation().col(2)[2])))
    assert shift >= 0.05 and tilt >= 10.0
    # softer: 10 N more on the plate's z sags it by 10 N / kp_z
    ff.get_mutable_source_value(ff.GetMyMutableContextFromRoot(root)).set_value(ff0 - np.array([0, 0, 10.0, 0, 0, 0]))
    z_before = plant.GetPositions(pc, scene.support)[2]
    simulator.AdvanceTo(1.1)
    sag = z_before - plant.GetPositions(pc, scene.support)[2]
    assert sag == pytest.approx(10.0 / S.HELD_ABOVE.kp[2], rel=0.02)


def test_set_support_gains_and_params():
    plant = MultibodyPlant(0.001)
    scene = S.add_guided_scene(plant, None, S.GuidedSceneParams(table_xyz_yaw=[0.7, 0.1, S.FLOOR_Z, 0.0],
                                                                support_xy_yaw=[0.0, 0.0, 0.2]))
    plant.Finalize()
    S.set_support_gains(plant, scene.support, [1e6] * 3 + [1e3] * 3, [1e3] * 3 + [0.5] * 3)
    gains = [plant.get_joint_actuator(a).get_controller_gains() for a in plant.GetJointActuatorIndices(scene.support)]
    assert [g.p for g in gains] == [1e6] * 3 + [1e3] * 3
    context = plant.CreateDefaultContext()
    X_WO = plant.GetFrameByName(S.PLATE_FRAME, scene.plate).CalcPoseInWorld(context)
    z_O = S.FLOOR_Z + S.TABLE_HEIGHT + S.PLATE_THICKNESS
    np.testing.assert_allclose(X_WO.translation(), [0.7, 0.1, z_O], atol=1e-12)
    assert RollPitchYaw(X_WO.rotation()).yaw_angle() == pytest.approx(0.2)
    with pytest.raises(ValueError):
        S.set_support_gains(plant, scene.support, [1.0] * 5, [1.0] * 6)
