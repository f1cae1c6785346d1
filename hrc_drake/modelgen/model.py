"""In-memory description of a generated robot model (links, joints, actuators), written to URDF by
``hrc_drake.modelgen.urdf``.

Plain dataclasses; numbers are SI (m, rad, kg, kg·m², N·m, N·m·s/rad). A ``Num`` is either a
float taken verbatim from the robot data (written with ``repr``, so it round-trips exactly) or a
``Computed`` value (written with 10 significant digits so that the output does not depend on
the last bit of floating-point arithmetic).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence, Union


@dataclass(frozen=True)
class Computed:
    """A value computed by the generator (inertia, centre, length, ...), not copied from data."""

    value: float

    def __float__(self) -> float:
        return float(self.value)


Num = Union[float, int, Computed]
Vec3 = tuple[Num, Num, Num]


@dataclass(frozen=True)
class Origin:
    """Pose of a child element in its parent frame: translation xyz (m), fixed-axis rpy (rad)."""

    xyz: Vec3 = (0, 0, 0)
    rpy: Vec3 = (0, 0, 0)


@dataclass(frozen=True)
class Shape:
    """A primitive shape. kind: "box" (size), "cylinder"/"capsule" (radius, length along the
    shape's own z axis), "sphere" (radius)."""

    kind: str
    radius: Num = 0.0
    length: Num = 0.0
    size: Vec3 = (0, 0, 0)


@dataclass(frozen=True)
class Geometry:
    """A shape placed in a link frame, used as visual and/or collision geometry."""

    name: str
    shape: Shape
    origin: Origin
    visual: bool = True
    collision: bool = True
    material: str | None = None


@dataclass(frozen=True)
class Inertial:
    """Mass (kg) and rotational inertia (kg·m²) about the centre of mass, in the frame ``origin``."""

    mass: Num
    origin: Origin
    ixx: Num
    iyy: Num
    izz: Num
    ixy: Num = 0
    ixz: Num = 0
    iyz: Num = 0


@dataclass
class Link:
    name: str
    inertial: Inertial | None = None
    geometries: list[Geometry] = field(default_factory=list)
    comment: str | None = None


@dataclass
class Joint:
    """A URDF joint. Revolute joints carry limits (rad, rad/s, N·m, rad/s²) and damping."""

    name: str
    type: str
    parent: str
    child: str
    origin: Origin
    axis: Vec3 | None = None
    lower: Num | None = None
    upper: Num | None = None
    velocity: Num | None = None
    effort: Num | None = None
    acceleration: Num | None = None
    damping: Num | None = None
    comment: str | None = None


@dataclass
class Actuator:
    """A SimpleTransmission actuator on ``joint`` with optional Drake extensions."""

    name: str
    joint: str
    p_gain: Num | None = None
    d_gain: Num | None = None
    rotor_inertia: Num | None = None
    gear_ratio: Num | None = None


@dataclass
class Material:
    name: str
    rgba: tuple[float, float, float, float]


@dataclass
class RobotModel:
    """Everything one URDF file contains."""

    name: str
    header: str
    materials: list[Material]
    links: list[Link]
    joints: list[Joint]
    actuators: list[Actuator]
    collision_filter_groups: list[tuple[str, Sequence[str]]] = field(default_factory=list)

    def link(self, name: str) -> Link:
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(name)
