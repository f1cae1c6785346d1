"""Typed parameters of the DC-motor cell (001 §5); defaults are the paper's values."""


from dataclasses import dataclass, field

from hrc_drake.config import ConfigError, require_choice, require_finite, require_nonnegative, require_positive
from hrc_drake.control.dc_motor_smc import ONE_SIDE_FORMS


@dataclass
class MotorConfig:
    """001 §5, Eqs. 42-43."""

    J_m: float = 0.1     # kg m^2
    b_m: float = 0.1     # N m s
    K_m_e: float = 0.01  # V s
    K_m_t: float = 0.01  # N m / A
    R_m: float = 1.0     # ohm
    L_m: float = 0.5     # H
    omega0: float = 0.0  # initial speed, rad/s (not given by the paper: motor at rest)
    i0: float = 0.0      # initial current, A (not given by the paper)


@dataclass
class ControllerConfig:
    """001 §5: K_eq,m = K_in,m = 0.1 s, e_max = 0.02 rad/s, u⁺ = 30.

    one_side_form: "two_constraints" (default, not in 001: e ≤ e_max and −e ≤ e_max as two rows,
    each with its own φ) or "paper" (001 Eq. 45: one row |e| − e_max on the error's side);
    hrc_drake/control/dc_motor_smc.py, one_side_two_constraints_phi.
    """

    K_eq_m: float = 0.1
    K_in_m: float = 0.1
    e_max: float = 0.02
    u_plus: float = 30.0
    one_side_form: str = ONE_SIDE_FORMS[0]


@dataclass
class ReferenceConfig:
    """ω_ref(t) = offset + amplitude sin(frequency_factor π t) = 0.05 + 0.1 sin(1.33 π t) rad/s."""

    offset: float = 0.05
    amplitude: float = 0.1
    frequency_factor: float = 1.33


@dataclass
class DcMotorConfig:
    """The DC-motor cell: one motor per controller, both on the same reference."""

    T_s: float = 0.001
    motor: MotorConfig = field(default_factory=MotorConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    reference: ReferenceConfig = field(default_factory=ReferenceConfig)

    def validate(self) -> None:
        """Raises ConfigError naming the first invalid value."""
        require_positive("T_s", self.T_s)
        for name in ("J_m", "K_m_t", "L_m"):
            require_positive(f"motor.{name}", getattr(self.motor, name))
        for name in ("b_m", "K_m_e", "R_m"):
            require_nonnegative(f"motor.{name}", getattr(self.motor, name))
        require_finite("motor.omega0", self.motor.omega0)
        require_finite("motor.i0", self.motor.i0)
        require_nonnegative("controller.K_eq_m", self.controller.K_eq_m)
        require_nonnegative("controller.K_in_m", self.controller.K_in_m)
        require_positive("controller.e_max", self.controller.e_max)
        require_positive("controller.u_plus", self.controller.u_plus)
        require_choice("controller.one_side_form", self.controller.one_side_form, ONE_SIDE_FORMS)
        for name in ("offset", "amplitude", "frequency_factor"):
            require_finite(f"reference.{name}", getattr(self.reference, name))
        if self.T_s > 0.1:
            raise ConfigError(f"T_s: {self.T_s} s is far slower than the motor (paper: 0.001 s)")
