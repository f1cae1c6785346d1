"""Level 2, surface orientation (hrc_drake/levels/surface_orientation.py, 000 Eq 19 and Table 1
lines 8-9), alone."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RotationMatrix
from pydrake.systems.analysis import Simulator

from hrc_drake.control.orientation import orientation_of_vector, rotation_from_angles
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN
from hrc_drake.levels.surface_orientation import SurfaceOrientationLevel


@pytest.fixture(scope="session", name="level2")
def level2_factory(N, T_S, R_WN, L2):
    def level2():
        return SurfaceOrientationLevel(N, T_S, R_WN=RotationMatrix(R_WN), **L2)

    return level2


@pytest.fixture(scope="session", name="expected_b2")
def expected_b2_factory(L2, sign):
    def expected_b2(kin, o_ref, od_ref, odd_ref):
        e = o_ref - kin.p[3:5]
        ed = od_ref - kin.pd[3:5]
        K_p2, K_d2, u2 = L2["K_p2"], L2["K_d2"], L2["u2_plus"]
        return odd_ref + K_d2 * ed + K_p2 * e + sign(ed + K_p2 / K_d2 * e) * u2

    return expected_b2


def test_level2_first_tick_against_eq19(level2, random_kinematics, R_WN, expected_b2):
    sys = level2()
    ctx = sys.CreateDefaultContext()
    kin = random_kinematics(6)
    n_W = np.array([0.1, -0.2, -1.0])
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    sys.GetInputPort("n_W").FixValue(ctx, n_W)
    task = sys.GetOutputPort("task").Eval(ctx)
    o_ref = np.array(orientation_of_vector(R_WN.T @ n_W))
    # α_ref, β_ref put the tool z axis on n (000 §3.3).
    z = R_WN @ rotation_from_angles(o_ref[0], o_ref[1], 0.7)[:, 2]
    np.testing.assert_allclose(z, n_W / np.linalg.norm(n_W), atol=1e-12)
    np.testing.assert_allclose(sys.GetOutputPort("o_ref").Eval(ctx), o_ref)
    np.testing.assert_allclose(task.A, kin.J[3:5])                       # A_2 = M_2 J
    np.testing.assert_allclose(task.b, expected_b2(kin, o_ref, np.zeros(2), np.zeros(2)))
    np.testing.assert_allclose(sys.GetOutputPort("e_o").Eval(ctx), o_ref - kin.p[3:5])
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 0.0


def test_level2_backward_differences_table1_lines_8_9(level2, random_kinematics, reach_tick, run_tick_updates, T_S, expected_b2, R_WN):
    sys = level2()
    sim = Simulator(sys)
    ctx = sim.get_mutable_context()
    kin = random_kinematics(7)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    normals = [np.array([0.0, 0.0, -1.0]), np.array([0.05, 0.0, -1.0]),
               np.array([0.12, 0.03, -1.0]), np.array([0.15, 0.1, -1.0])]
    o = [np.array(orientation_of_vector(R_WN.T @ n)) for n in normals]
    od = [np.zeros(2)] + [(o[k] - o[k - 1]) / T_S for k in range(1, 4)]
    odd = [np.zeros(2), np.zeros(2)] + [(od[k] - od[k - 1]) / T_S for k in range(2, 4)]
    for k, n_W in enumerate(normals):
        sys.GetInputPort("n_W").FixValue(ctx, n_W)
        reach_tick(sim, k)
        b = sys.GetOutputPort("task").Eval(ctx).b
        np.testing.assert_allclose(b, expected_b2(kin, o[k], od[k], odd[k]), rtol=1e-9,
                                   err_msg=f"tick {k}")
        run_tick_updates(sim, k)


def test_level2_hold_on_nan_normal_and_restart_of_differences(level2, random_kinematics, reach_tick, run_tick_updates, expected_b2, R_WN):
    sys = level2()
    sim = Simulator(sys)
    ctx = sim.get_mutable_context()
    kin = random_kinematics(8)
    sys.GetInputPort("kinematics").FixValue(ctx, kin)
    n1 = np.array([0.05, 0.0, -1.0])
    for k in range(2):
        sys.GetInputPort("n_W").FixValue(ctx, n1 * (1 + k))
        reach_tick(sim, k)
        run_tick_updates(sim, k)
    assert ctx.get_discrete_state(0).get_value()[4] == 2.0      # full history
    sys.GetInputPort("n_W").FixValue(ctx, [np.nan, 0.0, -1.0])
    reach_tick(sim, 2)
    task = sys.GetOutputPort("task").Eval(ctx)
    assert sys.GetOutputPort("hold").Eval(ctx)[0] == 1.0
    np.testing.assert_allclose(task.A, kin.J)
    np.testing.assert_allclose(task.b, -DEFAULT_HOLD_GAIN * kin.pd)
    assert np.all(np.isnan(sys.GetOutputPort("o_ref").Eval(ctx)))
    run_tick_updates(sim, 2)
    # Valid again: derivatives restart from zero (no spike from the stale history).
    n3 = np.array([0.3, 0.0, -1.0])
    sys.GetInputPort("n_W").FixValue(ctx, n3)
    reach_tick(sim, 3)
    o3 = np.array(orientation_of_vector(R_WN.T @ n3))
    np.testing.assert_allclose(sys.GetOutputPort("task").Eval(ctx).b,
                               expected_b2(kin, o3, np.zeros(2), np.zeros(2)), rtol=1e-12)
