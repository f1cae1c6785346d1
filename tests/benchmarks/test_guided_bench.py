"""The guided cell's bench cases (hrc_drake/cells/guided/benchmarks.py): they run, and the pure
math of 001 Table lines 4-23 computes the same q̈_c and q̇_c as the cell's Drake systems."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from hrc_drake.cells.guided.benchmarks import (CELL_SECONDS, GuidedControllerTick, GuidedTickInputs,
                                               cases, control_math_tick, default_inputs)
from hrc_drake.cells.guided.cell import build_control_plant
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.systems.controller.robot_kinematics import RobotKinematics

NAMES = ("guided tick, control math", "guided kinematics (Drake)", "guided tick, Drake systems",
         "guided cell, 0.2 s simulated")


@pytest.fixture(scope="module", name="cfg")
def cfg_fixture():
    return GuidedCellConfig()


@pytest.fixture(scope="module", name="kin_sys")
def kin_sys_fixture(cfg):
    cp, tcp_out = build_control_plant()
    return RobotKinematics(cp, tcp_out, RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy)))


@pytest.fixture(scope="module", name="drake_tick")
def drake_tick_fixture(cfg):
    return GuidedControllerTick(cfg)


def test_cases_are_named_and_run_once(cfg, drake_tick):
    cs = cases(quick=True)
    names = [c.name for c in cs]
    assert len(cs) == len(NAMES) and len(set(names)) == len(names)
    for expected, case in zip(NAMES, cs):
        assert case.name.startswith(expected) and case.group == "guided" and case.calls > 0
    results = [c.fn() for c in cs]
    # the math case's own result equals the Drake systems' for the same (default) inputs
    qdd_m, qd_c_m = results[0]
    assert np.all(np.isfinite(qdd_m)) and np.all(np.isfinite(qd_c_m)) and np.any(qdd_m != 0.0)
    drake_tick.set_inputs(default_inputs(cfg))
    qdd_d, qd_c_d = drake_tick.update()
    np.testing.assert_allclose(qdd_m, qdd_d, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(qd_c_m, qd_c_d, rtol=0.0, atol=1e-9)
    # the kinematics case is a usable Kinematics; the cell case simulated CELL_SECONDS
    assert results[1].valid and results[1].J.shape == (6, len(cfg.robot.q0))
    outcome = results[3]
    assert outcome.duration == pytest.approx(CELL_SECONDS) and outcome.wall_seconds > 0.0
    qd_cmd = outcome.signals["robot/qd_cmd"]
    assert qd_cmd.size and np.all(np.isfinite(qd_cmd))


def _released(cfg) -> GuidedTickInputs:
    """Away from q_0, moving, the operator's lateral force 1 N < F_l,0: Level 2 inactive."""
    q = np.asarray(cfg.robot.q0, float) + np.array([0.05, -0.04, 0.03, 0.06, -0.05, 0.04, -0.08])
    return GuidedTickInputs(q=q, qd=np.array([0.1, -0.05, 0.08, -0.06, 0.12, -0.04, 0.09]),
                            F_g=np.array([0.6, -0.8, -1.0, 0.0, 0.0, 0.0]),
                            F_g_prev=np.array([0.7, -0.9, -1.0, 0.0, 0.0, 0.0]),
                            qd_c_prev=np.array([0.11, -0.05, 0.07, -0.06, 0.12, -0.05, 0.09]))


@pytest.mark.parametrize("which, active2", [("default", 1.0), ("released", 0.0)])
def test_math_equals_drake_systems(cfg, kin_sys, drake_tick, which, active2):
    inp = default_inputs(cfg) if which == "default" else _released(cfg)
    qdd_m, qd_c_m = control_math_tick(cfg, kin_sys.compute(inp.q, inp.qd), inp)
    drake_tick.set_inputs(inp)
    lv2_ctx = drake_tick.level2.GetMyContextFromRoot(drake_tick.context)
    assert drake_tick.level2.GetOutputPort("active2").Eval(lv2_ctx)[0] == active2
    solver_ctx = drake_tick.solver.GetMyContextFromRoot(drake_tick.context)
    ranks = drake_tick.solver.GetOutputPort("solver_rank").Eval(solver_ctx)
    assert ranks[1] == active2 and ranks.sum() == len(cfg.robot.q0)   # every level gets its share
    qdd_d, qd_c_d = drake_tick.update()
    assert np.all(np.isfinite(qdd_m)) and np.max(np.abs(qdd_m)) < cfg.robot.qdd_max   # no bound applied
    np.testing.assert_allclose(qdd_m, qdd_d, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(qd_c_m, qd_c_d, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(qd_c_m, inp.qd_c_prev + cfg.T_s * qdd_m, rtol=0.0, atol=1e-15)


def test_drake_tick_case_keeps_running(cfg):
    tick = GuidedControllerTick(cfg)
    tick.set_inputs(default_inputs(cfg))
    for _ in range(5):
        tick.tick()
    qd_c = tick.integrator.GetOutputPort("qd_cmd").Eval(tick.integrator.GetMyContextFromRoot(tick.context))
    assert np.all(np.isfinite(qd_c))
