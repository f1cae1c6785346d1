"""The faults a campaign injects, per cell: which configuration keys a fault window sets, and
how the monitors of hrc_drake/sweep/invariants.py recognise that it was detected.

A fault window [t_start, t_end) of a kind becomes `--set` overrides of the cell's own fault
configuration (the same keys a user sets by hand):

- sanding_cell (000): guidance_nan / guidance_frozen: the guidance sensor outputs NaN / keeps
  its last reading (faults.force_nan, faults.force_freeze); camera_blocked: one camera (drawn)
  sees nothing; cameras_lost: every camera sees nothing (faults.cameras).
- guided_cell (001): treatment_nan / treatment_frozen / guide_nan / guide_frozen
  (faults.treatment_sensor, faults.guide_sensor; one window per sensor).
- bimanual_cell (003): treatment_nan / treatment_frozen (faults.treatment_sensor).

Windows that overlap (or come within RECOVERY_MARGIN of) an earlier one of the same trial, or
that use a sensor already given a window, are dropped at the draw, so that every injected fault
is monitored on its own: its detection, the stop and the resumption after it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

#: s: an injected window must start this long after the end of the previous one (the previous
#: fault's resumption is monitored in that time).
RECOVERY_MARGIN = 1.5


@dataclass(frozen=True)
class FaultKind:
    """One kind of fault of a cell.

    group: the signal group of the robot it stops ("robot", "str").
    sensor: "force" (a force/torque reading: the controller holds), "camera" (one camera:
        detected in vision/camera_ok, the estimate goes on with the others, no stop) or
        "cameras" (every camera: the estimate goes stale and the controller holds).
    target: the configuration key the window goes to.
    value: how the window is written there: "interval" (a [t_start, t_end] appended to a list),
        "camera_one" / "camera_all" (a CameraFaultConfig appended to a list), or "nan" / "frozen"
        (the sensor's single SensorFaultConfig).
    lifts: the cell's designed reaction to this fault takes the tool off the workpiece (the
        bimanual STR's retreat, hrc_drake/levels/treatment_force.py on_sensor_loss = "retreat"),
        so contact_true does not judge its window (hrc_drake/sweep/invariants.py).
    """

    name: str
    group: str
    sensor: str
    target: str
    value: str
    lifts: bool = False


_SANDING = (
    FaultKind("guidance_nan", "robot", "force", "faults.force_nan", "interval"),
    FaultKind("guidance_frozen", "robot", "force", "faults.force_freeze", "interval"),
    FaultKind("camera_blocked", "robot", "camera", "faults.cameras", "camera_one"),
    FaultKind("cameras_lost", "robot", "cameras", "faults.cameras", "camera_all"),
)
_GUIDED = (
    FaultKind("treatment_nan", "robot", "force", "faults.treatment_sensor", "nan"),
    FaultKind("treatment_frozen", "robot", "force", "faults.treatment_sensor", "frozen"),
    FaultKind("guide_nan", "robot", "force", "faults.guide_sensor", "nan"),
    FaultKind("guide_frozen", "robot", "force", "faults.guide_sensor", "frozen"),
)
_BIMANUAL = (
    FaultKind("treatment_nan", "str", "force", "faults.treatment_sensor", "nan", lifts=True),
    FaultKind("treatment_frozen", "str", "force", "faults.treatment_sensor", "frozen", lifts=True),
)
KINDS: dict[str, tuple[FaultKind, ...]] = {"sanding_cell": _SANDING, "guided_cell": _GUIDED,
                                           "bimanual_cell": _BIMANUAL, "dc_motor": ()}
#: the sanding cell's cameras (hrc_drake/cells/sanding/config.py sanding_cameras: a ring of 3)
SANDING_CAMERAS = ("cam0", "cam1", "cam2")


def fault_kinds(cell: str) -> list[str]:
    return [k.name for k in KINDS.get(cell, ())]


def fault_kind(cell: str, name: str) -> FaultKind:
    return next(k for k in KINDS[cell] if k.name == name)


def admit(cell: str, faults: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The drawn windows kept: none within RECOVERY_MARGIN of a kept one, one per sensor key
    that takes a single window. Each kept fault gets its FaultKind's fields and, for
    camera_blocked, the camera."""
    kept: list[dict[str, Any]] = []
    single_used: set[str] = set()
    for f in sorted(faults, key=lambda f: f["t_start"]):
        k = fault_kind(cell, f["kind"])
        if any(f["t_start"] < g["t_end"] + RECOVERY_MARGIN and g["t_start"] < f["t_end"] + RECOVERY_MARGIN
               for g in kept):
            continue
        single = k.value in ("nan", "frozen")
        if single and k.target in single_used:
            continue
        if single:
            single_used.add(k.target)
        g = dict(f)
        g.update(group=k.group, sensor=k.sensor, lifts=k.lifts)
        if k.value == "camera_one":
            g["camera"] = SANDING_CAMERAS[min(int(f["choice"] * len(SANDING_CAMERAS)), len(SANDING_CAMERAS) - 1)]
        kept.append(g)
    return kept


def fault_overrides(cell: str, faults: list[dict[str, Any]]) -> list[str]:
    """The `--set` overrides of the kept faults (admit) of one trial."""
    lists: dict[str, list] = {}
    out: list[str] = []
    for f in faults:
        k = fault_kind(cell, f["kind"])
        t0, t1 = f["t_start"], f["t_end"]
        if k.value == "interval":
            lists.setdefault(k.target, []).append([t0, t1])
        elif k.value in ("camera_one", "camera_all"):
            lists.setdefault(k.target, []).append(
                {"camera": f.get("camera", "all") if k.value == "camera_one" else "all",
                 "t_start": t0, "t_end": t1, "kind": "block"})
        else:
            out.append(f"{k.target}={json.dumps({'kind': k.value, 't_start': t0, 't_end': t1})}")
    out += [f"{key}={json.dumps(v)}" for key, v in lists.items()]
    return out
