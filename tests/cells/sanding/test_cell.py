"""The sanding cell of 000 (hrc_drake/cells/sanding/cell.py): the whole diagram builds with its ports
connected, a short simulation logs the contract, NaN force injection, a near-singular wrist, the
stand relocating the panel, hydroelastic pad contact on the true mesh."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.sanding.cell import build_sanding_cell
from hrc_drake.cells.sanding.scene import build_control_plant
from hrc_drake.systems.operator.hand_model import HandSegment, HandWaypoint, OperatorScript, PlacedWeight
from hrc_drake.systems.references.workpiece_stand import RelocationMove, RelocationScript
from hrc_drake.workpieces.door_panel import door_panel


CONTRACT_ROBOT = ["q", "qd", "q_cmd", "qd_cmd", "qdd_cmd", "qdd_level1", "qdd_level2", "qdd_level3",
                  "tool_p_W", "tool_rpy_W", "tool_twist_T", "solver_rank", "F_guide", "d", "n_W",
                  "d_true", "approach_phi", "approach_active", "boundary_sigma", "boundary_phi",
                  "boundary_active", "tool_p_boundary", "o_ref", "mode", "auto_stage", "p_ref",
                  "tracking_error", "hold", "auto_point", "tool_z_W", "e_o"]


def test_cell_builds_with_all_ports_connected(manual_cfg):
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


def test_short_simulation_logs_the_contract_without_nan(manual_cfg):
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


def test_nan_forces_never_reach_the_commands_and_the_tool_stops(manual_cfg):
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


def test_near_wrist_singularity_commands_stay_bounded(manual_cfg):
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


def test_stand_relocates_the_panel_and_the_pose_port_follows(manual_cfg):
    reloc = RelocationScript(moves=[RelocationMove(t_start=0.1, duration=1.0, target=[0.05, -0.04, 0.02, 0.1])])
    cell = build_sanding_cell(manual_cfg(), relocation_script=reloc)
    sim = Simulator(cell.diagram, cell.create_context())
    sim.AdvanceTo(1.6)
    s = cell.collect(sim.get_context())
    X0, X1 = s["workpiece/X_true"][0], s["workpiece/X_true"][-1]
    np.testing.assert_allclose(X1[:3] - X0[:3], [0.05, -0.04, 0.02], atol=1e-3)
    assert X1[5] - X0[5] == pytest.approx(0.1, abs=1e-3)
    np.testing.assert_allclose(s["workpiece/X_est"], s["workpiece/X_true"], atol=1e-12)


def test_pad_panel_contact_is_hydroelastic_on_the_true_mesh(manual_cfg):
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
