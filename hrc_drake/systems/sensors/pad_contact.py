"""Contact of the sanding tool with the workpiece, from the plant's contact results.

000_a0458bdf489b65e5.txt §1.2: surface treatment requires contact (and orthogonality); §3.4
stage 3 keeps the tool still "to ensure that the surface treatment is properly completed". The
sander of models/tools/sanding_tool.sdf has a compliant sanding disc that protrudes beyond the
rigid tip (frame `tcp`), so that resting at ε_d presses the disc onto the door while the rigid
parts (backing cup, housing, sensor) keep their margin. This system reports both:

    pad_contact_force = Σ over the disc's hydroelastic contact surfaces with the workpiece of
                        max(0, F · n̄)   (N),
        F = F_Ac_W, the contact force of the surface (on the body of geometry M, world frame),
        n̄ = the area-weighted mean face normal of the surface (Drake: pointing out of N into M).
        Both flip together when M and N are swapped, so F · n̄ is the compressive normal force
        whichever of the two geometries the disc is.
    rigid_contact = 1 when any other collision geometry of the tool (hydroelastic or point
                    contact) touches the workpiece, else 0.

In a discrete (SAP) plant the contact results are those of the last plant step.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import GeometryId, SceneGraph
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, Context, LeafSystem

#: Name of the sanding disc's collision geometry in models/tools/sanding_tool.sdf.
PAD_GEOMETRY_NAME = "pad_collision"


def _normal_force(info) -> float:
    """Compressive normal force (N, ≥ 0) of one hydroelastic contact."""
    surface = info.contact_surface()
    n = np.zeros(3)
    for f in range(surface.num_faces()):
        n += surface.area(f) * np.asarray(surface.face_normal(f), dtype=float)
    norm = float(np.linalg.norm(n))
    if norm <= 0.0:
        return 0.0
    F = np.asarray(info.F_Ac_W().translational(), dtype=float)
    return max(0.0, float(F @ n) / norm)


class PadContact(LeafSystem):
    """Normal force of the sanding disc on the workpiece and whether the rigid tool parts touch it.

    Input:   "contact_results" (abstract ContactResults, plant.get_contact_results_output_port()).
    Outputs: "pad_contact_force" (1, N, ≥ 0), "rigid_contact" (1: 1 or 0).
    """

    def __init__(self, pad_geometries: Iterable[GeometryId], rigid_geometries: Iterable[GeometryId],
                 workpiece_geometries: Iterable[GeometryId] | None = None) -> None:
        """
        Args:
            pad_geometries: collision geometries of the sanding disc.
            rigid_geometries: the tool's other collision geometries (backing, housing, sensor).
            workpiece_geometries: contacts count only against these; None = against anything.
        """
        super().__init__()
        self._pad = set(pad_geometries)
        self._rigid = set(rigid_geometries)
        if not self._pad:
            raise ValueError("pad_geometries is empty")
        if self._pad & self._rigid:
            raise ValueError("a geometry is both pad and rigid")
        self._work = None if workpiece_geometries is None else set(workpiece_geometries)
        self._cr = self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort("pad_contact_force", 1, self._calc_force)
        self.DeclareVectorOutputPort("rigid_contact", 1, self._calc_rigid)

    @classmethod
    def for_tool(cls, plant: MultibodyPlant, scene_graph: SceneGraph, tool: ModelInstanceIndex,
                 workpiece: ModelInstanceIndex | None = None,
                 pad_name: str = PAD_GEOMETRY_NAME) -> "PadContact":
        """The system for a tool model instance of a finalized `plant`: its collision geometry
        named `pad_name` is the disc, every other one of the instance is rigid; contacts count
        against the collision geometries of `workpiece` (None = anything)."""
        inspector = scene_graph.model_inspector()

        def geoms(instance: ModelInstanceIndex) -> list[GeometryId]:
            ids: list[GeometryId] = []
            for b in plant.GetBodyIndices(instance):
                ids += plant.GetCollisionGeometriesForBody(plant.get_body(b))
            return ids

        tool_ids = geoms(tool)
        pad = [g for g in tool_ids if inspector.GetName(g).split("::")[-1] == pad_name]
        if not pad:
            raise ValueError(f"the tool has no collision geometry named {pad_name!r}")
        rigid = [g for g in tool_ids if g not in pad]
        return cls(pad, rigid, None if workpiece is None else geoms(workpiece))

    def _against_workpiece(self, a: GeometryId, b: GeometryId, own: set) -> bool:
        for x, y in ((a, b), (b, a)):
            if x in own and (self._work is None or y in self._work):
                return True
        return False

    def _calc_force(self, context: Context, out: BasicVector) -> None:
        cr: ContactResults = self._cr.Eval(context)
        total = 0.0
        for i in range(cr.num_hydroelastic_contacts()):
            info = cr.hydroelastic_contact_info(i)
            s = info.contact_surface()
            if self._against_workpiece(s.id_M(), s.id_N(), self._pad):
                total += _normal_force(info)
        out.SetAtIndex(0, total)

    def _calc_rigid(self, context: Context, out: BasicVector) -> None:
        cr: ContactResults = self._cr.Eval(context)
        touch = False
        for i in range(cr.num_hydroelastic_contacts()):
            s = cr.hydroelastic_contact_info(i).contact_surface()
            touch = touch or self._against_workpiece(s.id_M(), s.id_N(), self._rigid)
        for i in range(cr.num_point_pair_contacts()):
            pp = cr.point_pair_contact_info(i).point_pair()
            touch = touch or self._against_workpiece(pp.id_A, pp.id_B, self._rigid)
        out.SetAtIndex(0, 1.0 if touch else 0.0)


__all__ = ["PadContact", "PAD_GEOMETRY_NAME"]
