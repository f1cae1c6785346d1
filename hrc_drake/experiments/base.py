"""What an experiment is: a cell config with overrides, a scripted run, checks and figures.

An experiment builds its cell (`build`, a `hrc_drake.cells.common.runtime.Cell`); `run` simulates
it with progress and derives the metrics and notes. Its checks and figures are functions listed
in the class (CHECKS, FIGURES), each called as f(signals, cfg, **check_kwargs()) /
f(signals, cfg, fig_dir, **figure_kwargs()). The runner (`hrc_drake/experiments/runner.py`)
turns an `Experiment` into the files of the output contract (shared/spec/outputs.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from hrc_drake.cells.common.runtime import Cell, simulate_cell


@dataclass
class Check:
    """One claim of a paper asserted on the logged signals.

    Attributes:
        name: short identifier, e.g. "error_within_band".
        value: the measured value.
        limit: the bound it is compared with, as text (e.g. "<= 0.0205 rad/s").
        passed: whether the claim holds.
        description: what the check asserts, in words.
    """

    name: str
    value: float
    limit: str
    passed: bool
    description: str = ""


@dataclass
class RunContext:
    """What a run gets from the runner."""

    config: Any
    duration: float
    seed: int
    out_dir: Path
    replay: bool = True
    progress: Callable[[float], None] = lambda t: None
    # `hrc-drake run --meshcat`: serve a live Meshcat (the run prints its URL) and simulate at
    # `realtime_rate` so a person can watch; cells without a scene ignore it.
    live_meshcat: bool = False
    realtime_rate: float = 0.0
    # `hrc-drake run --meshcat --teleop MODE`: the operator's references come live from the page
    # (experiments listing MODE in Experiment.teleop_modes)
    teleop: str | None = None
    # `hrc-drake run NAME --meshcat --interactive`: the operator is the person at the page
    # (Experiment.interactive; paced in real time, paused and stopped from the page:
    # hrc_drake/cells/common/live_session.py)
    interactive: bool = False


@dataclass
class RunResult:
    """What a run gives back to the runner."""

    signals: dict[str, np.ndarray]
    replay_html: str | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    #: the simulated time reached, when it differs from the run's duration (an interactive run
    #: stopped from the page, a run interrupted or failed); None = the whole duration
    simulated_seconds: float | None = None
    #: why the run ended early (Ctrl-C or an error; SimulationOutcome.stopped), None if it did not
    stopped: str | None = None
    interrupted: bool = False


CheckFunction = Callable[..., list[Check]]
FigureFunction = Callable[..., list[Path]]


def _guarded(f: CheckFunction, signals: dict[str, np.ndarray], cfg: Any, **kw: Any) -> list[Check]:
    """f's checks; a check function that raises (e.g. a run too short for what it looks at) is
    one failed check naming it and the error, so the run still writes its outputs."""
    try:
        return f(signals, cfg, **kw)
    except Exception as e:  # noqa: BLE001 - reported as a failed check, never swallowed silently
        name = getattr(f, "__name__", "check")
        name = "check" if name == "<lambda>" else name
        return [Check(f"{name}_error", float("nan"), "runs without error", False,
                      f"the check function {name} raised {type(e).__name__}: {e}")]


class Experiment:
    """Base class of the named experiments. Subclasses set the class attributes, `build` the cell
    and list their CHECKS and FIGURES; `derive_signals`, `metrics` and `notes` add what the
    experiment computes after the run."""

    name: str = ""
    paper: str = ""
    figure: str = ""
    summary: str = ""
    cell: str = ""
    config_type: type = object
    default_duration: float = 1.0
    has_scene: bool = False
    #: live teleoperation modes the experiment takes (`--teleop`)
    teleop_modes: tuple[str, ...] = ()
    #: the checks: functions (signals, cfg, **check_kwargs()) -> list[Check]
    CHECKS: tuple[CheckFunction, ...] = ()
    #: the figures: functions (signals, cfg, fig_dir, **figure_kwargs()) -> list[Path]
    FIGURES: tuple[FigureFunction, ...] = ()
    #: whether a person can guide it from the page (`--interactive`)
    interactive: bool = False
    #: an interactive run's length unless --duration is given (s; the page's stop button ends it)
    interactive_duration: float = 600.0
    #: the checks that hold whatever the operator does (interactive runs): functions
    #: (signals, cfg) -> list[Check], as CHECKS
    FREE_CHECKS: tuple[CheckFunction, ...] = ()
    #: the figures of an interactive run: functions (signals, cfg, fig_dir) -> list[Path]
    FREE_FIGURES: tuple[FigureFunction, ...] = ()

    def default_config(self) -> Any:
        """The cell's YAML defaults with this experiment's overrides."""
        from hrc_drake.config import load_config
        from hrc_drake.paths import diagram_config

        return self.configure(load_config(self.config_type, diagram_config(self.cell)))

    def configure(self, cfg: Any) -> Any:
        return cfg

    def derive(self, cfg: Any, overridden: Callable[[str], bool]) -> Any:
        """The values `configure` derives from others, derived again after the --set overrides,
        so that they follow them (e.g. a start pose from a moved workpiece), except those the
        user set (overridden(key) is True for a key given, or inside a section given, to --set)."""
        return cfg

    def duration_for(self, cfg: Any) -> float:
        """The run's length without --duration: default_duration, or (experiments whose script
        follows the configuration) computed from cfg."""
        return self.default_duration

    def build(self, ctx: RunContext) -> Cell:
        """The cell of this run (ctx.config, ctx.seed; a Meshcat when ctx.replay or live)."""
        raise NotImplementedError

    def run(self, ctx: RunContext) -> RunResult:
        """Builds the cell, simulates ctx.duration with progress, then derives signals, metrics
        and notes."""
        cell = self.build(ctx)
        if ctx.interactive:
            return self.run_interactive(cell, ctx)
        sim = simulate_cell(cell, ctx.duration, ctx.progress, replay=ctx.replay,
                            realtime_rate=ctx.realtime_rate, release=True)
        return self.result_of(sim, ctx)

    def result_of(self, sim, ctx: RunContext) -> RunResult:
        """The RunResult of a simulation: derived signals, metrics and notes. A simulation that
        ended early (sim.stopped) keeps what it logged; what cannot be derived from it is a note."""
        signals = sim.signals
        metrics = dict(sim.metrics)
        notes: list[str] = []
        try:
            self.derive_signals(signals, ctx.config)
            metrics.update(self.metrics(signals, ctx.config))
            notes = self.notes(signals, metrics, ctx.config)
        except Exception as e:  # noqa: BLE001 - only a run that ended early may lack what they need
            if sim.stopped is None:
                raise
            notes = [f"metrics not derived from the shortened run: {type(e).__name__}: {e}"]
        if sim.stopped is not None:
            notes.insert(0, f"the run ended early: {sim.stopped}")
        return RunResult(signals=signals, replay_html=sim.replay_html, metrics=metrics, notes=notes,
                         simulated_seconds=sim.duration if sim.stopped else None, stopped=sim.stopped,
                         interrupted=sim.interrupted)

    def run_interactive(self, cell: Cell, ctx: RunContext) -> RunResult:
        """The run of a person at the page (ctx.interactive): a LiveSession with the experiment's
        live actions; the scripted experiment's metrics and notes do not apply, the session's do."""
        from hrc_drake.cells.common.live_session import LiveSession

        if cell.meshcat is None:
            raise RuntimeError(f"{self.name}: an interactive run needs the cell's Meshcat")
        session = LiveSession(cell.meshcat, self.live_actions(cell, ctx),
                              realtime_rate=ctx.realtime_rate if ctx.realtime_rate > 0 else 1.0,
                              help_lines=self.live_help(cell, ctx))
        sim = simulate_cell(cell, ctx.duration, ctx.progress, replay=ctx.replay, session=session, release=True)
        signals = sim.signals
        self.derive_signals(signals, ctx.config)
        metrics = dict(sim.metrics)
        metrics.update(pauses=float(session.pauses),
                       slow_fraction=(session.slow_windows / session.windows if session.windows else 0.0))
        notes = [f"interactive run: a person guided it from the Meshcat page for {sim.duration:.1f} s"
                 + (" (stopped from the page)" if session.stopped_at is not None else "")
                 + "; the checks are those that hold whatever the operator does (FREE_CHECKS)"]
        if session.slow_windows:
            notes.append(f"the machine ran below {session.slow_ratio:g} x real time in "
                         f"{session.slow_windows} of {session.windows} {session.rate_window:g}-s windows")
        notes += [f"t = {t:.2f} s: {label}" for t, label in session.action_log]
        if sim.stopped is not None:
            notes.insert(0, f"the run ended early: {sim.stopped}")
        return RunResult(signals=signals, replay_html=sim.replay_html, metrics=metrics, notes=notes,
                         simulated_seconds=sim.duration, stopped=sim.stopped, interrupted=sim.interrupted)

    def live_actions(self, cell: Cell, ctx: RunContext) -> list:
        """The page buttons of an interactive run besides pause and stop (LiveAction list)."""
        return []

    def live_help(self, cell: Cell, ctx: RunContext) -> list[str]:
        """Lines printed when an interactive run starts (the key map)."""
        return []

    def free_checks(self, signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
        return [c for f in self.FREE_CHECKS for c in _guarded(f, signals, cfg)]

    def free_figures(self, signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path) -> list[Path]:
        return [p for f in self.FREE_FIGURES for p in f(signals, cfg, Path(fig_dir))]

    def derive_signals(self, signals: dict[str, np.ndarray], cfg: Any) -> None:
        """Adds signals computed after the run (none by default)."""

    def metrics(self, signals: dict[str, np.ndarray], cfg: Any) -> dict[str, float]:
        return {}

    def notes(self, signals: dict[str, np.ndarray], metrics: dict[str, float], cfg: Any) -> list[str]:
        return []

    def check_kwargs(self) -> dict[str, Any]:
        return {}

    def calibrate_cameras(self, cfg: Any, log: Callable[[str], None]) -> Any:
        """The camera calibration of this experiment's cell with `cfg` (`hrc-drake calibrate`):
        a report with .as_dict() and the file writer's input, or None when the cell has no
        camera network."""
        return None

    def figure_kwargs(self) -> dict[str, Any]:
        return self.check_kwargs()

    def checks(self, signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
        kw = self.check_kwargs()
        return [c for f in self.CHECKS for c in _guarded(f, signals, cfg, **kw)]

    def figures(self, signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path) -> list[Path]:
        kw = self.figure_kwargs()
        return [p for f in self.FIGURES for p in f(signals, cfg, Path(fig_dir), **kw)]
