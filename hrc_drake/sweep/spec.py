"""A campaign's declaration: sweeps/<experiment>.yaml, read into a SweepSpec, and its draws.

The file names the experiment, the trial length, the overrides every trial gets, the parameters
drawn per trial (a configuration key, `--set` syntax, and its distribution), the faults injected
(a fault kind of the experiment's cell, hrc_drake/sweep/faults.py, with its probability and the
ranges of its window), the invariants monitored (hrc_drake/sweep/invariants.py) and the two
parameters of the violations figure:

    experiment: sanding-campaign
    duration: 8.0                      # s per trial
    set: [vision.cameras.pipeline=inline]
    parameters:
      scenario.push_force: {uniform: [5.0, 40.0]}       # N
      guidance_sensor.noise_std: {uniform: [0.0, 0.3]}  # a list key: every element drawn
      scenario.face: {choice: [top, side, front, down]}
    faults:
      guidance_nan: {probability: 0.15, start: [1.0, 4.0], length: [0.3, 2.0]}
    invariants: [outside_region, commands_finite, fault_detected]
    figure: [scenario.push_force, scenario.hand_speed]

Distributions: uniform [lo, hi] (lo < hi), loguniform [lo, hi] (0 < lo < hi), integer [lo, hi]
(lo <= hi, both ends included), choice [v, ...] (at least one value). A list key draws every
element from [lo, hi], or element i from [lo_i, hi_i] with [[lo_0, lo_1, ...], [hi_0, hi_1, ...]]. Every name is checked when
the file is read (SpecError names the key), and every drawn configuration is validated by the
experiment's own configuration before anything runs.

A trial is its seed: draw(seed) uses numpy's default_rng(seed) only, so `hrc-drake run NAME
--trial SEED` re-draws the same configuration.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from hrc_drake.paths import REPO_DIR

SWEEPS_DIR = REPO_DIR / "sweeps"
DISTRIBUTIONS = ("uniform", "loguniform", "integer", "choice")
_TOP_KEYS = ("experiment", "duration", "set", "parameters", "faults", "invariants", "figure", "description")
_FAULT_KEYS = ("probability", "start", "length")


class SpecError(ValueError):
    """An invalid sweep file or campaign option; the message names the key."""


@dataclass(frozen=True)
class Distribution:
    """One drawn value: `kind` in DISTRIBUTIONS with its `args` (bounds or values)."""

    kind: str
    args: tuple
    #: args holds one (low, high) pair per element of a list key
    per_element: bool = False

    def draw(self, rng: np.random.Generator, size: int | None) -> Any:
        """A value, or a list of `size` values drawn independently (size None = a scalar)."""
        if self.per_element:
            return [Distribution(self.kind, pair).draw(rng, None) for pair in self.args]
        n = 1 if size is None else size
        if self.kind == "uniform":
            v = rng.uniform(self.args[0], self.args[1], n)
        elif self.kind == "loguniform":
            v = np.exp(rng.uniform(math.log(self.args[0]), math.log(self.args[1]), n))
        elif self.kind == "integer":
            v = rng.integers(self.args[0], self.args[1], n, endpoint=True)
        else:
            idx = rng.integers(0, len(self.args), n)
            vals = [self.args[i] for i in idx]
            return vals[0] if size is None else vals
        vals = [int(x) for x in v] if self.kind == "integer" else [float(x) for x in v]
        return vals[0] if size is None else vals


@dataclass(frozen=True)
class FaultDraw:
    """A fault kind injected with `probability` in a window [start, start + length) (s)."""

    kind: str
    probability: float
    start: tuple[float, float]
    length: tuple[float, float]


@dataclass
class SweepSpec:
    """A campaign's declaration (module docstring)."""

    experiment: str
    duration: float
    path: Path
    set: list[str] = field(default_factory=list)
    parameters: dict[str, Distribution] = field(default_factory=dict)
    faults: list[FaultDraw] = field(default_factory=list)
    invariants: list[str] = field(default_factory=list)
    figure: tuple[str, str] | None = None
    description: str = ""

    def draw(self, seed: int) -> "TrialDraw":
        """The configuration of trial `seed`: parameters in file order, then the faults."""
        from hrc_drake.sweep.faults import admit, fault_overrides

        rng = np.random.default_rng(int(seed))
        values: dict[str, Any] = {}
        for key, dist in self.parameters.items():
            values[key] = dist.draw(rng, self._sizes.get(key))
        faults: list[dict[str, Any]] = []
        for f in self.faults:
            hit = rng.uniform() < f.probability
            t0 = float(rng.uniform(*f.start))
            length = float(rng.uniform(*f.length))
            extra = float(rng.uniform())          # drawn always: one fault's draw never shifts another's
            if hit:
                faults.append({"kind": f.kind, "t_start": round(t0, 4), "t_end": round(t0 + length, 4),
                               "choice": extra})
        faults = admit(self.cell, faults)
        overrides = [f"{k}={json.dumps(v)}" for k, v in values.items()]
        overrides += fault_overrides(self.cell, faults)
        return TrialDraw(seed=int(seed), values=values, faults=faults, overrides=overrides + list(self.set))

    # list keys: how many elements each draws (set by load_spec from the default configuration)
    _sizes: dict[str, int] = field(default_factory=dict)
    cell: str = ""


