"""The automatic cycle (hrc_drake/systems/references/automatic_cycle.py, 000 §3.4.2) alone: the
tool follows its reference one tick late, modes and holds scripted."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator

from hrc_drake.systems.references.automatic_cycle import AutomaticCycle, segment_duration


@pytest.fixture(scope="session", name="run_cycle")
def run_cycle_factory(T_S, POINTS, CYCLE, reach_tick, run_tick_updates):
    def run_cycle(duration, mode_fn=lambda t: 0.0, X_fn=lambda t: RigidTransform([0.5, 0.0, 0.1]),
                  tool_fn=None, p0=(0.5, 0.0, 0.3), hold_fn=None, **extra):
        """Cycle alone; the tool follows p_ref exactly (one tick late) unless tool_fn(t, p_ref);
        hold_fn(t) feeds the "hold" input (unconnected when None)."""
        cyc = AutomaticCycle(POINTS, None, **CYCLE, **extra)
        sim = Simulator(cyc)
        ctx = sim.get_mutable_context()
        tool = np.asarray(p0, float)
        log = []
        for k in range(int(round(duration / T_S)) + 1):
            t = k * T_S
            cyc.GetInputPort("mode").FixValue(ctx, [mode_fn(t)])
            cyc.GetInputPort("X_WO").FixValue(ctx, X_fn(t))
            cyc.GetInputPort("tool_p_W").FixValue(ctx, tool)
            if hold_fn is not None:
                cyc.GetInputPort("hold").FixValue(ctx, [hold_fn(t)])
            reach_tick(sim, k)
            p_ref = cyc.GetOutputPort("p_ref_position").Eval(ctx).copy()
            stage = cyc.GetOutputPort("auto_stage").Eval(ctx)[0]
            point = cyc.GetOutputPort("auto_point").Eval(ctx)[0]
            run_tick_updates(sim, k)
            log.append((t, mode_fn(t), stage, point, p_ref, tool.copy()))
            tool = p_ref if tool_fn is None else tool_fn(t, p_ref)
        return cyc, log

    return run_cycle


def compress(log):
    seq = []
    for _, _, s, p, _, _ in log:
        if not seq or seq[-1] != (int(p), int(s)):
            seq.append((int(p), int(s)))
    return seq


def test_cycle_visits_stages_in_order_and_cycles_over_points(run_cycle, T_S, CYCLE):
    cyc, log = run_cycle(30.0)
    seq = compress(log)
    expected = [(p, s) for _ in range(3) for p in (0, 1) for s in (1, 2, 3, 4)]
    assert len(seq) >= 9
    assert seq == expected[:len(seq)]
    assert (1, 4) in seq and seq.count((0, 1)) >= 2           # wrapped around to point 0
    # Stage 3 holds the surface point for dwell_time; stage 2 ends at it; stage 4 ends at A_k.
    X = RigidTransform([0.5, 0.0, 0.1])
    P0, A0 = (X.multiply(np.array(v)) for v in cyc.targets_O(0))
    def first_run(stage, point):
        idx = [k for k, r in enumerate(log) if r[2] == stage and r[3] == point]
        end = next((j for j, k in enumerate(idx) if j and k != idx[j - 1] + 1), len(idx))
        return [log[k] for k in idx[:end]]

    st3 = first_run(3, 0)
    dwell = len(st3) * T_S
    assert dwell == pytest.approx(CYCLE["dwell_time"], abs=2.5 * T_S)
    for r in st3:
        np.testing.assert_allclose(r[4], P0, atol=1e-12)
    last4 = first_run(4, 0)[-1]
    np.testing.assert_allclose(last4[4], A0, atol=1e-9)
    # Stage 2 is a slow straight line: peak speed = slow_speed, points on the segment A0-P0.
    st2 = np.array([r[4] for r in first_run(2, 0)])
    speed = np.linalg.norm(np.diff(st2, axis=0), axis=1) / T_S
    assert speed.max() == pytest.approx(CYCLE["slow_speed"], rel=0.02)
    u = (st2 - A0) @ (P0 - A0) / np.dot(P0 - A0, P0 - A0)
    np.testing.assert_allclose(st2, A0 + u[:, None] * (P0 - A0), atol=1e-12)
    dur2 = len(st2) * T_S
    assert dur2 == pytest.approx(segment_duration(CYCLE["approach_distance"],
                                                  CYCLE["slow_speed"]), abs=2.5 * T_S)


def test_cycle_pauses_in_manual_and_resumes_the_stage_it_was_in(run_cycle):
    # Interrupt during stage 2 of point 0; the operator moves the tool away meanwhile.
    t_int, t_res = 3.2, 5.0
    mode = lambda t: 1.0 if t_int <= t < t_res else 0.0
    away = np.array([0.47, 0.03, 0.2])

    def tool_fn(t, p_ref):
        return away if t_int <= t < t_res else p_ref

    _, log = run_cycle(25.0, mode_fn=mode, tool_fn=tool_fn)
    before = [r for r in log if r[0] < t_int][-1]
    during = [r for r in log if t_int <= r[0] < t_res]
    after = [r for r in log if r[0] >= t_res]
    assert before[2] == 2.0
    assert {(r[2], r[3]) for r in during} == {(2.0, 0.0)}     # paused
    assert (after[0][2], after[0][3]) == (2.0, 0.0)            # resumed the same stage
    # While paused the reference tracks the tool (no jump when automatic returns) ...
    np.testing.assert_allclose(during[-1][4], away, atol=1e-12)
    np.testing.assert_allclose(after[0][4], away, atol=1e-12)
    # ... and the resumed stage 2 still ends at the surface point, then 3, 4 follow.
    seq = compress(log)
    assert seq[:5] == [(0, 1), (0, 2), (0, 3), (0, 4), (1, 1)]
    P0 = RigidTransform([0.5, 0.0, 0.1]).multiply(np.zeros(3))
    st3 = [r for r in after if r[2] == 3.0]
    np.testing.assert_allclose(st3[0][4], P0, atol=1e-9)


def test_cycle_pauses_while_the_levels_hold(run_cycle, T_S, CYCLE):
    # A hold (e.g. stale vision) during stage 3's dwell: the robot stops where it is (here: stays
    # at the point), the cycle's time must not run on; afterwards the full dwell follows.
    _, ref = run_cycle(8.0)
    t3 = next(r[0] for r in ref if r[2] == 3.0)
    t_h, t_r = t3 + 0.1, t3 + 2.0              # longer than the dwell (0.5 s)
    hold = lambda t: 1.0 if t_h <= t < t_r else 0.0
    _, log = run_cycle(16.0, hold_fn=hold)
    during = [r for r in log if t_h <= r[0] < t_r]
    assert {(r[2], r[3]) for r in during} == {(3.0, 0.0)}
    after = [r for r in log if r[0] >= t_r]
    assert (after[0][2], after[0][3]) == (3.0, 0.0)
    dwell_after = sum(1 for r in after if r[2] == 3.0 and r[3] == 0.0) * T_S
    assert dwell_after == pytest.approx(CYCLE["dwell_time"], abs=2.5 * T_S)
    assert compress(log)[:5] == [(0, 1), (0, 2), (0, 3), (0, 4), (1, 1)]
    # Without the hold input the same run is the reference one (the port is optional).
    _, log0 = run_cycle(12.0, hold_fn=lambda t: 0.0)
    _, ref12 = run_cycle(12.0)
    assert [r[2:4] for r in log0] == [r[2:4] for r in ref12]


def test_cycle_resumed_dwell_returns_to_point_and_dwells_fully(run_cycle, CYCLE, T_S):
    # Reach stage 3 of point 0, interrupt in the middle of the dwell, resume.
    _, ref = run_cycle(8.0)
    t3 = next(r[0] for r in ref if r[2] == 3.0)
    t_int, t_res = t3 + 0.2, t3 + 1.5
    mode = lambda t: 1.0 if t_int <= t < t_res else 0.0
    away = np.array([0.5, 0.0, 0.2])          # lifted 0.1 m above the point
    _, log = run_cycle(25.0, mode_fn=mode,
                       tool_fn=lambda t, p: away if t_int <= t < t_res else p)
    after3 = [r for r in log if r[0] >= t_res and r[2] == 3.0]
    T_back = segment_duration(0.1, CYCLE["slow_speed"])
    assert len(after3) * T_S == pytest.approx(T_back + CYCLE["dwell_time"], abs=3 * T_S)
    assert compress(log)[:5] == [(0, 1), (0, 2), (0, 3), (0, 4), (1, 1)]


def test_cycle_follows_a_relocated_workpiece(run_cycle):
    X0, X1 = RigidTransform([0.5, 0.0, 0.1]), RigidTransform(RotationMatrix.MakeZRotation(0.3),
                                                             [0.6, 0.1, 0.1])
    _, log = run_cycle(9.0, X_fn=lambda t: X0 if t < 1.0 else X1)
    st3 = [r for r in log if r[2] == 3.0 and r[3] == 0.0]
    assert st3
    for r in st3:
        np.testing.assert_allclose(r[4], X1.multiply(np.zeros(3)), atol=1e-9)


def test_cycle_output_has_no_feedthrough_from_mode_and_validates(POINTS, CYCLE):
    cyc = AutomaticCycle(POINTS, [[0, 0, 2.0], [0, 0.1, 1.0]], **CYCLE)
    out = cyc.GetOutputPort("p_ref_position").get_index()
    assert not cyc.HasDirectFeedthrough(cyc.GetInputPort("mode").get_index(), out)
    P, A = cyc.targets_O(1)
    np.testing.assert_allclose(A - P, 0.05 * np.array([0, 0.1, 1.0]) / np.hypot(0.1, 1.0))
    with pytest.raises(ValueError):
        AutomaticCycle([], None, **CYCLE)
    with pytest.raises(ValueError):
        AutomaticCycle(POINTS, None, **{**CYCLE, "slow_speed": 0.0})
    with pytest.raises(ValueError):
        AutomaticCycle(POINTS, [[0, 0, 0], [0, 0, 1]], **CYCLE)


def test_cycle_waits_for_the_tool_to_reach_the_point_before_the_dwell(run_cycle, POINTS, CYCLE, T_S):
    """reach_distance: stage 2 ends only when the tool is within reach_distance of P_k (the tool
    lags here like one slowed by Level 1's approach constraint), and the dwell is then complete;
    the wait is capped by reach_timeout."""
    X = RigidTransform([0.5, 0.0, 0.1])
    P0 = X.multiply(np.array(POINTS[0]))

    def lagging(t, p_ref, tool=[np.array([0.5, 0.0, 0.3])]):
        tool[0] = tool[0] + 0.01 * (p_ref - tool[0])          # first-order lag, τ ≈ 1 s
        return tool[0].copy()

    def stage_runs(log):
        runs = []
        for t, _, s_, p_, _, tool in log:
            if not runs or runs[-1][0] != (int(p_), int(s_)):
                runs.append([(int(p_), int(s_)), t, tool])
        return runs

    _, log = run_cycle(15.0, tool_fn=lagging, reach_distance=0.004, reach_timeout=10.0)
    runs = stage_runs(log)
    start3 = next(r for r in runs if r[0] == (0, 3))
    assert np.linalg.norm(start3[2] - P0) <= 0.004 + 1e-9          # at the point when dwelling
    t_end3 = next(r for r in runs if r[0] == (0, 4))[1]
    assert t_end3 - start3[1] == pytest.approx(CYCLE["dwell_time"], abs=2.5 * T_S)
    # Time based (no reach_distance): stage 3 starts while the tool is still far behind.
    _, log = run_cycle(15.0, tool_fn=lambda t, p, tool=[np.array([0.5, 0.0, 0.3])]:
                       (tool.__setitem__(0, tool[0] + 0.01 * (p - tool[0])), tool[0].copy())[1])
    start3_tb = next(r for r in stage_runs(log) if r[0] == (0, 3))
    assert np.linalg.norm(start3_tb[2] - P0) > 0.004
    # A point never reached: the wait ends after reach_timeout and the cycle goes on.
    _, log = run_cycle(12.0, tool_fn=lambda t, p: np.array([0.5, 0.0, 0.3]),
                       reach_distance=0.004, reach_timeout=1.0)
    assert (0, 4) in [r[0] for r in stage_runs(log)]
