"""Experiment `dc-motor-smc`: conventional vs one-side SMC of a DC motor, 001 §5, Fig. 3."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hrc_drake.cells.dc_motor.cell import build_dc_motor_cell, motor_parameters
from hrc_drake.cells.dc_motor.config import DcMotorConfig
from hrc_drake.control.dc_motor_smc import chattering_band
from hrc_drake.cells.common.runtime import Cell
from hrc_drake.experiments.base import Check, Experiment, RunContext
from hrc_drake.experiments.figure_style import label_time_axes, new_figure, save_figure

# The backward difference ė_k = (e_k − e_(k−1))/T_s (001 §4.8) puts one sample of delay in the relay
# loop, so φ can overshoot the Euler bound of 001 Eq. 24 by one more step: the band checked on φ
# is 2 Δφ. The error e (a first-order filter of φ with time constant K) is checked against Δφ itself.
PHI_BAND_FACTOR = 2.0
MIN_SWITCHING_SHARE = 0.2     # conventional SMC: share of ticks at which the voltage changes sign
MIN_ZERO_VOLTAGE_SHARE = 0.5  # one-side SMC: share of ticks with V = 0 ("a large share of the run")
ERROR_SETTLING_TIME_CONSTANTS = 5.0
MAX_REACHING_TIME = 1.0       # s; the paper's Fig. 3 shows the reaching phase well inside the first period


def reaching_index_conventional(phi: np.ndarray) -> int | None:
    """First tick at which φ changes sign (the state has reached the sliding surface)."""
    s = np.sign(phi)
    idx = np.nonzero(s[1:] * s[:-1] < 0)[0]
    return int(idx[0] + 1) if idx.size else None


def reaching_index_one_side(error: np.ndarray, phi: np.ndarray, e_max: float) -> int | None:
    """First tick at which the one-side SMC has reached its region: |e| <= e_max and the law's
    own modified constraint φ <= 0 (001 Eq. 14: φ decreases at a finite rate until it is <= 0;
    the logged φ: Eq. 45's row, or the larger of the two rows of the "two_constraints" form),
    never the first tick (its ė, hence φ, has no previous sample).

    Entering |e| <= e_max alone is not reaching: a motor that starts at rest inside the band while
    the reference already accelerates (0.2-0.5 rad/s² in the dc-motor campaign) leaves it within
    0.1 s, before 30 V can build the current it needs (u⁺/L_m = 60 A/s; 4-5 A), whatever the law;
    28 trials of the campaign had been counted as breaking the bound "after reaching" at t = 0."""
    e, f = np.asarray(error, dtype=float), np.asarray(phi, dtype=float)
    ok = (np.abs(e) <= e_max) & (f <= 0.0)
    ok[:1] = False
    idx = np.nonzero(ok)[0]
    return int(idx[0]) if idx.size else None


def dc_motor_checks(signals: dict[str, np.ndarray], cfg: DcMotorConfig) -> list[Check]:
    """001 §5 / Fig. 3 claims on the two motors' logged signals."""
    p = motor_parameters(cfg)
    c = cfg.controller
    out: list[Check] = []
    # Conventional SMC.
    t = signals["conventional/time"]
    e = signals["conventional/error"]
    phi = signals["conventional/phi"]
    u = signals["conventional/u"]
    band = chattering_band(p, c.K_eq_m, c.u_plus, cfg.T_s)
    k = reaching_index_conventional(phi)
    t_reach = float(t[k]) if k is not None else float("inf")
    out.append(Check("conventional_reaching_time", t_reach, f"<= {MAX_REACHING_TIME} s",
                     t_reach <= MAX_REACHING_TIME,
                     "conventional SMC reaches the sliding surface φ = 0 in finite time"))
    k = k if k is not None else len(t) - 1
    phi_max = float(np.max(np.abs(phi[k:])))
    out.append(Check("conventional_phi_in_band", phi_max, f"<= {PHI_BAND_FACTOR} Δφ = {PHI_BAND_FACTOR * band:.3g}",
                     phi_max <= PHI_BAND_FACTOR * band,
                     "after reaching, φ stays in the chattering band of 001 Eq. 24 (×2 for the one-step derivative delay)"))
    # On the surface φ = e + K ė = 0 the error itself decays with time constant K (001 Eq. 22):
    # it is checked from 5 K after reaching on (e(0) e^-5 is below the band).
    k_settled = int(np.searchsorted(t, t[k] + ERROR_SETTLING_TIME_CONSTANTS * c.K_eq_m))
    e_max_conv = float(np.max(np.abs(e[k_settled:]))) if k_settled < len(t) else float("inf")
    out.append(Check("conventional_error_in_band", e_max_conv, f"<= Δφ = {band:.3g} rad/s",
                     e_max_conv <= band,
                     "from 5 K_eq after reaching on, the tracking error stays within the chattering band"))
    du = np.sign(u[k:])
    share = float(np.mean(du[1:] * du[:-1] < 0)) if du.size > 1 else 0.0
    out.append(Check("conventional_switching_share", share, f">= {MIN_SWITCHING_SHARE}",
                     share >= MIN_SWITCHING_SHARE,
                     "the conventional SMC keeps the error at zero by switching continuously (sliding mode)"))
    # One-side SMC.
    t = signals["one_side/time"]
    e = signals["one_side/error"]
    u = signals["one_side/u"]
    band_in = chattering_band(p, c.K_in_m, c.u_plus, cfg.T_s)
    k = reaching_index_one_side(e, signals["one_side/phi"], c.e_max)
    t_reach = float(t[k]) if k is not None else float("inf")
    out.append(Check("one_side_reaching_time", t_reach, f"<= {MAX_REACHING_TIME} s",
                     t_reach <= MAX_REACHING_TIME,
                     "one-side SMC reaches its region in finite time: |e| <= e_max with its phi <= 0"))
    k = k if k is not None else len(t) - 1
    e_abs = float(np.max(np.abs(e[k:])))
    out.append(Check("one_side_error_bounded", e_abs, f"<= e_max + Δφ = {c.e_max + band_in:.4g} rad/s",
                     e_abs <= c.e_max + band_in, "after reaching, |e| <= e_max plus the chattering band"))
    zero_share = float(np.mean(u[k:] == 0.0))
    out.append(Check("one_side_zero_voltage_share", zero_share, f">= {MIN_ZERO_VOLTAGE_SHARE}",
                     zero_share >= MIN_ZERO_VOLTAGE_SHARE,
                     "the one-side SMC applies zero voltage while the error is inside the allowed region"))
    return out

def dc_motor_figures(signals: dict[str, np.ndarray], cfg: DcMotorConfig, fig_dir: Path) -> list[Path]:
    """001 Fig. 3: errors, voltages and speeds of both motors."""
    t = signals["conventional/time"]
    fig, ax = new_figure(4, 1, (8, 9), squeeze=True)
    ax[0].plot(t, signals["conventional/error"], color="tab:blue", lw=1, label="conventional SMC")
    ax[0].plot(signals["one_side/time"], signals["one_side/error"], color="tab:green", lw=1, label="one-side SMC")
    for s in (1, -1):
        ax[0].axhline(s * cfg.controller.e_max, color="tab:red", ls="--", lw=0.8)
    ax[0].set_ylabel("error e [rad/s]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, signals["conventional/u"], color="tab:blue", lw=0.5)
    ax[1].set_ylabel("V conventional [V]")
    ax[2].plot(signals["one_side/time"], signals["one_side/u"], color="tab:green", lw=0.5)
    ax[2].set_ylabel("V one-side [V]")
    ax[3].plot(t, signals["conventional/omega_ref"], color="k", lw=1, label="ω_ref")
    ax[3].plot(t, signals["conventional/omega"], color="tab:blue", lw=0.8, ls=":", label="ω conventional")
    ax[3].plot(signals["one_side/time"], signals["one_side/omega"], color="tab:green", lw=0.8, ls="--", label="ω one-side")
    ax[3].set_ylabel("ω [rad/s]")
    label_time_axes(ax)
    ax[3].legend(loc="upper right", fontsize=8)
    fig.suptitle("DC motor: conventional vs one-side SMC (001 Fig. 3)")
    return [save_figure(fig, Path(fig_dir, "fig3_dc_motor_smc.png"))]


class DcMotorSmc(Experiment):
    name = "dc-motor-smc"
    paper = "001_920554ab7f6b80e6.txt"
    figure = "Fig. 3"
    summary = "DC motor speed tracking: conventional SMC switches continuously, one-side SMC acts only at the error band"
    cell = "dc_motor"
    config_type = DcMotorConfig
    default_duration = 6.0
    has_scene = False
    CHECKS = (dc_motor_checks,)
    FIGURES = (dc_motor_figures,)

    def build(self, ctx: RunContext) -> Cell:
        return build_dc_motor_cell(ctx.config)

    def metrics(self, signals: dict[str, np.ndarray], cfg: DcMotorConfig) -> dict[str, float]:
        p = motor_parameters(cfg)
        c = cfg.controller
        return {"conventional_band_phi": chattering_band(p, c.K_eq_m, c.u_plus, cfg.T_s),
                "one_side_band_phi": chattering_band(p, c.K_in_m, c.u_plus, cfg.T_s)}
