"""The start configuration of an arm by Drake's IK: its tool at a point with the tool axis along a
direction (yaw free), or its tool frame at a full pose; nearest to a guess."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.solvers import Solve


def _solve_nearest(ik: InverseKinematics, q_guess: ArrayLike, what: str) -> np.ndarray:
    """Solves `ik` with a quadratic cost towards q_guess (also the initial guess)."""
    prog = ik.prog()
    q_guess = np.asarray(q_guess, float)
    prog.SetInitialGuess(ik.q(), q_guess)
    prog.AddQuadraticErrorCost(np.eye(len(q_guess)), q_guess, ik.q())
    res = Solve(prog)
    if not res.is_success():
        raise RuntimeError(f"no IK solution for {what}")
    return res.GetSolution(ik.q())


def solve_start_configuration(control_plant: MultibodyPlant, tcp: Frame, p_W: ArrayLike,
                              n_W: ArrayLike, q_guess: ArrayLike) -> np.ndarray:
    """q with the tool point at p_W (±10 µm) and the tool z axis along n_W (yaw free), nearest
    to q_guess; RuntimeError when Drake's IK finds none."""
    ik = InverseKinematics(control_plant)
    p = np.asarray(p_W, float)
    ik.AddPositionConstraint(tcp, np.zeros(3), control_plant.world_frame(), p - 1e-5, p + 1e-5)
    ik.AddAngleBetweenVectorsConstraint(control_plant.world_frame(), np.asarray(n_W, float),
                                        tcp, np.array([0.0, 0.0, 1.0]), 0.0, 1e-4)
    return _solve_nearest(ik, q_guess, f"the start tool position {list(p)}")


def solve_frame_pose(control_plant: MultibodyPlant, frame: Frame, X_WF: RigidTransform, q_guess: ArrayLike,
                     tol_pos: float = 1e-5, tol_rot: float = 1e-4) -> np.ndarray:
    """q with `frame` at X_WF (position ± tol_pos m, orientation ± tol_rot rad), nearest to
    q_guess; RuntimeError when Drake's IK finds none."""
    ik = InverseKinematics(control_plant)
    p = X_WF.translation()
    ik.AddPositionConstraint(frame, np.zeros(3), control_plant.world_frame(), p - tol_pos, p + tol_pos)
    ik.AddOrientationConstraint(control_plant.world_frame(), X_WF.rotation(), frame, RotationMatrix(), tol_rot)
    return _solve_nearest(ik, q_guess, f"{frame.name()} at {list(p)}")
