"""PoseVelocity: the spatial velocity of the workpiece pose the controllers read.

000_a0458bdf489b65e5.txt Eqs 11 and 14 take the rates of the approach distance and of the
boundary function from the robot alone (ḋ = −nᵀ J_v q̇, σ̇_b = ∇σ_bᵀ J_v q̇): the workpiece is
assumed still while the constraints act. The door can be moved (000 §1.3.2, §5.1: the camera
network tracks it), and a constraint that ignores the motion is held relative to a frame that has
moved on: with φ = σ + K σ̇ held at 0 and the region moving at v along ∇σ, σ settles at −K ∇σ·v,
i.e. the tool trails a receding boundary by K_b1 v (1.6 s × 1 cm/s = 16 mm) and an approaching
surface comes K_d1 v closer than ε_d (2.5 s × 1 mm/s = ε_d). Level 1
(hrc_drake/levels/approach_and_boundary.py) therefore takes the rates relative to the workpiece,
with the workpiece's velocity from this system (not in 000).

The velocity is the backward difference, at the controller period T_s, of the pose that the
controllers read (the PoseSmoother's output, or the raw estimate without smoothing), so the
displacement the constraints integrate from it is the displacement of that pose, and its noise
integrates to the pose's own noise, never more. It is clipped to `speed_max` (m/s, of the
workpiece origin) and `turn_rate_max` (rad/s): a pose estimate that re-acquires after a loss jumps,
and the smoothed pose then sweeps across the jump faster than any person or stand moves a door.

Input "X_WO" (abstract RigidTransform). Output "V_WO" (6: ω_W (rad/s), v_W (m/s) of the workpiece
origin, both in the world frame), direct feedthrough: the difference between the pose now and the
pose at the previous tick (zero before the second tick, and zero while the pose is non-finite).
Discrete state (period T_s): [p_prev (3), R_prev (9, row-major), count].
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from hrc_drake.vision.tracker import velocity

_P, _R, _N = slice(0, 3), slice(3, 12), 12


def clip_norm(x: np.ndarray, limit: float) -> np.ndarray:
    """x scaled down to norm `limit` if it is longer."""
    n = float(np.linalg.norm(x))
    return x * (limit / n) if n > limit else x


def pose_velocity(X_prev: RigidTransform, X: RigidTransform, T_s: float, speed_max: float,
                  turn_rate_max: float) -> np.ndarray:
    """[ω_W, v_W] (6) taking X_prev to X over T_s (module docstring; the tracker's finite
    difference, hrc_drake/vision/tracker.py), clipped."""
    omega, v = velocity(X_prev.GetAsMatrix4(), 0.0, X.GetAsMatrix4(), T_s)
    return np.concatenate([clip_norm(omega, turn_rate_max), clip_norm(v, speed_max)])


class PoseVelocity(LeafSystem):
    """Backward-difference velocity of a RigidTransform signal (module docstring)."""

    def __init__(self, T_s: float, speed_max: float, turn_rate_max: float) -> None:
        """
        Args:
            T_s: period (s), the controller's.
            speed_max: largest speed reported for the origin (m/s), > 0.
            turn_rate_max: largest angular rate reported (rad/s), > 0.
        """
        super().__init__()
        for name, val in (("T_s", T_s), ("speed_max", speed_max), ("turn_rate_max", turn_rate_max)):
            if not (math.isfinite(val) and val > 0.0):
                raise ValueError(f"{name} must be > 0, got {val!r}")
        self._T_s, self._v_max, self._w_max = float(T_s), float(speed_max), float(turn_rate_max)
        self._in = self.DeclareAbstractInputPort("X_WO", AbstractValue.Make(RigidTransform()))
        x0 = np.zeros(13)
        x0[_R] = np.eye(3).reshape(-1)
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(T_s, 0.0, self._update)
        self.DeclareVectorOutputPort("V_WO", 6, self._calc, {self.xd_ticket(), self._in.ticket()})

    def _finite_input(self, context: Context) -> RigidTransform | None:
        X: RigidTransform = self._in.Eval(context)
        return X if np.all(np.isfinite(X.GetAsMatrix4())) else None

    def _calc(self, context: Context, out: BasicVector) -> None:
        x = context.get_discrete_state(self._state).get_value()
        X = self._finite_input(context)
        if X is None or x[_N] < 0.5:
            out.SetFromVector(np.zeros(6))
            return
        X_prev = RigidTransform(RotationMatrix(x[_R].reshape(3, 3)), x[_P])
        out.SetFromVector(pose_velocity(X_prev, X, self._T_s, self._v_max, self._w_max))

    def _update(self, context: Context, ds: DiscreteValues) -> None:
        X = self._finite_input(context)
        x = np.array(context.get_discrete_state(self._state).get_value())
        if X is None:
            x[_N] = 0.0          # a gap: the next finite pose starts a new difference
        else:
            x[_P] = X.translation()
            x[_R] = X.rotation().matrix().reshape(-1)
            x[_N] = 1.0
        ds.get_mutable_vector(self._state).SetFromVector(x)