@dataclass
class TrialDraw:
    """What one trial runs: the drawn values, the injected faults and the `--set` overrides."""

    seed: int
    values: dict[str, Any]
    faults: list[dict[str, Any]]
    overrides: list[str]


def spec_path(experiment: str) -> Path:
    return SWEEPS_DIR / f"{experiment}.yaml"


def sweepable() -> list[str]:
    """The experiments that have a sweep file."""
    return sorted(p.stem for p in SWEEPS_DIR.glob("*.yaml"))


def _pair(key: str, v: Any, positive: bool = False, integer: bool = False, strict: bool = True) -> tuple:
    if not (isinstance(v, (list, tuple)) and len(v) == 2):
        raise SpecError(f"{key}: expected [low, high] (got {v!r})")
    try:
        lo, hi = (int(x) if integer else float(x) for x in v)
    except (TypeError, ValueError):
        raise SpecError(f"{key}: expected two numbers (got {v!r})") from None
    if integer and any(isinstance(x, float) and not float(x).is_integer() for x in v):
        raise SpecError(f"{key}: expected two integers (got {v!r})")
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise SpecError(f"{key}: bounds must be finite (got {v!r})")
    if (strict and not lo < hi) or (not strict and not lo <= hi):
        raise SpecError(f"{key}: empty range [{lo}, {hi}] (need low {'<' if strict else '<='} high)")
    if positive and not lo > 0:
        raise SpecError(f"{key}: loguniform needs low > 0 (got {lo})")
    return lo, hi


def parse_distribution(key: str, d: Any) -> Distribution:
    """{kind: args} -> Distribution; SpecError naming `key` for anything else."""
    if not (isinstance(d, dict) and len(d) == 1):
        raise SpecError(f"parameters.{key}: expected one distribution, e.g. {{uniform: [0.5, 2.0]}} "
                        f"(kinds: {', '.join(DISTRIBUTIONS)}; got {d!r})")
    (kind, args), = d.items()
    where = f"parameters.{key}.{kind}"
    if kind not in DISTRIBUTIONS:
        raise SpecError(f"parameters.{key}: unknown distribution {kind!r}; valid: {', '.join(DISTRIBUTIONS)}")
    if kind == "choice":
        if not (isinstance(args, list) and args):
            raise SpecError(f"{where}: expected a non-empty list of values (got {args!r})")
        return Distribution(kind, tuple(args))
    if (isinstance(args, list) and len(args) == 2 and all(isinstance(a, list) for a in args)):
        # per-element bounds of a list key: [[low_0, low_1, ...], [high_0, high_1, ...]]
        lows, highs = args
        if len(lows) != len(highs) or not lows:
            raise SpecError(f"{where}: per-element bounds need two lists of the same length (got {args!r})")
        pairs = tuple(_pair(f"{where}[{i}]", [lo, hi], positive=kind == "loguniform", integer=kind == "integer",
                            strict=kind != "integer") for i, (lo, hi) in enumerate(zip(lows, highs)))
        return Distribution(kind, pairs, per_element=True)
    return Distribution(kind, _pair(where, args, positive=kind == "loguniform", integer=kind == "integer",
                                    strict=kind != "integer"))


