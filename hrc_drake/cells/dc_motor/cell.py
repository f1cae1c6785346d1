"""The DC-motor cell of 001 §5: two motors, one under conventional SMC, one under one-side SMC."""

from __future__ import annotations

from pydrake.systems.framework import DiagramBuilder

from hrc_drake.cells.common.runtime import Cell
from hrc_drake.cells.dc_motor.config import DcMotorConfig
from hrc_drake.control.dc_motor_smc import DcMotorParameters
from hrc_drake.outputs import SignalRecorder
from hrc_drake.systems.plants.dc_motor import DcMotor
from hrc_drake.systems.controller.dc_motor_controller import CONVENTIONAL, ONE_SIDE, DcMotorSmcController


def motor_parameters(cfg: DcMotorConfig) -> DcMotorParameters:
    m = cfg.motor
    return DcMotorParameters(J_m=m.J_m, b_m=m.b_m, K_m_e=m.K_m_e, K_m_t=m.K_m_t, R_m=m.R_m, L_m=m.L_m)


def build_dc_motor_cell(cfg: DcMotorConfig) -> Cell:
    """Builds the diagram; groups "conventional" and "one_side" are logged at T_s."""
    cfg.validate()
    builder = DiagramBuilder()
    params = motor_parameters(cfg)
    recorders = []
    for kind in (CONVENTIONAL, ONE_SIDE):
        motor = builder.AddNamedSystem(f"{kind}_motor", DcMotor(params, cfg.motor.omega0, cfg.motor.i0))
        K = cfg.controller.K_eq_m if kind == CONVENTIONAL else cfg.controller.K_in_m
        ctrl = builder.AddNamedSystem(
            f"{kind}_smc",
            DcMotorSmcController(kind, cfg.T_s, K, cfg.controller.u_plus, cfg.controller.e_max,
                                 cfg.reference.offset, cfg.reference.amplitude,
                                 cfg.reference.frequency_factor, cfg.controller.one_side_form))
        builder.Connect(motor.GetOutputPort("omega"), ctrl.GetInputPort("omega"))
        builder.Connect(ctrl.GetOutputPort("V_m"), motor.GetInputPort("V_m"))
        rec = SignalRecorder(builder, kind, cfg.T_s)
        rec.add("omega", motor.GetOutputPort("omega"))
        rec.add("current", motor.GetOutputPort("current"))
        rec.add("omega_ref", ctrl.GetOutputPort("omega_ref"), held=True)
        rec.add("error", ctrl.GetOutputPort("error"), held=True)
        rec.add("phi", ctrl.GetOutputPort("phi"), held=True)
        rec.add("u", ctrl.GetOutputPort("V_m"), held=True)
        rec.add("fault", ctrl.GetOutputPort("fault"), held=True)
        recorders.append(rec)
    diagram = builder.Build()
    diagram.set_name("dc_motor_cell")
    return Cell(diagram=diagram, recorders=recorders)
