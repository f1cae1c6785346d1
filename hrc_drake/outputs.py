"""Signal logging and the files of the output contract (shared/spec/outputs.md).

`SignalRecorder` attaches one Drake `VectorLogSink` per signal, all of a group at the same period,
and collects them into `GROUP/NAME` arrays; `write_signals` and `write_summary` write
`signals.npz` and `summary.json`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from pydrake.systems.framework import Context, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink, ZeroOrderHold


class SignalRecorder:
    """Logs named vector output ports of one group at a fixed period.

    Row k of every signal belongs to controller tick t_k = k·period and holds the value the tick
    computed or read at t_k. Drake publishes a periodic log at the end of the step that reaches
    t_k, before the discrete updates at t_k run, so a port that outputs a controller's *discrete
    state* shows at t_k the value computed at t_(k−1). Add such ports with `held=True`: their
    samples are moved one row earlier, so that the row of t_k holds the value computed at t_k from
    the measurements at t_k (the last row, not yet computed, is dropped from every signal).

    Every other port (measurements, kinematics, a level's feedthrough output) is sampled by a
    ZeroOrderHold updated at the ticks (Drake's C++ primitive) and logged as held: the sample is
    taken in the tick's own discrete update, from the same context the controller evaluates, so
    the logged value is the one the controller used and the log reads no Python system again
    (without it, the publish before the update would evaluate the kinematics, the levels and
    the solver once more per tick, at the state before the plant's update).

    Args:
        builder: the diagram builder the sinks are added to.
        group: the group name, e.g. "robot" (keys become "robot/q", ...).
        period: logging period in s (the group's controller period).
    """

    def __init__(self, builder: DiagramBuilder, group: str, period: float) -> None:
        self.group = group
        self.period = float(period)
        self._builder = builder
        self._sinks: dict[str, tuple[VectorLogSink, Sequence[int] | None, bool]] = {}

    def add(self, name: str, port: OutputPort, indices: Sequence[int] | None = None,
            held: bool = False) -> None:
        """Logs `port` (or the `indices` of it) as GROUP/name; `held` for discrete-state outputs."""
        if name in self._sinks or name == "time":
            raise ValueError(f"signal {self.group}/{name} added twice")
        if not held:
            zoh = self._builder.AddSystem(ZeroOrderHold(self.period, port.size()))
            zoh.set_name(f"sample_{self.group}_{name}")
            self._builder.Connect(port, zoh.get_input_port())
            port, held = zoh.get_output_port(), True
        sink = LogVectorOutput(port, self._builder, publish_period=self.period)
        sink.set_name(f"log_{self.group}_{name}")
        self._sinks[name] = (sink, None if indices is None else list(indices), held)

    @property
    def names(self) -> list[str]:
        return list(self._sinks)

    def collect(self, root_context: Context) -> dict[str, np.ndarray]:
        """All signals of the group, trimmed to a common length, as float64 arrays."""
        logs = {}
        any_held = any(h for _, _, h in self._sinks.values())
        for name, (sink, idx, held) in self._sinks.items():
            log = sink.FindLog(root_context)
            # copies: log.data() is a view into the simulator's context, which may be freed
            # after the run (hrc_drake/systems/release_diagram.py)
            data = np.array(log.data(), dtype=float)  # (k, N)
            times = np.array(log.sample_times(), dtype=float)
            if idx is not None:
                data = data[idx]
            if held:
                data = data[:, 1:]
            elif any_held:
                data = data[:, :-1]
            logs[name] = (times[: data.shape[1]], data)
        if not logs:
            return {}
        n = min(t.shape[0] for t, _ in logs.values())
        t0 = next(iter(logs.values()))[0][:n]
        out = {f"{self.group}/time": t0}
        for name, (_, data) in logs.items():
            arr = data[:, :n].T
            out[f"{self.group}/{name}"] = arr[:, 0] if arr.shape[1] == 1 else arr
        return out


def write_signals(path: Path, signals: dict[str, np.ndarray]) -> None:
    """Writes signals.npz (compressed), every array float64."""
    np.savez_compressed(path, **{k: np.asarray(v, dtype=float) for k, v in signals.items()})


def read_signals(path: Path) -> dict[str, np.ndarray]:
    """Reads a signals.npz written by `write_signals`."""
    with np.load(path) as data:
        return {k: np.asarray(data[k]) for k in data.files}


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else str(v)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    return x


def write_summary(path: Path, summary: dict[str, Any]) -> None:
    """Writes summary.json (non-finite numbers are written as strings, JSON has none)."""
    path.write_text(json.dumps(_jsonable(summary), indent=2) + "\n")
