"""The bimanual cell's bench cases (hrc_drake/cells/bimanual/benchmarks.py): they run, and the pure
math of 003 Table 1 lines 5-26 (WR) and Table 2 lines 5-27 (STR) computes the same q̈_c and q̇_c as
the Drake systems (the bench's controller sub-diagrams and the cell's own), activation "paper"."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hrc_drake.cells.bimanual.benchmarks import (CELL_SECONDS, STRControllerTick, WRControllerTick, cases,
                                                 default_inputs, make_setup, str_control_math_tick,
                                                 str_level_states, wr_control_math_tick, wr_level3_state,
                                                 write_level_state)

NAMES = ("WR tick, control math", "STR tick, control math", "WR kinematics (Drake)", "STR kinematics (Drake)",
         "WR tick, Drake systems", "STR tick, Drake systems", "bimanual cell, 0.2 s simulated")
#: the "inside" inputs: every one-side row inactive (1 cm off the centres, α = 3°)
INSIDE = dict(wr_offset=(0.01, 0.0, 0.0), alpha_deg=3.0, str_offset=(0.01, 0.0))


@pytest.fixture(scope="module", name="setup")
def setup_fixture():
    return make_setup()


@pytest.fixture(scope="module", name="ticks")
def ticks_fixture(setup):
    return WRControllerTick(setup), STRControllerTick(setup)


@pytest.fixture(scope="module", name="inputs")
def inputs_fixture(setup):
    return {"limits": default_inputs(setup), "inside": default_inputs(setup, **INSIDE)}


def _close(math_result, drake_result) -> None:
    for a, b in zip(math_result, drake_result):
        assert np.all(np.isfinite(a))
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-9)


def test_cases_are_named_and_run_once(setup, ticks, inputs):
    cs = cases(quick=True)
    names = [c.name for c in cs]
    assert len(cs) == len(NAMES) and len(set(names)) == len(names)
    for expected, case in zip(NAMES, cs):
        assert case.name.startswith(expected) and case.group == "bimanual" and case.calls > 0
    results = [c.fn() for c in cs]
    # the math cases' own results equal the Drake systems' for the same (default) inputs
    wr_in, str_in = inputs["limits"]
    wr_tick, str_tick = ticks
    for result, tick, inp in ((results[0], wr_tick, wr_in), (results[1], str_tick, str_in)):
        assert np.any(result[0] != 0.0)
        tick.set_inputs(inp)
        _close(result, tick.update())
    # the kinematics cases are usable Kinematics; the cell case simulated CELL_SECONDS
    assert results[2].valid and results[2].J.shape == (6, 7)
    assert results[3].valid and results[3].J.shape == (6, 6)
    outcome = results[6]
    assert outcome.duration == pytest.approx(CELL_SECONDS) and outcome.wall_seconds > 0.0
    for key in ("wr/qd_cmd", "str/qd_cmd"):
        qd_cmd = outcome.signals[key]
        assert qd_cmd.size and np.all(np.isfinite(qd_cmd))


@pytest.mark.parametrize("which, active", [("limits", 1.0), ("inside", 0.0)])
def test_wr_math_equals_drake_systems(setup, ticks, inputs, which, active):
    inp = inputs[which][0]
    tick = ticks[0]
    math_result = wr_control_math_tick(setup, setup.wr_kin.compute(inp.q, inp.qd), inp)
    tick.set_inputs(inp)
    for level in tick.levels[:2]:     # activation "paper": no one-tick prediction on the rows
        assert level.GetOutputPort("task").Eval(tick.sub(level)).one_side is None
    rows = tick.solver.GetOutputPort("one_side_active").Eval(tick.sub(tick.solver))
    np.testing.assert_array_equal(rows, [active, active, 0.0, 0.0])     # boundary, α, β, γ
    for level in tick.levels:
        assert level.GetOutputPort("hold").Eval(tick.sub(level))[0] == 0.0
    teleop = tick.levels[2]
    assert teleop.GetOutputPort("ref_limited").Eval(tick.sub(teleop))[0] == 0.0
    ranks = tick.solver.GetOutputPort("solver_rank").Eval(tick.sub(tick.solver))
    assert ranks[0] == ranks[1] == active and ranks.sum() == 7
    drake_result = tick.update()
    _close(math_result, drake_result)
    qdd, qd_c, q_c = math_result
    assert np.max(np.abs(qdd)) < setup.cfg.wr.arm.qdd_max                           # no bound applied
    np.testing.assert_allclose(qd_c, inp.qd_c_prev + setup.cfg.wr.T_w * qdd, rtol=0.0, atol=1e-15)
    cp = setup.wr_plant
    assert np.all((q_c > cp.GetPositionLowerLimits()) & (q_c < cp.GetPositionUpperLimits()))


@pytest.mark.parametrize("which, active", [("limits", 1.0), ("inside", 0.0)])
def test_str_math_equals_drake_systems(setup, ticks, inputs, which, active):
    inp = inputs[which][1]
    tick = ticks[1]
    math_result = str_control_math_tick(setup, setup.str_kin.compute(inp.q, inp.qd), inp)
    tick.set_inputs(inp)
    boundary = tick.levels[0]
    assert boundary.GetOutputPort("task").Eval(tick.sub(boundary)).one_side is None
    assert tick.solver.GetOutputPort("one_side_active").Eval(tick.sub(tick.solver))[0] == active
    for level in tick.levels:
        assert level.GetOutputPort("hold").Eval(tick.sub(level))[0] == 0.0
    teleop = tick.levels[2]
    assert teleop.GetOutputPort("ref_limited").Eval(tick.sub(teleop))[0] == 0.0
    ranks = tick.solver.GetOutputPort("solver_rank").Eval(tick.sub(tick.solver))
    np.testing.assert_array_equal(ranks, [active, 3.0, 2.0 - active])
    drake_result = tick.update()
    _close(math_result, drake_result)
    qdd, qd_c, _ = math_result
    assert np.max(np.abs(qdd)) < setup.cfg.str.arm.qdd_max
    np.testing.assert_allclose(qd_c, inp.qd_c_prev + setup.cfg.str.T_s * qdd, rtol=0.0, atol=1e-15)


def test_cell_systems_equal_math(setup, inputs):
    """The cell's own controllers (build_bimanual_cell, activation "paper"), in the cell's context
    with both arms at the made-up states and the levels' "prev" values written, compute the
    math's q̈_c and q̇_c; the references, F and X_WB are what the cell's sources give there."""
    from hrc_drake.cells.bimanual.cell import build_bimanual_cell

    wr_in, str_in = inputs["limits"]
    cell = build_bimanual_cell(setup.cfg)
    ctx = cell.create_context()
    plant, scene = cell.plant, cell.systems["scene"]
    pc = plant.GetMyMutableContextFromRoot(ctx)
    for robot, inp in ((scene.wr_robot, wr_in), (scene.str_robot, str_in)):
        plant.SetPositions(pc, robot, inp.q)
        plant.SetVelocities(pc, robot, inp.qd)
    sub = lambda system: system.GetMyMutableContextFromRoot(ctx)   # noqa: E731
    wr, st = cell.systems["wr"], cell.systems["str"]
    # the cell's inputs, with the made-up steps of the "prev" values
    p_ref = np.array(wr.level(3).GetInputPort("p_ref").Eval(sub(wr.level(3))))
    wr_in = dataclasses.replace(wr_in, p_ref=p_ref, p_ref_prev=p_ref - (wr_in.p_ref - wr_in.p_ref_prev))
    ref = np.array(st.level(3).GetInputPort("p_ref").Eval(sub(st.level(3))))
    str_in = dataclasses.replace(str_in, p_ref=ref, p_ref_prev=ref - (str_in.p_ref - str_in.p_ref_prev),
                                 F=np.array(st.level(2).GetInputPort("F_t").Eval(sub(st.level(2)))))
    X_WB = st.level(1).GetInputPort("X_WB").Eval(sub(st.level(1)))
    np.testing.assert_allclose(X_WB.GetAsMatrix4(), str_in.X_WB.GetAsMatrix4(), rtol=0.0, atol=1e-12)
    write_level_state(wr.level(3), sub(wr.level(3)), wr_level3_state(wr_in))
    for level, values in zip(st.levels, str_level_states(str_in)):
        write_level_state(level, sub(level), values)
    for ctrl, inp in ((wr, wr_in), (st, str_in)):
        ctrl.integrator.set_commanded_state(sub(ctrl.integrator), inp.q_c_prev, inp.qd_c_prev)
    assert st.level(1).GetOutputPort("active").Eval(sub(st.level(1)))[0] == 1.0
    np.testing.assert_array_equal(wr.solver.GetOutputPort("one_side_active").Eval(sub(wr.solver)), [1, 1, 0, 0])
    for ctrl, math_result in ((wr, wr_control_math_tick(setup, setup.wr_kin.compute(wr_in.q, wr_in.qd), wr_in)),
                              (st, str_control_math_tick(setup, setup.str_kin.compute(str_in.q, str_in.qd),
                                                         str_in))):
        n = len(math_result[0])
        qdd = np.array(ctrl.solver.GetOutputPort("qdd_cmd").Eval(sub(ctrl.solver)))
        x = ctrl.integrator.EvalUniquePeriodicDiscreteUpdate(sub(ctrl.integrator)).get_vector(0).CopyToVector()
        _close(math_result, (qdd, x[n:2 * n], x[:n]))


def test_drake_tick_cases_keep_the_inputs(setup, inputs):
    """The bench's tick recomputes the update at a new robot state every call, without writing it
    back: the made-up "prev" values stay, and with them the active one-side rows."""
    wr_in, str_in = inputs["limits"]
    for tick, inp, rows in ((WRControllerTick(setup), wr_in, [1.0, 1.0, 0.0, 0.0]),
                            (STRControllerTick(setup), str_in, [1.0])):
        tick.set_inputs(inp)
        x0 = _all_groups(tick.context.get_discrete_state())
        states = set()
        for _ in range(6):
            update = tick.tick()
            x = _all_groups(update)
            assert np.all(np.isfinite(x))
            states.add(tuple(x))
            np.testing.assert_array_equal(
                tick.solver.GetOutputPort("one_side_active").Eval(tick.sub(tick.solver)), rows)
        assert len(states) > 1                                   # a new robot state every call
        np.testing.assert_array_equal(_all_groups(tick.context.get_discrete_state()), x0)


def _all_groups(values) -> np.ndarray:
    """Every group of a DiscreteValues, concatenated (the levels' states and the integrator's)."""
    return np.concatenate([values.get_vector(i).CopyToVector() for i in range(values.num_groups())])
