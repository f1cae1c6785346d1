"""Double integration of the commanded joint accelerations at the controller period T_s.

000 Table 1 lines 32-33 (semi-implicit Euler, velocity first):

    q̇_c = q̇_c,prev + q̈_c,3 T_s        (line 32)
    q_c  = q_c,prev  + q̇_c T_s          (line 33)

and line 34 sends q_c (here with q̇_c, as "desired_state") to the joint controllers, which hold it
for the period. 001_920554ab7f6b80e6.txt (Table, lines 23-24) integrates once and sends q̇_c to
joint velocity controllers: the same q̇_c (line 32 = 001 line 23), the joint loop reading only
its velocity (hrc_drake/systems/controller/priority_controller.py, joint_command = "velocity"). Discrete state, updated by a periodic event every T_s (offset 0); every output
depends on the state only (no direct feedthrough), so what the joint loop receives is what the
controller held during the period, as on the real robot.

Safety additions (000 gives none of these; COMMON.md "bad input never becomes NaN joint commands"):
  * hold: when the "hold" input is > 0.5, or any entry of q̈ is non-finite, the applied
    acceleration is the one that decelerates q̇_c to zero, at most ``hold_decel`` rad/s² on the
    fastest joint with all joints scaled together (the commanded joint-space path keeps its
    direction and every joint stops at the same tick):
        q̈_hold = -q̇_c / max(T_s, max_i |q̇_c,i| / hold_decel_i)
    A non-finite q̈ additionally sets "fault" = 1 for that period.
  * |q̈| bound (optional ``qdd_max``): if some |q̈_i| > qdd_max_i the whole vector is scaled by
    min_i qdd_max_i / |q̈_i| (direction kept, so a task-space direction is not distorted).
  * joint position limits (optional ``q_lower``/``q_upper``): after the update q_c is clamped
    into the limits and q̇_c of every clamped joint is set to zero (the command stops at the
    limit instead of pushing through it; leaving the limit needs an acceleration away from it).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

#: Default deceleration used by "hold" (rad/s², per joint); 000 gives no value. With typical
#: guidance joint speeds (< 0.5 rad/s) the command stops within 0.1 s.
DEFAULT_HOLD_DECEL: float = 5.0


class CommandIntegrator(LeafSystem):
    """q̈_c -> (q_c, q̇_c) at T_s (000 Table 1 lines 32-34).

    Input ports: "qdd_cmd" (n), "hold" (1, optional: unconnected means 0; > 0.5 or non-finite
    decelerates the commanded velocity to zero).
    Output ports: "desired_state" (2n: [q_c, q̇_c]), "q_cmd" (n), "qd_cmd" (n),
    "qdd_applied" (n: the acceleration actually integrated in the last update, after hold, bound
    and limits), "fault" (1: 1.0 when the last update received a non-finite q̈ and held).
    Discrete state: [q_c (n), q̇_c (n), q̈_applied (n), fault (1)].
    """

    def __init__(
        self,
        n: int,
        T_s: float,
        q0: ArrayLike,
        qdd_max: float | Sequence[float] | None = None,
        q_lower: ArrayLike | None = None,
        q_upper: ArrayLike | None = None,
        hold_decel: float | Sequence[float] = DEFAULT_HOLD_DECEL,
    ) -> None:
        """
        Args:
            n: number of joints.
            T_s: controller period (s), 000 §5.2: 0.01.
            q0: initial commanded configuration (n,); the initial q̇_c is zero.
            qdd_max: optional bound on |q̈_i| (scalar or (n,)), rad/s².
            q_lower, q_upper: optional joint position limits (n,) for q_c (rad).
            hold_decel: deceleration of a hold (scalar or (n,)), rad/s², > 0.
        """
        super().__init__()
        if n <= 0:
            raise ValueError(f"n must be positive, got {n}")
        if not (T_s > 0.0 and math.isfinite(T_s)):
            raise ValueError(f"T_s must be > 0, got {T_s}")
        self._n = n = int(n)
        self._T_s = float(T_s)
        self._q0 = _vec(q0, n, "q0")
        self._qdd_max = None if qdd_max is None else _positive(qdd_max, n, "qdd_max")
        self._hold_decel = _positive(hold_decel, n, "hold_decel")
        lo = np.full(n, -np.inf) if q_lower is None else _vec(q_lower, n, "q_lower")
        hi = np.full(n, np.inf) if q_upper is None else _vec(q_upper, n, "q_upper")
        if np.any(lo > hi):
            raise ValueError("q_lower must be <= q_upper")
        self._has_limits = bool(np.isfinite(lo).any() or np.isfinite(hi).any())
        self._lo, self._hi = lo, hi
        if self._has_limits and np.any((self._q0 < lo) | (self._q0 > hi)):
            raise ValueError(f"q0 {self._q0} outside the joint limits [{lo}, {hi}]")

        self._qdd_port = self.DeclareVectorInputPort("qdd_cmd", n)
        self._hold_port = self.DeclareVectorInputPort("hold", 1)
        x0 = np.concatenate([self._q0, np.zeros(2 * n + 1)])
        self._xi = self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(self._T_s, 0.0, self._update)
        dep = {self.xd_ticket()}
        self.DeclareVectorOutputPort("desired_state", 2 * n, self._slice_calc(0, 2 * n), dep)
        self.DeclareVectorOutputPort("q_cmd", n, self._slice_calc(0, n), dep)
        self.DeclareVectorOutputPort("qd_cmd", n, self._slice_calc(n, 2 * n), dep)
        self.DeclareVectorOutputPort("qdd_applied", n, self._slice_calc(2 * n, 3 * n), dep)
        self.DeclareVectorOutputPort("fault", 1, self._slice_calc(3 * n, 3 * n + 1), dep)

    @property
    def T_s(self) -> float:
        return self._T_s

    def set_commanded_state(self, context: Context, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Overwrite (q_c, q̇_c) in ``context`` (this system's context), e.g. with the measured state."""
        n = self._n
        x = np.zeros(3 * n + 1)
        x[:n] = _vec(q, n, "q")
        if qd is not None:
            x[n:2 * n] = _vec(qd, n, "qd")
        context.SetDiscreteState(self._xi, x)

    def step(self, x: np.ndarray, qdd: np.ndarray, hold: bool) -> np.ndarray:
        """One update of the state vector x = [q_c, q̇_c, q̈_applied, fault] (pure function)."""
        n, T_s = self._n, self._T_s
        q = x[:n]
        qd = x[n:2 * n]
        fault = 0.0
        if not math.isfinite(float(np.sum(qdd))):
            hold = True
            fault = 1.0
        if hold:
            # Decelerate to a stop: fastest joint at hold_decel, all joints together.
            t_stop = max(T_s, float(np.max(np.abs(qd) / self._hold_decel)))
            a = -qd / t_stop
        else:
            a = np.array(qdd, dtype=float)
            if self._qdd_max is not None:
                ratio = float(np.max(np.abs(a) / self._qdd_max))
                if ratio > 1.0:
                    a = a / ratio
        qd_new = qd + a * T_s                     # 000 Table 1 line 32
        q_new = q + qd_new * T_s                  # 000 Table 1 line 33
        if self._has_limits:
            out = (q_new < self._lo) | (q_new > self._hi)
            if out.any():
                q_new = np.clip(q_new, self._lo, self._hi)
                qd_new = np.where(out, 0.0, qd_new)
        y = np.empty(3 * n + 1)
        y[:n] = q_new
        y[n:2 * n] = qd_new
        y[2 * n:3 * n] = a
        y[3 * n] = fault
        return y

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._xi).get_value()
        qdd = self._qdd_port.Eval(context)
        # A non-finite hold signal counts as "hold" (not (NaN <= 0.5)).
        hold = self._hold_port.HasValue(context) and not self._hold_port.Eval(context)[0] <= 0.5
        discrete_state.get_mutable_vector(self._xi).SetFromVector(self.step(x, qdd, bool(hold)))

    def _slice_calc(self, start: int, stop: int):
        def calc(context: Context, output: BasicVector) -> None:
            output.SetFromVector(context.get_discrete_state(self._xi).get_value()[start:stop])
        return calc


def _vec(v: ArrayLike, n: int, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (n,) or not np.isfinite(a).all():
        raise ValueError(f"{name} must be a finite ({n},) vector, got {v!r}")
    return a.copy()


def _positive(v: float | Sequence[float], n: int, name: str) -> np.ndarray:
    a = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
    if not np.all(a > 0.0) or not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    return a
