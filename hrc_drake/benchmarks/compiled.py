"""Bench cases of the compiled (numba) control math (hrc_drake/control/compiled), group "compiled".

Issue "Performance", goal 1: one controller iteration in the time the papers quote for compiled C
(000 §4.1 "around 0.015 milliseconds", 001 §6 "around 15 microseconds", 003 §6 "around 12
microseconds"), i.e. ≤ GOAL_US per tick, and ≥ GOAL_SPEEDUP × faster than Drake's
DoDifferentialInverseKinematics on the same robot in the same run. Per controller three cases:

  "<controller>: compiled tick (numba)"      the control math of one tick (kinematics and sensor
      values given, as the reference) as one njit call on preallocated arrays
      (``<Controller>TickPacker.call``, hrc_drake/control/compiled/*_tick.py);
  "<controller>: reference tick (numpy)"     the same tick by the numpy reference (the cells'
      ``control_math_tick`` / ``wr_control_math_tick`` / ``str_control_math_tick``), same inputs;
  "<controller>: Drake DoDifferentialInverseKinematics"   Drake's QP differential IK for a 6-D
      tool twist on the same control plant and configuration (a comparison point).

Controllers (``CONTROLLERS``): sanding (000, KR6 + tool, 3 levels), guided (001, Sawyer + tool,
4 levels), WR (003, iiwa + adapter, 4 levels), STR (003, KR6 + brush, 3 levels), each at the
inputs of its cell's bench cases. ``case_name(controller, kind)`` gives the names,
``goal_rows(results)`` the goal table from ``time_case`` results.

Goal 5 (tick part): ``tick_scaling(quick)`` times the compiled solver against the number of
priority levels (1-8) on 6, 7 and 14 joints beside the numpy reference, ``scaling_verdict`` says
whether the cost grows linearly in the levels.
"""

from __future__ import annotations


import numpy as np

from hrc_drake.benchmarks.base import BenchCase, per_call_us

GROUP = "compiled"
#: the papers' compiled-C time per iteration (µs) and the required speed-up over Drake's diff IK
GOAL_US = 15.0
GOAL_SPEEDUP = 3.0
#: controller key -> label of its cases
CONTROLLERS = {
    "sanding": "sanding (000 Table 1, KR6 6 DoF, 3 levels)",
    "guided": "guided (001 Table, Sawyer 7 DoF, 4 levels)",
    "wr": "bimanual WR (003 Table 1, iiwa 7 DoF, 4 levels)",
    "str": "bimanual STR (003 Table 2, KR6 6 DoF, 3 levels)",
}
KINDS = {"compiled": "compiled tick (numba)", "reference": "reference tick (numpy)",
         "diff_ik": "Drake DoDifferentialInverseKinematics"}


def case_name(controller: str, kind: str) -> str:
    """Name of the case of `controller` (a CONTROLLERS key) and `kind` (a KINDS key)."""
    return f"{CONTROLLERS[controller]}: {KINDS[kind]}"


def _diff_ik_case(controller: str, plant, frame, q, T_s: float, calls: int) -> BenchCase:
    from pydrake.multibody.inverse_kinematics import (DifferentialInverseKinematicsParameters,
                                                      DoDifferentialInverseKinematics)

    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, np.asarray(q, float))
    params = DifferentialInverseKinematicsParameters(plant.num_positions(), plant.num_velocities())
    params.set_time_step(T_s)
    V = np.array([0.0, 0.0, 0.01, 0.01, -0.01, -0.0245])
    return BenchCase(case_name(controller, "diff_ik"),
                     lambda: DoDifferentialInverseKinematics(plant, ctx, V, frame, params),
                     calls=calls, group=GROUP)


