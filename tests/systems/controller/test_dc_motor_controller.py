"""The DC-motor SMC controller system of 001 §5 (hrc_drake/systems/controller/dc_motor_controller.py)."""

import pytest
from pydrake.systems.analysis import Simulator

from hrc_drake.systems.controller.dc_motor_controller import CONVENTIONAL, ONE_SIDE, DcMotorSmcController


@pytest.mark.parametrize("kind", [CONVENTIONAL, ONE_SIDE])
def test_controller_holds_voltage_and_rejects_nan(kind):
    ctrl = DcMotorSmcController(kind, 1e-3, 0.1, 30.0, 0.02, 0.05, 0.1, 1.33)
    sim = Simulator(ctrl)
    ctx = sim.get_mutable_context()
    ctrl.get_input_port(0).FixValue(ctx, [0.0])
    sim.AdvanceTo(0.0005)  # the tick at t = 0 has run
    assert ctrl.GetOutputPort("V_m").Eval(ctx)[0] == 30.0  # e = 0.05 > 0: speed up
    ctrl.get_input_port(0).FixValue(ctx, [float("nan")])
    sim.AdvanceTo(0.0015)
    assert ctrl.GetOutputPort("V_m").Eval(ctx)[0] == 0.0
    assert ctrl.GetOutputPort("fault").Eval(ctx)[0] == 1.0
