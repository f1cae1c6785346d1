"""Discrete sliding-mode speed controllers of the DC motor, 001 §5 (Eqs. 44-47)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from hrc_drake.control.dc_motor_smc import (
    ONE_SIDE_FORMS,
    conventional_phi,
    conventional_voltage,
    one_side_phi,
    one_side_two_constraints_phi,
    one_side_two_constraints_voltage,
    one_side_voltage,
    sinusoidal_reference,
)

CONVENTIONAL = "conventional"
ONE_SIDE = "one_side"


class DcMotorSmcController(LeafSystem):
    """Conventional (001 Eqs. 44, 46) or one-side (Eqs. 45, 47) SMC of the motor speed.

    one_side_form (one-side only): "two_constraints" (default) evaluates e ≤ e_max and
    −e ≤ e_max as two rows with their own φ (hrc_drake/control/dc_motor_smc.py,
    one_side_two_constraints_phi; the logged φ is the larger of the two); "paper" is 001 Eq. 45
    as written, one row |e| − e_max on the side the error is on.

    Discrete at T_s: at each tick it reads ω, computes e = ω_ref − ω, ė by a backward difference
    over T_s (as 001 Table/§4.8 does for its derivatives), φ, and holds the voltage for the period.

    Input "omega" (1). Outputs "V_m" (1, held voltage), "omega_ref" (1), "error" (1), "phi" (1),
    "fault" (1: the measurement was non-finite and the voltage was set to zero).
    Discrete state [V, ω_ref, e, φ, e_prev, initialized, fault].
    """

    def __init__(self, kind: str, T_s: float, K: float, u_plus: float, e_max: float,
                 ref_offset: float, ref_amplitude: float, ref_frequency_factor: float,
                 one_side_form: str = ONE_SIDE_FORMS[0]) -> None:
        super().__init__()
        if kind not in (CONVENTIONAL, ONE_SIDE):
            raise ValueError(f"kind must be {CONVENTIONAL!r} or {ONE_SIDE!r}, got {kind!r}")
        if one_side_form not in ONE_SIDE_FORMS:
            raise ValueError(f"one_side_form must be one of {ONE_SIDE_FORMS}, got {one_side_form!r}")
        self._two_rows = one_side_form == "two_constraints"
        self._kind = kind
        self._T_s = T_s
        self._K = K
        self._u_plus = u_plus
        self._e_max = e_max
        self._ref = (ref_offset, ref_amplitude, ref_frequency_factor)
        self.DeclareVectorInputPort("omega", 1)
        self._state = self.DeclareDiscreteState(7)
        self.DeclarePeriodicDiscreteUpdateEvent(T_s, 0.0, self._update)
        for i, name in enumerate(["V_m", "omega_ref", "error", "phi"]):
            self.DeclareVectorOutputPort(name, 1, self._make_output(i), {self.xd_ticket()})
        self.DeclareVectorOutputPort("fault", 1, self._make_output(6), {self.xd_ticket()})

    def _make_output(self, index: int):
        def calc(context: Context, output: BasicVector) -> None:
            output.SetAtIndex(0, context.get_discrete_state(self._state).GetAtIndex(index))
        return calc

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        x = context.get_discrete_state(self._state).CopyToVector()
        omega = float(self.get_input_port(0).Eval(context)[0])
        t = context.get_time()
        omega_ref = float(sinusoidal_reference(t, *self._ref))
        if not math.isfinite(omega):
            # Bad measurement: apply no voltage, keep the previous error for the next difference.
            discrete_state.get_mutable_vector(self._state).SetFromVector(
                np.array([0.0, omega_ref, x[2], x[3], x[4], x[5], 1.0]))
            return
        e = omega_ref - omega
        e_dot = (e - x[4]) / self._T_s if x[5] > 0.5 else 0.0
        if self._kind == CONVENTIONAL:
            phi = conventional_phi(e, e_dot, self._K)
            V = conventional_voltage(phi, self._u_plus)
        elif self._two_rows:
            phi_p, phi_m = one_side_two_constraints_phi(e, e_dot, self._K, self._e_max)
            phi = max(phi_p, phi_m)
            V = one_side_two_constraints_voltage(phi_p, phi_m, self._u_plus)
        else:
            phi = one_side_phi(e, e_dot, self._K, self._e_max)
            V = one_side_voltage(e, phi, self._u_plus)
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.array([V, omega_ref, e, phi, e, 1.0, 0.0]))
