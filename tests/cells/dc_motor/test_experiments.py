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


def test_two_constraints_keep_the_error_bound_where_eq45_breaks_it(tmp_path):
    """A motor 10-15 % off nominal (the dc-motor campaign's seed 9) coasts through e = 0 at
    |ė| > e_max/K_in inside the band: 001 Eq. 45's single |e| row sees the far bound only once e
    has crossed, and |e| reaches ~0.038 rad/s; the two rows e ≤ e_max, −e ≤ e_max (default) brake
    before the crossing and keep e_max + Δφ (a limit from the parameters)."""
    cfg = DcMotorSmc().default_config()
    m = cfg.motor
    m.J_m, m.b_m, m.R_m, m.L_m, m.omega0 = 0.1148, 0.0915, 1.0413, 0.5555, 0.0216
    cfg.reference.offset, cfg.reference.amplitude = 0.0915, 0.1102
    assert cfg.controller.one_side_form == "two_constraints"
    checks, _ = _run(cfg, duration=2.0, tmp_path=tmp_path / "two")
    assert checks["one_side_error_bounded"].passed, checks["one_side_error_bounded"].value
    assert checks["one_side_zero_voltage_share"].passed
    cfg.controller.one_side_form = "paper"
    checks, _ = _run(cfg, duration=2.0, tmp_path=tmp_path / "paper")
    assert not checks["one_side_error_bounded"].passed
    assert checks["one_side_error_bounded"].value > 0.03


def test_reaching_needs_the_laws_phi_not_only_the_band():
    """One-side reaching (001 Eq. 14) is φ <= 0 inside the band, φ from a measured ė: an error
    that starts inside the band but leaves it fast is still reaching."""
    import numpy as np

    from hrc_drake.cells.dc_motor.experiments import reaching_index_one_side

    T, K, e_max = 1e-3, 0.1, 0.02
    t = np.arange(400) * T

    def phi(e):   # Eq. 45's φ with the backward difference (0 at the first tick, as logged)
        ed = np.r_[0.0, np.diff(e) / T]
        return np.abs(e) - e_max + K * np.sign(e) * ed

    leaving = 0.01 + 0.4 * t            # inside at t = 0, ė = 0.4: φ = e − 0.02 + 0.04 > 0
    assert phi(leaving)[0] < 0          # the first tick alone would look reached
    assert reaching_index_one_side(leaving, phi(leaving), e_max) is None
    settling = np.r_[leaving[:60], leaving[59] - 0.2 * (t[60:] - t[59])]   # then heads back in
    k = reaching_index_one_side(settling, phi(settling), e_max)
    assert k is not None and k >= 60
    entering = 0.03 - 0.2 * t           # from outside with an inward rate: the first tick inside
    k = reaching_index_one_side(entering, phi(entering), e_max)
    assert k == int(np.nonzero(np.abs(entering) <= e_max)[0][0])
