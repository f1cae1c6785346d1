"""Building blocks shared by the robot generators: joints, inertials and filters from robot data,
and the rule that turns a reference inertia into PD gains."""

from __future__ import annotations

import math
from typing import Any, Sequence

from hrc_drake.modelgen.model import Actuator, Computed, Inertial, Joint, Origin


def origin_of(entry: dict[str, Any]) -> Origin:
    """Origin of a robot-data entry with ``origin: {xyz, rpy}`` (values verbatim)."""
    o = entry["origin"]
    return Origin(tuple(o["xyz"]), tuple(o["rpy"]))


def revolute_joint(
    data: dict[str, Any],
    *,
    effort: float | None = None,
    damping: float | None = None,
    acceleration: float | None = None,
    comment: str | None = None,
) -> Joint:
    """A revolute joint from a robot-data ``joints`` entry: origin, axis, lower/upper/velocity
    limits verbatim; effort from the data unless ``effort`` is given; damping from the data's
    ``dynamics`` unless ``damping`` is given."""
    limit = data["limit"]
    if damping is None and "dynamics" in data:
        damping = data["dynamics"]["damping"]
    return Joint(
        name=data["name"],
        type="revolute",
        parent=data["parent"],
        child=data["child"],
        origin=origin_of(data),
        axis=tuple(data["axis"]),
        lower=limit["lower"],
        upper=limit["upper"],
        velocity=limit["velocity"],
        effort=limit["effort"] if effort is None else effort,
        acceleration=acceleration,
        damping=damping,
        comment=comment,
    )


def fixed_joint(data: dict[str, Any], comment: str | None = None) -> Joint:
    """A fixed joint from a robot-data fixed-joint entry (name, parent, child, origin)."""
    return Joint(data["name"], "fixed", data["parent"], data["child"], origin_of(data), comment=comment)


def data_inertial(item: dict[str, Any]) -> Inertial:
    """Inertial of a robot-data ``links.items`` entry, values verbatim."""
    i = item["inertia"]
    return Inertial(
        mass=item["mass"],
        origin=origin_of({"origin": item["inertial_origin"]}),
        ixx=i["ixx"],
        iyy=i["iyy"],
        izz=i["izz"],
        ixy=i["ixy"],
        ixz=i["ixz"],
        iyz=i["iyz"],
    )


def link_items(data: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Robot-data link inertial entries by link name."""
    return {item["name"]: item for item in data["links"]["items"]}


def pd_actuator(
    joint: str,
    reference_inertia: float,
    frequency_hz: float,
    damping_ratio: float = 1.0,
    rotor_inertia: float | None = None,
    gear_ratio: float | None = None,
) -> Actuator:
    """Actuator with PD gains p = I ω², d = 2 ζ I ω (ω = 2π f) for a joint whose reference
    inertia about its axis is ``reference_inertia`` (kg·m²); both rounded to 2 significant
    digits. The reference inertias are listed in each robot generator (``REFERENCE_INERTIA``)
    and checked against the model's mass matrix by tests/modelgen/test_models.py."""
    w = 2.0 * math.pi * frequency_hz
    p = _round2(reference_inertia * w * w)
    d = _round2(2.0 * damping_ratio * reference_inertia * w)
    return Actuator(
        name=f"{joint}_motor",
        joint=joint,
        p_gain=Computed(p),
        d_gain=Computed(d),
        rotor_inertia=rotor_inertia,
        gear_ratio=gear_ratio,
    )


def _round2(x: float) -> float:
    return float(f"{x:.2g}")


def chain_filter_groups(prefix: str, chain: Sequence[Sequence[str]], span: int = 3) -> list[tuple[str, list[str]]]:
    """Collision filter groups that ignore contacts between any two bodies at most ``span − 1``
    steps apart along the kinematic chain. ``chain[i]`` lists the links of chain element i (a
    moving link plus the links welded to it)."""
    groups = []
    for i in range(max(1, len(chain) - span + 1)):
        members = [name for element in chain[i : i + span] for name in element]
        groups.append((f"{prefix}_near_{i}", members))
    return groups