def _sanding_cases(calls: int) -> list[BenchCase]:
    from hrc_drake.cells.sanding import benchmarks as sb
    from hrc_drake.control.compiled.sanding_tick import SandingTickPacker

    cfg, cp, tcp, R_WN, kin_sys, kin, q, qd, X_WO = sb._setup()
    state = dict(n_W=np.array([0.0, 0.0, -1.0]), d=0.05, F=np.array([0.0, 0.0, 1.7, 0.0, 0.0, 0.0]),
                 R_NW=R_WN.matrix().T, o_prev=np.zeros(2), od_prev=np.zeros(2), q_c=q.copy(), qd_c=qd.copy())
    packer = SandingTickPacker(cfg, R_WN.matrix(), cp.num_velocities())
    packer.set_inputs(state["n_W"], state["d"], state["F"], state["o_prev"], state["od_prev"],
                      X_WO.translation(), X_WO.rotation().matrix(), state["q_c"], state["qd_c"])
    packer.tick(kin)    # compile / load from the cache, and check the inputs once
    return [BenchCase(case_name("sanding", "compiled"), lambda: packer.call(kin), calls=calls, group=GROUP),
            BenchCase(case_name("sanding", "reference"), lambda: sb.control_math_tick(cfg, kin, X_WO, state),
                      calls=calls, group=GROUP),
            _diff_ik_case("sanding", cp, tcp, q, cfg.T_s, calls)]


def _guided_cases(calls: int) -> list[BenchCase]:
    from pydrake.math import RollPitchYaw, RotationMatrix

    from hrc_drake.cells.guided import benchmarks as gb
    from hrc_drake.cells.guided.cell import build_control_plant
    from hrc_drake.cells.guided.config import GuidedCellConfig
    from hrc_drake.control.compiled.guided_tick import GuidedTickPacker
    from hrc_drake.systems.controller.robot_kinematics import RobotKinematics

    cfg = GuidedCellConfig()
    cp, tcp_out = build_control_plant()
    kin_sys = RobotKinematics(cp, tcp_out, RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy)))
    inp = gb.default_inputs(cfg)
    kin = kin_sys.compute(inp.q, inp.qd)
    packer = GuidedTickPacker(cfg, cp.num_velocities())
    packer.set_inputs(inp.F_t, inp.F_t_prev, inp.F_g, inp.F_g_prev, inp.qd_c_prev)
    packer.tick(kin)
    return [BenchCase(case_name("guided", "compiled"), lambda: packer.call(kin), calls=calls, group=GROUP),
            BenchCase(case_name("guided", "reference"), lambda: gb.control_math_tick(cfg, kin, inp),
                      calls=calls, group=GROUP),
            _diff_ik_case("guided", cp, tcp_out, inp.q, cfg.T_s, calls)]


def _bimanual_cases(calls: int) -> list[BenchCase]:
    from hrc_drake.cells.bimanual import benchmarks as bb
    from hrc_drake.control.compiled.str_tick import STRTickPacker
    from hrc_drake.control.compiled.wr_tick import WRTickPacker

    setup = bb.make_setup()
    wr_in, st_in = bb.default_inputs(setup)
    wr_kin = setup.wr_kin.compute(wr_in.q, wr_in.qd)
    st_kin = setup.str_kin.compute(st_in.q, st_in.qd)
    wr = WRTickPacker(setup.cfg, setup.q_w0, setup.X_W0.translation(), setup.X_W0.rotation().matrix())
    wr.set_inputs(wr_in.p_ref, wr_in.p_ref_prev, wr_in.pd_ref_prev, wr_in.qd_c_prev, wr_in.q_c_prev)
    wr.tick(wr_kin)
    st = STRTickPacker(setup.cfg, setup.str_plant.num_velocities())
    st.set_inputs(st_in.F, st_in.F_prev, st_in.X_WB.translation(), st_in.X_WB.rotation().matrix(),
                  st_in.p_sb_prev, st_in.sigma1_prev, st_in.p_ref, st_in.p_ref_prev, st_in.pd_ref_prev,
                  st_in.qd_c_prev, st_in.q_c_prev)
    st.tick(st_kin)
    cfg = setup.cfg
    return [BenchCase(case_name("wr", "compiled"), lambda: wr.call(wr_kin), calls=calls, group=GROUP),
            BenchCase(case_name("wr", "reference"), lambda: bb.wr_control_math_tick(setup, wr_kin, wr_in),
                      calls=calls, group=GROUP),
            _diff_ik_case("wr", setup.wr_plant, setup.wr_frame, wr_in.q, cfg.wr.T_w, calls),
            BenchCase(case_name("str", "compiled"), lambda: st.call(st_kin), calls=calls, group=GROUP),
            BenchCase(case_name("str", "reference"), lambda: bb.str_control_math_tick(setup, st_kin, st_in),
                      calls=calls, group=GROUP),
            _diff_ik_case("str", setup.str_plant, setup.str_frame, st_in.q, cfg.str.T_s, calls)]


