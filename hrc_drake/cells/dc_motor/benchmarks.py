"""Bench cases of the DC-motor study (001 §5): the SMC law and the controller system tick."""

from __future__ import annotations

from pydrake.systems.analysis import Simulator

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.control.dc_motor_smc import conventional_phi, conventional_voltage, one_side_phi, one_side_voltage
from hrc_drake.systems.controller.dc_motor_controller import CONVENTIONAL, DcMotorSmcController


def cases(quick: bool) -> list[BenchCase]:
    def conventional_law() -> float:
        return conventional_voltage(conventional_phi(0.01, -0.2, 0.1), 30.0)

    def one_side_law() -> float:
        e = 0.019
        return one_side_voltage(e, one_side_phi(e, 0.05, 0.1, 0.02), 30.0)

    ctrl = DcMotorSmcController(CONVENTIONAL, 1e-3, 0.1, 30.0, 0.02, 0.05, 0.1, 1.33)
    sim = Simulator(ctrl)
    ctx = sim.get_mutable_context()
    ctrl.get_input_port(0).FixValue(ctx, [0.01])
    sim.Initialize()
    state = {"t": 0.0}

    def controller_tick() -> None:
        state["t"] += 1e-3
        sim.AdvanceTo(state["t"])

    return [
        BenchCase("DC motor conventional SMC law (001 Eq. 46)", conventional_law, 20000, "dc_motor"),
        BenchCase("DC motor one-side SMC law (001 Eq. 47)", one_side_law, 20000, "dc_motor"),
        BenchCase("DC motor controller tick (Drake system, 1 ms)", controller_tick, 5000, "dc_motor"),
    ]
