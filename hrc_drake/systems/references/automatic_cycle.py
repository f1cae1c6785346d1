"""Reference generator of the automatic operation (000_a0458bdf489b65e5.txt §3.4.2).

For each pre-established surface point P_k (cyclically, k = 0, 1, ..., N−1, 0, ...) the tool
position reference p̄_ref goes through four stages:

  1. fast approach to the approach point A_k = P_k + h n_k, at a distance h
     (`approach_distance`) from the surface along its outward normal n_k;
  2. slow linear approach from A_k to P_k;
  3. dwell at P_k for `dwell_time` ("kept still during a time lapse");
  4. slow linear retreat from P_k back to A_k;
then stage 1 of the next point. When manual guidance interrupts (mode = 1), the cycle pauses; when
the automatic mode comes back, "it resumes the stage where it was before the interruption".
A hold of the control levels (input "hold" ≥ 0.5: stale vision, non-finite sensors; the project's
rule, hrc_drake/levels/hold.py) pauses it the same way, so that the cycle's time does not run on
while the robot is stopped.

Readings chosen (the paper gives no trajectory law, speeds or distances):
- Every stage is a straight segment in the workpiece frame O from a start to the stage's target,
  with the smooth time law s(u) = 10u³ − 15u⁴ + 6u⁵ (zero velocity and acceleration at both
  ends, so the backward differences of Level 3 see no steps) and duration T = 1.875 L / v, so
  that the peak speed equals the configured speed v (fast for stage 1, slow for 2-4). Stage 3's
  target is P_k, its motion part is empty when entered from stage 2, followed by the dwell.
- Points, normals and segment starts are kept in O and mapped to world with the current X_WO at
  every tick, so the cycle follows a relocated workpiece.
- Resume: while paused, the segment start is reset every tick to the tool position (in O) and
  the segment timer to 0; on resuming, the current stage restarts from where the operator left
  the tool (stage 3: back to P_k at slow speed, then the full dwell again, so the treatment
  time at the point is always complete).
- Stages 1 and 4 end when their timer has reached T (time based). Stages 2 and 3 (with
  `reach_distance`) also wait, after their motion, until the tool point is within reach_distance
  of P_k before the dwell starts ("the tool is taken to the point", then "kept still", §3.4.2):
  Level 1 lets the tool approach the surface only as fast as (d − ε_d)/K_d1 (000 Eq 10), so a
  purely time-based dwell would start, and could end, with the tool still centimetres away. The
  wait is capped by `reach_timeout` (then the dwell starts anyway). Level 1 keeps the tool at ε_d
  from the surface, so P_k itself is never reached exactly: reach_distance must exceed ε_d.
  reach_distance None = purely time based.
- The "p_ref_position" output depends on the discrete state, X_WO and tool_p_W (before the
  first tick it is the tool position itself), never on "mode", so the loop
  Level 3 mode → cycle → Level 3 has no direct feedthrough.
- Normals: given per point (`normals_O`, unit vectors in O pointing out of the surface, the side
  the tool works from); None means the workpiece +z axis for every point (the door panel's O
  frame has z along the outward skin normal at its crown).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from hrc_drake.control.min_jerk import MIN_JERK_PEAK_RATE, min_jerk

# Discrete state layout: [stage (1-4), point index, timer (s), start_O (3), initialized,
# waited for the tool (s), reached in this stage (0/1)].
_STAGE, _POINT, _TIMER = 0, 1, 2
_START = slice(3, 6)
_INIT = 6
_WAIT, _REACHED = 7, 8


def smooth_step(u: float) -> float:
    """s(u) = 10u³ − 15u⁴ + 6u⁵ on [0, 1] (clamped outside): hrc_drake.control.min_jerk."""
    return min_jerk(u)[0]


def segment_duration(length: float, speed: float) -> float:
    """Duration (s) of a segment of `length` (m) whose peak speed under `smooth_step` is `speed`."""
    return MIN_JERK_PEAK_RATE * length / speed


class AutomaticCycle(LeafSystem):
    """Four-stage, resumable cycle over the configured surface points (000 §3.4.2).

    Inputs:  "mode" (1: ≥ 0.5 manual → pause), "X_WO" (abstract RigidTransform),
             "tool_p_W" (3), "hold" (1: ≥ 0.5 the levels hold the robot → pause; optional,
             unconnected = 0).
    Outputs: "p_ref_position" (3, world), "auto_stage" (1: 1-4), "auto_point" (1: 0-based index
             into `points_O`).
    Discrete state (period T_s): [stage, point, timer, segment start in O (3), initialized,
    wait (s), reached].
    `reach_distance` (m, None = time based) and `reach_timeout` (s): see the module docstring.
    """

    def __init__(self, points_O: Sequence[ArrayLike], normals_O: Sequence[ArrayLike] | None,
                 approach_distance: float, fast_speed: float, slow_speed: float,
                 dwell_time: float, T_s: float, reach_distance: float | None = None,
                 reach_timeout: float = 10.0) -> None:
        super().__init__()
        P = np.asarray(points_O, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] == 0 or not np.all(np.isfinite(P)):
            raise ValueError(f"points_O must be a non-empty list of finite xyz, got {points_O!r}")
        if normals_O is None:
            Nn = np.tile([0.0, 0.0, 1.0], (P.shape[0], 1))
        else:
            Nn = np.asarray(normals_O, dtype=float)
            if Nn.shape != P.shape or not np.all(np.isfinite(Nn)):
                raise ValueError("normals_O must give one finite 3-vector per point")
            norms = np.linalg.norm(Nn, axis=1)
            if np.any(norms < 1e-9):
                raise ValueError("normals_O has a zero vector")
            Nn = Nn / norms[:, None]
        for name, val, strict in (("approach_distance", approach_distance, False),
                                  ("fast_speed", fast_speed, True),
                                  ("slow_speed", slow_speed, True),
                                  ("dwell_time", dwell_time, False), ("T_s", T_s, True)):
            v = float(val)
            if not np.isfinite(v) or v < 0.0 or (strict and v == 0.0):
                raise ValueError(f"{name} must be {'> 0' if strict else '>= 0'}, got {val!r}")
        if reach_distance is not None and not (np.isfinite(reach_distance) and reach_distance > 0.0):
            raise ValueError(f"reach_distance must be > 0 or None, got {reach_distance!r}")
        if not (np.isfinite(reach_timeout) and reach_timeout >= 0.0):
            raise ValueError(f"reach_timeout must be >= 0, got {reach_timeout!r}")
        self._reach = None if reach_distance is None else float(reach_distance)
        self._reach_timeout = float(reach_timeout)
        self._P = P
        self._A = P + float(approach_distance) * Nn
        self._fast = float(fast_speed)
        self._slow = float(slow_speed)
        self._dwell = float(dwell_time)
        self._T_s = float(T_s)
        self._mode = self.DeclareVectorInputPort("mode", 1)
        self._X_WO = self.DeclareAbstractInputPort("X_WO", AbstractValue.Make(RigidTransform()))
        self._tool = self.DeclareVectorInputPort("tool_p_W", 3)
        self._hold = self.DeclareVectorInputPort("hold", 1)
        x0 = np.zeros(9)
        x0[_STAGE] = 1.0
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(self._T_s, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "p_ref_position", 3, self._calc_p_ref,
            {self.xd_ticket(), self._X_WO.ticket(), self._tool.ticket()})
        self.DeclareVectorOutputPort(
            "auto_stage", 1, lambda c, o: o.SetAtIndex(0, self._x(c)[_STAGE]), {self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "auto_point", 1, lambda c, o: o.SetAtIndex(0, self._x(c)[_POINT]), {self.xd_ticket()})

    @property
    def num_points(self) -> int:
        return int(self._P.shape[0])

    def targets_O(self, point: int) -> tuple[np.ndarray, np.ndarray]:
        """(surface point P_k, approach point A_k) in O."""
        return self._P[point].copy(), self._A[point].copy()

    def _x(self, context: Context) -> np.ndarray:
        return context.get_discrete_state(self._state).CopyToVector()

    def _stage_target(self, stage: int, point: int) -> np.ndarray:
        return self._A[point] if stage in (1, 4) else self._P[point]

    def _stage_duration(self, stage: int, point: int, start: np.ndarray) -> tuple[float, float]:
        """(motion duration, total duration) of `stage` from `start`."""
        L = float(np.linalg.norm(self._stage_target(stage, point) - start))
        T_move = segment_duration(L, self._fast if stage == 1 else self._slow)
        return T_move, T_move + (self._dwell if stage == 3 else 0.0)

    def _position_O(self, x: np.ndarray) -> np.ndarray:
        stage, point = int(round(x[_STAGE])), int(round(x[_POINT]))
        start = x[_START]
        target = self._stage_target(stage, point)
        T_move, _ = self._stage_duration(stage, point, start)
        s = 1.0 if T_move <= 0.0 else smooth_step(x[_TIMER] / T_move)
        return start + s * (target - start)

    def _calc_p_ref(self, context: Context, output: BasicVector) -> None:
        x = self._x(context)
        if x[_INIT] < 0.5:
            output.SetFromVector(self._tool.Eval(context))
            return
        X_WO: RigidTransform = self._X_WO.Eval(context)
        output.SetFromVector(X_WO.multiply(self._position_O(x)))

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = self._x(context)
        X_WO: RigidTransform = self._X_WO.Eval(context)
        tool = np.asarray(self._tool.Eval(context), dtype=float)
        mode = float(self._mode.Eval(context)[0])
        pose_ok = bool(np.all(np.isfinite(X_WO.GetAsMatrix4())))
        tool_ok = bool(np.all(np.isfinite(tool)))
        if not (pose_ok and np.isfinite(mode)):
            return  # freeze: nothing trustworthy to advance with
        held = self._hold.HasValue(context) and not float(self._hold.Eval(context)[0]) < 0.5
        paused = mode >= 0.5 or held
        if x[_INIT] < 0.5 or paused:
            # Start (or pause): the current stage's segment restarts from the tool position.
            if tool_ok:
                x[_START] = X_WO.inverse().multiply(tool)
                x[_TIMER] = 0.0
                x[_INIT] = 1.0
                x[_WAIT] = x[_REACHED] = 0.0
        else:
            stage, point = int(round(x[_STAGE])), int(round(x[_POINT]))
            T_move, T_total = self._stage_duration(stage, point, x[_START])
            gated = (self._reach is not None and stage in (2, 3) and x[_REACHED] < 0.5
                     and x[_TIMER] >= T_move)
            if gated and tool_ok and float(np.linalg.norm(X_WO.inverse().multiply(tool)
                                                          - self._P[point])) <= self._reach:
                x[_REACHED] = 1.0
                gated = False
            if gated and x[_WAIT] < self._reach_timeout:
                x[_WAIT] += self._T_s      # motion done, the tool not yet at P_k: wait
            elif x[_TIMER] >= T_total:
                x[_START] = self._stage_target(stage, point)
                x[_TIMER] = 0.0
                x[_WAIT] = 0.0
                x[_REACHED] = 1.0 if stage == 2 and x[_REACHED] > 0.5 else 0.0
                if stage < 4:
                    x[_STAGE] = stage + 1
                else:
                    x[_STAGE] = 1.0
                    x[_POINT] = (point + 1) % self.num_points
            else:
                x[_TIMER] += self._T_s
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)
