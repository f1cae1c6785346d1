"""`hrc-drake`: list, show-config, run and bench the experiments.

    hrc-drake list
    hrc-drake show-config NAME
    hrc-drake run NAME [--out DIR] [--duration S] [--set dotted.key=value ...] [--seed N]
                       [--no-figures] [--no-replay] [--meshcat] [--realtime-rate R]
                       [--teleop gamepad|keys] [--interactive]
    hrc-drake compare-activation NAME [--out DIR] [--duration S] [--set dotted.key=value ...]
    hrc-drake run NAME --trial SEED [--set ...]      (re-runs trial SEED of NAME's campaign)
    hrc-drake sweep NAME --trials N [--seed S] [--duration D] [--workers K | --scheduler ADDRESS]
                         [--out DIR] [--resume] [--set dotted.key=value ...] [--keep failed|all|none]
    hrc-drake bench [--quick] [--out FILE]
    hrc-drake reproduce [--runs DIR] [--out DIR] [--jobs N] [--only NAME ...] [--duration S]
    hrc-drake report [--runs DIR] [--out DIR]

Exit codes of `run`: 0 all checks passed, 1 a check failed (or the simulation failed: what it
simulated is written), 2 bad usage or configuration, 3 a registered cell's module does not import
(the message names the cell), 130 interrupted by Ctrl-C (what it simulated is written). `sweep`:
0 every trial ran and kept every invariant, 1 a violation or a crashed trial, 2 bad input
(nothing run), 130 interrupted (the finished trials are kept; --resume continues).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from hrc_drake.config import ConfigError, dump_config
from hrc_drake.experiments.registry import CellImportError
from hrc_drake.sweep.spec import SpecError
from hrc_drake.experiments.runner import (
    EXIT_CHECK_FAILED,
    EXIT_OK,
    EXIT_USAGE,
    UsageError,
    get_experiment,
    resolve_config,
    run_experiment,
)


EXIT_BROKEN_CELL = 3


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 too; keep its message format
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="hrc-drake", description="Human-robot collaborative surface treatment in Drake.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="list the experiments")
    sc = sub.add_parser("show-config", help="print an experiment's resolved configuration (YAML)")
    sc.add_argument("name")
    sc.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    r = sub.add_parser("run", help="run an experiment and write signals, summary, figures, replay")
    r.add_argument("name")
    r.add_argument("--out", type=Path, default=None, help="output folder (default: runs/NAME)")
    r.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the experiment's)")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a configuration value, e.g. --set controller.u_plus=20")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--trial", type=int, default=None, metavar="SEED",
                   help="re-run trial SEED of the experiment's campaign (hrc-drake sweep): the same drawn "
                        "configuration and faults, seed SEED, the campaign's trial length unless --duration")
    r.add_argument("--no-figures", action="store_true")
    r.add_argument("--no-replay", action="store_true")
    r.add_argument("--meshcat", action="store_true",
                   help="serve a live Meshcat (prints its URL) and simulate in real time (cells with a scene)")
    r.add_argument("--realtime-rate", type=float, default=None,
                   help="target simulated s per wall s (default: 1 with --meshcat, else as fast as possible)")
    r.add_argument("--teleop", choices=("gamepad", "keys"), default=None,
                   help="with --meshcat: teleoperate from the browser (bimanual experiments; the mapping is printed)")
    r.add_argument("--interactive", action="store_true",
                   help="with --meshcat: you are the operator: guide the robot from the page in real time "
                        "(keys, sliders, buttons; the key map is printed and shown on the page); the page's "
                        "stop button ends the run, which then writes its outputs")
    ca = sub.add_parser("compare-activation",
                        help="run a sanding experiment with level1.activation = predictive and = paper")
    ca.add_argument("name")
    ca.add_argument("--out", type=Path, default=None, help="output folder (default: runs/NAME-activation)")
    ca.add_argument("--duration", type=float, default=None)
    ca.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ca.add_argument("--seed", type=int, default=0)
    ca.add_argument("--replay", action="store_true", help="also write each run's replay.html")
    rp = sub.add_parser("reproduce", help="run every experiment at full length in parallel, then write the "
                                           "reproduction report (every paper claim beside its measurement)")
    rp.add_argument("--runs", type=Path, default=Path("runs/reproduction"), help="where the runs go")
    rp.add_argument("--out", type=Path, default=Path("reports/reproduction"), help="where the report goes")
    rp.add_argument("--jobs", type=int, default=None, help="parallel runs (default: one per core)")
    rp.add_argument("--only", action="append", default=[], metavar="NAME", help="only this experiment (repeatable)")
    rp.add_argument("--duration", type=float, default=None,
                    help="simulate every experiment for S seconds instead of its full length (a smoke run)")
    rr = sub.add_parser("report", help="write the reproduction report from existing runs")
    rr.add_argument("--runs", type=Path, default=Path("runs/reproduction"))
    rr.add_argument("--out", type=Path, default=Path("reports/reproduction"))
    sw = sub.add_parser("sweep", help="a robustness campaign: N randomized trials on Dask, every safety "
                                      "invariant monitored (sweeps/NAME.yaml)")
    sw.add_argument("name")
    sw.add_argument("--trials", type=int, required=True, help="number of trials (seeds S .. S+N-1)")
    sw.add_argument("--seed", type=int, default=0, help="first trial seed (default 0)")
    sw.add_argument("--duration", type=float, default=None, help="simulated s per trial (default: the sweep file's)")
    sw.add_argument("--workers", type=int, default=None, help="local Dask workers (default: one per core)")
    sw.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786 (its workers run the trials)")
    sw.add_argument("--out", type=Path, default=None, help="output folder (default: runs/sweep/NAME)")
    sw.add_argument("--resume", action="store_true", help="continue the campaign in --out (only seeds without a row)")
    sw.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="applied to every trial after its draw, e.g. --set level1.activation=paper")
    sw.add_argument("--keep", default="failed", choices=("failed", "all", "none"),
                    help="which trials keep their signals and summary in DIR/trials/SEED (default: failed)")
    cal = sub.add_parser("calibrate", help="calibrate a cell's cameras with the robot and write their extrinsics "
                                           "(YAML for vision.cameras.calibration.mode=file)")
    cal.add_argument("cell", help="an experiment (its configuration) or a cell name, e.g. sanding")
    cal.add_argument("--out", type=Path, required=True, help="the extrinsics file to write (a figure beside it)")
    cal.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    b = sub.add_parser("bench", help="time the control laws, systems and experiments")
    b.add_argument("--quick", action="store_true", help="fewer calls and short experiment runs")
    b.add_argument("--out", type=Path, default=Path("runs/bench/bench.json"), help="JSON file to write")
    b.add_argument("--only", action="append", default=[], help="only cases whose group or name contains this")
    return p


def _cmd_list() -> int:
    from hrc_drake.experiments.registry import experiments

    exps = experiments()
    width = max(len(n) for n in exps)
    for name, exp in exps.items():
        print(f"{name:<{width}}  {exp.paper:<26} {exp.figure:<14} {exp.summary}")
    return EXIT_OK


def _cmd_show_config(args: argparse.Namespace) -> int:
    exp = get_experiment(args.name)
    cfg = resolve_config(exp, args.overrides)
    print(f"# {exp.name}: {exp.paper} {exp.figure}; cell {exp.cell}, default duration {exp.default_duration} s")
    print(dump_config(cfg), end="")
    return EXIT_OK


def _cmd_run(args: argparse.Namespace) -> int:
    if args.trial is not None:
        return _cmd_run_trial(args)
    out = args.out if args.out is not None else Path("runs") / args.name
    outcome = run_experiment(args.name, out, duration=args.duration, overrides=args.overrides,
                             seed=args.seed, figures=not args.no_figures, replay=not args.no_replay,
                             live_meshcat=args.meshcat, teleop=args.teleop, interactive=args.interactive,
                             realtime_rate=(args.realtime_rate if args.realtime_rate is not None
                                            else (1.0 if args.meshcat else 0.0)))
    s = outcome.summary
    print(f"{s['experiment']}: {s['simulated_seconds']:.2f} s simulated in {s['wall_seconds']:.2f} s "
          f"(realtime factor {s['realtime_factor']:.2f})")
    for c in outcome.checks:
        print(f"  [{'PASS' if c.passed else 'FAIL'}] {c.name}: {c.value:.6g} (limit {c.limit})")
    m = s["metrics"]
    if "pose_error_max_mm" in m:
        line = (f"  workpiece pose used by the controller: error median {m['pose_error_median_mm']:.2f} / "
                f"p95 {m['pose_error_p95_mm']:.2f} / max {m['pose_error_max_mm']:.2f} mm, max "
                f"{m['pose_error_rot_max_deg']:.3f} deg, usable {100 * m['pose_usable_fraction']:.0f} % of the ticks")
        if "vision_update_ms_median" in m:
            line += (f"; camera updates {m['vision_update_ms_median']:.1f} ms median wall, "
                     f"{100 * m['vision_updates_over_33ms_fraction']:.0f} % over 33 ms")
        print(line)
    if "outside_region_max_m" in m and "min_distance_true_m" in m:
        act = s["parameters"].get("level1", {}).get("activation", "?")
        print(f"  constraints (level1.activation = {act}): tool tip at least "
              f"{1e3 * m['min_distance_true_m']:.2f} mm from the door, at most "
              f"{1e3 * m['outside_region_max_m']:.2f} mm outside the region"
              + (f", disc force at the door up to {m['pad_contact_force_max_N']:.2f} N"
                 if "pad_contact_force_max_N" in m else ""))
    for note in s["notes"]:
        print(f"  note: {note}")
    if s.get("stopped"):
        print(f"  the run ended early ({s['stopped']}); the signals and summary hold what was simulated")
    print(f"outputs in {outcome.out_dir.resolve()}: signals.npz, summary.json"
          + (f", {len(s['files']['figures'])} figures in figures/" if s["files"]["figures"] else "")
          + (", replay.html" if s["files"]["replay"] else ""))
    return outcome.exit_code


def _cmd_run_trial(args: argparse.Namespace) -> int:
    """`run NAME --trial SEED`: the campaign's draw of SEED, run and monitored as in the campaign."""
    import json

    from hrc_drake.sweep.invariants import evaluate
    from hrc_drake.sweep.spec import load_spec
    from hrc_drake.sweep.trial import trial_overrides

    if args.interactive or args.meshcat or args.teleop:
        raise UsageError("--trial: a trial is scripted; it takes no --meshcat, --teleop or --interactive")
    spec = load_spec(args.name)
    draw = spec.draw(args.trial)
    out = args.out if args.out is not None else Path("runs") / f"{args.name}-trial-{args.trial}"
    duration = args.duration if args.duration is not None else spec.duration
    print(f"{args.name} trial {args.trial}: " + ", ".join(f"{k} = {v}" for k, v in draw.values.items()))
    for f in draw.faults:
        print(f"  fault {f['kind']}" + (f" ({f['camera']})" if "camera" in f else "")
              + f" during [{f['t_start']:.3f}, {f['t_end']:.3f}) s")
    outcome = run_experiment(args.name, out, duration=duration, overrides=trial_overrides(draw, args.overrides),
                             seed=args.trial, figures=not args.no_figures, replay=not args.no_replay)
    results = evaluate(spec.invariants, outcome.signals, outcome.config, draw.faults, outcome.checks)
    for r in results:
        print(f"  [{'PASS' if r.passed else 'FAIL'}] {r.name}: {r.value:.6g} ({r.limit})"
              + (f" - {r.detail}" if not r.passed and r.detail else ""))
    summary_path = out / "summary.json"
    s = json.loads(summary_path.read_text())
    s["trial"] = {"seed": args.trial, "spec": str(spec.path), "values": draw.values, "faults": draw.faults,
                  "invariants": [r.__dict__ for r in results], "passed": all(r.passed for r in results)}
    summary_path.write_text(json.dumps(s, indent=2, default=str))
    print(f"outputs in {out.resolve()}: signals.npz, summary.json (its \"trial\" holds the invariants)")
    if outcome.exit_code == 130:
        return outcome.exit_code
    return EXIT_OK if all(r.passed for r in results) and outcome.summary.get("stopped") is None else EXIT_CHECK_FAILED


