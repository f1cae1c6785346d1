"""The DC motor of 001 §5 as a continuous Drake system (Eqs. 42-43)."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, Context, ContinuousState, LeafSystem

from hrc_drake.control.dc_motor_smc import DcMotorParameters, dc_motor_derivatives


class DcMotor(LeafSystem):
    """Armature-controlled DC motor, 001 Eqs. 42-43.

    Input "V_m" (1, V). Continuous state [ω (rad/s), i_m (A)]. Outputs "omega" (1, rad/s) and
    "current" (1, A).
    """

    def __init__(self, params: DcMotorParameters, omega0: float = 0.0, i0: float = 0.0) -> None:
        super().__init__()
        self._p = params
        self.DeclareContinuousState(2)
        self._x0 = (omega0, i0)
        self.DeclareVectorInputPort("V_m", 1)
        self.DeclareVectorOutputPort("omega", 1, self._calc_omega, {self.xc_ticket()})
        self.DeclareVectorOutputPort("current", 1, self._calc_current, {self.xc_ticket()})

    def SetDefaultState(self, context: Context, state) -> None:  # noqa: N802 (Drake API)
        state.get_mutable_continuous_state().get_mutable_vector().SetFromVector(list(self._x0))

    def DoCalcTimeDerivatives(self, context: Context, derivatives: ContinuousState) -> None:  # noqa: N802
        omega, i_m = context.get_continuous_state_vector().CopyToVector()
        V_m = self.get_input_port(0).Eval(context)[0]
        derivatives.get_mutable_vector().SetFromVector(list(dc_motor_derivatives(self._p, omega, i_m, V_m)))

    def _calc_omega(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_continuous_state_vector().GetAtIndex(0))

    def _calc_current(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_continuous_state_vector().GetAtIndex(1))
