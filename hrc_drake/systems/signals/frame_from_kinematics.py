"""A frame fixed on an arm's tool, from that arm's controller kinematics: 003_add137451ab957de.txt
Table 2 lines 3-4 (GetWRPose, PoseToPositionAndRot): the STR's boundary frame on the board is
computed from the WR's pose p_w (its controller's own kinematics of the measured joints), not
from a sensor of the board."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from hrc_drake.systems.controller.types import Kinematics
from hrc_drake.systems.signals.pose_vector import pose_vector


class FrameFromKinematics(LeafSystem):
    """Input "kinematics" (abstract Kinematics of an arm, tool frame T); outputs "X_WB" (abstract
    RigidTransform: X_WT · X_TB, NaN when the kinematics are not finite) and "X_WB_vector" (6:
    xyz + Drake RollPitchYaw)."""

    def __init__(self, X_TB: RigidTransform) -> None:
        super().__init__()
        self._X_TB = RigidTransform(X_TB)
        self._kin = self.DeclareAbstractInputPort("kinematics", AbstractValue.Make(Kinematics.empty(1)))
        self.DeclareAbstractOutputPort("X_WB", lambda: AbstractValue.Make(RigidTransform()), self._calc)
        self.DeclareVectorOutputPort("X_WB_vector", 6, self._calc_vec)

    def frame(self, context: Context) -> RigidTransform:
        k: Kinematics = self._kin.Eval(context)
        R, p = np.asarray(k.R_WT, float), np.asarray(k.p_WT, float)
        if not (np.all(np.isfinite(R)) and np.all(np.isfinite(p))):
            return _nan_transform()
        return RigidTransform(RotationMatrix(R), p).multiply(self._X_TB)

    def _calc(self, context: Context, out: AbstractValue) -> None:
        out.set_value(self.frame(context))

    def _calc_vec(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector(pose_vector(self.frame(context)))


def _nan_transform() -> RigidTransform:
    """A RigidTransform whose translation is NaN (a rotation cannot be NaN in Drake): downstream
    finiteness checks see it."""
    X = RigidTransform()
    X.set_translation(np.full(3, np.nan))
    return X
