"""The papers' DH tables (hrc_drake/robots/dh.py) against the generated Drake models.

For each table, the model's frame ``end_frame`` (CalcRelativeTransform from the world) must equal
X_WB · X_BD · T_dh(q + joint_offset) at 100 seeded random configurations inside the joint limits,
to 1e-9 m and 1e-9 rad; likewise the flange through X_FE⁻¹.
"""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from hrc_drake.robots import dh
from hrc_drake.robots.dh import DH_TABLES, KR6_000_FROM_003_OFFSET, inverse, kr6_table_000, kr6_table_003
from hrc_drake.robots.loading import add_robot, robot_info

TOL = 1e-9
N_CONFIGS = 100
# A non-trivial base pose, so that the weld in add_robot is exercised too.
X_WB = RigidTransform(RollPitchYaw(0.1, -0.2, 0.3), [0.4, -0.5, 0.6])


def rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """Angle of Raᵀ Rb (rad), accurate for small angles: ‖R − I‖_F = 2√2 sin(θ/2)."""
    d = np.linalg.norm(Ra.T @ Rb - np.eye(3))
    return float(2.0 * np.arcsin(min(1.0, d / (2.0 * np.sqrt(2.0)))))


def pose_error(Xa: np.ndarray, Xb: np.ndarray) -> tuple[float, float]:
    return float(np.linalg.norm(Xa[:3, 3] - Xb[:3, 3])), rotation_angle(Xa[:3, :3], Xb[:3, :3])


@pytest.fixture(scope="module")
def robots():
    """Finalized single-robot plants (continuous; kinematics only) keyed by robot."""
    out = {}
    for robot in ("kr6", "iiwa14"):
        plant = MultibodyPlant(0.0)
        instance = add_robot(plant, Parser(plant), robot, X_WB=X_WB)
        plant.Finalize()
        out[robot] = (plant, instance, plant.CreateDefaultContext())
    return out


def _random_configs(plant, seed):
    rng = np.random.default_rng(seed)
    lo, hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    return [rng.uniform(lo, hi) for _ in range(N_CONFIGS)]


@pytest.mark.parametrize("name", sorted(DH_TABLES))
def test_model_end_frame_equals_dh_table(robots, name):
    table = DH_TABLES[name]
    plant, instance, context = robots[table.robot]
    info = robot_info(table.robot)
    assert info.dh_end_frames[name] == table.end_frame
    assert plant.num_positions() == table.num_joints == len(info.joint_names)
    # canonical joint order = URDF joint order = plant position order for a single robot
    for i, joint_name in enumerate(info.joint_names):
        assert plant.GetJointByName(joint_name, instance).position_start() == i
    end = plant.GetFrameByName(table.end_frame, instance)
    flange = plant.GetFrameByName(table.flange_frame, instance)
    X_WB_m = X_WB.GetAsMatrix4()
    worst = [0.0, 0.0, 0.0, 0.0]
    for q in _random_configs(plant, seed=sum(map(ord, name))):
        plant.SetPositions(context, q)
        X_WE = plant.CalcRelativeTransform(context, plant.world_frame(), end).GetAsMatrix4()
        X_WF = plant.CalcRelativeTransform(context, plant.world_frame(), flange).GetAsMatrix4()
        e = pose_error(X_WE, X_WB_m @ table.forward(q)) + pose_error(X_WF, X_WB_m @ table.forward_flange(q))
        worst = [max(a, b) for a, b in zip(worst, e)]
    assert worst[0] < TOL and worst[1] < TOL, f"{name}: end frame error {worst[:2]}"
    assert worst[2] < TOL and worst[3] < TOL, f"{name}: flange error {worst[2:]}"


@pytest.mark.parametrize("name", sorted(DH_TABLES))
def test_table_is_not_trivially_satisfied(robots, name):
    """Without the documented mapping the table does not reproduce the model (the check has teeth)."""
    table = DH_TABLES[name]
    plant, instance, context = robots[table.robot]
    end = plant.GetFrameByName(table.end_frame, instance)
    q = _random_configs(plant, seed=7)[0]
    plant.SetPositions(context, q)
    X_WE = plant.CalcRelativeTransform(context, plant.world_frame(), end).GetAsMatrix4()
    perturbed = q.copy()
    perturbed[1] += 1e-3
    assert pose_error(X_WE, X_WB.GetAsMatrix4() @ table.forward(perturbed))[0] > 1e-5
    if np.any(table.joint_offset):
        raw = table.X_BD @ table.dh_forward(q)  # the paper's "θ_i = q_i" read literally
        assert pose_error(X_WE, X_WB.GetAsMatrix4() @ raw)[0] > 0.1


