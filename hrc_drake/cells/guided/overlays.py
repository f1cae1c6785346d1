"""GuidedOverlays: the guided cell's constraint states in Meshcat (001_920554ab7f6b80e6.txt §4.4-4.5).

  /overlays/treatment_force/{held,off}  an arrow along the tool axis, as long as the treatment
                        force |F_t,z| (length_per_newton m/N), its tip beside the tool point (offset_W:
                        the tool and the arm would hide it on the axis): green while F_t,z is
                        within Level 1's chattering band of F_z,ref (001 Eq 24: Level 1 holds the
                        force), orange outside it; hidden without contact (|F_t,z| < 0.5 N);
  /overlays/guidance/{idle,active}      a sphere at the hand ("grip_p_W": the scripted hand's
                        position, or the grip for a person at the page): grey while Level 2 (the
                        operator's lateral force, Eqs 35-39) is inactive, green while it follows it;
  /overlays/hand_force  an arrow from there along the hand's force (length_per_newton m/N),
                        hidden below 0.5 N: what the person pushes with.
Updated by a periodic publish event at `period` and written into the Meshcat recording, so the
replay shows them as the live page does.

Inputs: "tool_p_W" (3), "tool_z_W" (3), "F_t" (6: the treatment wrench in the tool frame,
F_t,z = row 2), "active2" (1), "grip_p_W" (3), "F_hand_W" (6). Non-finite inputs hide what
they draw.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import Context

from hrc_drake.cells.common.meshcat_overlay import MeshcatOverlay

GREEN = Rgba(0.1, 0.85, 0.2, 1.0)
ORANGE = Rgba(1.0, 0.55, 0.0, 1.0)
GREY = Rgba(0.6, 0.6, 0.6, 0.8)
BLUE = Rgba(0.1, 0.3, 1.0, 1.0)
CONTACT_MIN_N = 0.5


def _arrow(meshcat: Meshcat, path: str, color: Rgba, radius: float = 0.003) -> None:
    """A unit arrow along +z under {path}/scaled (scaled along z to its length when drawn)."""
    meshcat.SetObject(f"{path}/scaled/shaft", Cylinder(radius, 0.8), color)
    meshcat.SetTransform(f"{path}/scaled/shaft", RigidTransform([0, 0, 0.4]))
    meshcat.SetObject(f"{path}/scaled/head", Cylinder(2.5 * radius, 0.2), color)
    meshcat.SetTransform(f"{path}/scaled/head", RigidTransform([0, 0, 0.9]))


class GuidedOverlays(MeshcatOverlay):
    """The overlays of the module docstring.

    Args: meshcat; F_z_ref (N, 001 §7.2: −10); band (N, Level 1's chattering band on F_t,z);
    period (s); length_per_newton (m/N); offset_W (m, world) of the force arrow's tip from the
    tool point; prefix (Meshcat path).
    """

    def __init__(self, meshcat: Meshcat, F_z_ref: float, band: float, period: float = 0.05,
                 length_per_newton: float = 0.005, offset_W=(0.0, 0.08, 0.0), prefix: str = "/overlays") -> None:
        super().__init__(meshcat, period, prefix)
        self._F_ref, self._band, self._k = float(F_z_ref), float(band), float(length_per_newton)
        self._offset = np.asarray(offset_W, float)
        self._tool = self.DeclareVectorInputPort("tool_p_W", 3)
        self._z = self.DeclareVectorInputPort("tool_z_W", 3)
        self._F_t = self.DeclareVectorInputPort("F_t", 6)
        self._active2 = self.DeclareVectorInputPort("active2", 1)
        self._grip = self.DeclareVectorInputPort("grip_p_W", 3)
        self._hand = self.DeclareVectorInputPort("F_hand_W", 6)
        p = self._p
        _arrow(meshcat, f"{p}/treatment_force/held", GREEN)
        _arrow(meshcat, f"{p}/treatment_force/off", ORANGE)
        _arrow(meshcat, f"{p}/hand_force", BLUE)
        meshcat.SetObject(f"{p}/guidance/idle", Sphere(0.012), GREY)
        meshcat.SetObject(f"{p}/guidance/active", Sphere(0.014), GREEN)
        meshcat.SetProperty(f"{p}/guidance/active", "visible", False)

    def _draw_arrow(self, path: str, arrows: tuple[str, ...], origin: np.ndarray, vector: np.ndarray,
                    t: float) -> None:
        """Places `path` at origin along vector and scales its `arrows` (made by _arrow) to k |vector|."""
        n = float(np.linalg.norm(vector))
        R = RotationMatrix.MakeFromOneVector(vector / n, 2)
        self._mc.SetTransform(path, RigidTransform(R, origin), t)
        for a in arrows:
            self._mc.SetProperty(f"{a}/scaled", "scale", [1.0, 1.0, self._k * n], t)

    def draw(self, context: Context, t: float) -> None:
        p = self._p
        tool, z, F_t = self.vec(self._tool, context), self.vec(self._z, context), self.vec(self._F_t, context)
        contact = tool is not None and z is not None and F_t is not None and abs(F_t[2]) >= CONTACT_MIN_N
        held = contact and abs(F_t[2] - self._F_ref) <= self._band
        if contact:
            # the force the tool exerts on the plate, along the tool axis (F_t,z < 0: pressing),
            # drawn with its tip at the offset tool point
            f = -F_t[2] * z
            self._draw_arrow(f"{p}/treatment_force", (f"{p}/treatment_force/held", f"{p}/treatment_force/off"),
                             tool + self._offset - self._k * f, f, t)
        self.show("treatment_force/held", bool(contact and held), t)
        self.show("treatment_force/off", bool(contact and not held), t)
        grip, hand = self.vec(self._grip, context), self.vec(self._hand, context)
        if grip is not None:
            self._mc.SetTransform(f"{p}/guidance", RigidTransform(grip), t)
        self.show_state("guidance", self.flag(self._active2, context), t)
        pushing = grip is not None and hand is not None and np.linalg.norm(hand[:3]) >= CONTACT_MIN_N
        if pushing:
            self._draw_arrow(f"{p}/hand_force", (f"{p}/hand_force",), grip, hand[:3], t)
        self.show("hand_force", bool(pushing), t)
