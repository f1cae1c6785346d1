"""MeshcatTeleop (003 §6.1's Xbox controller, live from the browser): key presses and gamepad
messages, injected into Drake's Meshcat as the page would send them, move the references."""

import math

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from hrc_drake.systems.operator.meshcat_teleop import KEYS, MeshcatTeleop, mapping_text
from hrc_drake.systems.operator.page_messages import click, gamepad


P0 = np.array([0.6, 0.0, 0.6, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat()


def _run(system, seconds):
    sim = Simulator(system)
    sim.AdvanceTo(seconds)
    ctx = sim.get_context()
    return system.GetOutputPort("wr_p_ref").Eval(ctx), system.GetOutputPort("str_p_ref").Eval(ctx)


def test_key_presses_step_the_references(meshcat):
    meshcat.DeleteAddedControls()
    teleop = MeshcatTeleop(meshcat, "keys", P0, key_step=0.005, key_step_angle=math.radians(1.0))
    assert set(meshcat.GetButtonNames()) == {label for label, _, _, _ in KEYS}
    for label, times in (("WR +x (W)", 3), ("WR yaw - (L)", 2), ("STR -y (ArrowRight)", 4)):
        click(meshcat, label, times)
    wr, st = _run(teleop, 0.05)
    assert wr == pytest.approx(P0 + [0.015, 0, 0, 0, 0, -math.radians(2.0)])
    assert st == pytest.approx([0.0, -0.02])
    assert "WR +x (W)" in mapping_text("keys")


def test_gamepad_sticks_set_velocities(meshcat):
    meshcat.DeleteAddedControls()
    teleop = MeshcatTeleop(meshcat, "gamepad", P0, period=0.02, wr_speed=0.05, str_speed=0.05)
    assert meshcat.GetButtonNames()          # the mapping is listed on the page
    gamepad(meshcat, axes=[0.0, -1.0, 0.5, 0.05], button_values=[0.0] * 5 + [1.0] + [0.0] * 10)
    wr, st = _run(teleop, 1.0)                 # 50 updates of 20 ms
    assert wr[0] == pytest.approx(0.6 + 0.05 * 1.02, rel=0.03)   # left stick up: WR +x
    assert wr[2] == pytest.approx(0.6 + 0.05 * 1.02, rel=0.03)   # RB: WR up
    assert st[1] == pytest.approx(-0.5 * 0.05 * 1.02, rel=0.03)  # right stick x: STR -y
    assert st[0] == 0.0                                          # inside the dead zone


def test_bad_mode_is_refused(meshcat):
    with pytest.raises(ValueError, match="teleop mode"):
        MeshcatTeleop(meshcat, "mouse", P0)
