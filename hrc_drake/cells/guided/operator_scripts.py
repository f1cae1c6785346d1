"""The scripted operator of the guided-treatment experiments (001_920554ab7f6b80e6.txt §7.3):
strokes of the hand on the T handle over the plate, as a person polishing it would make them.

001 gives no path (its Fig. 7 is the tool trajectory the operator produced). Chosen here: a
boustrophedon over the plate, in strokes of 10 cm along its long side and 1.5-2 cm across,
each a minimum-jerk leg (people move point to point with bell-shaped speed profiles), peak hand
speed speed_scale × 0.1 m/s (the stroke corners are the cell config's operator.table_strokes and
held_strokes: along the plate's long side, W x, and across it; the tool centre stays > 1 cm
inside the plate's edges from a grab point near the plate centre); the hand grabs the handle, makes the strokes, comes back near where
it started and lets go. The hand is the spring-damper of hrc_drake/systems/operator/hand_model.py
(300 N/m: a lateral lead of 1 cm = 3 N = F_l,0), so the force on the handle is what the path
demands, tens of N at most (the hand's saturation).
"""

from __future__ import annotations

import math

import numpy as np

from hrc_drake.control.min_jerk import MIN_JERK_PEAK_RATE
from hrc_drake.systems.operator.hand_model import HandSegment, HandWaypoint

#: Peak hand speed of a leg at speed_scale = 1 (m/s).
PEAK_SPEED = 0.10
#: Pause at each corner (s): the hand stops there (minimum-jerk legs end at rest).
CORNER_PAUSE = 0.3


def stroke_segment(t_attach: float, strokes, speed_scale: float = 1.0,
                   settle: float = 0.5) -> HandSegment:
    """A hand segment that grabs the handle at t_attach, holds still for `settle` s, then moves
    through `strokes` (xy displacements, m; z kept) with minimum-jerk legs of peak speed
    speed_scale × PEAK_SPEED, pausing CORNER_PAUSE at each corner, and lets go after the last."""
    if not (math.isfinite(speed_scale) and speed_scale > 0):
        raise ValueError(f"speed_scale must be > 0 (got {speed_scale})")
    v = PEAK_SPEED * speed_scale
    t = t_attach + settle
    p_prev = np.zeros(2)
    waypoints = [HandWaypoint(t=t, p=[0.0, 0.0, 0.0])]
    for xy in strokes:
        p = np.asarray(xy, float)
        t += MIN_JERK_PEAK_RATE * float(np.linalg.norm(p - p_prev)) / v
        waypoints.append(HandWaypoint(t=t, p=[float(p[0]), float(p[1]), 0.0]))
        t += CORNER_PAUSE
        waypoints.append(HandWaypoint(t=t, p=[float(p[0]), float(p[1]), 0.0]))
        p_prev = p
    return HandSegment(t_attach=t_attach, t_detach=t, waypoints=waypoints)


def stroke_extent(strokes) -> tuple[float, float]:
    """The hand path's extent along W x and W y (m), the start (0, 0) included."""
    p = np.vstack([[0.0, 0.0], np.asarray(strokes, float)])
    return float(np.ptp(p[:, 0])), float(np.ptp(p[:, 1]))


class TreatmentTimeline:
    """When what happens in `guided-treatment` (s), from the cell config: the first grasp
    (operator.t_attach, table strokes), its release, the lift (plate.lift_time, lift_duration),
    the second grasp (regrab_delay after the plate is held, held strokes) and its release."""

    def __init__(self, cfg) -> None:
        op, plate = cfg.operator, cfg.plate
        self.table = stroke_segment(op.t_attach, op.table_strokes, op.speed_scale)
        self.lift_start = plate.lift_time
        self.held_from = plate.lift_time + plate.lift_duration
        self.held = stroke_segment(self.held_from + op.regrab_delay, op.held_strokes, op.speed_scale)
        self.releases = (self.table.t_detach, self.held.t_detach)


#: Seconds between a release and the lift (the tool must come to rest first, 001 §7.3 "smoothly
#: stops") and after the last release (the run's end).
STOP_TIME = 3.0


def lift_time_after_table_phase(cfg) -> float:
    """The lift time that leaves STOP_TIME + 0.5 s after the first release."""
    seg = stroke_segment(cfg.operator.t_attach, cfg.operator.table_strokes, cfg.operator.speed_scale)
    return seg.t_detach + STOP_TIME + 0.5