def _cmd_sweep(args: argparse.Namespace) -> int:
    from hrc_drake.sweep.campaign import CampaignOptions, run_campaign

    opts = CampaignOptions(experiment=args.name, trials=args.trials, seed=args.seed, duration=args.duration,
                           extra_set=tuple(args.overrides), workers=args.workers, scheduler=args.scheduler,
                           out=args.out if args.out is not None else Path("runs") / "sweep" / args.name,
                           resume=args.resume, keep=args.keep)
    code, s = run_campaign(opts)
    print(f"{s['experiment']}: {s['finished']} of {s['trials']} trials in {s['wall_seconds']:.0f} s on "
          f"{s['workers']} workers ({s['trial_wall_seconds_mean']:.1f} s per trial), {s['passed']} passed, "
          f"{s['crashed']} crashed")
    for name, n in s["violations"].items():
        print(f"  {name}: {n} violations" + (f" (worst seeds {s['worst'][name]})" if n else ""))
    for seed, err in list(s["crashed_seeds"].items())[:5]:
        print(f"  crashed: seed {seed}: {err}")
    if s.get("interrupted"):
        print(f"  {s['interrupted']}: `hrc-drake sweep {args.name} --trials {args.trials} --seed {args.seed} "
              f"--out {opts.out} --resume` continues it")
    print(f"outputs in {Path(opts.out).resolve()}: trials.csv, summary.json, figures/violations.png; "
          f"re-run a trial with `{s['rerun']}`")
    return code


