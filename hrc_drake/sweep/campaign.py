"""`hrc-drake sweep NAME --trials N`: a campaign of randomized trials on Dask.

The trials (hrc_drake/sweep/trial.py run_trial) run on a dask.distributed cluster: a LocalCluster
with one single-threaded worker process per core by default (`--workers K`), or the scheduler at
`--scheduler ADDRESS`, so that the same campaign runs on a cluster unchanged (its workers need
this package installed). Every finished trial is appended to DIR/trials.csv at once, so an
interrupted campaign (Ctrl-C, a dead worker, a lost machine) keeps every finished row and
`--resume` runs only the seeds that have none (with another --trials it extends the campaign, or
ends it at fewer seeds: the summary counts seeds seed .. seed + trials - 1). A trial whose worker dies is retried by Dask on
another worker; a trial that raises, or whose worker dies again, is a row with its error.

Outputs in DIR (shared/spec/outputs.md): trials.csv, summary.json, figures/violations.png,
campaign.json (the campaign's options, which --resume must match) and trials/<seed>/ (the
signals and summary of every trial that violated an invariant or crashed).
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence, TextIO

from hrc_drake.sweep.spec import SpecError, SweepSpec, load_spec

EXIT_INTERRUPTED = 130


@dataclass
class CampaignOptions:
    experiment: str
    trials: int
    seed: int = 0
    duration: float | None = None
    extra_set: tuple[str, ...] = ()
    workers: int | None = None
    scheduler: str | None = None
    out: Path = Path("runs/sweep")
    resume: bool = False
    keep: str = "failed"

    def identity(self) -> dict[str, Any]:
        """What a resumed campaign must share with the one it continues (not --trials: a resumed
        campaign may run more seeds, or stop at fewer)."""
        return {"experiment": self.experiment, "seed": self.seed, "duration": self.duration,
                "set": list(self.extra_set)}


def seeds(opts: CampaignOptions) -> list[int]:
    """Trial seeds: seed, seed + 1, ..., seed + trials - 1."""
    return [opts.seed + i for i in range(opts.trials)]


def columns(spec: SweepSpec) -> list[str]:
    """trials.csv's header: the seed and status, the drawn values, every invariant's worst value
    and pass flag, the times, the error of a crashed trial."""
    cols = ["seed", "status", "passed", "violations", "n_faults", "faults"]
    cols += [f"param:{k}" for k in spec.parameters]
    for name in spec.invariants:
        cols += [name, f"{name}:pass", f"{name}:limit"]
    cols += ["sim_s", "wall_s", "worker", "error", "details", "run_dir"]
    return cols


def validate(opts: CampaignOptions, stream: TextIO | None = None) -> SweepSpec:
    """Every check done before anything runs (SpecError / ConfigError / UsageError, exit 2)."""
    from hrc_drake.experiments.runner import UsageError, get_experiment, resolve_config
    from hrc_drake.sweep.trial import trial_overrides

    get_experiment(opts.experiment)
    if isinstance(opts.trials, bool) or not isinstance(opts.trials, int) or opts.trials < 1:
        raise UsageError(f"--trials: must be an integer >= 1 (got {opts.trials})")
    if opts.workers is not None and opts.workers < 1:
        raise UsageError(f"--workers: must be >= 1 (got {opts.workers})")
    if opts.workers is not None and opts.scheduler:
        raise UsageError("--workers and --scheduler: give one (the scheduler's cluster has its own workers)")
    if opts.duration is not None and not (math.isfinite(opts.duration) and opts.duration > 0):
        raise UsageError(f"--duration: must be > 0 (got {opts.duration})")
    if opts.keep not in ("failed", "all", "none"):
        raise UsageError(f"--keep: failed, all or none (got {opts.keep!r})")
    spec = load_spec(opts.experiment)
    exp = get_experiment(opts.experiment)
    # every trial's configuration is valid before the first one runs
    base = exp.default_config()
    t0 = time.perf_counter()
    for i, s in enumerate(seeds(opts)):
        resolve_config(exp, trial_overrides(spec.draw(s), opts.extra_set), base=base)
        if stream is not None and (time.perf_counter() - t0 > 5.0 and i % 50 == 0):
            stream.write(f"[sweep {opts.experiment}] validating the drawn configurations: {i}/{opts.trials}\n")
    return spec


def _sha256(path: Path) -> str:
    """The sweep file's digest: a trial is its seed given this file (its draws follow its order)."""
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _read_rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        return [r for r in csv.DictReader(f) if r.get("seed")]


