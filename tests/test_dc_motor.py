"""DC-motor study of 001 §5: the laws, the systems, the experiment's checks."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.dc_motor.cell import build_dc_motor_cell
from hrc_drake.cells.dc_motor.config import DcMotorConfig
from hrc_drake.config import ConfigError
from hrc_drake.control.dc_motor_smc import (
    DcMotorParameters,
    chattering_band,
    conventional_voltage,
    dc_motor_derivatives,
    lg_phi_magnitude,
    one_side_phi,
    one_side_voltage,
)
from hrc_drake.experiments.base import RunContext
from hrc_drake.cells.dc_motor.experiments import DcMotorSmc
from hrc_drake.systems.controller.dc_motor_controller import CONVENTIONAL, ONE_SIDE, DcMotorSmcController


def test_motor_equations_match_eqs_42_43():
    p = DcMotorParameters()
    w_dot, i_dot = dc_motor_derivatives(p, omega=2.0, i_m=3.0, V_m=5.0)
    assert w_dot == pytest.approx((0.01 * 3.0 - 0.1 * 2.0) / 0.1)
    assert i_dot == pytest.approx((-1.0 * 3.0 + 5.0 - 0.01 * 2.0) / 0.5)


def test_lg_phi_matches_finite_difference_of_phi_dot():
    # φ = e + K ė, e = ω_ref − ω: ∂φ̇/∂V = −K ∂ω̈/∂V = −K K_t/(L J); |L_g φ| must equal it.
    p = DcMotorParameters()
    K = 0.1

    def omega_ddot(V):
        _, i_dot = dc_motor_derivatives(p, 0.3, 1.0, V)
        w_dot, _ = dc_motor_derivatives(p, 0.3, 1.0, V)
        return (p.K_m_t * i_dot - p.b_m * w_dot) / p.J_m

    h = 1e-3
    d_phidot_dV = -K * (omega_ddot(1.0 + h) - omega_ddot(1.0 - h)) / (2 * h)
    assert -d_phidot_dV == pytest.approx(lg_phi_magnitude(p, K), rel=1e-9)
    assert chattering_band(p, K, 30.0, 1e-3) == pytest.approx(1e-3 * lg_phi_magnitude(p, K) * 30.0)


def test_one_side_law_is_zero_inside_and_pushes_back_outside():
    assert one_side_voltage(0.01, one_side_phi(0.01, 0.0, 0.1, 0.02), 30.0) == 0.0
    assert one_side_voltage(0.03, one_side_phi(0.03, 0.0, 0.1, 0.02), 30.0) == 30.0
    assert one_side_voltage(-0.03, one_side_phi(-0.03, 0.0, 0.1, 0.02), 30.0) == -30.0
    # Inside but moving out fast: the modified constraint (001 Eq. 23) acts before the boundary.
    assert one_side_voltage(0.015, one_side_phi(0.015, 0.1, 0.1, 0.02), 30.0) == 30.0
    assert conventional_voltage(-1e-9, 30.0) == -30.0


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


def test_cell_runs_and_logs_consistent_rows():
    cell = build_dc_motor_cell(DcMotorConfig())
    sim = Simulator(cell.diagram)
    sim.Initialize()
    sim.AdvanceTo(0.5)
    s = {}
    for r in cell.recorders:
        s.update(r.collect(sim.get_context()))
    t = s["conventional/time"]
    assert np.allclose(np.diff(t), 1e-3)
    # Row k: the error is computed from ω measured at t_k (held samples shifted by SignalRecorder).
    assert np.allclose(s["conventional/error"], s["conventional/omega_ref"] - s["conventional/omega"], atol=1e-12)
    assert s["one_side/u"][0] == 30.0  # e(0) = 0.05 > e_max: pushes immediately


def _run(cfg, duration=6.0, tmp_path=None):
    exp = DcMotorSmc()
    res = exp.run(RunContext(config=cfg, duration=duration, seed=0, out_dir=tmp_path))
    return {c.name: c for c in exp.checks(res.signals, cfg)}, res


def test_experiment_reproduces_fig3_claims(tmp_path):
    checks, res = _run(DcMotorSmc().default_config(), tmp_path=tmp_path)
    assert all(c.passed for c in checks.values()), {k: (c.value, c.limit) for k, c in checks.items() if not c.passed}
    assert checks["one_side_zero_voltage_share"].value > 0.6
    figs = DcMotorSmc().figures(res.signals, DcMotorSmc().default_config(), tmp_path)
    assert figs and figs[0].stat().st_size > 10_000


def test_checks_fail_when_the_switching_gain_is_too_small(tmp_path):
    # u⁺ = 0.5 V cannot dominate L_f φ (001 Eq. 11): no sliding mode, the band checks must fail.
    cfg = DcMotorSmc().default_config()
    cfg.controller.u_plus = 0.5
    checks, _ = _run(cfg, duration=3.0, tmp_path=tmp_path)
    assert not checks["conventional_error_in_band"].passed
    assert not checks["one_side_error_bounded"].passed


def test_invalid_parameters_are_named():
    cfg = DcMotorConfig()
    cfg.controller.u_plus = -1.0
    with pytest.raises(ConfigError, match="controller.u_plus"):
        cfg.validate()
    cfg = DcMotorConfig()
    cfg.T_s = 0.0
    with pytest.raises(ConfigError, match="T_s"):
        cfg.validate()
