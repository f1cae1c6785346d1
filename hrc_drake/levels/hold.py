"""Holding equation that a level outputs when its inputs are not usable.

Project rule (no paper equation): non-finite force, distance, normal or pose never reach the
joint commands. A level whose inputs are non-finite (or whose `Kinematics` is flagged invalid)
replaces its own equation by a "stop" equation and flags it:

    J q̈_c = −K_hold ṗ        (6 rows; decelerates the whole tool pose to rest, time constant
                               1/K_hold, using the analytic Jacobian of 000 Eq 2)
    I q̈_c = −K_hold q̇        (joint space, when the Kinematics itself is invalid or non-finite)

Because the equation is a full stop, it takes all the degrees of freedom it can at its priority;
the levels above keep their own (valid) equations.
"""

from __future__ import annotations

import math

import numpy as np

from hrc_drake.systems.controller.types import Kinematics, TaskEquation

#: Gain of the holding equation (1/s). Not from the papers: 5 s⁻¹ stops a 0.1 m/s tool in
#: about 0.6 s (95 %) without exceeding 0.5 m/s² of commanded Cartesian deceleration.
DEFAULT_HOLD_GAIN: float = 5.0


def all_finite(*arrays: object) -> bool:
    """True when every argument converts to a finite float array.

    One reduction per argument (every level calls this on every tick): a NaN or an infinity
    anywhere makes the sum non-finite; only then, or when finite values overflow the sum, are
    the elements checked one by one."""
    for a in arrays:
        if isinstance(a, float):
            if not math.isfinite(a):
                return False
            continue
        try:
            arr = a if isinstance(a, np.ndarray) and a.dtype == np.float64 else np.asarray(a, dtype=float)
        except (TypeError, ValueError):
            return False
        if not math.isfinite(arr.sum()) and not np.isfinite(arr).all():
            return False
    return True


def kinematics_usable(kin: Kinematics) -> bool:
    """True when `kin` is flagged valid and all of its arrays are finite."""
    return bool(kin.valid) and all_finite(kin.q, kin.qd, kin.p, kin.pd, kin.J, kin.J_n,
                                          kin.R_WT, kin.p_WT)


def hold_equation(kin: Kinematics, n: int, gain: float = DEFAULT_HOLD_GAIN,
                  name: str = "hold") -> TaskEquation:
    """Stop equation (see module docstring), flagged with diagnostics["hold"] = 1."""
    if kinematics_usable(kin):
        A = np.array(kin.J, dtype=float, copy=True)
        b = -gain * np.asarray(kin.pd, dtype=float)
    else:
        A = np.eye(n)
        qd = np.asarray(kin.qd, dtype=float)
        b = -gain * qd if qd.shape == (n,) and all_finite(qd) else np.zeros(n)
    return TaskEquation(A=A, b=b, name=name, diagnostics={"hold": 1.0})
