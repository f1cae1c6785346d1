"""RobotKinematics (hrc_drake/systems/controller/robot_kinematics.py) on the KR6 + sanding tool, alone
(CreateDefaultContext, FixValue, Eval): pose, Jacobians against finite differences and Drake,
invalid states."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from hrc_drake.cells.sanding.scene import build_control_plant
from hrc_drake.control.orientation import rotation_from_angles
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics
from hrc_drake.systems.controller.types import Kinematics


RNG_SEED = 7


@pytest.fixture(scope="module")
def kr6(R_WN_DOWN):
    plant, tcp = build_control_plant()
    kin = RobotKinematics(plant, tcp, R_WN_DOWN)
    return plant, tcp, kin


def _random_q(plant, rng):
    lo, hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    lo = np.maximum(lo, -2.5)
    hi = np.minimum(hi, 2.5)
    return lo + (hi - lo) * (0.2 + 0.6 * rng.random(len(lo)))


def _eval_kin(kin, q, qd):
    ctx = kin.CreateDefaultContext()
    kin.GetInputPort("state").FixValue(ctx, np.concatenate([q, qd]))
    return ctx, kin.GetOutputPort("kinematics").Eval(ctx)


def test_kinematics_ports_and_pose_match_drake(kr6, R_WN_DOWN):
    plant, tcp, kin = kr6
    rng = np.random.default_rng(RNG_SEED)
    q = _random_q(plant, rng)
    qd = rng.standard_normal(6) * 0.3
    ctx, k = _eval_kin(kin, q, qd)
    assert isinstance(k, Kinematics) and k.valid
    pctx = plant.CreateDefaultContext()
    plant.SetPositions(pctx, q)
    X = tcp.CalcPoseInWorld(pctx)
    np.testing.assert_allclose(k.p_WT, X.translation(), atol=1e-12)
    np.testing.assert_allclose(k.R_WT, X.rotation().matrix(), atol=1e-12)
    # p[3:] is the controller parametrization R_WT = R_WN Rx(α) Ry(β) Rz(γ)
    np.testing.assert_allclose(R_WN_DOWN.matrix() @ rotation_from_angles(*k.p[3:]), k.R_WT, atol=1e-10)
    np.testing.assert_allclose(kin.GetOutputPort("pose").Eval(ctx), k.p)
    np.testing.assert_allclose(kin.GetOutputPort("tool_p_W").Eval(ctx), X.translation())
    np.testing.assert_allclose(kin.GetOutputPort("tool_rpy_W").Eval(ctx),
                               RollPitchYaw(X.rotation()).vector(), atol=1e-12)
    np.testing.assert_allclose(k.pd, k.J @ qd, atol=1e-12)
    # tool twist = Drake's spatial velocity of the TCP frame, expressed in the tool frame
    plant.SetVelocities(pctx, qd)
    V_W = tcp.CalcSpatialVelocityInWorld(pctx)
    R_TW = X.rotation().matrix().T
    twist = kin.GetOutputPort("tool_twist_T").Eval(ctx)
    np.testing.assert_allclose(twist[:3], R_TW @ V_W.translational(), atol=1e-12)
    np.testing.assert_allclose(twist[3:], R_TW @ V_W.rotational(), atol=1e-12)
    assert kin.GetOutputPort("valid").Eval(ctx)[0] == 1.0
    # cached: a second evaluation returns the same object without recomputing
    assert kin.GetOutputPort("kinematics").Eval(ctx) is k


def test_analytic_jacobian_against_finite_differences(kr6):
    plant, _, kin = kr6
    rng = np.random.default_rng(RNG_SEED + 1)
    h = 1e-6
    for _ in range(5):
        q = _random_q(plant, rng)
        k = kin.compute(q, np.zeros(6))
        if abs(math.cos(k.p[4])) < 0.2:
            continue  # stay away from the parametrization singularity for the difference test
        J_fd = np.zeros((6, 6))
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            pp, pm = kin.compute(q + dq, np.zeros(6)).p, kin.compute(q - dq, np.zeros(6)).p
            d = pp - pm
            d[3:] = (d[3:] + math.pi) % (2 * math.pi) - math.pi
            J_fd[:, i] = d / (2 * h)
        np.testing.assert_allclose(k.J, J_fd, atol=2e-7, rtol=1e-6)


def test_tool_frame_jacobian_against_finite_differences_of_drake_transform(kr6):
    plant, tcp, kin = kr6
    rng = np.random.default_rng(RNG_SEED + 2)
    pctx = plant.CreateDefaultContext()

    def X(q):
        plant.SetPositions(pctx, q)
        return tcp.CalcPoseInWorld(pctx)

    h = 1e-6
    for _ in range(4):
        q = _random_q(plant, rng)
        k = kin.compute(q, np.zeros(6))
        R = X(q).rotation().matrix()
        Jn_fd = np.zeros((6, 6))
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            Xp, Xm = X(q + dq), X(q - dq)
            Jn_fd[:3, i] = R.T @ (Xp.translation() - Xm.translation()) / (2 * h)
            # ω_W from dR: R(q+h) R(q-h)^T ≈ exp([ω_W] 2h)
            dR = (Xp.rotation() @ Xm.rotation().inverse()).matrix()
            w_W = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / 2
            Jn_fd[3:, i] = R.T @ w_W / (2 * h)
        np.testing.assert_allclose(k.J_n, Jn_fd, atol=2e-7)


def test_yaw_rows_never_tilt_the_tool_axis(kr6, KR6_Q_TOOL_DOWN):
    """Moving along the null space of the (α, β) rows only changes γ and position: z_T fixed."""
    plant, _, kin = kr6
    q = KR6_Q_TOOL_DOWN + np.array([0.1, 0.05, -0.1, 0.2, -0.1, 0.3])
    k = kin.compute(q, np.zeros(6))
    # joint direction that produces pure yaw rate (γ̇ = 1, everything else 0)
    dq = np.linalg.solve(k.J, np.array([0, 0, 0, 0, 0, 1.0]))
    k2 = kin.compute(q + 1e-5 * dq, np.zeros(6))
    np.testing.assert_allclose(k2.R_WT[:, 2], k.R_WT[:, 2], atol=1e-9)
    assert abs(k2.p[5] - k.p[5] - 1e-5) < 1e-9


def test_kinematics_invalid_on_non_finite_state_and_at_cos_beta_zero(kr6, KR6_Q_TOOL_DOWN):
    plant, tcp, kin = kr6
    q = KR6_Q_TOOL_DOWN.copy()
    q[2] = np.nan
    ctx, k = _eval_kin(kin, q, np.zeros(6))
    assert not k.valid and kin.GetOutputPort("valid").Eval(ctx)[0] == 0.0
    assert np.all(k.J == 0.0) and np.all(k.J_n == 0.0)
    assert np.all(np.isfinite(kin.GetOutputPort("pose").Eval(ctx)))
    qd = np.zeros(6)
    qd[0] = np.inf
    _, k = _eval_kin(kin, KR6_Q_TOOL_DOWN, qd)
    assert not k.valid

    # A reference R_WN that puts the current tool orientation at β = π/2 exactly.
    R_WT = kin.compute(KR6_Q_TOOL_DOWN, np.zeros(6)).R_WT
    R_WN = R_WT @ RotationMatrix.MakeYRotation(math.pi / 2).matrix().T
    kin_s = RobotKinematics(plant, tcp, RotationMatrix(R_WN))
    ks = kin_s.compute(KR6_Q_TOOL_DOWN, np.ones(6))
    assert not ks.valid
    assert abs(abs(ks.p[4]) - math.pi / 2) < 1e-9
    assert np.all(np.isfinite(ks.J)) and np.all(np.isfinite(ks.pd))
    # slightly off the singularity it is valid again
    assert kin_s.compute(KR6_Q_TOOL_DOWN + np.array([0, 0, 0, 0, 0.05, 0]), np.zeros(6)).valid