def cases(quick: bool) -> list[BenchCase]:
    """The compiled / reference / diff-IK cases of the four controllers (module docstring)."""
    calls = 300 if quick else 3000
    return _sanding_cases(calls) + _guided_cases(calls) + _bimanual_cases(calls)


def goal_rows(results: list[dict]) -> list[dict]:
    """One row per controller from timing results (dicts with "name" and "median_us", as
    hrc_drake/bench.py time_case makes them): compiled_us, reference_us, diff_ik_us,
    speedup_vs_diff_ik = diff_ik_us / compiled_us, goal_us, verdict ("pass" iff compiled_us ≤
    GOAL_US and the speed-up ≥ GOAL_SPEEDUP; "missing" when a case was not timed)."""
    by_name = {r["name"]: float(r["median_us"]) for r in results}
    rows = []
    for key in CONTROLLERS:
        t = {kind: by_name.get(case_name(key, kind)) for kind in KINDS}
        if t["compiled"] is None or t["diff_ik"] is None:
            rows.append({"controller": key, "compiled_us": t["compiled"], "reference_us": t["reference"],
                         "diff_ik_us": t["diff_ik"], "speedup_vs_diff_ik": None, "goal_us": GOAL_US,
                         "verdict": "missing"})
            continue
        speedup = t["diff_ik"] / t["compiled"] if t["compiled"] > 0 else float("inf")
        ok = t["compiled"] <= GOAL_US and speedup >= GOAL_SPEEDUP
        rows.append({"controller": key, "compiled_us": t["compiled"], "reference_us": t["reference"],
                     "diff_ik_us": t["diff_ik"], "speedup_vs_diff_ik": speedup, "goal_us": GOAL_US,
                     "verdict": "pass" if ok else "fail"})
    return rows


# ------------------------------------------------------------------ goal 5: scaling in levels
SCALING_JOINTS = (6, 7, 14)
SCALING_LEVELS = tuple(range(1, 9))
SV_THRESHOLD = 1e-6


def scaling_stack(n: int, levels: int, rows_per_level: int = 6, seed: int = 0
                  ) -> list[tuple[np.ndarray, np.ndarray]]:
    """A stack of `levels` levels on n joints: level i has min(rows_per_level, remaining) rows
    (remaining = n − rows of the levels above; at least 1 row once the freedom is used up: a
    level that is still evaluated, with rank 0), each A_i a Jacobian-like matrix of its own task
    (singular values in [0.3, 1.5], random row and column spaces), b_i random. With 6 rows per
    level (pose-sized levels, 000 Eq 23 / 001 Eq 40 / 003 Eq 43): ranks 6, 0, ... on 6 joints;
    6, 1, 0, ... on 7; 6, 6, 2, 0, ... on 14."""
    rng = np.random.default_rng(seed + 100 * n + 10 * rows_per_level + levels)
    tasks, used = [], 0
    for _ in range(levels):
        m = min(rows_per_level, max(n - used, 1))
        used += m
        U, _ = np.linalg.qr(rng.standard_normal((m, m)))
        V, _ = np.linalg.qr(rng.standard_normal((n, n)))
        S = np.zeros((m, n))
        k = min(m, n)
        S[np.arange(k), np.arange(k)] = rng.uniform(0.3, 1.5, k)
        tasks.append((U @ S @ V.T, rng.standard_normal(m)))
    return tasks


def _median_us(fn, calls: int) -> float:
    return float(np.median(per_call_us(fn, calls)))


