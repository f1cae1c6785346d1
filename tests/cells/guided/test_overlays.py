"""GuidedOverlays: the treatment-force arrow is green within Level 1's band of F_z,ref and orange
outside, hidden without contact; the guidance sphere is green while Level 2 is active; the hand's
arrow shows while a hand pushes; non-finite inputs hide what they draw."""

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.cells.guided.overlays import GuidedOverlays


def _visible(mc: Meshcat, path: str) -> bool:
    packed = mc._GetPackedProperty(path, "visible")
    assert packed, f"no visibility set on {path}"
    return packed.endswith(b"\xc3")


def _publish(mc: Meshcat, F_z: float, active2: float, hand_N: float, tool=(0.5, 0.0, 0.1)) -> None:
    b = DiagramBuilder()
    ov = b.AddSystem(GuidedOverlays(mc, F_z_ref=-10.0, band=2.0))
    for port, v in (("tool_p_W", tool), ("tool_z_W", (0, 0, -1)), ("F_t", (0, 0, F_z, 0, 0, 0)),
                    ("active2", (active2,)), ("grip_p_W", (0.5, 0.0, 0.2)), ("F_hand_W", (hand_N, 0, 0, 0, 0, 0))):
        src = b.AddSystem(ConstantVectorSource(np.asarray(v, float)))
        b.Connect(src.get_output_port(), ov.GetInputPort(port))
    d = b.Build()
    d.ForcedPublish(d.CreateDefaultContext())


@pytest.fixture
def mc():
    return Meshcat()


def test_force_held_within_band(mc):
    _publish(mc, F_z=-10.5, active2=1.0, hand_N=5.0)
    assert _visible(mc, "/overlays/treatment_force/held") and not _visible(mc, "/overlays/treatment_force/off")
    assert _visible(mc, "/overlays/guidance/active") and not _visible(mc, "/overlays/guidance/idle")
    assert _visible(mc, "/overlays/hand_force")


def test_force_off_band_and_no_contact(mc):
    _publish(mc, F_z=-15.0, active2=0.0, hand_N=0.0)
    assert _visible(mc, "/overlays/treatment_force/off") and not _visible(mc, "/overlays/treatment_force/held")
    assert _visible(mc, "/overlays/guidance/idle") and not _visible(mc, "/overlays/hand_force")
    _publish(mc, F_z=-0.1, active2=0.0, hand_N=0.0)
    assert not _visible(mc, "/overlays/treatment_force/off") and not _visible(mc, "/overlays/treatment_force/held")


def test_non_finite_inputs_hide_the_arrow(mc):
    _publish(mc, F_z=-10.0, active2=0.0, hand_N=0.0, tool=(np.nan, 0.0, 0.1))
    assert not _visible(mc, "/overlays/treatment_force/held")


def test_arrows_are_as_long_as_the_forces(mc):
    _publish(mc, F_z=-10.0, active2=0.0, hand_N=4.0)
    for path, length in (("/overlays/treatment_force/held", 0.05), ("/overlays/treatment_force/off", 0.05),
                         ("/overlays/hand_force", 0.02)):
        packed = mc._GetPackedProperty(f"{path}/scaled", "scale")
        assert packed, path
        import struct
        z = struct.unpack(">d", packed[-8:])[0]           # the last float64 of [1, 1, k |F|]
        assert z == pytest.approx(length), path