def _open_client(opts: CampaignOptions):
    """A dask.distributed Client: to --scheduler, or to a new LocalCluster (closed by the caller)."""
    import dask
    from distributed import Client, LocalCluster

    from hrc_drake.experiments.runner import UsageError

    # non-daemonic workers: a trial may start its own processes (vision.cameras.pipeline = process)
    # one thread per worker process: the workers are the parallelism (besides Dask's own limits for
    # OpenMP and BLAS: Mesa's software renderer of the cameras, and numba)
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {})
    environ.update(LP_NUM_THREADS=1, NUMBA_NUM_THREADS=1)
    dask.config.set({"distributed.worker.daemon": False, "distributed.scheduler.allowed-failures": 1,
                     "distributed.nanny.pre-spawn-environ": environ, "logging.distributed": "error"})
    if opts.scheduler:
        try:
            return Client(opts.scheduler, timeout="5s"), None
        except (OSError, TimeoutError, ValueError) as e:
            raise UsageError(f"--scheduler {opts.scheduler}: cannot reach the scheduler ({type(e).__name__}: {e})") from e
    n = opts.workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=50)
    return Client(cluster), cluster


def _progress(stream: TextIO, name: str, done: int, total: int, crashed: int, failed: int, t0: float,
              workers: int, resumed: int = 0) -> None:
    """A progress bar redrawn in place on a terminal; one line every 5 % into a log file."""
    tty = getattr(stream, "isatty", lambda: False)()
    if not tty and done not in (0, total) and done % max(1, total // 20):
        return
    el = time.perf_counter() - t0
    width = 30
    fill = int(width * done / total) if total else width
    ran = done - resumed                     # trials finished by this process (the rate's)
    rate = el / ran if ran > 0 else float("nan")
    eta = rate * (total - done) if ran > 0 else float("nan")
    stream.write(("\r" if tty else "") + f"[sweep {name}] [{'#' * fill}{'.' * (width - fill)}] {done}/{total} trials, "
                 f"{failed} with violations, {crashed} crashed; {el:6.0f} s"
                 + (f", ETA {eta:5.0f} s" if ran > 0 and done < total else "") + f" ({workers} workers)"
                 + ("  " if tty else "\n"))
    stream.flush()


def run_campaign(opts: CampaignOptions, stream: TextIO = sys.stderr) -> tuple[int, dict[str, Any]]:
    """Runs the campaign; returns (exit code, summary). 0: every trial ran and passed; 1: a
    violation or a crash; 130: interrupted (the finished rows and a summary are written)."""
    from distributed import as_completed

    from hrc_drake.experiments.runner import UsageError
    from hrc_drake.sweep.trial import run_trial

    spec = validate(opts, stream)
    out = Path(opts.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / "figures").mkdir(exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {out}: cannot create the folder ({e.strerror})") from e
    csv_path, meta_path = out / "trials.csv", out / "campaign.json"
    done_rows = []
    if opts.resume:
        if not meta_path.is_file():
            raise UsageError(f"--resume: {out} holds no campaign (no campaign.json)")
        old = json.loads(meta_path.read_text())
        if old.get("identity") != opts.identity():
            raise UsageError(f"--resume: {out} holds another campaign ({old.get('identity')}); "
                             f"give the same NAME, --seed, --duration and --set")
        if old.get("spec_sha256") not in (None, _sha256(spec.path)):
            raise UsageError(f"--resume: {spec.path} changed since the campaign in {out} started: a seed "
                             f"would draw another trial; start a new campaign (another --out)")
        wanted = set(seeds(opts))
        done_rows = [r for r in _read_rows(csv_path) if int(r["seed"]) in wanted]
    elif csv_path.exists():
        raise UsageError(f"--out {out}: already holds trials.csv; --resume continues it, or choose another folder")
    cols = columns(spec)
    done_seeds = {int(r["seed"]) for r in done_rows}
    todo = [s for s in seeds(opts) if s not in done_seeds]
    new_file = not csv_path.exists()
    if not new_file:
        with csv_path.open(newline="") as f:
            header = next(csv.reader(f), [])
        if header != cols:
            raise UsageError(f"--resume: {csv_path} has other columns than {spec.path.name} gives "
                             f"(the sweep file changed): start a new campaign (another --out)")
    client = cluster = None
    if todo:      # an unreachable scheduler is bad input: nothing written
        client, cluster = _open_client(opts)
    meta_path.write_text(json.dumps({"identity": opts.identity(), "spec": str(spec.path),
                                     "spec_sha256": _sha256(spec.path),
                                     "started": time.strftime("%Y-%m-%d %H:%M:%S")}, indent=2))

    fh = csv_path.open("a", newline="")
    writer = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
    if new_file:
        writer.writeheader()
        fh.flush()
    rows = list(done_rows)
    interrupted = None
    t0 = time.perf_counter()
    n_workers = 0
    try:
        if todo:
            n_workers = len(client.scheduler_info().get("workers", {}))
            stream.write(f"[sweep {opts.experiment}] {len(todo)} trials on {n_workers} Dask workers"
                         + (f" (dashboard {client.dashboard_link})" if client.dashboard_link else "")
                         + (f"; {len(done_rows)} already in {csv_path}" if done_rows else "") + "\n")
            futures = {client.submit(run_trial, opts.experiment, s, opts.duration, list(opts.extra_set),
                                     str(out), opts.keep, pure=False, key=f"trial-{opts.experiment}-{s}"): s
                       for s in todo}
            counts = {"done": len(rows), "crashed": sum(r.get("status") == "crashed" for r in rows),
                      "failed": sum(str(r.get("passed")) != "True" for r in rows)}
            _progress(stream, opts.experiment, counts["done"], opts.trials, counts["crashed"], counts["failed"],
                      t0, n_workers, len(done_rows))
            for fut in as_completed(futures):
                s = futures[fut]
                try:
                    row = fut.result()
                except Exception as e:  # noqa: BLE001 - the worker died (KilledWorker) or Dask failed
                    row = {"seed": s, "status": "crashed", "passed": False,
                           "error": f"{type(e).__name__}: {e}".replace("\n", " ")[:2000]}
                writer.writerow(row)
                fh.flush()
                rows.append({k: str(v) for k, v in row.items()})
                counts["done"] += 1
                counts["crashed"] += row.get("status") == "crashed"
                counts["failed"] += not row.get("passed")
                _progress(stream, opts.experiment, counts["done"], opts.trials, counts["crashed"],
                          counts["failed"], t0, n_workers, len(done_rows))
            if getattr(stream, "isatty", lambda: False)():
                stream.write("\n")
    except KeyboardInterrupt:
        interrupted = "interrupted (Ctrl-C)"
        stream.write(f"\n[sweep {opts.experiment}] interrupted: {len(rows)} finished trials kept in {csv_path}; "
                     f"--resume continues\n")
    finally:
        fh.close()
        for c in (client, cluster):
            if c is not None:
                try:
                    c.close()
                except Exception:  # noqa: BLE001 - closing a cluster that is going down anyway
                    pass
    from hrc_drake.sweep.report import summarize, violations_figure

    in_range = set(seeds(opts))            # rows of this campaign's seeds (a shortened resume keeps the others)
    final_rows = [r for r in _read_rows(csv_path) if int(r["seed"]) in in_range]
    summary = summarize(spec, opts, final_rows, time.perf_counter() - t0, n_workers, interrupted)
    previous = 0.0                         # the campaign's earlier processes (a resumed campaign)
    if opts.resume and (out / "summary.json").is_file():
        old_s = json.loads((out / "summary.json").read_text())
        previous = float(old_s.get("wall_seconds_total", old_s.get("wall_seconds", 0.0)) or 0.0)
    summary["wall_seconds_total"] = previous + summary["wall_seconds"]
    fig = violations_figure(spec, final_rows, out / "figures" / "violations.png")
    summary["files"] = {"trials": csv_path.name, "figures": [str(fig.relative_to(out))] if fig else []}
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    if interrupted:
        return EXIT_INTERRUPTED, summary
    ok = summary["crashed"] == 0 and summary["finished"] == opts.trials and not any(summary["violations"].values())
    return (0 if ok else 1), summary


__all__ = ["CampaignOptions", "run_campaign", "SpecError", "columns", "seeds", "EXIT_INTERRUPTED"]
