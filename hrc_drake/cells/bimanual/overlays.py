"""BimanualOverlays: the Meshcat overlay of 003_add137451ab957de.txt §6.3's video inset.

003 §6.3: "the blue dots represent the boundary of the allowed area on the workpiece for the STR
tool (i.e., the 2D modified superellipse), which turn green when the corresponding boundary
constraint becomes active; the static yellow dot corresponds to the initial position of the
workpiece center; the purple dot is the current position of the workpiece center ...; the cyan dot
is the reference position commanded by the user to the workpiece center ...; the red dot is the
current position of the STR tool; and the moving yellow dot is the reference position commanded by
the user to the STR tool." Added here: the WR's superellipsoid (003 Eq 30) as a translucent mesh
around the initial centre, pink, green while WR Level 1 is active.

Paths under /overlays: str_region/{idle,active} (the dots, in the board frame B, moved with the
frame the STR reads), wr_start, wr_centre, wr_ref, str_tool, str_ref, wr_boundary/{idle,active}.
Updated by a periodic publish event (every update also goes into the Meshcat recording, so
replay.html shows them).

Inputs: "X_WB" (abstract RigidTransform), "wr_tool_p_W" (3), "wr_p_ref" (6), "str_tool_p_W" (3),
"str_p_ref" (2, board frame), "wr_active" (1), "str_active" (1).
"""

from __future__ import annotations


import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context

from hrc_drake.cells.common.meshcat_overlay import MeshcatOverlay
from hrc_drake.cells.common.overlay_meshes import boundary_mesh
from hrc_drake.control.superellipse import modified_superellipse_outline

BLUE = Rgba(0.1, 0.3, 1.0, 1.0)
GREEN = Rgba(0.1, 0.85, 0.2, 1.0)
YELLOW = Rgba(1.0, 0.9, 0.0, 1.0)
PURPLE = Rgba(0.6, 0.1, 0.8, 1.0)
CYAN = Rgba(0.0, 0.9, 0.9, 1.0)
RED = Rgba(0.9, 0.1, 0.1, 1.0)
PINK_T = Rgba(1.0, 0.41, 0.71, 0.18)
GREEN_T = Rgba(0.1, 0.85, 0.2, 0.25)
#: radius of the dots (m) and the number of boundary dots
DOT = 0.006
N_DOTS = 32


class BimanualOverlays(MeshcatOverlay):
    """The overlay of the module docstring.

    Args: meshcat; X_W0 (the WR's start pose: the superellipsoid's centre and axes); the WR
    boundary (W, H, M, m); the STR region (W, H, m); period (s); prefix (Meshcat path).
    """

    def __init__(self, meshcat: Meshcat, X_W0: RigidTransform, wr_axes: tuple[float, float, float, float],
                 str_region: tuple[float, float, float], period: float = 1.0 / 30.0,
                 prefix: str = "/overlays") -> None:
        super().__init__(meshcat, period, prefix)
        self._X = self.DeclareAbstractInputPort("X_WB", AbstractValue.Make(RigidTransform()))
        self._wr_tool = self.DeclareVectorInputPort("wr_tool_p_W", 3)
        self._wr_ref = self.DeclareVectorInputPort("wr_p_ref", 6)
        self._str_tool = self.DeclareVectorInputPort("str_tool_p_W", 3)
        self._str_ref = self.DeclareVectorInputPort("str_p_ref", 2)
        self._wr_on = self.DeclareVectorInputPort("wr_active", 1)
        self._str_on = self.DeclareVectorInputPort("str_active", 1)
        p = self._p
        for state, color in (("idle", BLUE), ("active", GREEN)):
            for i, (x, y) in enumerate(modified_superellipse_outline(*str_region, n=N_DOTS)):
                path = f"{p}/str_region/{state}/{i}"
                meshcat.SetObject(path, Sphere(DOT * 0.7), color)
                meshcat.SetTransform(path, RigidTransform([x, y, 0.002]))
        meshcat.SetProperty(f"{p}/str_region/active", "visible", False)
        for name, color in (("wr_start", YELLOW), ("wr_centre", PURPLE), ("wr_ref", CYAN), ("str_tool", RED),
                            ("str_ref", YELLOW)):
            meshcat.SetObject(f"{p}/{name}", Sphere(DOT), color)
        meshcat.SetTransform(f"{p}/wr_start", RigidTransform(X_W0.translation()))
        V, F = boundary_mesh(np.zeros(3), *wr_axes, n_lat=24, n_lon=48)
        meshcat.SetTriangleMesh(f"{p}/wr_boundary/idle", V, F, PINK_T)
        meshcat.SetTriangleMesh(f"{p}/wr_boundary/active", V, F, GREEN_T)
        meshcat.SetProperty(f"{p}/wr_boundary/active", "visible", False)
        meshcat.SetTransform(f"{p}/wr_boundary", X_W0)

    def _point(self, name: str, p: np.ndarray | None, t: float) -> None:
        self.show(name, p is not None, t)
        if p is not None:
            self._mc.SetTransform(self.path(name), RigidTransform(p), t)

    def draw(self, context: Context, t: float) -> None:
        mc, p = self._mc, self._p
        X_WB: RigidTransform = self._X.Eval(context)
        board_ok = bool(np.all(np.isfinite(X_WB.GetAsMatrix4())))
        if board_ok:
            mc.SetTransform(f"{p}/str_region", X_WB, t)
        self.show_state("str_region", self.flag(self._str_on, context), t)
        self.show_state("wr_boundary", self.flag(self._wr_on, context), t)
        self._point("wr_centre", self.vec(self._wr_tool, context), t)
        ref = self.vec(self._wr_ref, context)
        self._point("wr_ref", None if ref is None else ref[:3], t)
        self._point("str_tool", self.vec(self._str_tool, context), t)
        sref = self.vec(self._str_ref, context)
        self._point("str_ref", None if (sref is None or not board_ok) else X_WB @ np.array([sref[0], sref[1], 0.0]), t)