def tick_scaling(quick: bool, rows_per_level: int = 6) -> list[dict]:
    """Median µs of one solve against the number of levels (1-8) on 6, 7, 14 joints
    (``scaling_stack``): the compiled kernel on packed arrays (solve_packed_into, the call a
    compiled tick makes) and the numpy reference solve_task_priority on the same stack. Rows
    {"joints", "levels", "rows" (per-level row counts), "ranks", "compiled_us", "reference_us"}."""
    from hrc_drake.control.compiled.task_priority import pack_tasks, solve_packed_into
    from hrc_drake.control.task_priority import solve_task_priority

    calls_c = 300 if quick else 3000
    calls_r = 50 if quick else 500
    out = []
    for n in SCALING_JOINTS:
        for L in SCALING_LEVELS:
            tasks = scaling_stack(n, L, rows_per_level)
            A, b, level_rows = pack_tasks(tasks, n)
            x = np.empty(n)
            ranks = np.empty(L, dtype=np.int64)
            null_dims = np.empty(L, dtype=np.int64)
            contrib = np.empty((L, n))
            solve_packed_into(A, b, level_rows, SV_THRESHOLD, False, x, ranks, null_dims, contrib)
            out.append({
                "joints": n, "levels": L, "rows": level_rows.tolist(), "ranks": ranks.tolist(),
                "compiled_us": _median_us(lambda: solve_packed_into(A, b, level_rows, SV_THRESHOLD, False,
                                                                    x, ranks, null_dims, contrib), calls_c),
                "reference_us": _median_us(lambda: solve_task_priority(tasks, n, SV_THRESHOLD), calls_r),
            })
    return out


def _linear_fit(levels: np.ndarray, t: np.ndarray) -> tuple[float, float, float, float]:
    """(intercept, slope, R², max |t − fit| / t) of the least-squares line t = a + b L."""
    Amat = np.vstack([np.ones_like(levels), levels]).T
    (a, b), *_ = np.linalg.lstsq(Amat, t, rcond=None)
    fit = a + b * levels
    ss_res = float(np.sum((t - fit) ** 2))
    ss_tot = float(np.sum((t - t.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return float(a), float(b), r2, float(np.max(np.abs(t - fit) / t))


def scaling_verdict(rows: list[dict], key: str = "compiled_us", r2_min: float = 0.95,
                    flat_max: float = 0.25) -> str:
    """Whether the cost (`key`) grows linearly in the levels, one line per joint count: slope
    (µs per level) of the least-squares line over levels 1-8, R², max relative deviation, and
    the verdict "linear" (R² ≥ r2_min), "flat" (cost within flat_max of its minimum over all
    level counts: the extra levels cost next to nothing) or "not linear"; then the same fit over
    the level counts whose last level still has freedom left (rank > 0), and what each level
    after that adds. Where the cost is not linear in the levels listed it is because levels
    without freedom left (rank 0: skipped after their finiteness / all-zero check) are cheap:
    the cost is linear in the levels that act."""
    lines = []
    for n in sorted({r["joints"] for r in rows}):
        sub = sorted((r for r in rows if r["joints"] == n), key=lambda r: r["levels"])
        L = np.array([r["levels"] for r in sub], float)
        t = np.array([r[key] for r in sub], float)
        a, b, r2, dev = _linear_fit(L, t)
        if r2 >= r2_min:
            verdict = "linear"
        elif (t.max() - t.min()) / t.min() <= flat_max:
            verdict = "flat"
        else:
            verdict = "not linear"
        text = (f"{n} joints, {key}: {b:.2f} µs/level (+{a:.2f}), R² {r2:.3f}, "
                f"max deviation {100 * dev:.0f}% -> {verdict}")
        acting = [i for i, r in enumerate(sub) if r["ranks"][-1] > 0]
        last = int(L[acting[-1]]) if acting else 0
        if len(acting) >= 2:
            _, b2, r2b, _ = _linear_fit(L[acting], t[acting])
            text += f"; levels 1-{last} (freedom left): {b2:.2f} µs/level, R² {r2b:.3f}"
        if last < len(sub):
            tail = t[max(last - 1, 0):]
            step = float(np.mean(np.diff(tail))) if tail.size > 1 else 0.0
            text += f"; levels {last + 1}-{int(L[-1])} (no freedom left, rank 0): {step:+.2f} µs/level"
        lines.append(text)
    return "\n".join(lines)


__all__ = ["cases", "goal_rows", "case_name", "tick_scaling", "scaling_verdict", "scaling_stack",
           "CONTROLLERS", "KINDS", "GOAL_US", "GOAL_SPEEDUP", "GROUP"]
