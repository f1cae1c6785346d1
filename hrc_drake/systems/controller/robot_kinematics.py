"""Robot kinematics once per evaluation: pose, analytic and tool-frame Jacobians (000 Eqs 1-2).

`RobotKinematics` turns the measured robot state (q, q̇) into one abstract `Kinematics` value that
every priority level reads (000 Table 1 lines 3-4: p = l(q), ṗ = J q̇). Kinematics are computed
with Drake on a private *control plant* (robot + tool, no world clutter); the orientation
parametrization of the controllers (R_WT = R_WN Rx(α) Ry(β) Rz(γ), see
hrc_drake/control/orientation.py) is applied on top of Drake's geometric Jacobian:

    J_W   = CalcJacobianSpatialVelocity(q, kV, tool frame, origin, W, W)     (6, n), [J_ω; J_v]
    p     = [p_WT, α, β, γ],  (α, β, γ) = angles_from_rotation(R_WN^T R_WT)  (000 Eq 1)
    J     = [J_v ; E(α, β)^-1 R_WN^T J_ω,W]   analytic Jacobian of p           (000 Eq 2)
    J_n   = [R_WT^T J_v ; R_WT^T J_ω,W]       geometric Jacobian, tool frame   (000 Eq 20)
    ṗ     = J q̇,   tool twist in the tool frame v_n = J_n q̇ (linear first)
    J̇_v q̇ = CalcBiasTranslationalAcceleration(q, q̇, tool point, W)          (000 Eq 3's J̇ q̇)

Jacobians are taken with respect to the generalized velocities (kV); the control plant is
expected to have q̇ = v (revolute/prismatic joints only), which is checked at construction.

The computation is done once per context and cached (the output port "kinematics" depends on the
"state" input only); the vector outputs read that cached value, so one controller tick costs one
Drake Jacobian evaluation however many levels and loggers read the kinematics.

Validity: `Kinematics.valid` is False (and J, J_n, p zeroed) when q or q̇ is non-finite, and
False (with finite values, cos β clamped) at the representation singularity |cos β| < min_cos_beta
of the pose parametrization, where E is not invertible. The levels must then hold.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, JacobianWrtVariable
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from hrc_drake.control.orientation import (
    COS_BETA_MIN,
    angles_from_rotation,
    angular_rate_matrix_inverse,
)
from hrc_drake.systems.controller.types import Kinematics


class RobotKinematics(LeafSystem):
    """q, q̇ -> Kinematics (pose p, ṗ, analytic J, tool-frame J_n, R_WT) on a control plant.

    Input port:
        "state" (2n): [q, q̇] of the robot, in the control plant's position/velocity order.
    Output ports:
        "kinematics" (abstract `Kinematics`), "pose" (6: p = [x y z α β γ]),
        "tool_p_W" (3: tool point in world, m), "tool_rpy_W" (3: Drake RollPitchYaw of R_WT, rad;
        for logging only, never used by the controllers), "tool_twist_T" (6: J_n q̇ =
        [v_x v_y v_z ω_x ω_y ω_z] in the tool frame), "tool_z_W" (3: the tool's z axis in world,
        the third column of R_WT), "valid" (1: 1.0 when `Kinematics.valid`).
    """

    def __init__(
        self,
        control_plant: MultibodyPlant,
        tool_frame: Frame,
        R_WN: RotationMatrix | np.ndarray,
        min_cos_beta: float = COS_BETA_MIN,
    ) -> None:
        """
        Args:
            control_plant: finalized plant of robot + tool only (world = robot base frame's world).
            tool_frame: frame of ``control_plant`` at the tool point (TCP): in the sanding cell the
                rigid tip (end of the sander's backing, the disc protrudes beyond it), z out of
                the tool.
            R_WN: constant orientation reference of the cell (COMMON.md: default Rx(π)).
            min_cos_beta: |cos β| below this marks the representation singularity (valid=False).
                Default: hrc_drake.control.orientation.COS_BETA_MIN (1e-6).
        """
        super().__init__()
        if not control_plant.is_finalized():
            raise ValueError("control_plant must be finalized")
        n = control_plant.num_velocities()
        if control_plant.num_positions() != n:
            raise ValueError(
                f"control_plant must have q̇ = v (num_positions {control_plant.num_positions()} "
                f"!= num_velocities {n}); quaternion floating bases are not supported")
        if not min_cos_beta > 0.0:
            raise ValueError(f"min_cos_beta must be > 0, got {min_cos_beta}")
        self._plant = control_plant
        self._frame = tool_frame
        self._world = control_plant.world_frame()
        self._n = n
        R = R_WN.matrix() if isinstance(R_WN, RotationMatrix) else np.asarray(R_WN, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
            raise ValueError("R_WN must be a rotation matrix")
        self._R_WN = R.copy()
        self._R_NW = R.T.copy()
        self._min_cos = float(min_cos_beta)
        # Scratch context of the control plant (a workspace, fully overwritten on every
        # calculation; no simulation state lives here).
        self._plant_context = control_plant.CreateDefaultContext()
        self._origin = np.zeros(3)
        self._P = np.zeros((12, 6))  # scratch, see compute()
        self._P[0:3, 3:6] = np.eye(3)

        self._state_port = self.DeclareVectorInputPort("state", 2 * n)
        self._kin_port = self.DeclareAbstractOutputPort(
            "kinematics",
            lambda: AbstractValue.Make(Kinematics.empty(n)),
            self._calc_kinematics,
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())},
        )
        kin_ticket = {self._kin_port.cache_entry().ticket()}
        self.DeclareVectorOutputPort("pose", 6, self._calc_pose, kin_ticket)
        self.DeclareVectorOutputPort("tool_p_W", 3, self._calc_p, kin_ticket)
        self.DeclareVectorOutputPort("tool_rpy_W", 3, self._calc_rpy, kin_ticket)
        self.DeclareVectorOutputPort("tool_twist_T", 6, self._calc_twist, kin_ticket)
        self.DeclareVectorOutputPort("tool_z_W", 3, self._calc_z, kin_ticket)
        self.DeclareVectorOutputPort("valid", 1, self._calc_valid, kin_ticket)

    @property
    def num_joints(self) -> int:
        return self._n

    @property
    def R_WN(self) -> np.ndarray:
        return self._R_WN.copy()

    # ------------------------------------------------------------------ computation
    def compute(self, q: np.ndarray, qd: np.ndarray) -> Kinematics:
        """The kinematics at (q, q̇) (the same calculation as the output port, usable directly)."""
        n = self._n
        q = np.array(q, dtype=float).reshape(n)
        qd = np.array(qd, dtype=float).reshape(n)
        if not math.isfinite(float(q.sum() + qd.sum())):
            k = Kinematics.empty(n)
            k.q, k.qd = q, qd
            return k
        plant, ctx = self._plant, self._plant_context
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, qd)
        X_WT = self._frame.CalcPoseInWorld(ctx)
        J_W = plant.CalcJacobianSpatialVelocity(
            ctx, JacobianWrtVariable.kV, self._frame, self._origin, self._world, self._world)
        R_WT = X_WT.rotation().matrix()
        p_WT = X_WT.translation()
        alpha, beta, gamma = angles_from_rotation(self._R_NW @ R_WT)
        Einv, singular = angular_rate_matrix_inverse(alpha, beta, self._min_cos)
        # One product for both Jacobians: [J; J_n] = P [J_ω; J_v] with
        # P = [[0, I], [E^-1 R_WN^T, 0], [0, R_WT^T], [R_WT^T, 0]]   (12 x 6).
        P = self._P
        R_TW = R_WT.T
        P[3:6, 0:3] = Einv @ self._R_NW
        P[6:9, 3:6] = R_TW
        P[9:12, 0:3] = R_TW
        JJ = P @ J_W
        J = JJ[:6]
        p = np.array([p_WT[0], p_WT[1], p_WT[2], alpha, beta, gamma])
        a_bias = plant.CalcBiasTranslationalAcceleration(
            ctx, JacobianWrtVariable.kV, self._frame, self._origin, self._world, self._world)
        return Kinematics(q=q, qd=qd, p=p, pd=J @ qd, J=J, J_n=JJ[6:], R_WT=R_WT, p_WT=p_WT,
                          valid=not singular, a_bias_W=np.asarray(a_bias, dtype=float).reshape(3))

    def _calc_kinematics(self, context: Context, output: AbstractValue) -> None:
        x = self._state_port.Eval(context)
        output.set_value(self.compute(x[: self._n], x[self._n:]))

    def _kin(self, context: Context) -> Kinematics:
        return self._kin_port.Eval(context)

    def _calc_pose(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._kin(context).p)

    def _calc_p(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._kin(context).p_WT)

    def _calc_rpy(self, context: Context, output: BasicVector) -> None:
        k = self._kin(context)
        if not np.isfinite(k.q).all():
            output.SetFromVector(np.full(3, np.nan))
            return
        output.SetFromVector(RollPitchYaw(RotationMatrix(k.R_WT)).vector())

    def _calc_twist(self, context: Context, output: BasicVector) -> None:
        k = self._kin(context)
        output.SetFromVector(k.J_n @ k.qd)

    def _calc_z(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(np.asarray(self._kin(context).R_WT, float)[:, 2])

    def _calc_valid(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, 1.0 if self._kin(context).valid else 0.0)
