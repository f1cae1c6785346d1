"""The sanding cell of 000: workpiece mesh, models, proximity, hand, stand, config and the whole
diagram (builds, ports connected, short simulation, NaN force injection, near-singular wrist)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.sanding.cell import build_sanding_cell
from hrc_drake.cells.sanding.scene import build_control_plant
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.config import ConfigError, apply_overrides, load_config
from hrc_drake.paths import diagram_config
from hrc_drake.systems.operator.hand_model import (HandModel, HandParameters, HandSegment, HandWaypoint,
                                          OperatorScript, PlacedWeight)
from hrc_drake.systems.sensors.surface_proximity import MeshProximityQuery, SurfaceProximity
from hrc_drake.systems.references.workpiece_stand import RelocationMove, RelocationScript
from hrc_drake.workpieces.door_panel import door_panel

CONTRACT_ROBOT = ["q", "qd", "q_cmd", "qd_cmd", "qdd_cmd", "qdd_level1", "qdd_level2", "qdd_level3",
                  "tool_p_W", "tool_rpy_W", "tool_twist_T", "solver_rank", "F_guide", "d", "n_W",
                  "d_true", "approach_phi", "approach_active", "boundary_sigma", "boundary_phi",
                  "boundary_active", "tool_p_boundary", "o_ref", "mode", "auto_stage", "p_ref",
                  "tracking_error", "hold", "auto_point", "tool_z_W", "e_o"]


def manual_cfg() -> SandingCellConfig:
    cfg = SandingCellConfig()
    cfg.automatic.enabled = False
    return cfg


# ---------------------------------------------------------------------------------- workpiece
def test_door_panel_mesh_is_a_closed_solid_with_its_features():
    m = door_panel()
    o = m.to_open3d()
    assert o.is_watertight() and o.is_orientable() and not o.is_self_intersecting()
    lo, hi = m.bounds()
    np.testing.assert_allclose([lo[0], lo[1], hi[0], hi[1]], [-0.5, -0.4, 0.5, 0.4])
    assert hi[2] == pytest.approx(0.0, abs=1e-12)  # the crown (O origin) is the top of the skin
    assert m.skin_height(np.array(0.0), np.array(0.0)) == 0.0
    np.testing.assert_allclose(m.skin_normal(0.0, 0.0), [0, 0, 1], atol=1e-9)
    q = MeshProximityQuery(m.vertices, m.triangles)
    # Window opening: from its centre, 5 cm below the skin level, the nearest surface is far.
    x0, x1, y0, y1 = m.params.window
    d, _, _ = q.query(np.array([[0.5 * (x0 + x1), 0.5 * (y0 + y1), -0.05]]))
    assert d[0] > 0.05
    # Handle pocket: the skin inside it is pocket_depth below the skin around it.
    cx, cy = m.params.pocket_center
    assert m.skin_height(np.array(cx), np.array(cy)) == pytest.approx(
        m.skin_height(np.array(cx), np.array(cy), with_pocket=False) - m.params.pocket_depth)
    # Crease: slope discontinuity across y = crease_y.
    yc, h = m.params.crease_y, 1e-3
    s_above = (m.skin_height(np.array(0.0), np.array(yc + 2 * h)) - m.skin_height(np.array(0.0), np.array(yc + h))) / h
    s_below = (m.skin_height(np.array(0.0), np.array(yc - h)) - m.skin_height(np.array(0.0), np.array(yc - 2 * h))) / h
    assert s_below - s_above == pytest.approx(m.params.crease_slope, rel=0.05)


def test_door_panel_makes_point_to_plane_icp_well_conditioned():
    """All six directions of the point-to-plane normal equations are observable on the panel
    (a smooth curved patch alone leaves in-plane sliding nearly unobservable)."""
    o = door_panel().to_open3d()
    pc = o.sample_points_uniformly(20000, use_triangle_normal=True)
    P, N = np.asarray(pc.points), np.asarray(pc.normals)
    vis = N[:, 2] > -0.1  # what cameras above the panel can see
    J = np.hstack([np.cross(P[vis], N[vis]), N[vis]])
    w = np.linalg.eigvalsh(J.T @ J / vis.sum())
    assert w[-1] / w[0] < 100.0
    # ... while a smooth patch of the skin alone is degenerate.
    patch = vis & (N[:, 2] > 0.99) & (np.abs(P[:, 0]) < 0.3) & (np.abs(P[:, 1]) < 0.1)
    Jp = np.hstack([np.cross(P[patch], N[patch]), N[patch]])
    wp = np.linalg.eigvalsh(Jp.T @ Jp / patch.sum())
    assert wp[-1] / wp[0] > 1e4


def test_surface_proximity_distance_normal_and_invalid_inputs():
    m = door_panel()
    sp = SurfaceProximity(m.vertices, m.triangles)
    ctx = sp.CreateDefaultContext()
    X_WO = RigidTransform(RotationMatrix.MakeZRotation(0.3), [0.7, 0.1, 0.3])
    sp.GetInputPort("X_WO").FixValue(ctx, X_WO)
    for p_O, d_expected in (([0.0, 0.0, 0.2], 0.2), ([0.0, 0.0, -0.01], -0.01)):
        sp.GetInputPort("tool_p_W").FixValue(ctx, X_WO.multiply(np.array(p_O)))
        assert sp.GetOutputPort("d").Eval(ctx)[0] == pytest.approx(d_expected, abs=1e-6)
        n_W = sp.GetOutputPort("n_W").Eval(ctx)
        np.testing.assert_allclose(n_W, -X_WO.rotation().matrix()[:, 2], atol=1e-3)
        assert sp.GetOutputPort("valid").Eval(ctx)[0] == 1.0
    # Above a tilted part of the skin n follows the skin normal (into the surface).
    x, y = -0.2, -0.25
    p_O = m.skin_point(x, y) + 0.05 * m.skin_normal(x, y)
    sp.GetInputPort("tool_p_W").FixValue(ctx, X_WO.multiply(p_O))
    assert sp.GetOutputPort("d").Eval(ctx)[0] == pytest.approx(0.05, abs=1e-3)
    n_O = X_WO.rotation().matrix().T @ sp.GetOutputPort("n_W").Eval(ctx)
    assert math.degrees(math.acos(np.clip(-n_O @ m.skin_normal(x, y), -1, 1))) < 0.5
    sp.GetInputPort("tool_p_W").FixValue(ctx, np.array([np.nan, 0.0, 0.0]))
    assert sp.GetOutputPort("valid").Eval(ctx)[0] == 0.0
    assert not np.isfinite(sp.GetOutputPort("d").Eval(ctx)[0])


# ---------------------------------------------------------------------------------- models
def test_tool_model_frames_and_sensor_weld():
    cp, tcp = build_control_plant()
    ctx = cp.CreateDefaultContext()
    X_T0_TCP = tcp.CalcPose(ctx, cp.GetFrameByName("tool0"))
    np.testing.assert_allclose(X_T0_TCP.translation(), [0, 0, 0.08], atol=1e-12)  # d_tool, 000 Table 2
    np.testing.assert_allclose(X_T0_TCP.rotation().matrix(), np.eye(3), atol=1e-12)
    # The tcp frame coincides with the generated model's 000 DH end frame.
    X = tcp.CalcPose(ctx, cp.GetFrameByName("dh000_end"))
    np.testing.assert_allclose(X.GetAsMatrix4(), np.eye(4), atol=1e-12)
    assert cp.GetJointByName("ft_sensor_weld").type_name() == "weld"


# ---------------------------------------------------------------------------------- hand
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


# ---------------------------------------------------------------------------------- config
def test_yaml_defaults_are_the_papers_values():
    cfg = load_config(SandingCellConfig, diagram_config("sanding_cell"))
    # The YAML runs the experiments with the camera network; the dataclass default (used by the
    # unit tests that build the cell directly) takes the plant's pose. Everything else is equal.
    assert cfg.vision.mode == "cameras"
    defaults = SandingCellConfig()
    defaults.vision.mode = "cameras"
    assert cfg == defaults
    cfg.validate()
    l1, l2, l3 = cfg.level1, cfg.level2, cfg.level3
    assert (cfg.T_s, l1.eps_d, l1.K_d1, l1.K_b1, l1.u1_plus, l1.m, l1.W, l1.H, l1.M) == \
        (0.01, 0.002, 2.5, 1.6, 0.65, 4.0, 0.2, 0.25, 0.35)
    assert (l2.K_p2, l2.K_d2, l2.u2_plus) == (1.5, 1.8, 0.01)
    assert (l3.M3, l3.C3, l3.F_th, l3.u3m_plus, l3.u3a_plus, l3.K_p3, l3.K_d3) == \
        (10.0, 70.0, 1.0, 0.01, 0.01, 2.0, 4.2)


@pytest.mark.parametrize("override, message", [
    ("level1.W=-1", "level1.W: must be > 0 (got -1"),
    ("level1.H=0", "level1.H: must be > 0"),
    ("level1.M=-0.3", "level1.M: must be > 0"),
    ("level1.m=1.0", "level1.m: must be > 1"),
    ("T_s=0", "T_s: must be > 0"),
    ("level1.K_d1=-2.5", "level1.K_d1: must be >= 0"),
    ("level1.u1_plus=-0.1", "level1.u1_plus: must be >= 0"),
    ("level2.u2_plus=-1", "level2.u2_plus: must be >= 0"),
    ("level3.F_th=-1", "level3.F_th: must be >= 0"),
    ("level3.u3a_plus=-0.01", "level3.u3a_plus: must be >= 0"),
    ("automatic.points=[[-0.22,-0.02,-0.006],[0.5,0.0,0.0]]", "automatic.points[1]"),
    ("vision.mode=lidar", "vision.mode"),
    ("faults.force_nan=[[3.0,1.0]]", "faults.force_nan[0]"),
])
def test_config_validation_names_the_offending_key(override, message):
    cfg = apply_overrides(SandingCellConfig(), [override])
    with pytest.raises(ConfigError) as e:
        cfg.validate()
    assert str(e.value).startswith(message.split(":")[0])
    assert message in str(e.value)


def test_config_rejects_unknown_keys():
    with pytest.raises(ConfigError):
        apply_overrides(SandingCellConfig(), ["level1.radius=3"])


# ---------------------------------------------------------------------------------- the cell
def test_cell_builds_with_all_ports_connected():
    cell = build_sanding_cell(manual_cfg())
    ctx = cell.create_context()
    # Inputs that may stay unconnected, and why.
    allowed = {
        ("robot.command_integrator", "hold"),  # the levels stop the tool themselves (holding equations)
    }
    unconnected = []
    for sys in cell.diagram.GetSystems():
        sub = sys.GetMyContextFromRoot(ctx)
        for i in range(sys.num_input_ports()):
            port = sys.get_input_port(i)
            if not port.HasValue(sub):
                unconnected.append((sys.get_name(), port.get_name()))
    plant = cell.plant.get_name()
    unexpected = [u for u in unconnected if u not in allowed and not (
        u[0] == plant and (u[1].endswith("_actuation") or u[1].endswith("_desired_state")
                           or u[1] in ("actuation", "applied_generalized_force")))]
    assert not unexpected, unexpected
    # The robot and the stand are actuated through their ports.
    for inst in (cell.systems["robot"], cell.systems["stand_instance"]):
        assert cell.plant.get_desired_state_input_port(inst).HasValue(cell.plant.GetMyContextFromRoot(ctx))


def test_short_simulation_logs_the_contract_without_nan():
    cell = build_sanding_cell(manual_cfg(), operator_script=OperatorScript(
        weights=[PlacedWeight(t_on=0.3, t_off=-1.0, mass=0.175)]))
    sim = Simulator(cell.diagram, cell.create_context())
    sim.AdvanceTo(1.5)
    s = cell.collect(sim.get_context())
    for k in CONTRACT_ROBOT:
        assert f"robot/{k}" in s, k
    for k in ("workpiece/X_true", "workpiece/X_est", "workpiece/est_valid", "workpiece/icp_fitness",
              "operator/F_hand_W"):
        assert k in s, k
    n = len(s["robot/time"])
    assert n == pytest.approx(150, abs=2)
    for k, v in s.items():
        assert np.all(np.isfinite(v)), k
    # The weight drives the tool down at F/C3 (000 Eq 20) in manual mode.
    t = s["robot/time"]
    late = t > 1.0
    assert np.all(s["robot/mode"][late] == 1.0)
    v_z = s["robot/tool_twist_T"][late, 2]
    np.testing.assert_allclose(v_z, 0.175 * 9.81 / 70.0, rtol=0.02)
    assert np.max(np.abs(s["robot/tracking_error"])) < 1e-3


def test_nan_forces_never_reach_the_commands_and_the_tool_stops():
    cfg = manual_cfg()
    cfg.faults.force_nan = [[1.0, 3.0]]
    cell = build_sanding_cell(cfg, operator_script=OperatorScript(
        weights=[PlacedWeight(t_on=0.2, t_off=-1.0, mass=0.175)]))
    sim = Simulator(cell.diagram, cell.create_context())
    sim.AdvanceTo(3.5)
    s = cell.collect(sim.get_context())
    t = s["robot/time"]
    for k in ("q_cmd", "qd_cmd", "qdd_cmd", "qdd_applied"):
        assert np.all(np.isfinite(s[f"robot/{k}"])), k
    fault = (t >= 1.02) & (t < 3.0)
    assert not np.any(np.isfinite(s["robot/F_guide"][fault]))
    assert np.all(s["robot/hold"][fault] == 1.0)          # flagged
    assert np.all(s["robot/hold"][t < 0.95] == 0.0)
    before = (t > 0.8) & (t < 1.0)
    assert np.all(np.abs(s["robot/tool_twist_T"][before, 2]) > 0.02)   # moving at F/C3
    stopped = (t > 2.5) & (t < 3.0)
    speed = np.linalg.norm(s["robot/tool_twist_T"][stopped, :3], axis=1)
    assert np.all(speed < 1e-3)                                        # the tool has stopped
    assert np.all(np.linalg.norm(s["robot/qd_cmd"][stopped], axis=1) < 1e-2)


def test_near_wrist_singularity_commands_stay_bounded():
    """Start with A5 = 0.02 rad (A4 and A6 aligned) and the tool axis off the surface normal, so
    Level 2 has to turn the wrist through the singular configuration: q̈_c stays finite and
    within the integrator bound, the solver reports the rank it used."""
    cfg = manual_cfg()
    cfg.robot.q0 = [0.0, -1.55, 2.45, 0.0, 0.02, 3.1416]
    cell = build_sanding_cell(cfg, operator_script=OperatorScript(segments=[HandSegment(
        t_attach=0.1, t_detach=3.0, waypoints=[HandWaypoint(t=2.5, p=[0.05, 0.05, 0.0])])]))
    sim = Simulator(cell.diagram, cell.create_context())
    sim.AdvanceTo(3.0)
    s = cell.collect(sim.get_context())
    qdd = s["robot/qdd_applied"]
    assert np.all(np.isfinite(qdd)) and np.all(np.isfinite(s["robot/qdd_cmd"]))
    assert np.max(np.abs(qdd)) <= cfg.robot.qdd_max + 1e-9
    assert np.all(np.isfinite(s["robot/q_cmd"]))
    assert np.max(np.abs(s["robot/qd_cmd"])) < 3.0
    assert abs(s["robot/q"][0, 4]) < 0.03  # it did start at the singularity


def test_stand_relocates_the_panel_and_the_pose_port_follows():
    reloc = RelocationScript(moves=[RelocationMove(t_start=0.1, duration=1.0, target=[0.05, -0.04, 0.02, 0.1])])
    cell = build_sanding_cell(manual_cfg(), relocation_script=reloc)
    sim = Simulator(cell.diagram, cell.create_context())
    sim.AdvanceTo(1.6)
    s = cell.collect(sim.get_context())
    X0, X1 = s["workpiece/X_true"][0], s["workpiece/X_true"][-1]
    np.testing.assert_allclose(X1[:3] - X0[:3], [0.05, -0.04, 0.02], atol=1e-3)
    assert X1[5] - X0[5] == pytest.approx(0.1, abs=1e-3)
    np.testing.assert_allclose(s["workpiece/X_est"], s["workpiece/X_true"], atol=1e-12)


def test_meshcat_overlays_and_replay():
    from pydrake.geometry import Meshcat

    meshcat = Meshcat()
    cell = build_sanding_cell(manual_cfg(), meshcat=meshcat)
    sim = Simulator(cell.diagram, cell.create_context())
    cell.start_recording()
    sim.AdvanceTo(0.3)
    html = cell.finish_recording()
    assert meshcat.get_mutable_recording().frames_per_second() == 20.0
    empty = Meshcat().StaticHtml()
    assert len(html) > len(empty) + 500_000   # the scene (panel mesh, robot, overlays) is embedded
    for path in ("/overlays/boundary/idle", "/overlays/n_arrow", "/overlays/nearest/active"):
        assert meshcat.HasPath(path), path


def test_pad_panel_contact_is_hydroelastic_on_the_true_mesh():
    """Rigid tip 3 mm above the skin, the sanding disc (protruding 10 mm beyond it,
    models/tools/sanding_tool.sdf) pressed 7 mm: one hydroelastic contact surface (no point pair)
    whose force the guidance sensor measures, pushing the tool back along its axis (≈ 0.3 N, the
    disc's documented force). Tool in the window opening (inside the panel's convex hull, outside
    the mesh): no contact at all."""
    from hrc_drake.cells.common.start_configuration import solve_start_configuration
    from hrc_drake.cells.sanding.experiments import workpiece_pose

    cfg0 = manual_cfg()
    cp, tcp = build_control_plant()
    mesh = door_panel()
    X_WO = workpiece_pose(cfg0)
    n_W = -X_WO.rotation().matrix()[:, 2]
    x0, x1, y0, y1 = mesh.params.window
    out = []
    for p_O in (mesh.skin_point(-0.15, -0.05) + 0.003 * mesh.skin_normal(-0.15, -0.05),
                np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1), -0.03])):
        cfg = manual_cfg()
        cfg.robot.q0 = list(solve_start_configuration(cp, tcp, X_WO.multiply(p_O), n_W, cfg.robot.q0))
        cell = build_sanding_cell(cfg)
        sim = Simulator(cell.diagram, cell.create_context())
        sim.AdvanceTo(0.003)  # a discrete plant reports the contact of its last step
        root = sim.get_context()
        cr = cell.plant.get_contact_results_output_port().Eval(cell.plant.GetMyContextFromRoot(root))
        ft = cell.systems["sensor"]
        F = ft.GetOutputPort("wrench_true").Eval(ft.GetMyContextFromRoot(root))
        out.append((cr.num_hydroelastic_contacts(), cr.num_point_pair_contacts(), F[2]))
    assert out[0][0] == 1 and out[0][1] == 0
    assert -1.0 < out[0][2] < -0.1   # the disc pushes the tool back (against its +z), gently
    assert out[1][:2] == (0, 0)
