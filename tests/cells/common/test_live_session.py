"""LiveSession (an interactive run's pacing and page buttons), with the page's clicks injected
into Drake's Meshcat: stop ends the run early, pause holds the simulation until resumed, an
action's callback gets the context at the time it was pressed, a machine that cannot keep up is
reported in the terminal and on the page."""

import io
import re
import time

import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.cells.common.live_session import PAUSE_BUTTON, STOP_BUTTON, LiveAction, LiveSession
from hrc_drake.systems.operator.page_messages import click


@pytest.fixture
def meshcat():
    mc = Meshcat()
    yield mc
    mc.DeleteAddedControls()


def _sim() -> Simulator:
    sim = Simulator(ConstantVectorSource([1.0]))
    sim.Initialize()
    return sim


def test_stop_ends_the_run_where_it_is(meshcat):
    out = io.StringIO()
    session = LiveSession(meshcat, realtime_rate=10.0, stream=out)
    session.open()
    assert meshcat.web_url() in out.getvalue() and STOP_BUTTON[0] in out.getvalue()
    sim = _sim()
    # the page's clicks arrive on Meshcat's main thread: here from the run's progress callback
    t = session.run(sim, 100.0, progress=lambda t: t >= 2.0 and click(meshcat, STOP_BUTTON[0]),
                    progress_every=1.0)
    assert session.stopped_at == pytest.approx(t) and 2.0 <= t <= 2.1     # stopped, far from 100
    session.close()
    assert STOP_BUTTON[0] not in meshcat.GetButtonNames()


def test_pause_holds_the_simulation_until_resumed(meshcat, monkeypatch):
    import hrc_drake.cells.common.live_session as live

    session = LiveSession(meshcat, realtime_rate=10.0, stream=io.StringIO())
    session.open()
    click(meshcat, PAUSE_BUTTON[0])
    sim = _sim()
    waits = []
    real_sleep = time.sleep

    def sleep(s):                    # while paused: the person clicks resume after ten waits
        waits.append(sim.get_context().get_time())
        if len(waits) == 10:
            click(meshcat, PAUSE_BUTTON[0])
        real_sleep(s)

    monkeypatch.setattr(live.time, "sleep", sleep)
    t = session.run(sim, 1.0)
    assert t == pytest.approx(1.0) and session.pauses == 1
    assert waits == [0.0] * 10                     # the simulation did not advance while paused


def test_an_action_gets_the_context_when_pressed(meshcat):
    seen = []
    session = LiveSession(meshcat, [LiveAction("do it (R)", "KeyR", lambda c: seen.append(c.get_time()))],
                          realtime_rate=20.0, stream=io.StringIO())
    session.open()
    assert "do it (R)" in meshcat.GetButtonNames()
    click(meshcat, "do it (R)")
    session.run(_sim(), 0.5)
    assert seen == [0.0] and session.action_log == [(0.0, "do it (R)")]


class SlowSimulator:
    """A Simulator that needs twice the wall time of what it simulates (a machine at x0.5)."""

    def __init__(self) -> None:
        self.sim = _sim()

    def set_target_realtime_rate(self, rate: float) -> None:
        self.sim.set_target_realtime_rate(rate)

    def get_context(self):
        return self.sim.get_context()

    def get_mutable_context(self):
        return self.sim.get_mutable_context()

    def AdvanceTo(self, t: float) -> None:
        time.sleep(2.0 * (t - self.sim.get_context().get_time()))
        self.sim.AdvanceTo(t)


def test_a_slow_machine_is_reported(meshcat):
    out = io.StringIO()
    session = LiveSession(meshcat, realtime_rate=1.0, rate_window=0.2, step=0.05, stream=out)
    session.open()
    labels = []
    orig = session._set_slow_label
    session._set_slow_label = lambda label: (labels.append(label), orig(label))
    session.run(SlowSimulator(), 0.5)
    # the slow simulator runs at x0.5 at most (its sleep alone); what else it costs lowers it
    rates = [float(r) for r in re.findall(r"cannot keep up: x([0-9.]+)", out.getvalue())]
    assert session.slow_windows >= 1 and rates and all(0.2 <= r <= 0.5 for r in rates), out.getvalue()
    assert any(lbl and "cannot keep up" in lbl for lbl in labels)
    session.close()
    assert not any("cannot keep up" in n for n in meshcat.GetButtonNames())
