"""Workpiece poses as signals: the ground truth from the plant, and any pose as a 6-vector."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import BasicVector, Context, LeafSystem


def pose_vector(X: RigidTransform) -> np.ndarray:
    """6-vector xyz + Drake RollPitchYaw of X (NaN when X is non-finite)."""
    if not np.all(np.isfinite(X.GetAsMatrix4())):
        return np.full(6, np.nan)
    return np.concatenate([X.translation(), RollPitchYaw(X.rotation()).vector()])


class WorkpiecePoseFromPlant(LeafSystem):
    """Ground-truth workpiece pose: a body's pose from the plant's "body_poses".

    Outputs "X_WO" (abstract RigidTransform) and "X_WO_vector" (6: xyz + Drake RollPitchYaw),
    "valid" (1, always 1) and "fitness" (1, always 1: a perfect registration).
    """

    def __init__(self, body_index) -> None:
        super().__init__()
        self._i = int(body_index)
        self._poses = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareAbstractOutputPort("X_WO", lambda: AbstractValue.Make(RigidTransform()),
                                       self._calc_X)
        self.DeclareVectorOutputPort("X_WO_vector", 6, self._calc_vec)
        self.DeclareVectorOutputPort("valid", 1, lambda c, o: o.SetFromVector([1.0]),
                                     {self.nothing_ticket()})
        self.DeclareVectorOutputPort("fitness", 1, lambda c, o: o.SetFromVector([1.0]),
                                     {self.nothing_ticket()})

    def _calc_X(self, context: Context, out: AbstractValue) -> None:
        out.set_value(self._poses.Eval(context)[self._i])

    def _calc_vec(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector(pose_vector(self._poses.Eval(context)[self._i]))


class PoseToVector(LeafSystem):
    """Abstract RigidTransform -> 6-vector xyz + Drake RollPitchYaw (NaN when non-finite)."""

    def __init__(self) -> None:
        super().__init__()
        self._X = self.DeclareAbstractInputPort("X", AbstractValue.Make(RigidTransform()))
        self.DeclareVectorOutputPort("vector", 6, lambda c, o: o.SetFromVector(pose_vector(self._X.Eval(c))))
