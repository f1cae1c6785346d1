"""PoseSourcePorts: what a source of the workpiece pose (the plant's truth, a camera network +
ICP, …) gives the cell that uses it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from pydrake.systems.framework import Context, OutputPort

from hrc_drake.outputs import SignalRecorder


@dataclass
class PoseSourcePorts:
    """The ports of a workpiece-pose source.

    Attributes:
        X_WO: abstract RigidTransform, the workpiece pose the controllers use.
        valid: (1) 1 while the pose is usable.
        fitness: (1) registration fitness (1 = perfect).
        extra: more signals for the cell's "workpiece" log group: name -> (port, indices or None).
        recorders: log groups of the source's own (e.g. at the camera rate).
        initialize: called with the root context once the initial state is set (e.g. a first
            acquisition).
        calibration: what the source found while it was built, for the run's summary (e.g.
            the camera calibration's report, hrc_drake/perception/camera_calibration.py).
        events: (t, callback(root context)) for the cell's Cell.events (e.g. a camera bumped on
            its mount).
    """

    X_WO: OutputPort
    valid: OutputPort
    fitness: OutputPort
    extra: dict[str, tuple[OutputPort, list[int] | None]] = field(default_factory=dict)
    recorders: list[SignalRecorder] = field(default_factory=list)
    initialize: Callable[[Context], None] | None = None
    calibration: Any = None
    events: list[tuple[float, Callable[[Context], None]]] = field(default_factory=list)
