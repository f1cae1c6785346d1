"""The bimanual cell of 003_add137451ab957de.txt as one Drake diagram (§4, §5 Tables 1-2, §6).

Scene (hrc_drake/cells/bimanual/scene.py): the WR (iiwa 14 R820 + adapter) holding the board on a
compliant bushing, the STR (KR6 + Axia80 + brush on its bristle spring). MultibodyPlant discrete
at plant_dt, SAP, hydroelastic brush-board contact.

Two priority controllers in one diagram, each at its own rate (003 §6.2), each integrating q̈_c
twice and sending q_c to its position servo (Tables 1-2 lines 25-28):

    WR "wr", T_w = 5 ms:   L1 workspace boundary (Eq 35)  L2 orientation limits (Eq 42)
                           L3 pose teleoperation (Eq 43)  L4 home configuration (Eq 44)
    STR "str", T_s = 1/75 s: L1 board boundary (Eq 50)    L2 force and torques (Eq 56)
                           L3 board-frame teleoperation (Eq 58)

The STR reads the WR's pose at its own tick (Table 2 line 3, GetWRPose): the board frame B is the
WR's tool frame (the adapter face, from the WR controller's kinematics of the measured joints) ·
Tz(board thickness) (``FrameFromKinematics``). The treatment sensor (Axia80 weld reaction,
weight and inertia compensated, hrc_drake/cells/common/wrench_sensor.py) reports the wrench the
brush exerts on the board in the tool frame tcp (z from the brush into the board): F_z,ref =
+20 N is a push (hrc_drake/levels/treatment_force.py's law with 003's sign).

Angles: each controller's pose p = [x y z α β γ] with R_WT = R_WN Rx(α) Ry(β) Rz(γ)
(hrc_drake/control/orientation.py). The WR's R_WN is the board's initial orientation, so α, β,
γ are the board's roll and pitch about its own initial x and y axes and its yaw about its normal,
all 0 at the start: 003 §6.2's mid values α_w(0) = β_w(0) = γ_w(0) are 0 and each σ_w2 of Eqs
36-38 reads one coordinate of p (H_w2 of Eq 40 selects one row of J). The STR's R_WN is
Rx(π) (tool pointing down).

Signals (shared/spec/outputs.md): groups "wr" and "str" (the controllers' own keys plus the
levels'), "board" (the board's true pose and the frame the STR reads).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import Context, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

from hrc_drake.cells.bimanual.config import BimanualCellConfig
from hrc_drake.cells.bimanual.overlays import BimanualOverlays
from hrc_drake.cells.bimanual.scene import (BOARD_BODY, BimanualScene, BRUSH_BODY, HEAD_BODY, SENSOR_WELD, TCP_FRAME,
                                            X_W_board_start, X_board_B, add_bimanual_scene,
                                            build_str_control_plant, build_wr_control_plant)
from hrc_drake.cells.common.runtime import Cell
from hrc_drake.cells.common.start_configuration import solve_frame_pose
from hrc_drake.cells.common.visualization import add_scene_visualizer
from hrc_drake.cells.common.wrench_sensor import add_guarded_wrench_sensor
from hrc_drake.control.switching import make_switching
from hrc_drake.levels.home_configuration import HomeConfigurationLevel
from hrc_drake.levels.orientation_limits import OrientationLimitsLevel
from hrc_drake.levels.pose_teleoperation import PoseTeleoperationLevel
from hrc_drake.levels.surface_boundary import SurfaceBoundaryLevel
from hrc_drake.levels.surface_teleoperation import SurfaceTeleoperationLevel
from hrc_drake.levels.treatment_force import TreatmentForceLevel
from hrc_drake.levels.workspace_boundary import WorkspaceBoundaryLevel
from hrc_drake.outputs import SignalRecorder
from hrc_drake.systems.controller.priority_controller import add_priority_controller
from hrc_drake.systems.operator.meshcat_teleop import MeshcatTeleop
from hrc_drake.systems.operator.teleop_reference import TeleopReference
from hrc_drake.systems.signals.frame_from_kinematics import FrameFromKinematics
from hrc_drake.systems.signals.pose_vector import WorkpiecePoseFromPlant

WR_N, STR_N = 7, 6
#: above this exerted normal force (N) the brush counts as touching the board ("contact")
CONTACT_FORCE = 0.5


def start_configurations(cfg: BimanualCellConfig, wr=None, str_=None) -> tuple[np.ndarray, np.ndarray]:
    """(q_w0, q_s0): the WR with the board at scene.board_center_W (level), the STR with the tcp
    str.start_gap above B, pointing down (Drake IK from the configs' guesses). wr, str_: the
    (control plant, frame) pairs of build_wr_control_plant / build_str_control_plant when the
    caller has them (built here otherwise)."""
    wr_cp, wr_frame = wr or build_wr_control_plant(cfg.scene)
    q_w0 = solve_frame_pose(wr_cp, wr_frame, X_W_board_start(cfg.scene), cfg.wr.arm.q0)
    str_cp, tcp = str_ or build_str_control_plant()
    X_WB = X_W_board_start(cfg.scene).multiply(X_board_B())
    X_Wtcp = RigidTransform(X_WB.rotation().multiply(RotationMatrix.MakeXRotation(math.pi)),
                            X_WB.translation() + X_WB.rotation().matrix()[:, 2] * cfg.str.start_gap)
    q_s0 = solve_frame_pose(str_cp, tcp, X_Wtcp, cfg.str.arm.q0)
    return q_w0, q_s0


def wr_levels(cfg: BimanualCellConfig, q_w0: np.ndarray, X_W0: RigidTransform) -> list[tuple[str, object]]:
    """The WR's four levels (003 §4.5, Table 1), named, in priority order: the start pose X_W0
    is the superellipsoid's centre and orientation, the angles' mid values are 0 (R_WN = its
    rotation) and q_w0 is the home configuration."""
    w = cfg.wr
    l1, l2, l3, l4 = w.level1, w.level2, w.level3, w.level4
    return [
        ("level1_workspace_boundary", WorkspaceBoundaryLevel(
            WR_N, w.T_w, X_W0.translation(), X_W0.rotation().matrix(), l1.W, l1.H, l1.M, l1.m, l1.K_w1,
            l1.u_w1_plus, activation=l1.activation)),
        ("level2_orientation_limits", OrientationLimitsLevel(
            WR_N, w.T_w, np.zeros(3), np.radians(l2.angle_max_deg), l2.K_w2, l2.W_w2, l2.u_w2_plus,
            activation=l2.activation)),
        ("level3_teleoperation", PoseTeleoperationLevel(
            WR_N, w.T_w, l3.K_w3v, l3.K_w3p, l3.u_w3_plus, max_ref_speed=l3.max_ref_speed,
            max_ref_rate=l3.max_ref_rate)),
        ("level4_home_configuration", HomeConfigurationLevel(WR_N, q_w0, l4.K_w4p, l4.K_w4v)),
    ]


def str_levels(cfg: BimanualCellConfig) -> list[tuple[str, object]]:
    """The STR's three levels (003 §4.6, Table 2), named, in priority order (Level 2 lifts the
    brush when its reading is lost, on_sensor_loss="retreat")."""
    s = cfg.str
    sl1, sl2, sl3 = s.level1, s.level2, s.level3
    return [
        ("level1_surface_boundary", SurfaceBoundaryLevel(STR_N, s.T_s, sl1.W, sl1.H, sl1.m, sl1.K_s1,
                                                         sl1.u_s1_plus, activation=sl1.activation)),
        ("level2_treatment_force", TreatmentForceLevel(
            STR_N, s.T_s, sl2.F_z_ref, sl2.K_s2, sl2.W_s2_bar, sl2.u_s2_plus,
            switching=make_switching(sl2.switching), phi_scale=sl2.phi_scale, on_sensor_loss="retreat",
            derivative_ticks=sl2.derivative_ticks)),
        ("level3_teleoperation", SurfaceTeleoperationLevel(STR_N, s.T_s, sl3.K_s3v, sl3.K_s3p, sl3.u_s3_plus,
                                                           max_ref_speed=sl3.max_ref_speed)),
    ]


def add_plant_and_scene(builder: DiagramBuilder, cfg: BimanualCellConfig):
    """The cell's simulation plant (discrete, SAP, hydroelastic with fallback) with its scene,
    finalized: (plant, scene_graph, BimanualScene). Also the physics floor's
    (cells/bimanual/physics_floor.py)."""
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=cfg.plant_dt, discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback"), builder)
    plant.set_name("plant")
    scene = add_bimanual_scene(plant, scene_graph, cfg.scene)
    plant.Finalize()
    return plant, scene_graph, scene


def board_on_adapter(plant: MultibodyPlant, scene: BimanualScene,
                     cfg: BimanualCellConfig) -> Callable[[Context], None]:
    """The initializer of every run: the free board on the WR's adapter, its bushing at rest. Also
    the physics floor's."""
    board_body = plant.GetBodyByName(BOARD_BODY, scene.board)
    X_W_board0 = X_W_board_start(cfg.scene)

    def board_at_start(root_context: Context) -> None:
        plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(root_context), board_body, X_W_board0)
    return board_at_start