def _cmd_compare_activation(args: argparse.Namespace) -> int:
    from hrc_drake.cells.sanding.compare_activation import compare_activations

    out = args.out if args.out is not None else Path("runs") / f"{args.name}-activation"
    code, cmp = compare_activations(args.name, out, duration=args.duration, overrides=args.overrides,
                                    seed=args.seed, replay=args.replay)
    print(f"{args.name}: level1.activation compared (figure {out / cmp['figure']})")
    for mode, r in cmp["runs"].items():
        m = r["metrics"]
        fmt = lambda k, scale=1.0: "n/a" if m.get(k) is None else f"{scale * m[k]:.3f}"  # noqa: E731
        print(f"  {mode:<10} min d_true {fmt('min_distance_true_m', 1e3)} mm, outside max "
              f"{fmt('outside_region_max_m', 1e3)} mm, sigma_b max {fmt('boundary_sigma_max')}; "
              + ("all checks pass" if r["passed"] else f"failed: {', '.join(r['failed_checks'])}"))
    return code


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from hrc_drake.experiments.registry import experiments
    from hrc_drake.report.reproduce import reproduce

    known = experiments()
    bad = [n for n in args.only if n not in known]
    if bad:
        raise UsageError(f"--only: unknown experiment {bad[0]!r}; valid names: {', '.join(known)}")
    if args.jobs is not None and args.jobs < 1:
        raise UsageError(f"--jobs: must be >= 1 (got {args.jobs})")
    if args.duration is not None and not args.duration > 0:
        raise UsageError(f"--duration: must be > 0 (got {args.duration})")
    records, page, _ = reproduce(args.runs, args.out, names=args.only or None, jobs=args.jobs,
                                 duration=args.duration)
    print(f"report: {page.resolve()}")
    return EXIT_OK if all(r.code in (0, 1) for r in records) else EXIT_CHECK_FAILED


