"""Deaths of the vision worker process in a sanding run, from the logged signals only: the summary
metrics and notes of a run whose worker died (killed, crashed) and was restarted or not.

With vision.cameras.pipeline = "process" the cameras' rendering, cloud and ICP (000 §1.3.2, §2.1,
§5.1: the workpiece located "in real-time" by a network of three RGB-D cameras) run in a worker
process; a worker that dies is a fault of the camera pipeline (hrc_drake/perception/
vision_worker.py VisionPipeline): no estimate arrives, the estimate goes stale after
vision.stale_stop_time, Level 1 holds the robot, the worker is restarted (at most
MAX_WORKER_RESTARTS times) and the panel re-acquired by global registration. Signals used: group
"vision" worker_died, worker_exit_code, worker_restarts, registered (one row per camera frame),
group "workpiece" est_valid and group "robot" hold (at T_s).
"""

from __future__ import annotations

import signal
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WorkerDeath:
    """One death of the vision worker process.

    t: camera instant at which it was found dead (s); exit_code: its exit code (negative: killed
    by that signal); restarts_before: restarts earlier in the run; restarted: a new worker was
    started; stale_from: first controller tick at
    which the estimate was unusable because of it (None: it stayed usable); stale_to: first tick
    usable again (None: stale to the end of the run); t_end: last logged tick (s); held:
    fraction of the stale ticks at which the robot held (nan when it was not stale).
    """

    t: float
    exit_code: int
    restarts_before: int
    restarted: bool
    stale_from: float | None
    stale_to: float | None
    t_end: float
    held: float

    @property
    def stale_seconds(self) -> float:
        """How long the estimate was unusable (s; to the end of the run if never again)."""
        if self.stale_from is None:
            return 0.0
        return (self.t_end if self.stale_to is None else self.stale_to) - self.stale_from


def worker_deaths(signals: dict[str, np.ndarray]) -> list[WorkerDeath]:
    """The worker deaths of a run (empty without the worker signals)."""
    if "vision/worker_died" not in signals or "workpiece/est_valid" not in signals:
        return []
    tv = signals["vision/time"]
    died = np.flatnonzero(signals["vision/worker_died"] > 0.5)
    restarts = signals["vision/worker_restarts"]
    registered = signals["vision/registered"] > 0.5
    out = []
    for i in died:
        before = restarts[i - 1] if i > 0 else 0.0
        back = np.flatnonzero(registered[i + 1:])          # the first frame registered again
        t_back = float(tv[i + 1 + back[0]]) if back.size else float("inf")
        a, b = _stale_interval(signals, float(tv[i]), t_back)
        out.append(WorkerDeath(t=float(tv[i]), exit_code=int(signals["vision/worker_exit_code"][i]),
                               restarts_before=int(before), restarted=bool(restarts[i] > before),
                               stale_from=a, stale_to=b, t_end=float(signals["workpiece/time"][-1]), held=_held_fraction(signals, a, b)))
    return out


def _stale_interval(signals: dict[str, np.ndarray], t: float, t_back: float) -> tuple[float | None, float | None]:
    """(first unusable tick, first usable tick after it or None) of the stale estimate that the
    death found at t caused: the stale interval that contains t or begins before the first
    frame registered again (t_back); (None, None) if there is none."""
    tw = signals["workpiece/time"]
    bad = signals["workpiece/est_valid"] < 0.5
    j = int(np.searchsorted(tw, t - 1e-9))
    if j >= len(tw):
        return None, None
    if bad[j]:
        while j > 0 and bad[j - 1]:
            j -= 1
    else:
        later = np.flatnonzero(bad[j:] & (tw[j:] <= t_back))
        if not later.size:
            return None, None
        j += int(later[0])
    good = np.flatnonzero(~bad[j:])
    return float(tw[j]), (float(tw[j + good[0]]) if good.size else None)


def _held_fraction(signals: dict[str, np.ndarray], a: float | None, b: float | None) -> float:
    """Fraction of the robot ticks in [a, b) (b None: to the end) at which the robot held."""
    if a is None or "robot/hold" not in signals:
        return float("nan")
    tr = signals["robot/time"]
    w = (tr >= a) & (tr < (np.inf if b is None else b))
    return float(np.mean(signals["robot/hold"][w] > 0.5)) if w.any() else float("nan")


def worker_metrics(signals: dict[str, np.ndarray]) -> dict[str, float]:
    """vision_worker_restarts, vision_worker_deaths and vision_worker_stale_s (total seconds of
    unusable estimate the deaths caused); empty without the worker signals."""
    if "vision/worker_restarts" not in signals:
        return {}
    deaths = worker_deaths(signals)
    return {"vision_worker_restarts": float(np.max(signals["vision/worker_restarts"], initial=0.0)),
            "vision_worker_deaths": float(len(deaths)),
            "vision_worker_stale_s": float(sum(d.stale_seconds for d in deaths))}


def _code_text(code: int) -> str:
    if code < 0:
        try:
            return f"exit code {code}, {signal.Signals(-code).name}"
        except ValueError:
            pass
    return f"exit code {code}"


def _held_text(held: float) -> str:
    if not np.isfinite(held):
        return ""
    return " and the robot held" if held >= 0.99 else f"; the robot held during {100 * held:.0f} % of it"


def worker_notes(signals: dict[str, np.ndarray]) -> list[str]:
    """One summary note per death of the vision worker process."""
    notes = []
    for d in worker_deaths(signals):
        head = f"the vision worker process died at t = {d.t:.2f} s ({_code_text(d.exit_code)})"
        if d.restarted:
            head += " and was restarted"
        else:
            n = d.restarts_before
            head += (f" and was not restarted (after {n} restart{'' if n == 1 else 's'}, the limit per run, "
                     "hrc_drake/perception/vision_worker.py MAX_WORKER_RESTARTS)")
        if d.stale_from is None:
            notes.append(head + "; the estimate stayed usable")
        elif d.stale_to is None:
            notes.append(f"{head}; the estimate was stale from t = {d.stale_from:.2f} s to the end of the run "
                         f"({d.stale_seconds:.2f} s){_held_text(d.held)}")
        else:
            notes.append(f"{head}; the estimate was stale for {d.stale_seconds:.2f} s (t = {d.stale_from:.2f}-"
                         f"{d.stale_to:.2f} s){_held_text(d.held)}")
    return notes
