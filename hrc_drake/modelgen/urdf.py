"""Deterministic URDF writer for ``RobotModel`` (with Drake extension tags).

Drake tags used (Drake's parsing documentation, "Drake extensions"):
``drake:capsule`` (geometry), ``limit/@drake:acceleration``,
``transmission/actuator/drake:rotor_inertia@value``, ``drake:gear_ratio@value``,
``drake:controller_gains@p,d`` (PD-controlled joint actuator; only used by a discrete
MultibodyPlant and disarmed while the model instance's desired-state port is unconnected),
``drake:collision_filter_group`` with ``drake:member`` and ``drake:ignored_collision_filter_group``.
Drake creates an actuator only for a SimpleTransmission whose joint has a positive effort limit.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

from hrc_drake.modelgen.model import Computed, Geometry, Inertial, Num, Origin, RobotModel

DRAKE_NS = "http://drake.mit.edu"


def fmt(x: Num) -> str:
    """Text of a number: data floats exactly (shortest round-trip repr), computed ones to 10
    significant digits; integral values without a trailing ``.0``; no negative zero."""
    if isinstance(x, Computed):
        v = float(x.value)
        if not math.isfinite(v):
            raise ValueError(f"non-finite computed value {v}")
        s = format(v, ".10g")
    else:
        v = float(x)
        if not math.isfinite(v):
            raise ValueError(f"non-finite value {v}")
        s = repr(v)
    if "e" not in s and "." in s:
        s = s.rstrip("0").rstrip(".")
    if s in ("-0", "-0.0", ""):
        s = "0"
    return s


def fmt_vec(values) -> str:
    return " ".join(fmt(v) for v in values)


def _origin(parent: ET.Element, origin: Origin) -> None:
    ET.SubElement(parent, "origin", {"xyz": fmt_vec(origin.xyz), "rpy": fmt_vec(origin.rpy)})


def _shape(parent: ET.Element, g: Geometry) -> None:
    geo = ET.SubElement(parent, "geometry")
    s = g.shape
    if s.kind == "box":
        ET.SubElement(geo, "box", {"size": fmt_vec(s.size)})
    elif s.kind == "cylinder":
        ET.SubElement(geo, "cylinder", {"radius": fmt(s.radius), "length": fmt(s.length)})
    elif s.kind == "sphere":
        ET.SubElement(geo, "sphere", {"radius": fmt(s.radius)})
    elif s.kind == "capsule":
        ET.SubElement(geo, "drake:capsule", {"radius": fmt(s.radius), "length": fmt(s.length)})
    else:
        raise ValueError(f"unknown shape {s.kind!r}")


def _inertial(parent: ET.Element, inertial: Inertial) -> None:
    el = ET.SubElement(parent, "inertial")
    _origin(el, inertial.origin)
    ET.SubElement(el, "mass", {"value": fmt(inertial.mass)})
    ET.SubElement(
        el,
        "inertia",
        {
            "ixx": fmt(inertial.ixx),
            "ixy": fmt(inertial.ixy),
            "ixz": fmt(inertial.ixz),
            "iyy": fmt(inertial.iyy),
            "iyz": fmt(inertial.iyz),
            "izz": fmt(inertial.izz),
        },
    )


def to_urdf(model: RobotModel) -> str:
    """URDF text of ``model`` (UTF-8, 2-space indentation, trailing newline)."""
    robot = ET.Element("robot", {"name": model.name, "xmlns:drake": DRAKE_NS})
    for m in model.materials:
        mat = ET.SubElement(robot, "material", {"name": m.name})
        ET.SubElement(mat, "color", {"rgba": " ".join(fmt(c) for c in m.rgba)})

    for link in model.links:
        if link.comment:
            robot.append(ET.Comment(f" {link.comment} "))
        el = ET.SubElement(robot, "link", {"name": link.name})
        if link.inertial is not None:
            _inertial(el, link.inertial)
        for g in link.geometries:
            if g.visual:
                vis = ET.SubElement(el, "visual", {"name": f"{g.name}_visual"})
                _origin(vis, g.origin)
                _shape(vis, g)
                if g.material:
                    ET.SubElement(vis, "material", {"name": g.material})
        for g in link.geometries:
            if g.collision:
                col = ET.SubElement(el, "collision", {"name": f"{g.name}_collision"})
                _origin(col, g.origin)
                _shape(col, g)

    for j in model.joints:
        if j.comment:
            robot.append(ET.Comment(f" {j.comment} "))
        el = ET.SubElement(robot, "joint", {"name": j.name, "type": j.type})
        _origin(el, j.origin)
        ET.SubElement(el, "parent", {"link": j.parent})
        ET.SubElement(el, "child", {"link": j.child})
        if j.type != "fixed":
            ET.SubElement(el, "axis", {"xyz": fmt_vec(j.axis)})
            limit = {
                "lower": fmt(j.lower),
                "upper": fmt(j.upper),
                "velocity": fmt(j.velocity),
                "effort": fmt(j.effort),
            }
            if j.acceleration is not None:
                limit["drake:acceleration"] = fmt(j.acceleration)
            ET.SubElement(el, "limit", limit)
            if j.damping is not None:
                ET.SubElement(el, "dynamics", {"damping": fmt(j.damping)})

    for a in model.actuators:
        tr = ET.SubElement(robot, "transmission", {"name": f"{a.joint}_transmission"})
        ET.SubElement(tr, "type").text = "transmission_interface/SimpleTransmission"
        jt = ET.SubElement(tr, "joint", {"name": a.joint})
        ET.SubElement(jt, "hardwareInterface").text = "hardware_interface/EffortJointInterface"
        act = ET.SubElement(tr, "actuator", {"name": a.name})
        if a.rotor_inertia is not None:
            ET.SubElement(act, "drake:rotor_inertia", {"value": fmt(a.rotor_inertia)})
        if a.gear_ratio is not None:
            ET.SubElement(act, "drake:gear_ratio", {"value": fmt(a.gear_ratio)})
        if a.p_gain is not None:
            ET.SubElement(act, "drake:controller_gains", {"p": fmt(a.p_gain), "d": fmt(a.d_gain)})

    for group, members in model.collision_filter_groups:
        el = ET.SubElement(robot, "drake:collision_filter_group", {"name": group})
        for m in members:
            ET.SubElement(el, "drake:member", {"link": m})
        ET.SubElement(el, "drake:ignored_collision_filter_group", {"name": group})

    ET.indent(robot, space="  ")
    body = ET.tostring(robot, encoding="unicode")
    header = "\n".join(f"  {line}".rstrip() for line in model.header.strip("\n").splitlines())
    return f'<?xml version="1.0" encoding="utf-8"?>\n<!--\n{header}\n-->\n{body}\n'
