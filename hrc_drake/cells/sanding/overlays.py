"""SandingOverlays: Meshcat overlays of the sanding cell's controller quantities.

Shows what 000's figures show (Fig. 2: d and n; Fig. 13: the boundary superellipsoid mesh):
  /overlays/boundary/{idle,active}  the allowed region of 000 Eq. 13 (σ_b = 0) as a translucent
                                    mesh in the workpiece frame O, moved with "X_WO"; pink while
                                    the boundary constraint is inactive, green while it is active;
  /overlays/n_arrow                 the vector n from the tool point (length 0.1 m);
  /overlays/nearest/{idle,active}   the nearest surface point; green while the approach
                                    constraint (000 Eq. 10) is active;
  /overlays/tool_ref                the automatic-mode position reference p̄_ref (sphere),
                                    hidden in manual mode.
Updated by a periodic publish event at `period` (≥ the controller period; never every plant step).
Every update is also written into the Meshcat recording (time_in_recording = sim time), so the
replay.html of a run shows the overlays.

Inputs (all vector ports optional except X_WO and tool_p_W): "X_WO" (abstract RigidTransform),
"tool_p_W" (3), "n_W" (3), "closest_p_W" (3), "p_ref" (6), "mode" (1), "constraint_active" (2:
approach, boundary; the rows of Level 1 as the solver applied them, TaskPrioritySolver
"one_side_active", so that a row activated one step ahead shows as active).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import Context

from hrc_drake.cells.common.meshcat_overlay import MeshcatOverlay
from hrc_drake.cells.common.overlay_meshes import boundary_mesh

PINK = Rgba(1.0, 0.41, 0.71, 0.22)
GREEN = Rgba(0.1, 0.85, 0.2, 0.30)
GREEN_SOLID = Rgba(0.1, 0.85, 0.2, 1.0)
GREY = Rgba(0.6, 0.6, 0.6, 0.8)
ARROW = Rgba(0.1, 0.3, 1.0, 1.0)
REF = Rgba(1.0, 0.55, 0.0, 0.9)


def _rotation_z_to(v: np.ndarray) -> RotationMatrix:
    """A rotation whose z axis is along v (unit)."""
    z = v / np.linalg.norm(v)
    return RotationMatrix.MakeFromOneVector(z, 2)


class SandingOverlays(MeshcatOverlay):
    """Meshcat overlays of boundary, n, nearest point and tool reference (see module docstring).

    Args:
        meshcat: the Meshcat instance.
        boundary: (center_O (3), W, H, M, m) of the superellipsoid (000 Eq. 13).
        period: update period (s).
        prefix: Meshcat path prefix.
    """

    def __init__(self, meshcat: Meshcat, center_O, W: float, H: float, M: float, m: float,
                 period: float = 0.05, prefix: str = "/overlays") -> None:
        super().__init__(meshcat, period, prefix)
        self._X = self.DeclareAbstractInputPort("X_WO", AbstractValue.Make(RigidTransform()))
        self._tool = self.DeclareVectorInputPort("tool_p_W", 3)
        self._n = self.DeclareVectorInputPort("n_W", 3)
        self._closest = self.DeclareVectorInputPort("closest_p_W", 3)
        self._pref = self.DeclareVectorInputPort("p_ref", 6)
        self._mode = self.DeclareVectorInputPort("mode", 1)
        self._active = self.DeclareVectorInputPort("constraint_active", 2)

        V, F = boundary_mesh(np.asarray(center_O, float), W, H, M, m)
        p = self._p
        meshcat.SetTriangleMesh(f"{p}/boundary/idle", V, F, PINK)
        meshcat.SetTriangleMesh(f"{p}/boundary/active", V, F, GREEN)
        meshcat.SetProperty(f"{p}/boundary/active", "visible", False)
        L = 0.1
        meshcat.SetObject(f"{p}/n_arrow/shaft", Cylinder(0.003, L * 0.8), ARROW)
        meshcat.SetTransform(f"{p}/n_arrow/shaft", RigidTransform([0, 0, 0.4 * L]))
        meshcat.SetObject(f"{p}/n_arrow/head", Cylinder(0.008, L * 0.2), ARROW)
        meshcat.SetTransform(f"{p}/n_arrow/head", RigidTransform([0, 0, 0.9 * L]))
        meshcat.SetObject(f"{p}/nearest/idle", Sphere(0.006), GREY)
        meshcat.SetObject(f"{p}/nearest/active", Sphere(0.008), GREEN_SOLID)
        meshcat.SetProperty(f"{p}/nearest/active", "visible", False)
        meshcat.SetObject(f"{p}/tool_ref", Sphere(0.008), REF)

    def draw(self, context: Context, t: float) -> None:
        mc, p = self._mc, self._p
        X_WO: RigidTransform = self._X.Eval(context)
        if np.all(np.isfinite(X_WO.GetAsMatrix4())):
            mc.SetTransform(f"{p}/boundary", X_WO, t)
        active = self.vec(self._active, context)
        approach_on = bool(active is not None and active[0] > 0.5)
        boundary_on = bool(active is not None and active[1] > 0.5)
        self.show_state("boundary", boundary_on, t)
        tool = self.vec(self._tool, context)
        n = self.vec(self._n, context)
        if tool is not None and n is not None and np.linalg.norm(n) > 1e-9:
            mc.SetTransform(f"{p}/n_arrow", RigidTransform(_rotation_z_to(n), tool), t)
            self.show("n_arrow", True, t)
        else:
            self.show("n_arrow", False, t)
        c = self.vec(self._closest, context)
        if c is not None:
            mc.SetTransform(f"{p}/nearest", RigidTransform(c), t)
        self.show_state("nearest", approach_on, t)
        pref = self.vec(self._pref, context)
        mode = self.vec(self._mode, context)
        auto = mode is not None and mode[0] < 0.5
        if pref is not None:
            mc.SetTransform(f"{p}/tool_ref", RigidTransform(pref[:3]), t)
        self.show("tool_ref", bool(auto and pref is not None), t)
