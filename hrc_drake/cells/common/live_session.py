"""LiveSession: an interactive run (`hrc-drake run NAME --meshcat --interactive`) driven from the
Meshcat page: simulated in real time, paused, resumed and stopped from the browser, with the
cell's own actions (relocate the workpiece, ...) as page buttons.

`simulate_cell(..., session=LiveSession(...))` advances the simulator in steps of `step` s of
simulated time, paced at `realtime_rate` by the Simulator's target realtime rate, and between
steps polls the page:
- "pause / resume (P)": the simulation stops advancing until it is pressed again;
- "stop and save the run (X)": the run ends here, and writes its outputs as any run does;
- each LiveAction's button: its callback gets the root context at the current time (changes of
  the context the diagram cannot make itself; e.g. a new relocation move of the stand) and may
  return a line for the terminal (what it did).
Every `rate_window` s of wall time it measures simulated s per wall s; below `slow_ratio` of
the target it says so in the terminal and on the page (a button labelled with the measured rate,
replaced at each window; removed when the machine keeps up again).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Callable, TextIO

from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context

PAUSE_BUTTON = ("pause / resume (P)", "KeyP")
STOP_BUTTON = ("stop and save the run (X)", "KeyX")


@dataclass
class LiveAction:
    """A page button (label, key code) and what pressing it does to the root context (the
    callback may return what it did, for the terminal)."""

    label: str
    key: str
    callback: Callable[[Context], str | None]


class LiveSession:
    """The live run of the module docstring (the page's pause, stop and action buttons)."""

    def __init__(self, meshcat: Meshcat, actions: list[LiveAction] | None = None,
                 realtime_rate: float = 1.0, step: float = 0.05, rate_window: float = 2.0,
                 slow_ratio: float = 0.9, stream: TextIO = sys.stderr,
                 help_lines: list[str] | None = None) -> None:
        if not realtime_rate > 0:
            raise ValueError(f"LiveSession realtime_rate: must be > 0 (got {realtime_rate})")
        self.meshcat, self.actions = meshcat, list(actions or [])
        self.realtime_rate, self.step = float(realtime_rate), float(step)
        self.rate_window, self.slow_ratio, self.stream = float(rate_window), float(slow_ratio), stream
        self.help_lines = list(help_lines or [])
        self._clicks: dict[str, int] = {}
        self._slow_label: str | None = None
        self.stopped_at: float | None = None
        self.pauses = 0
        self.slow_windows = 0
        self.windows = 0
        self.action_log: list[tuple[float, str]] = []

    def _buttons(self) -> list[tuple[str, str]]:
        return [PAUSE_BUTTON, STOP_BUTTON] + [(a.label, a.key) for a in self.actions]

    def open(self) -> None:
        """Adds the buttons and prints the page's address and the key map."""
        for label, key in self._buttons():
            self.meshcat.AddButton(label, key)
            self._clicks[label] = 0
        self.stream.write(f"[interactive] open {self.meshcat.web_url()} ; simulating in real time "
                          f"(x{self.realtime_rate:g}); the page's buttons: "
                          + "; ".join(label for label, _ in self._buttons()) + "\n")
        for line in self.help_lines:
            self.stream.write(f"[interactive] {line}\n")
        self.stream.flush()

    def close(self) -> None:
        for label, _ in self._buttons():
            self.meshcat.DeleteButton(label)
        self._set_slow_label(None)

    def _pressed(self, label: str) -> int:
        n = self.meshcat.GetButtonClicks(label)
        new = n - self._clicks.get(label, 0)
        self._clicks[label] = n
        return new

    def _set_slow_label(self, label: str | None) -> None:
        if self._slow_label is not None:
            self.meshcat.DeleteButton(self._slow_label)
        self._slow_label = label
        if label is not None:
            self.meshcat.AddButton(label)

    def run(self, simulator: Simulator, t_end: float, progress: Callable[[float], None] | None = None,
            progress_every: float = 5.0) -> float:
        """Advances `simulator` to t_end (or until stopped from the page); returns the time reached."""
        simulator.set_target_realtime_rate(self.realtime_rate)
        ctx = simulator.get_mutable_context()
        paused = False
        wall_w, sim_w = time.perf_counter(), ctx.get_time()
        next_progress = ctx.get_time() + progress_every
        while ctx.get_time() < t_end - 1e-9:
            if self._pressed(STOP_BUTTON[0]):
                self.stopped_at = ctx.get_time()
                self.stream.write(f"[interactive] stopped from the page at t = {self.stopped_at:.2f} s\n")
                break
            if self._pressed(PAUSE_BUTTON[0]) % 2 == 1:
                paused = not paused
                self.pauses += int(paused)
                self.stream.write(f"[interactive] {'paused' if paused else 'resumed'} at t = {ctx.get_time():.2f} s\n")
                wall_w, sim_w = time.perf_counter(), ctx.get_time()
            for a in self.actions:
                if self._pressed(a.label):
                    said = a.callback(ctx)
                    self.action_log.append((ctx.get_time(), a.label))
                    self.stream.write(f"[interactive] {a.label} at t = {ctx.get_time():.2f} s"
                                      + (f": {said}" if said else "") + "\n")
            if paused:
                time.sleep(0.05)
                continue
            simulator.AdvanceTo(min(t_end, ctx.get_time() + self.step))
            wall = time.perf_counter() - wall_w
            if wall >= self.rate_window:
                self._report_rate((ctx.get_time() - sim_w) / wall)
                wall_w, sim_w = time.perf_counter(), ctx.get_time()
            if progress is not None and ctx.get_time() >= next_progress:
                progress(ctx.get_time())
                next_progress += progress_every
        return ctx.get_time()

    def _report_rate(self, rate: float) -> None:
        self.windows += 1
        if rate < self.slow_ratio * self.realtime_rate:
            self.slow_windows += 1
            label = f"this machine cannot keep up: x{rate:.2f} of real time"
            if self._slow_label is None:
                self.stream.write(f"[interactive] {label} (target x{self.realtime_rate:g})\n")
                self.stream.flush()
            self._set_slow_label(label)
        elif self._slow_label is not None:
            self.stream.write(f"[interactive] keeping up again: x{rate:.2f} of real time\n")
            self._set_slow_label(None)
