"""Control core of the papers, pure numpy (no Drake import anywhere in this package).

Modules (one concept each):
  switching       sign, pos and the chattering-free switching functions (001 Eqs 10, 13, §7.4);
                  the per-level choice SwitchingConfig(name = sign | sat | tanh |
                  quasi_continuous | super_twisting | twisting, width, k1, k2, r1, r2) and its
                  stateful interface make_switching(config, one_side) -> Switching with
                  state_size(m), initial_state(m), step(phi, state, T_s) -> (value, next_state)
  super_twisting  discrete super-twisting and twisting steps (001 §7.4, its ref. [16]) in the
                  normalized form b = -W s u+, Levant's gain rules
  task_priority   task-priority recursion (000 Eqs 4-6, 001 Eqs 5-7)
  smc             SMC laws as task right-hand sides (001 Eqs 10, 13, 22-24, 40, 41; 000 Eqs 9, 19,
                  22, 23; 003 Eqs 43, 44, 56, 58)
  one_side        one-side constraints in discrete time: the paper's activation and the predictive
                  (one-step-ahead) activation with its solver loop (docs/constraints.md)
  superellipsoid  superellipsoid boundary and gradient (000 Eqs 13, 15; 003 Eqs 30, 31, 33)
  superellipse    modified superellipse boundary and gradient (003 Eqs 28, 45, 46, 49, 59)
  orientation     R = R_WN Rx(α) Ry(β) Rz(γ) parametrization, E(α, β), analytic and tool-frame
                  Jacobians, orientation of a vector (000 Table 1 line 2)
  min_jerk        the minimum-jerk time law of the scripted paths (automatic cycle, hand)
"""

from hrc_drake.control.orientation import (
    analytic_jacobian,
    angles_from_rotation,
    angular_rate_matrix,
    angular_rate_matrix_inverse,
    orientation_of_vector,
    rotation_from_angles,
    tool_frame_jacobian,
    wrap_angle,
)
from hrc_drake.control.smc import (
    admittance_rhs,
    chattering_band,
    equality_smc,
    home_configuration_rhs,
    hybrid_tracking_rhs,
    modified_constraint,
    one_side_smc,
    speed_reduction_rhs,
)
from hrc_drake.control.superellipse import (
    modified_superellipse_gradient,
    modified_superellipse_sigma,
)
from hrc_drake.control.superellipsoid import superellipsoid_gradient, superellipsoid_sigma
from hrc_drake.control.switching import (
    SWITCHING_FUNCTIONS,
    SWITCHING_NAMES,
    Switching,
    SwitchingConfig,
    held,
    make_switching,
    pos,
    sign,
)
from hrc_drake.control.task_priority import TaskPriorityResult, solve_task_priority

__all__ = [
    "SWITCHING_FUNCTIONS",
    "SWITCHING_NAMES",
    "Switching",
    "SwitchingConfig",
    "TaskPriorityResult",
    "admittance_rhs",
    "analytic_jacobian",
    "angles_from_rotation",
    "angular_rate_matrix",
    "angular_rate_matrix_inverse",
    "chattering_band",
    "equality_smc",
    "held",
    "home_configuration_rhs",
    "hybrid_tracking_rhs",
    "make_switching",
    "modified_constraint",
    "modified_superellipse_gradient",
    "modified_superellipse_sigma",
    "one_side_smc",
    "orientation_of_vector",
    "pos",
    "rotation_from_angles",
    "sign",
    "solve_task_priority",
    "speed_reduction_rhs",
    "superellipsoid_gradient",
    "superellipsoid_sigma",
    "tool_frame_jacobian",
    "wrap_angle",
]