def test_dh_link_is_rz_tz_tx_rx():
    rng = np.random.default_rng(0)
    for _ in range(20):
        th, d, a, al = rng.uniform(-3, 3, 4)
        expected = (
            dh.transform(dh.rot_z(th)) @ dh.transform(None, (0, 0, d)) @ dh.transform(None, (a, 0, 0))
            @ dh.transform(dh.rot_x(al))
        )
        np.testing.assert_allclose(dh.dh_link(th, d, a, al), expected, atol=1e-15)


def test_base_and_tool_transforms_documented_values():
    for t in DH_TABLES.values():
        for X in (t.X_BD, t.X_FE):
            R = X[:3, :3]
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
            assert np.isclose(np.linalg.det(R), 1.0)
            np.testing.assert_array_equal(X[3], [0, 0, 0, 1])
    kr6_000, kr6_003, iiwa = DH_TABLES["kr6_000"], DH_TABLES["kr6_003"], DH_TABLES["iiwa_003"]
    np.testing.assert_allclose(kr6_000.X_BD, dh.transform(dh.rot_x(np.pi)), atol=1e-15)
    np.testing.assert_allclose(kr6_003.X_BD, dh.transform(dh.rot_x(np.pi)), atol=1e-15)
    np.testing.assert_allclose(iiwa.X_BD, np.eye(4), atol=0)
    # DH end frame z axis = tool axis = flange x for the KR6, d_tool along it
    np.testing.assert_allclose(kr6_000.X_FE[:3, 2], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(kr6_000.X_FE[:3, 3], [0.08, 0, 0], atol=1e-15)
    np.testing.assert_allclose(kr6_003.X_FE[:3, 3], [0.06, 0, 0], atol=1e-15)
    np.testing.assert_allclose(iiwa.X_FE, dh.transform(dh.rot_x(np.pi / 2), (0, 0, 0.026)), atol=1e-15)
    # README notation T_flange = X T_dh Y: iiwa Y = Rx(-π/2) with the 0.026 m along the joint-7 axis
    np.testing.assert_allclose(iiwa.Y[:3, :3], dh.rot_x(-np.pi / 2), atol=1e-15)
    np.testing.assert_allclose(iiwa.Y @ iiwa.X_FE, np.eye(4), atol=1e-15)
    assert iiwa.X is iiwa.X_BD
    # the 003 iiwa d7 exceeds the URDF flange distance by the adapter length
    assert iiwa.d[-1] == pytest.approx(0.152)
    assert iiwa.d[-1] - dh.IIWA_JOINT6_TO_FLANGE == pytest.approx(0.026, abs=1e-15)


def test_joint_mapping_round_trip():
    rng = np.random.default_rng(1)
    for t in DH_TABLES.values():
        q = rng.uniform(-3, 3, t.num_joints)
        np.testing.assert_allclose(t.from_dh(t.to_dh(q)), q, atol=1e-15)
        np.testing.assert_allclose(t.theta(q), q + t.joint_offset + t.theta_offset, atol=1e-15)
    with pytest.raises(ValueError):
        DH_TABLES["kr6_000"].dh_forward(np.zeros(7))


def test_kr6_tables_agree_through_documented_offset():
    """000 Table 2 and 003 Table 3 describe the same arm: same flange for the same KUKA angles,
    and with equal d_tool the raw tables agree when q_000 = q_003 + (0, π, −π/2, 0, 0, 0), up to
    a rotation by π about the tool axis."""
    a, b = kr6_table_000(), kr6_table_003()
    a0, b0 = kr6_table_000(d_tool=0.0), kr6_table_003(d_tool=0.0)
    np.testing.assert_array_equal(np.abs(a.a), np.abs(b.a))
    np.testing.assert_array_equal(a.d[:5], b.d[:5])
    rng = np.random.default_rng(3)
    Rz_pi = dh.transform(dh.rot_z(np.pi))
    for _ in range(100):
        q = rng.uniform(-3, 3, 6)
        assert max(pose_error(a.forward_flange(q), b.forward_flange(q))) < 1e-12
        q_003 = b0.to_dh(q)
        T_a = a0.dh_forward(q_003 + KR6_000_FROM_003_OFFSET)
        T_b = b0.dh_forward(q_003)
        assert max(pose_error(T_a, T_b @ Rz_pi)) < 1e-12
        # end frames with the papers' own tool lengths: 0.02 m apart along the common tool axis
        X_ab = inverse(b.forward(q)) @ a.forward(q)
        np.testing.assert_allclose(X_ab, dh.transform(dh.rot_z(np.pi), (0, 0, 0.02)), atol=1e-12)
    # read literally (both "θ = q") they are far apart
    q = np.zeros(6)
    assert np.linalg.norm(a0.dh_forward(q)[:3, 3] - b0.dh_forward(q)[:3, 3]) > 0.5