def load_spec(experiment: str, path: Path | None = None) -> SweepSpec:
    """Reads and checks the sweep file of `experiment` (SpecError naming the key)."""
    from hrc_drake.config import ConfigError, _check_key_path
    from hrc_drake.experiments.runner import get_experiment
    from hrc_drake.sweep.faults import fault_kinds
    from hrc_drake.sweep.invariants import MONITORS

    path = Path(path) if path is not None else spec_path(experiment)
    if not path.is_file():
        raise SpecError(f"{experiment!r} has no sweep file ({path}); experiments with one: "
                        + (", ".join(sweepable()) or "none"))
    try:
        raw = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise SpecError(f"{path.name}: not valid YAML: {e}") from e
    if not isinstance(raw, dict):
        raise SpecError(f"{path.name}: expected a mapping")
    for k in raw:
        if k not in _TOP_KEYS:
            raise SpecError(f"{path.name}: unknown key {k!r}; valid keys: {', '.join(_TOP_KEYS)}")
    if raw.get("experiment") != experiment:
        raise SpecError(f"{path.name}: experiment: must be {experiment!r} (got {raw.get('experiment')!r})")
    exp = get_experiment(experiment)
    cfg = exp.default_config()
    dur = raw.get("duration")
    if not (isinstance(dur, (int, float)) and math.isfinite(dur) and dur > 0):
        raise SpecError(f"{path.name}: duration: must be > 0 s (got {dur!r})")
    sets = raw.get("set", []) or []
    if not (isinstance(sets, list) and all(isinstance(s, str) and "=" in s for s in sets)):
        raise SpecError(f"{path.name}: set: expected a list of dotted.key=value")
    params: dict[str, Distribution] = {}
    sizes: dict[str, int] = {}
    for key, d in (raw.get("parameters") or {}).items():
        try:
            _check_key_path(cfg, key)
        except ConfigError as e:
            raise SpecError(f"parameters.{e}") from None
        params[key] = parse_distribution(key, d)
        current = _value_at(cfg, key)
        if isinstance(current, list):
            if not current or not all(isinstance(x, (int, float)) for x in current):
                raise SpecError(f"parameters.{key}: a list key must hold numbers to be drawn (holds {current!r})")
            sizes[key] = len(current)
        if params[key].per_element and len(params[key].args) != (len(current) if isinstance(current, list) else -1):
            raise SpecError(f"parameters.{key}: per-element bounds for {len(params[key].args)} elements, but the key "
                            f"holds {len(current) if isinstance(current, list) else 'a scalar'}")
    kinds = fault_kinds(exp.cell)
    faults: list[FaultDraw] = []
    for kind, f in (raw.get("faults") or {}).items():
        if kind not in kinds:
            raise SpecError(f"faults.{kind}: unknown fault kind for cell {exp.cell}; valid: "
                            + (", ".join(kinds) or "none"))
        if not isinstance(f, dict) or set(f) != set(_FAULT_KEYS):
            raise SpecError(f"faults.{kind}: expected keys {', '.join(_FAULT_KEYS)} (got {f!r})")
        p = f["probability"]
        if not (isinstance(p, (int, float)) and 0.0 <= p <= 1.0):
            raise SpecError(f"faults.{kind}.probability: must be in [0, 1] (got {p!r})")
        start = _pair(f"faults.{kind}.start", f["start"], strict=False)
        length = _pair(f"faults.{kind}.length", f["length"], strict=False)
        if start[0] < 0 or length[0] <= 0:
            raise SpecError(f"faults.{kind}: start must be >= 0 and length > 0")
        if start[1] + length[1] >= dur:
            raise SpecError(f"faults.{kind}: the latest window ends at {start[1] + length[1]} s, not "
                            f"before the trial's end ({dur} s): its recovery could not be monitored")
        faults.append(FaultDraw(kind, float(p), start, length))
    invariants = raw.get("invariants") or []
    if not isinstance(invariants, list) or not invariants:
        raise SpecError(f"{path.name}: invariants: at least one (monitors: {', '.join(MONITORS)}, "
                        f"or check:<name> for one of the experiment's checks)")
    for name in invariants:
        if not (isinstance(name, str) and (name in MONITORS or (name.startswith("check:") and len(name) > 6))):
            raise SpecError(f"invariants: unknown invariant {name!r}; monitors: {', '.join(MONITORS)}, "
                            f"or check:<name> for one of the experiment's checks")
    figure = raw.get("figure")
    if figure is not None:
        if not (isinstance(figure, list) and len(figure) == 2 and all(k in params for k in figure)):
            raise SpecError(f"figure: two of the drawn parameters (got {figure!r})")
        for k in figure:
            if k in sizes or params[k].kind == "choice":
                raise SpecError(f"figure: {k} must be a scalar numeric parameter")
        figure = (figure[0], figure[1])
    return SweepSpec(experiment=experiment, duration=float(dur), path=path, set=list(sets), parameters=params,
                     faults=faults, invariants=list(invariants), figure=figure,
                     description=str(raw.get("description", "")), _sizes=sizes, cell=exp.cell)


def _value_at(cfg: Any, dotted: str) -> Any:
    obj = cfg
    for k in dotted.split("."):
        obj = getattr(obj, k)
    return obj
