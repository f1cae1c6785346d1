"""PoseSmoother: the workpiece pose as the controllers read it, without the camera network's steps.

The pose estimate of the camera network (000 §1.3.2, §5.1) changes in steps at the camera rate
(30 Hz), each step carrying the registration noise (~0.1 mm, a few hundredths of a degree). The
controller takes backward differences of what it derives from the pose at T_s (000 Table 1 lines
8-11: ȯ_ref, ö_ref of the normal's angles, ṗ_ref, p̈_ref of the automatic reference), so each
step becomes an acceleration spike of δ/T_s² (a 0.1 mm step: 1 m/s² for one tick), against 000
§4.2's first guideline ("the noise introduced by the numerical derivatives is negligible"). The
spikes jerk the tool up and down; a one-side constraint held one step ahead
(hrc_drake/control/one_side.py) blocks the jerks towards the surface and not those away from it,
so the tool ratchets away and hovers above ε_d (measured: 8-10 mm instead of 2 mm in the automatic
dwells with the cameras).

This system passes the pose through two cascaded first-order filters of time constant tau at the
controller period (position: exponential smoothing; rotation: slerp by the same fraction), so the
derived reference has a continuous rate: a step δ reaches the controller with a peak rate of
δ/(e tau) and no spike. It lags a moving pose by 2 tau (tau = 0.05 s: 1.6 mm during the 1.6 cm/s
relocations of the experiments). Not in 000 (its cameras and filtering are not described).

Lead (`lead_baseline` > 0; not in 000): for a door that moves, the 2 τ lag is a position error
of the pose every constraint is held on (5 cm/s: ~5 mm), so the filters are fed the input moved
ahead by their own ramp lag, L = 2 T_s (1 − a)/a (a = 1 − e^(−T_s/τ): each discrete stage lags a
ramp by T_s (1 − a)/a), along the input's velocity over the last `lead_baseline` seconds (a
backward difference over that baseline, so that one camera step changes the lead by δ L/baseline,
which the filters then smooth like any step). A ramp then comes out without lag; a step δ still
comes out with a continuous rate (an overshoot of about δ L/baseline while the step is inside the
baseline). The velocity restarts from zero after a non-finite input.

Input "X_in" (abstract RigidTransform). Output "X_WO" (abstract RigidTransform): the filtered
pose (the input itself before the first update). A non-finite input leaves the filter where it is
(staleness is reported by the pose source's own valid flag). Discrete state (period T_s):
[p_1 (3), q_1 (4, w x y z), p_2 (3), q_2 (4), initialized, count, history: N × (p (3), q (4))],
N = round(lead_baseline / T_s), the last N inputs oldest first (none without lead).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis, Quaternion
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

_P1, _Q1, _P2, _Q2, _INIT, _COUNT, _HIST = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 14), 14, 15, 16


def _quat(R: RotationMatrix) -> np.ndarray:
    return R.ToQuaternion().wxyz()


def _rotation(q: np.ndarray) -> RotationMatrix:
    return RotationMatrix(Quaternion(q / np.linalg.norm(q)))


def _slerp(q0: np.ndarray, q1: np.ndarray, a: float) -> np.ndarray:
    if float(q0 @ q1) < 0.0:
        q1 = -q1
    return Quaternion(q0 / np.linalg.norm(q0)).slerp(a, Quaternion(q1 / np.linalg.norm(q1))).wxyz()


class PoseSmoother(LeafSystem):
    """Two cascaded first-order filters of a RigidTransform (module docstring)."""

    def __init__(self, T_s: float, tau: float, lead_baseline: float = 0.0) -> None:
        """
        Args:
            T_s: update period (s), the controller's.
            tau: time constant of each of the two filters (s), > 0.
            lead_baseline: baseline (s) of the input velocity for the lead (module docstring);
                0: no lead (the filters lag a moving pose by 2 τ).
        """
        super().__init__()
        if not (math.isfinite(T_s) and T_s > 0.0):
            raise ValueError(f"T_s must be > 0, got {T_s!r}")
        if not (math.isfinite(tau) and tau > 0.0):
            raise ValueError(f"tau must be > 0, got {tau!r}")
        if not (math.isfinite(lead_baseline) and lead_baseline >= 0.0):
            raise ValueError(f"lead_baseline must be >= 0, got {lead_baseline!r}")
        self._a = 1.0 - math.exp(-T_s / tau)
        self._T_s = float(T_s)
        self._n = max(1, int(round(lead_baseline / T_s))) if lead_baseline > 0.0 else 0
        #: the two stages' ramp lag (s), the lead applied to the input
        self.lead = 2.0 * T_s * (1.0 - self._a) / self._a if self._n else 0.0
        self._in = self.DeclareAbstractInputPort("X_in", AbstractValue.Make(RigidTransform()))
        x0 = np.zeros(16 + 7 * self._n)
        x0[3] = x0[10] = 1.0
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(T_s, 0.0, self._update)
        self.DeclareAbstractOutputPort("X_WO", lambda: AbstractValue.Make(RigidTransform()),
                                       self._calc, {self.xd_ticket(), self._in.ticket()})

    def _calc(self, context: Context, out: AbstractValue) -> None:
        x = context.get_discrete_state(self._state).get_value()
        if x[_INIT] < 0.5:
            out.set_value(self._in.Eval(context))
            return
        q = Quaternion(x[_Q2] / np.linalg.norm(x[_Q2]))
        out.set_value(RigidTransform(RotationMatrix(q), x[_P2]))

    def _update(self, context: Context, ds: DiscreteValues) -> None:
        x = np.array(context.get_discrete_state(self._state).get_value())
        X: RigidTransform = self._in.Eval(context)
        M = X.GetAsMatrix4()
        if not np.all(np.isfinite(M)):
            if self._n and x[_COUNT] > 0:        # the lead's velocity restarts after a gap
                x[_COUNT] = 0.0
                ds.get_mutable_vector(self._state).SetFromVector(x)
            return
        p, q = X.translation(), _quat(X.rotation())
        if self._n:
            p, q = self._led(x, p, q)
        if x[_INIT] < 0.5:
            x[_P1] = x[_P2] = p
            x[_Q1] = x[_Q2] = q
            x[_INIT] = 1.0
        else:
            a = self._a
            x[_P1] = x[_P1] + a * (p - x[_P1])
            x[_Q1] = _slerp(x[_Q1], q, a)
            x[_P2] = x[_P2] + a * (x[_P1] - x[_P2])
            x[_Q2] = _slerp(x[_Q2], x[_Q1], a)
        ds.get_mutable_vector(self._state).SetFromVector(x)

    def _led(self, x: np.ndarray, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The input moved ahead by `lead` along its velocity over the baseline (the oldest of the
        held inputs to this one); pushes the input into the history (x is modified)."""
        n, count = self._n, int(x[_COUNT])
        hist = x[_HIST:].reshape(n, 7)
        p_led, q_led = p, q
        if count >= n:
            span = n * self._T_s
            p_led = p + self.lead * (p - hist[0, :3]) / span
            R, R_old = _rotation(q), _rotation(hist[0, 3:])
            aa = R.multiply(R_old.inverse()).ToAngleAxis()
            turn = aa.angle() * self.lead / span
            if turn > 0.0:
                q_led = _quat(RotationMatrix(AngleAxis(turn, aa.axis())).multiply(R))
        hist[:-1] = hist[1:].copy()
        hist[-1, :3], hist[-1, 3:] = p, q
        x[_HIST:] = hist.reshape(-1)
        x[_COUNT] = min(count + 1, n)
        return p_led, q_led
