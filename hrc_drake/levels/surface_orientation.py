"""Level 2 of the sanding cell: keep the tool axis on the surface normal.

000_a0458bdf489b65e5.txt §3.3, Eq 19, Table 1 lines 2, 8-9, 12-13, 18-19, 35-36:

    o_ref = OrientationOfVector(n) = [α_ref, β_ref]                          (line 2)
    ȯ_ref = (o_ref − o_ref,prev)/T_s,   ö_ref = (ȯ_ref − ȯ_ref,prev)/T_s      (lines 8-9)
    e_o = o_ref − M_2 p,   ė_o = ȯ_ref − M_2 ṗ                                (lines 12-13)
    M_2 J q̈_c = ö_ref + K_d2 ė_o + K_p2 e_o + sign(ė_o + (K_p2/K_d2) e_o) u_2⁺  (Eq 19, 18-19)

with M_2 = [0 0 0 1 0 0; 0 0 0 0 1 0] selecting α, β of p = [x y z α β γ] in the project's
parametrization R_WT = R_WN Rx(α) Ry(β) Rz(γ) (hrc_drake/control/orientation.py), so that α, β
alone fix the tool z axis and γ is left to Level 3. n is a world vector; it is mapped to the N
frame with R_WNᵀ before `orientation_of_vector`.

Readings chosen (the paper is silent on them):
- Start-up of the backward differences: the first valid sample gives ȯ_ref = ö_ref = 0, the
  second gives ȯ_ref by difference and ö_ref = 0, full differences from the third. The same
  restart happens after any sample with unusable input, so a gap in the vision data never
  turns into a derivative spike.
- Angle differences (o_ref − o_prev, o_ref − M_2 p) are wrapped to (−π, π].
- Non-finite n (or |n| ≈ 0) or an invalid Kinematics → holding equation (hrc_drake/levels/
  hold.py), "hold" output = 1, o_ref / e_o outputs NaN where they cannot be computed.

Switching (001_920554ab7f6b80e6.txt §7.4): sign by default (Eq 19 exactly); any two-sided
hrc_drake.control.switching.Switching (sat, tanh, quasi-continuous, super-twisting, twisting)
replaces sign(ė_o + (K_p2/K_d2) e_o), its memory (if any) appended to the level's discrete state
and restarted whenever the level holds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.math import RotationMatrix
from pydrake.systems.framework import Context

from hrc_drake.control.orientation import orientation_of_vector
from hrc_drake.control.smc import hybrid_tracking_rhs
from hrc_drake.control.switching import Switching, require_two_sided
from hrc_drake.levels.base import LevelResult, PriorityLevel, backward_differences, wrap_angle
from hrc_drake.levels.hold import DEFAULT_HOLD_GAIN, all_finite, kinematics_usable
from hrc_drake.systems.controller.types import Kinematics, TaskEquation


def as_rotation_array(R: RotationMatrix | ArrayLike) -> np.ndarray:
    """(3, 3) array from a Drake RotationMatrix or an array."""
    if isinstance(R, RotationMatrix):
        return R.matrix().copy()
    out = np.asarray(R, dtype=float)
    if out.shape != (3, 3):
        raise ValueError(f"rotation must be (3, 3), got {out.shape}")
    return out


class SurfaceOrientationLevel(PriorityLevel):
    """Level 2 (000 Eq 19): hybrid PD + SMC control of roll and pitch towards the normal n.

    Inputs:  "kinematics" (abstract Kinematics), "n_W" (3, world).
    Outputs: "task" (abstract TaskEquation, A = M_2 J (2, n), b (2,)), "o_ref" (2: α_ref, β_ref),
             "e_o" (2), "hold" (1).
    Discrete state (period T_s, Table 1 lines 35-36): [o_ref,prev (2), ȯ_ref,prev (2), count,
    switching memory (switching.state_size(2); none for sign)].
    Outputs are computed from the inputs and the state held since the last tick, i.e. exactly
    the quantities of Table 1 at the tick where the command integrator samples them.

    Args: n joints; T_s (s); K_p2 (1/s²); K_d2 (1/s); u2_plus (rad/s²); R_WN; hold_gain (1/s);
    switching: the two-sided switching of Eq 19 (001 §7.4; default sign).
    """

    def __init__(self, n: int, T_s: float, K_p2: float, K_d2: float, u2_plus: float,
                 R_WN: RotationMatrix | ArrayLike, hold_gain: float = DEFAULT_HOLD_GAIN,
                 switching: Switching | None = None) -> None:
        self._sw = require_two_sided(switching, "SurfaceOrientationLevel")
        self._sw0 = self._sw.initial_state(2)
        super().__init__(n, "surface_orientation", hold_gain, T_s,
                         x0=np.concatenate([np.zeros(5), self._sw0]))
        self._K_p2 = float(K_p2)
        self._K_d2 = float(K_d2)
        self._u2_plus = float(u2_plus)
        self._R_WN = as_rotation_array(R_WN)
        self._n_W = self.declare_input("n_W", 3)
        self.declare_outputs(("o_ref", 2), ("e_o", 2))

    def calc_result(self, context: Context) -> LevelResult:
        kin: Kinematics = self.kinematics_port.Eval(context)
        n_W = np.asarray(self._n_W.Eval(context), dtype=float)
        x = self.state(context)
        o_prev, od_prev, count = x[0:2], x[2:4], int(round(x[4]))
        nan2 = np.full(2, np.nan)
        n_ok = all_finite(n_W) and float(np.linalg.norm(n_W)) > 0.5
        o_ref = np.array(orientation_of_vector(self._R_WN.T @ n_W)) if n_ok else nan2
        if not (n_ok and kinematics_usable(kin)):
            return self.hold_result(kin, np.concatenate([o_prev, od_prev, [0.0], self._sw0]),
                                    o_ref=o_ref, e_o=nan2)
        # Table 1 lines 8-9 (backward differences at T_s).
        od_ref, odd_ref = backward_differences(o_ref, o_prev, od_prev, count, self.T_s,
                                               angular=[True, True])
        p = np.asarray(kin.p, dtype=float)
        pd = np.asarray(kin.pd, dtype=float)
        e_o = wrap_angle(o_ref - p[3:5])          # line 12
        ed_o = od_ref - pd[3:5]                   # line 13
        A = np.array(kin.J, dtype=float)[3:5].copy()   # line 18: A_2 = M_2 J
        switch, sw_next = self._sw.tick(
            lambda: ed_o + (np.full(2, self._K_p2) / np.full(2, self._K_d2)) * e_o, x[5:], self.T_s)
        b = hybrid_tracking_rhs(odd_ref, e_o, ed_o, self._K_p2, self._K_d2, self._u2_plus,
                                switch)
        task = TaskEquation(A=A, b=b, name=self.task_name,
                            diagnostics={"e_alpha": float(e_o[0]), "e_beta": float(e_o[1]),
                                         "hold": 0.0})
        # Table 1 lines 35-36: o_ref,prev = o_ref ; ȯ_ref,prev = ȯ_ref.
        return LevelResult(task, 0.0, {"o_ref": o_ref, "e_o": e_o},
                           np.concatenate([o_ref, od_ref, [float(min(count + 1, 2))], sw_next]))
