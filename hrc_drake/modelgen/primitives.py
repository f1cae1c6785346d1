"""Primitive geometry from the robot data and the inertia of those primitives as uniform solids.

Shapes: box, cylinder and capsule (axis = the shape frame's z axis; a capsule's ``length`` is
that of its cylindrical part, as Drake's ``Capsule``), sphere. Inertias are about the centre of
mass in the shape frame, which is a principal frame for all four shapes.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from hrc_drake.modelgen.model import Computed, Geometry, Inertial, Origin, Shape, Vec3

_AXIS_RPY: dict[tuple[int, int, int], tuple[float, float, float]] = {
    # exact fixed-axis rpy that turn +z onto each coordinate direction
    (0, 0, 1): (0.0, 0.0, 0.0),
    (0, 0, -1): (0.0, math.pi, 0.0),
    (1, 0, 0): (0.0, math.pi / 2, 0.0),
    (-1, 0, 0): (0.0, -math.pi / 2, 0.0),
    (0, 1, 0): (-math.pi / 2, 0.0, 0.0),
    (0, -1, 0): (math.pi / 2, 0.0, 0.0),
}


def _c(x: float) -> Computed:
    return Computed(float(x))


def axis_rpy(direction: Sequence[float]) -> Vec3:
    """Fixed-axis rpy of a frame whose z axis points along ``direction`` (need not be unit).

    Coordinate directions get exact angles; otherwise R = Rz(yaw)·Ry(pitch) with
    pitch = atan2(√(ux²+uy²), uz), yaw = atan2(uy, ux).
    """
    n = math.sqrt(sum(float(v) ** 2 for v in direction))
    if n == 0.0:
        raise ValueError("zero-length axis")
    u = [float(v) / n for v in direction]
    key = tuple(int(round(v)) for v in u)
    if all(abs(v - k) < 1e-15 for v, k in zip(u, key)) and key in _AXIS_RPY:
        return _AXIS_RPY[key]
    pitch = math.atan2(math.hypot(u[0], u[1]), u[2])
    yaw = math.atan2(u[1], u[0])
    return (0.0, _c(pitch), _c(yaw))


def solid_principal_inertia(shape: Shape, mass: float) -> tuple[float, float, float]:
    """Principal moments (Ixx, Iyy, Izz) of a uniform solid ``shape`` of ``mass`` kg (kg·m²).

    box a×b×c: m(b²+c²)/12, ...; cylinder r, L: ⊥ m(3r²+L²)/12, axial m r²/2; sphere 2/5 m r²;
    capsule (cylinder r, L plus two hemispheres, same density): cylinder part m_c, each
    hemisphere m_h, axial m_c r²/2 + 2·(2/5) m_h r², ⊥ m_c(L²/12 + r²/4)
    + 2 m_h (2/5 r² + L²/4 + 3 L r/8).
    """
    m = float(mass)
    if shape.kind == "box":
        a, b, c = (float(v) for v in shape.size)
        return (m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0)
    r = float(shape.radius)
    if shape.kind == "sphere":
        i = 0.4 * m * r * r
        return (i, i, i)
    L = float(shape.length)
    if shape.kind == "cylinder":
        perp = m * (3.0 * r * r + L * L) / 12.0
        return (perp, perp, 0.5 * m * r * r)
    if shape.kind == "capsule":
        v_cyl = math.pi * r * r * L
        v_hemi = 2.0 / 3.0 * math.pi * r**3
        rho = m / (v_cyl + 2.0 * v_hemi)
        m_c, m_h = rho * v_cyl, rho * v_hemi
        axial = 0.5 * m_c * r * r + 2.0 * 0.4 * m_h * r * r
        perp = m_c * (L * L / 12.0 + r * r / 4.0) + 2.0 * m_h * (0.4 * r * r + L * L / 4.0 + 3.0 * L * r / 8.0)
        return (perp, perp, axial)
    raise ValueError(f"unknown shape {shape.kind!r}")


def shape_volume(shape: Shape) -> float:
    """Volume of ``shape`` (m³)."""
    if shape.kind == "box":
        a, b, c = (float(v) for v in shape.size)
        return a * b * c
    r = float(shape.radius)
    if shape.kind == "sphere":
        return 4.0 / 3.0 * math.pi * r**3
    L = float(shape.length)
    if shape.kind == "cylinder":
        return math.pi * r * r * L
    if shape.kind == "capsule":
        return math.pi * r * r * L + 4.0 / 3.0 * math.pi * r**3
    raise ValueError(f"unknown shape {shape.kind!r}")


def solid_inertial(geometry: Geometry, mass: float | Computed) -> Inertial:
    """Inertial of ``geometry`` as a uniform solid of ``mass`` kg (centre of mass at its centre)."""
    ixx, iyy, izz = solid_principal_inertia(geometry.shape, float(mass))
    return Inertial(mass=mass, origin=geometry.origin, ixx=_c(ixx), iyy=_c(iyy), izz=_c(izz))


def envelope_geometry(envelope: dict[str, Any], name: str, material: str | None = None) -> Geometry:
    """Geometry of a robot-data ``envelopes`` entry (its ``suggested`` primitive, link frame).

    box: center, size; cylinder: axis, center, length, radius; sphere: center, radius;
    capsule: segment p0 -> p1 and radius (centre = segment midpoint, length = |p1 − p0|).
    """
    s = envelope["suggested"]
    kind = s["shape"]
    if kind == "box":
        return Geometry(name, Shape("box", size=tuple(s["size"])), Origin(tuple(s["center"])), material=material)
    if kind == "sphere":
        return Geometry(name, Shape("sphere", radius=s["radius"]), Origin(tuple(s["center"])), material=material)
    if kind == "cylinder":
        return Geometry(
            name,
            Shape("cylinder", radius=s["radius"], length=s["length"]),
            Origin(tuple(s["center"]), axis_rpy(s["axis"])),
            material=material,
        )
    if kind == "capsule":
        p0 = [float(v) for v in s["p0"]]
        p1 = [float(v) for v in s["p1"]]
        d = [b - a for a, b in zip(p0, p1)]
        center = tuple(a if a == b else _c((a + b) / 2.0) for a, b in zip(p0, p1))
        length = _c(math.sqrt(sum(v * v for v in d)))
        return Geometry(
            name,
            Shape("capsule", radius=s["radius"], length=length),
            Origin(center, axis_rpy(d)),
            material=material,
        )
    raise ValueError(f"unknown envelope shape {kind!r}")


def source_primitive_geometry(prim: dict[str, Any], name: str, material: str | None = None) -> Geometry:
    """Geometry of a robot-data ``source_collision_primitives`` entry (box, cylinder, sphere)."""
    origin = Origin(tuple(prim["origin"]["xyz"]), tuple(prim["origin"]["rpy"]))
    kind = prim["shape"]
    if kind == "box":
        shape = Shape("box", size=tuple(prim["size"]))
    elif kind == "cylinder":
        shape = Shape("cylinder", radius=prim["radius"], length=prim["length"])
    elif kind == "sphere":
        shape = Shape("sphere", radius=prim["radius"])
    else:
        raise ValueError(f"unsupported source primitive {kind!r}")
    return Geometry(name, shape, origin, material=material)
