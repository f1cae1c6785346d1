"""What an experiment is: a cell config with overrides, a scripted run, checks and figures.

The runner (`hrc_drake/experiments/runner.py`) turns an `Experiment` into the files of the output
contract (shared/spec/outputs.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np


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


@dataclass
class RunResult:
    """What a run gives back to the runner."""

    signals: dict[str, np.ndarray]
    replay_html: str | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


class Experiment:
    """Base class of the named experiments. Subclasses set the class attributes and implement
    `run`, `checks` and `figures`."""

    name: str = ""
    paper: str = ""
    figure: str = ""
    summary: str = ""
    cell: str = ""
    config_type: type = object
    default_duration: float = 1.0
    has_scene: bool = False

    def default_config(self) -> Any:
        """The cell's YAML defaults with this experiment's overrides."""
        from hrc_drake.config import load_config
        from hrc_drake.paths import diagram_config

        return self.configure(load_config(self.config_type, diagram_config(self.cell)))

    def configure(self, cfg: Any) -> Any:
        return cfg

    def run(self, ctx: RunContext) -> RunResult:
        raise NotImplementedError

    def checks(self, signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
        raise NotImplementedError

    def figures(self, signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path) -> list[Path]:
        return []
