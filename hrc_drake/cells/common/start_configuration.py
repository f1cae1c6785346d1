"""The start configuration of an arm: its tool at a point, its tool axis along a direction."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.solvers import Solve


def solve_start_configuration(control_plant: MultibodyPlant, tcp: Frame, p_W: ArrayLike,
                              n_W: ArrayLike, q_guess: ArrayLike) -> np.ndarray:
    """q with the tool point at p_W (±10 µm) and the tool z axis along n_W (yaw free), nearest
    to q_guess; RuntimeError when Drake's IK finds none."""
    ik = InverseKinematics(control_plant)
    p = np.asarray(p_W, float)
    ik.AddPositionConstraint(tcp, np.zeros(3), control_plant.world_frame(), p - 1e-5, p + 1e-5)
    ik.AddAngleBetweenVectorsConstraint(control_plant.world_frame(), np.asarray(n_W, float),
                                        tcp, np.array([0.0, 0.0, 1.0]), 0.0, 1e-4)
    prog = ik.prog()
    q_guess = np.asarray(q_guess, float)
    prog.SetInitialGuess(ik.q(), q_guess)
    prog.AddQuadraticErrorCost(np.eye(len(q_guess)), q_guess, ik.q())
    res = Solve(prog)
    if not res.is_success():
        raise RuntimeError(f"no IK solution for the start tool position {list(p)}")
    return res.GetSolution(ik.q())
