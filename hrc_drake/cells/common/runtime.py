"""The runtime every cell shares: its diagram, initial state, log groups, Meshcat recording, and
the simulation of a run (shared/spec/outputs.md: the signals, and replay.html for cells with a
scene).

A cell's builder returns a `Cell`; `simulate_cell` runs it for an experiment. Nothing here knows a
particular cell: the initial state is a list of (model instance, q0) of a plant plus callbacks
(e.g. the camera network's first acquisition), the signals are the cell's `SignalRecorder`s.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context, Diagram

from hrc_drake.outputs import SignalRecorder
from hrc_drake.simulation import advance_with_progress
from hrc_drake.systems.release_diagram import release_diagram

if TYPE_CHECKING:
    from hrc_drake.cells.common.live_session import LiveSession


@dataclass
class Cell:
    """A built cell.

    Attributes:
        diagram: the whole diagram.
        recorders: its log groups (collected in this order).
        plant: the simulation plant (None for cells without one, e.g. the DC motor).
        initial_positions: (model instance, q0): set at zero velocity in every new context.
        initializers: called with the root context after the positions are set.
        meshcat: the Meshcat the scene is drawn in (None = no scene / not asked for).
        recording_fps: frames per second of the replay recording.
        systems: the cell's parts by short name (for tests and tools).
        chunk_seconds: progress is reported every chunk_seconds of simulated time
            (0 = ten reports per run).
        events: (t, callback(root_context)): changes of the context the diagram cannot make
            itself (e.g. unlocking a joint, a context parameter), applied when the simulation
            reaches t (the simulator stops there and applies it; the diagram's caches see the
            change, its periodic events keep their schedule: no re-initialization).
    """

    diagram: Diagram
    recorders: list[SignalRecorder]
    plant: MultibodyPlant | None = None
    initial_positions: list[tuple[ModelInstanceIndex, np.ndarray]] = field(default_factory=list)
    initializers: list[Callable[[Context], None]] = field(default_factory=list)
    meshcat: Meshcat | None = None
    recording_fps: float = 30.0
    systems: dict[str, object] = field(default_factory=dict)
    chunk_seconds: float = 0.0
    events: list[tuple[float, Callable[[Context], None]]] = field(default_factory=list)

    def create_context(self) -> Context:
        """A diagram context in the cell's initial state."""
        ctx = self.diagram.CreateDefaultContext()
        self.set_initial_state(ctx)
        return ctx

    def set_initial_state(self, root_context: Context) -> None:
        if self.plant is not None and self.initial_positions:
            pc = self.plant.GetMyMutableContextFromRoot(root_context)
            for instance, q0 in self.initial_positions:
                self.plant.SetPositions(pc, instance, np.asarray(q0, float))
                self.plant.SetVelocities(pc, instance, np.zeros(self.plant.num_velocities(instance)))
        for init in self.initializers:
            init(root_context)

    def collect(self, root_context: Context) -> dict[str, np.ndarray]:
        """Every log group's signals ("group/name" arrays)."""
        out: dict[str, np.ndarray] = {}
        for r in self.recorders:
            out.update(r.collect(root_context))
        return out

    def start_recording(self) -> None:
        if self.meshcat is not None:
            self.meshcat.StartRecording(frames_per_second=self.recording_fps,
                                        set_visualizations_while_recording=False)

    def finish_recording(self) -> str | None:
        """Stops the Meshcat recording and returns the self-contained replay HTML."""
        if self.meshcat is None:
            return None
        self.meshcat.StopRecording()
        self.meshcat.PublishRecording()
        return self.meshcat.StaticHtml()


def meshcat_if_needed(replay: bool, live: bool) -> Meshcat | None:
    """A Meshcat only when a replay or a live view is asked for (never otherwise: it costs)."""
    return Meshcat(MeshcatParams()) if (replay or live) else None


@dataclass
class SimulationOutcome:
    """What `simulate_cell` gives back."""

    signals: dict[str, np.ndarray]
    replay_html: str | None
    duration: float
    wall_seconds: float
    #: why the simulation ended before `duration` (None: it did not): "interrupted (Ctrl-C) at
    #: t = ... s", or "failed at t = ... s: <error>"; the signals are those logged until then
    stopped: str | None = None
    #: True when it was Ctrl-C (the run exits 130)
    interrupted: bool = False

    @property
    def metrics(self) -> dict[str, float]:
        """Wall seconds of the simulation alone and simulated s per wall s."""
        rate = self.duration / self.wall_seconds if self.wall_seconds > 0 else float("inf")
        return {"sim_wall_seconds": self.wall_seconds, "realtime_factor": rate}


def simulate_cell(cell: Cell, duration: float, progress: Callable[[float], None] | None = None,
                  replay: bool = False, realtime_rate: float = 0.0,
                  session: "LiveSession | None" = None, release: bool = False) -> SimulationOutcome:
    """Simulates `cell` for `duration` s from its initial state, reporting progress; records the
    Meshcat replay when `replay` and the cell has a Meshcat. With a `session` (an interactive
    run, hrc_drake/cells/common/live_session.py) the page paces, pauses and may stop the run
    early: the outcome's duration is then the time reached. Ctrl-C (KeyboardInterrupt) or an
    error during the simulation ends it there too, with the signals logged so far and the
    reason in `stopped` (nothing simulated is lost). `release`: the cell is not used afterwards;
    its diagram is freed once the signals and the replay are taken from it
    (hrc_drake/systems/release_diagram.py: pydrake 1.51.1 would keep it forever)."""
    simulator = Simulator(cell.diagram, cell.create_context())
    if realtime_rate > 0:
        simulator.set_target_realtime_rate(realtime_rate)
    simulator.Initialize()
    record = replay and cell.meshcat is not None
    if record:
        cell.start_recording()
    chunks = max(1, int(math.ceil(duration / cell.chunk_seconds))) if cell.chunk_seconds > 0 else 10
    wall0 = time.perf_counter()
    t_done = 0.0

    def advance(span: float) -> bool:
        """Advances by span; False when the page stopped the run."""
        if session is not None:
            t0 = simulator.get_context().get_time()
            return session.run(simulator, t0 + span, progress) >= t0 + span - 1e-9
        advance_with_progress(simulator, span, progress,
                              chunks=max(1, int(math.ceil(chunks * span / duration))))
        return True

    stopped, interrupted = None, False
    try:
        if session is not None:
            session.open()
        going = True
        for t_event, apply in sorted(cell.events, key=lambda e: e[0]):
            if not 0.0 <= t_event < duration:
                continue
            span = t_event - t_done
            if span > 0:
                going = advance(span)
            if not going:
                break
            apply(simulator.get_mutable_context())   # caches follow; the event schedule is unchanged
            t_done = t_event
        if going:
            advance(duration - t_done)
    except KeyboardInterrupt:
        stopped, interrupted = f"interrupted (Ctrl-C) at t = {simulator.get_context().get_time():.3f} s", True
    except Exception as e:  # noqa: BLE001 - reported in the outcome, the signals so far are kept
        stopped = f"failed at t = {simulator.get_context().get_time():.3f} s: {type(e).__name__}: {e}"
    finally:
        if session is not None:
            session.close()
    wall = time.perf_counter() - wall0
    reached = simulator.get_context().get_time()
    html = cell.finish_recording() if record else None
    signals = cell.collect(simulator.get_context())     # copies, not views into the context
    if release:
        del simulator
        release_diagram(cell.diagram)
    return SimulationOutcome(signals, html, float(reached), wall, stopped=stopped, interrupted=interrupted)