def build_bimanual_cell(cfg: BimanualCellConfig, meshcat: Meshcat | None = None, seed: int = 0,
                        teleop: str | None = None) -> Cell:
    """Builds the bimanual diagram (module docstring); cfg validated here. teleop ("gamepad" |
    "keys", with a meshcat): the operator's references come live from the browser
    (hrc_drake/systems/operator/meshcat_teleop.py) instead of the scripts."""
    cfg.validate()
    if teleop is not None and meshcat is None:
        raise ValueError("live teleoperation needs a Meshcat")
    builder = DiagramBuilder()
    plant, scene_graph, scene = add_plant_and_scene(builder, cfg)
    wr_cp, wr_frame = build_wr_control_plant(cfg.scene)
    str_cp, tcp = build_str_control_plant()
    q_w0, q_s0 = start_configurations(cfg, (wr_cp, wr_frame), (str_cp, tcp))

    # --- WR (003 §4.5, Table 1): the start pose fixes the boundary, the angles' mid values, R_WN
    w = cfg.wr
    ctx = wr_cp.CreateDefaultContext()
    wr_cp.SetPositions(ctx, q_w0)
    X_W0 = wr_frame.CalcPoseInWorld(ctx)
    wr = add_priority_controller(builder, "wr", w.T_w, plant, scene.wr_robot, wr_cp, wr_frame, X_W0.rotation(),
                                 wr_levels(cfg, q_w0, X_W0), q_w0, w.arm.kp, w.arm.kd, sv_threshold=cfg.sv_threshold,
                                 one_side_rows=(1, 3), qdd_max=w.arm.qdd_max, hold_decel=w.arm.hold_decel)
    p_w0 = np.concatenate([X_W0.translation(), np.zeros(3)])
    if teleop is None:
        wr_ref = builder.AddNamedSystem("wr.teleop_reference", TeleopReference(p_w0, w.teleop, cfg.script_time_scale))
        str_ref = builder.AddNamedSystem("str.teleop_reference", TeleopReference(np.zeros(2), cfg.str.teleop,
                                                                                 cfg.script_time_scale))
        wr_ref_port, str_ref_port = wr_ref.get_output_port(), str_ref.get_output_port()
    else:
        live = builder.AddNamedSystem("meshcat_teleop", MeshcatTeleop(meshcat, teleop, p_w0))
        wr_ref_port, str_ref_port = live.GetOutputPort("wr_p_ref"), live.GetOutputPort("str_p_ref")
    builder.Connect(wr_ref_port, wr.level(3).GetInputPort("p_ref"))

    # --- STR (003 §4.6, Table 2)
    s = cfg.str
    board_frame = builder.AddNamedSystem("str.get_wr_pose", FrameFromKinematics(X_board_B()))
    builder.Connect(wr.port("kinematics"), board_frame.GetInputPort("kinematics"))
    named = str_levels(cfg)
    boundary, force, teleop_level = (level for _, level in named)
    sl1 = s.level1
    R_WN_s = RotationMatrix(RollPitchYaw(s.arm.R_WN_rpy))
    st = add_priority_controller(builder, "str", s.T_s, plant, scene.str_robot, str_cp, tcp, R_WN_s, named,
                                 q_s0, s.arm.kp, s.arm.kd, sv_threshold=cfg.sv_threshold, one_side_rows=(1,),
                                 qdd_max=s.arm.qdd_max, hold_decel=s.arm.hold_decel)
    for level in (boundary, teleop_level):
        builder.Connect(board_frame.GetOutputPort("X_WB"), level.GetInputPort("X_WB"))
    sensor, F, F_stale = add_guarded_wrench_sensor(
        builder, plant, scene.tool, SENSOR_WELD, HEAD_BODY, TCP_FRAME, RigidTransform(), s.sensor,
        "str.treatment_sensor", seed, cfg.faults.treatment_sensor, s.T_s, cfg.faults.stale_repeats,
        carried=(BRUSH_BODY,))
    builder.Connect(F, force.GetInputPort("F_t"))
    builder.Connect(str_ref_port, teleop_level.GetInputPort("p_ref"))

    # --- logging (shared/spec/outputs.md)
    wl = wr.log
    wl.add("p", wr.port("pose"))
    wl.add("p_ref", wr_ref_port)
    for key, level, port in (("sigma1", 1, "sigma"), ("phi1", 1, "phi"), ("p_b", 1, "p_b"),
                             ("sigma2", 2, "sigma"), ("phi2", 2, "phi"),
                             ("p_ref_used", 3, "p_ref_used"), ("e", 3, "e"), ("ref_limited", 3, "ref_limited")):
        wl.add(key, wr.level(level).GetOutputPort(port))
    wl.add("active1", wr.port("one_side_active"), [0])
    wl.add("active2", wr.port("one_side_active"), [1, 2, 3])
    sl = st.log
    sl.add("p_sb", teleop_level.GetOutputPort("p_sb"))
    sl.add("p_sb_ref", str_ref_port)
    for key, level, port in (("sigma1", boundary, "sigma"), ("phi1", boundary, "phi"),
                             ("sigma2", force, "sigma1"), ("phi2", force, "phi1"),
                             ("p_ref_used", teleop_level, "p_ref_used"), ("e", teleop_level, "e"),
                             ("ref_limited", teleop_level, "ref_limited")):
        sl.add(key, level.GetOutputPort(port))
    sl.add("active1", st.port("one_side_active"), [0])
    sl.add("F", F)
    sl.add("F_true", sensor.GetOutputPort("wrench_true"))
    sl.add("F_stale", F_stale)
    sl.add("X_WB", board_frame.GetOutputPort("X_WB_vector"))
    board_pose = builder.AddNamedSystem("board_pose", WorkpiecePoseFromPlant(
        plant.GetBodyByName(BOARD_BODY, scene.board).index()))
    builder.Connect(plant.get_body_poses_output_port(), board_pose.GetInputPort("body_poses"))
    bl = SignalRecorder(builder, "board", s.T_s)
    bl.add("X_true", board_pose.GetOutputPort("X_WO_vector"))     # the board link (back-face centre)
    q0w = builder.AddNamedSystem("wr.home_configuration_q0", ConstantVectorSource(q_w0))
    wl.add("q0", q0w.get_output_port())

    if meshcat is not None:
        add_scene_visualizer(builder, scene_graph, meshcat)
        ov = builder.AddNamedSystem("overlays", BimanualOverlays(
            meshcat, X_W0, (w.level1.W, w.level1.H, w.level1.M, w.level1.m), (sl1.W, sl1.H, sl1.m)))
        for port, src in (("X_WB", board_frame.GetOutputPort("X_WB")), ("wr_tool_p_W", wr.port("tool_p_W")),
                          ("wr_p_ref", wr_ref_port), ("str_tool_p_W", st.port("tool_p_W")),
                          ("str_p_ref", str_ref_port)):
            builder.Connect(src, ov.GetInputPort(port))
        wr_on = builder.AddNamedSystem("overlays.wr_active", MatrixGain(np.eye(4)[:1]))
        builder.Connect(wr.port("one_side_active"), wr_on.get_input_port())
        builder.Connect(wr_on.get_output_port(), ov.GetInputPort("wr_active"))
        builder.Connect(st.port("one_side_active"), ov.GetInputPort("str_active"))
    diagram = builder.Build()
    diagram.set_name("bimanual_cell")
    return Cell(diagram=diagram, recorders=[wl, sl, bl], plant=plant,
                initial_positions=[(scene.wr_robot, q_w0), (scene.str_robot, q_s0)],
                initializers=[board_on_adapter(plant, scene, cfg)], meshcat=meshcat,
                systems=dict(wr=wr, str=st, sensor=sensor, scene=scene, q_w0=q_w0, q_s0=q_s0,
                             X_W0=X_W0, board_frame=board_frame),
                chunk_seconds=5.0)
