"""release_diagram (hrc_drake/systems/release_diagram.py): a finished diagram with Python
systems is freed, which pydrake 1.51.1 never does by itself (the control case of each test)."""

from __future__ import annotations

import gc
import io
import weakref

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.systems.release_diagram import release_diagram


class Payload:
    """What a system holds (a mesh, a grid): weakly referenceable, to see it freed."""

    def __init__(self) -> None:
        self.data = np.zeros(1000)


class Holder(LeafSystem):
    """A system as this package writes them: a bound-method port, a lambda over self, a
    periodic update, an input port, and a payload."""

    def __init__(self) -> None:
        super().__init__()
        self.payload = Payload()
        self.u = self.DeclareVectorInputPort("u", 1)
        self.DeclareVectorOutputPort("y", 1, self._calc)
        self.DeclareVectorOutputPort("z", 1, lambda c, o: o.SetAtIndex(0, float(self.payload.data[0])))
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(0.01, 0.0, self._update)

    def _calc(self, context, output) -> None:
        output.SetAtIndex(0, self.u.Eval(context)[0])

    def _update(self, context, state) -> None:
        state.get_mutable_vector().SetAtIndex(0, self.u.Eval(context)[0])


def _run_one(release: bool) -> weakref.ref:
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([2.0]))
    inner = DiagramBuilder()                     # a sub-diagram, as the camera network is
    holder = inner.AddSystem(Holder())
    inner.ExportInput(holder.get_input_port(0), "u")
    inner.ExportOutput(holder.GetOutputPort("y"), "y")
    sub = builder.AddSystem(inner.Build())
    builder.Connect(src.get_output_port(), sub.get_input_port(0))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.05)
    assert sub.get_output_port(0).Eval(sub.GetMyContextFromRoot(simulator.get_context()))[0] == 2.0
    ref = weakref.ref(holder.payload)
    del simulator
    if release:
        assert release_diagram(diagram) == 1     # the one Python system
    return ref


def _diagrams_alive() -> int:
    gc.collect()
    return sum(isinstance(o, Diagram) for o in gc.get_objects())


@pytest.mark.parametrize("release", [False, True], ids=["pydrake alone", "released"])
def test_a_released_diagram_and_what_its_systems_hold_are_freed(release):
    before = _diagrams_alive()
    refs = [_run_one(release) for _ in range(3)]
    gc.collect()
    alive_payloads = sum(r() is not None for r in refs)
    alive_diagrams = _diagrams_alive() - before
    if release:
        assert alive_payloads == 0 and alive_diagrams == 0
    else:   # what release_diagram is for: pydrake keeps every one of them
        assert alive_payloads == 3 and alive_diagrams == 6     # each run's diagram and sub-diagram


def test_logged_signals_do_not_point_into_the_simulator():
    """SignalRecorder.collect copies the logs: the signals outlive a released diagram."""
    from hrc_drake.outputs import SignalRecorder

    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([1.0, 2.0]))
    group = SignalRecorder(builder, "g", period=0.01)
    group.add("x", src.get_output_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.1)
    signals = group.collect(simulator.get_context())
    del simulator
    release_diagram(diagram)
    del diagram
    gc.collect()
    for key, value in signals.items():
        root = value
        while isinstance(root.base, np.ndarray):
            root = root.base
        assert root.base is None, (key, type(root.base))      # numpy owns it, not a VectorLog
        assert np.all(np.isfinite(value))
    assert np.allclose(signals["g/x"], [1.0, 2.0])


@pytest.mark.parametrize("name", ["dc-motor-smc", "guided-chattering"])
def test_a_finished_experiment_leaves_no_diagram_behind(tmp_path, name):
    """Experiment.run (and the chattering variants' own loop) release their cells: a campaign
    worker running trial after trial does not keep them (hrc_drake/sweep)."""
    from hrc_drake.experiments.runner import run_experiment

    before = _diagrams_alive()
    for i in range(2):
        out = run_experiment(name, tmp_path / str(i), duration=0.1, figures=False, replay=False,
                             stream=io.StringIO())
        assert out.signals and all(np.all(np.isfinite(v)) for v in out.signals.values())
    assert _diagrams_alive() <= before        # none of the runs' diagrams (2 x 1, or 2 x 5 variants)