def _cmd_report(args: argparse.Namespace) -> int:
    from hrc_drake.report.reproduction import build_report

    if not args.runs.is_dir():
        raise UsageError(f"--runs {args.runs}: no such folder (run `hrc-drake reproduce` first)")
    page, md = build_report(args.runs, args.out)
    print(f"report: {page.resolve()} (and {md.name})")
    return EXIT_OK


def _cmd_calibrate(args: argparse.Namespace) -> int:
    """`calibrate CELL --out FILE`: the camera calibration of an experiment's cell (or of the
    first experiment of cell CELL / CELL_cell), its extrinsics YAML and figure."""
    from hrc_drake.experiments.registry import experiments
    from hrc_drake.experiments.calibration_figure import calibration_figure
    from hrc_drake.perception.camera_calibration import write_extrinsics

    exps = experiments()
    name = args.cell
    if name not in exps:
        cells = {e.cell: n for n, e in reversed(list(exps.items()))}
        key = name if name in cells else f"{name}_cell"
        if key not in cells:
            raise UsageError(f"calibrate: {name!r} is neither an experiment nor a cell (cells: "
                             + ", ".join(sorted(c.removesuffix("_cell") for c in cells)) + ")")
        name = cells[key]
    exp = get_experiment(name)
    cfg = resolve_config(exp, args.overrides)
    if args.out.suffix.lower() not in (".yaml", ".yml"):
        raise UsageError(f"--out: a .yaml file (got {str(args.out)!r})")

    def log(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    report = exp.calibrate_cameras(cfg, log)
    if report is None:
        raise UsageError(f"calibrate: the {exp.cell} ({name}) has no camera network to calibrate")
    path = write_extrinsics(args.out, report, exp.cell)
    fig = calibration_figure(report, path.with_suffix(".png"), f"{exp.cell}: camera calibration with the robot "
                             f"({len(report.poses)} poses)")
    print(f"{exp.cell}: {len(report.cameras)} cameras calibrated from {len(report.poses)} robot poses "
          f"in {report.wall_seconds:.1f} s")
    for c in report.cameras:
        print(f"  {c.name}: rms residual {1e3 * c.rmse:.2f} mm on {c.inliers} points, condition {c.condition:.0f}, "
              f"1-sigma {1e3 * c.sigma_position:.3f} mm / {np.degrees(c.sigma_rotation):.4f} deg; calibrated - true "
              f"{1e3 * c.error_position:.2f} mm / {np.degrees(c.error_rotation):.3f} deg (believed before: "
              f"{1e3 * c.error_before_position:.2f} mm / {np.degrees(c.error_before_rotation):.3f} deg)")
    print(f"extrinsics in {path.resolve()} (use: --set vision.cameras.calibration.mode=file "
          f"--set vision.cameras.calibration.file={path}); figure {fig}")
    return EXIT_OK


def _cmd_bench(args: argparse.Namespace) -> int:
    from hrc_drake.bench import run_bench

    run_bench(quick=args.quick, out=args.out, only=args.only)
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            return _cmd_list()
        if args.command == "show-config":
            return _cmd_show_config(args)
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "compare-activation":
            return _cmd_compare_activation(args)
        if args.command == "bench":
            return _cmd_bench(args)
        if args.command == "calibrate":
            return _cmd_calibrate(args)
        if args.command == "reproduce":
            return _cmd_reproduce(args)
        if args.command == "report":
            return _cmd_report(args)
        if args.command == "sweep":
            return _cmd_sweep(args)
    except KeyboardInterrupt:
        print("hrc-drake: interrupted (Ctrl-C) before the simulation started: nothing written", file=sys.stderr)
        return 130
    except (UsageError, ConfigError, SpecError) as e:
        print(f"hrc-drake: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except CellImportError as e:  # a registered cell that does not import: name it, simulate nothing
        print(f"hrc-drake: error: {e}", file=sys.stderr)
        return EXIT_BROKEN_CELL
    return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
