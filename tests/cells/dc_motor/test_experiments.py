"""The DC-motor experiment of 001 §5 (hrc_drake/cells/dc_motor/experiments.py): its checks and figure."""

from hrc_drake.cells.dc_motor.experiments import DcMotorSmc
from hrc_drake.experiments.base import RunContext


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
