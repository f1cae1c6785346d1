"""`hrc-drake reproduce` (`make reproduce`): every registered experiment at full length, in
parallel over the cores, then the reproduction report (hrc_drake/report/reproduction.py).

Each experiment runs as its own `hrc-drake run NAME --out RUNS/NAME` process (a crash or a
failed check of one never stops the others; its output goes to RUNS/NAME/run.log). Progress: a
line when each experiment starts and ends (verdict, checks passed, wall time), and every
`heartbeat` s the experiments still running with their elapsed time.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence, TextIO

from hrc_drake.report.reproduction import build_report


@dataclass
class RunRecord:
    """One experiment's process: name, exit code, wall seconds."""

    name: str
    code: int
    wall: float


def _run_one(name: str, runs_dir: Path, duration: float | None, extra: Sequence[str]) -> RunRecord:
    out = runs_dir / name
    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "hrc_drake.cli", "run", name, "--out", str(out), *extra]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    t0 = time.perf_counter()
    with open(out / "run.log", "w") as log:
        code = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT,
                               env=dict(os.environ, PYTHONUNBUFFERED="1"))
    return RunRecord(name, code, time.perf_counter() - t0)


def _verdict(runs_dir: Path, rec: RunRecord) -> str:
    import json

    f = runs_dir / rec.name / "summary.json"
    if rec.code not in (0, 1) or not f.exists():
        return f"ERROR (exit {rec.code}; see {runs_dir / rec.name / 'run.log'})"
    s = json.loads(f.read_text())
    n = len(s["checks"])
    ok = sum(c["passed"] for c in s["checks"])
    return f"{'PASS' if s['passed'] else 'FAIL'} ({ok}/{n} checks)"


def reproduce(runs_dir: Path, report_dir: Path, names: Sequence[str] | None = None, jobs: int | None = None,
              duration: float | None = None, extra: Sequence[str] = (), heartbeat: float = 60.0,
              stream: TextIO = sys.stderr) -> tuple[list[RunRecord], Path, Path]:
    """Runs the experiments (all registered ones by default) with `jobs` processes (default: one
    per core), then writes the report; returns the records and the report's two files."""
    from hrc_drake.experiments.registry import experiments

    names = list(names) if names else list(experiments())
    jobs = max(1, jobs or os.cpu_count() or 1)
    runs_dir, report_dir = Path(runs_dir), Path(report_dir)
    runs_dir.mkdir(parents=True, exist_ok=True)
    started: dict[str, float] = {}
    lock = threading.Lock()
    done = threading.Event()
    t_all = time.perf_counter()

    def job(name: str) -> RunRecord:
        with lock:
            started[name] = time.perf_counter()
            stream.write(f"[reproduce] start {name}\n")
            stream.flush()
        return _run_one(name, runs_dir, duration, extra)

    def beat() -> None:
        while not done.wait(heartbeat):
            with lock:
                now = time.perf_counter()
                running = ", ".join(f"{n} {now - t:.0f} s" for n, t in started.items())
            stream.write(f"[reproduce] {now - t_all:.0f} s: running {running}\n")
            stream.flush()

    threading.Thread(target=beat, daemon=True).start()
    records: list[RunRecord] = []
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(job, n) for n in names]
        for fut in as_completed(futures):
            rec = fut.result()
            records.append(rec)
            with lock:
                started.pop(rec.name, None)
                stream.write(f"[reproduce] {len(records)}/{len(names)} {rec.name}: {_verdict(runs_dir, rec)} "
                             f"in {rec.wall:.0f} s\n")
                stream.flush()
    done.set()
    page, md = build_report(runs_dir, report_dir)
    stream.write(f"[reproduce] {len(names)} experiments in {time.perf_counter() - t_all:.0f} s on {jobs} "
                 f"processes; report: {page} (and {md.name})\n")
    return records, page, md
