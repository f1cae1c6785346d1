"""Checks and figure of `guided-chattering` (001_920554ab7f6b80e6.txt §7.4, Fig. 9), on the
signals of every variant (groups `robot_<variant>`, hrc_drake/cells/guided/chattering.py).

Limits, fixed from parameters before the run:
- F_t,z within 001 Eq 24's band around F_z,ref, Δφ_z = T_s u1⁺ W̄_1,z K_t,s,z, from the first
  contact + SETTLE on, for every variant; contact kept (F_t,z < 0);
- √(F_t,x² + F_t,y²) ≤ F_xy,max + Δφ_xy, Δφ_xy = T_s u1⁺ W̄_1,xy K_face,z (the band of the
  lateral row with the face's stiffness against the obstacle), for every variant;
- the tool rides over the bump: its height rises by at least a quarter of the bump's (the
  obstacle is on the path; the Ø43 mm face sinks into the 21 mm cap and the head spring takes
  the rest, so the tool point rises by less than the cap's height);
- super-twisting: the power of φ_1,α between HF_BAND Hz (up to f_SM = 1/(2 T_s)) at least
  HF_RATIO times lower than with sign (001: "lower"), and a smoother path (RMS jerk of the tool's
  x y lower than with sign).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from hrc_drake.cells.guided.checks import max_or_nan
from hrc_drake.cells.guided.scene import face_stiffness
from hrc_drake.experiments.base import Check
from hrc_drake.experiments.figure_style import label_time_axes, new_figure, save_figure

#: the band of the high-frequency power (Hz): from 5 Hz to the sliding-mode frequency 1/(2 T_s)
HF_BAND_LOW = 5.0
#: super-twisting must lower the high-frequency power of φ_1,α at least this much (issue aim: 3×)
HF_RATIO = 3.0
#: sliding mode is established this long after the first contact (s)
SETTLE = 1.0


def eq24_bands(cfg: Any) -> tuple[float, float, float]:
    """001 Eq 24 for the rows z, α, β of Level 1: T_s u1⁺ W̄_1,i K_t,s,i (N, N m, N m)."""
    kz, ka = cfg.contact.stiffness()
    base = cfg.T_s * cfg.level1.u1_plus
    w = cfg.level1.W1_bar
    return base * w[0] * kz, base * w[1] * ka, base * w[2] * ka


def lateral_band(cfg: Any) -> float:
    """The lateral row's band, T_s u1⁺ W̄_1,xy K_face,z (N)."""
    return cfg.T_s * cfg.level1.u1_plus * cfg.level1.W1_xy_bar * face_stiffness(cfg.contact.face_modulus)[0]


def _group(signals: dict[str, np.ndarray], variant: str) -> dict[str, np.ndarray]:
    pre = f"robot_{variant}/"
    return {k[len(pre):]: v for k, v in signals.items() if k.startswith(pre)}


def _lap(g: dict[str, np.ndarray], cfg: Any) -> np.ndarray:
    """Ticks from the end of the path's ramp on."""
    return g["time"] >= cfg.path.t_start + cfg.path.ramp


def hf_power(x: np.ndarray, T_s: float, low: float = HF_BAND_LOW) -> float:
    """Mean power of x (mean removed) above `low` Hz up to Nyquist, from its periodogram."""
    x = np.asarray(x, float) - np.mean(x)
    f = np.fft.rfftfreq(x.size, T_s)
    P = np.abs(np.fft.rfft(x)) ** 2 / x.size
    return float(np.sum(P[f >= low]))


def rms_jerk(p: np.ndarray, T_s: float) -> float:
    """RMS of the third difference of p (N, k) over T_s³ (m/s³)."""
    j = np.diff(p, n=3, axis=0) / T_s**3
    return float(np.sqrt(np.mean(np.sum(j * j, axis=1))))


def spectrum(x: np.ndarray, T_s: float) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, float) - np.mean(x)
    return np.fft.rfftfreq(x.size, T_s), np.abs(np.fft.rfft(x)) ** 2 / x.size


def variant_metrics(signals: dict[str, np.ndarray], cfg: Any, variants: Sequence[str]) -> dict[str, float]:
    m: dict[str, float] = {}
    for v in variants:
        g = _group(signals, v)
        if not g or not _lap(g, cfg).any():
            continue
        lap = _lap(g, cfg)
        F = g["F_treat"]
        m[f"F_z_rms_error_N_{v}"] = float(np.sqrt(np.mean((F[lap, 2] - cfg.level1.F_z_ref) ** 2)))
        m[f"F_xy_max_N_{v}"] = float(np.max(np.hypot(F[lap, 0], F[lap, 1])))
        m[f"phi1_alpha_hf_power_{v}"] = hf_power(g["phi1"][lap, 1], cfg.T_s)
        m[f"tool_xy_rms_jerk_{v}"] = rms_jerk(g["tool_p_W"][lap, :2], cfg.T_s)
        m[f"path_error_rms_mm_{v}"] = float(1e3 * np.sqrt(np.mean(np.sum(
            (g["tool_p_W"][lap, :2] - g["p_ref_xy"][lap]) ** 2, axis=1))))
    return m


def chattering_checks(signals: dict[str, np.ndarray], cfg: Any, variants: Sequence[str]) -> list[Check]:
    band_z = eq24_bands(cfg)[0]
    F_lim = cfg.level1.F_xy_max + lateral_band(cfg)
    checks: list[Check] = []
    for v in variants:
        g = _group(signals, v)
        t, F = g["time"], g["F_treat"]
        hit = np.nonzero(F[:, 2] < 0.5 * cfg.level1.F_z_ref)[0]
        if not hit.size:
            checks.append(Check(f"contact_kept_{v}", float("nan"), "< 0 N", False, f"{v}: never pressed"))
            continue
        t_c = t[hit[0]]
        after, sl = t >= t_c, t >= t_c + SETTLE
        err = np.abs(F[sl, 2] - cfg.level1.F_z_ref)
        Fxy = np.hypot(F[after, 0], F[after, 1])
        before_path = sl & (t < cfg.path.t_start)
        z0 = float(np.median(g["tool_p_W"][before_path, 2])) if before_path.any() else float("nan")
        rise = max_or_nan(g["tool_p_W"][t >= cfg.path.t_start, 2]) - z0
        checks += [
            Check(f"contact_kept_{v}", max_or_nan(F[after, 2]), "< 0 N", bool(max_or_nan(F[after, 2]) < 0),
                  f"{v}: F_t,z < 0 at every tick after the first contact"),
            Check(f"force_within_band_{v}", max_or_nan(err), f"<= {band_z:.2f} N", bool(max_or_nan(err) <= band_z),
                  f"{v}: max |F_t,z - F_z,ref| from {SETTLE} s after contact; 001 Eq 24 band T_s u1+ W1bar_z K_t,s,z"),
            Check(f"lateral_force_limited_{v}", max_or_nan(Fxy), f"<= {F_lim:.2f} N", bool(max_or_nan(Fxy) <= F_lim),
                  f"{v}: max sqrt(F_t,x^2 + F_t,y^2); F_xy,max = {cfg.level1.F_xy_max} N (001 §7.4) + the row's "
                  f"band T_s u1+ W1bar_xy K_face,z"),
            Check(f"bump_crossed_{v}", 1e3 * rise, f">= {1e3 * cfg.path.bump_height / 4:.2f} mm",
                  bool(rise >= cfg.path.bump_height / 4),
                  f"{v}: the tool rose over the obstacle (highest tool point on the path above its pressed height "
                  f"before the path starts)"),
        ]
    if "sign" in variants and "super_twisting" in variants:
        gs, gt = _group(signals, "sign"), _group(signals, "super_twisting")
        ls, lt = _lap(gs, cfg), _lap(gt, cfg)
        if ls.sum() < 4 or lt.sum() < 4:
            why = "not evaluable: the run ends before the lap (path.t_start + path.ramp)"
            return checks + [Check("super_twisting_lower_hf_power_alpha", float("nan"), f">= {HF_RATIO}", False, why),
                             Check("super_twisting_smoother_path", float("nan"), "> 1", False, why)]
        p_s, p_t = hf_power(gs["phi1"][ls, 1], cfg.T_s), hf_power(gt["phi1"][lt, 1], cfg.T_s)
        ratio = p_s / p_t if p_t > 0 else float("inf")
        j_s, j_t = rms_jerk(gs["tool_p_W"][ls, :2], cfg.T_s), rms_jerk(gt["tool_p_W"][lt, :2], cfg.T_s)
        checks += [
            Check("super_twisting_lower_hf_power_alpha", ratio, f">= {HF_RATIO}", bool(ratio >= HF_RATIO),
                  f"power of phi1,alpha above {HF_BAND_LOW} Hz (to f_SM = {0.5 / cfg.T_s:.0f} Hz), sign over "
                  f"super-twisting, over the lap (001 Fig. 9b)"),
            Check("super_twisting_smoother_path", j_s / j_t, "> 1", bool(j_s > j_t),
                  f"RMS jerk of the tool's x y path, sign over super-twisting ({j_s:.3g} vs {j_t:.3g} m/s^3; "
                  f"001 Fig. 9a)"),
        ]
    return checks


def chattering_figure(signals: dict[str, np.ndarray], cfg: Any, fig_dir: Path,
                      variants: Sequence[str]) -> list[Path]:
    """Fig. 9: (a) the tool paths with the reference circle, (b) the spectra of φ_1,α; plus the
    force rows over time."""
    fig_dir = Path(fig_dir)
    fig, ax = new_figure(1, 2, size=(12.0, 5.0), sharex=False)
    a, b = ax[0, 0], ax[0, 1]
    ref_drawn = False
    for v in variants:
        g = _group(signals, v)
        if not g:
            continue
        lap = _lap(g, cfg)
        if not lap.any():
            continue
        if not ref_drawn:
            a.plot(1e3 * g["p_ref_xy"][:, 0], 1e3 * g["p_ref_xy"][:, 1], "k--", lw=0.8, label="reference")
            ref_drawn = True
        a.plot(1e3 * g["tool_p_W"][lap, 0], 1e3 * g["tool_p_W"][lap, 1], lw=0.7, label=v)
        f, P = spectrum(g["phi1"][lap, 1], cfg.T_s)
        b.semilogy(f[1:], P[1:], lw=0.7, label=v)
    a.set_aspect("equal")
    a.set_xlabel("x [mm]")
    a.set_ylabel("y [mm]")
    a.set_title("(a) tool path (world x y), 001 Fig. 9a")
    a.legend(fontsize=7)
    b.axvline(HF_BAND_LOW, color="k", ls=":", lw=0.8)
    b.set_xlabel("frequency [Hz]")
    b.set_ylabel("power of phi1,alpha [(N m)^2]")
    b.set_title("(b) spectrum of phi1,alpha, 001 Fig. 9b")
    b.legend(fontsize=7)
    out = [save_figure(fig, fig_dir / "paths_and_spectra.png")]
    fig, ax = new_figure(3, 1, size=(9.0, 8.0))
    for v in variants:
        g = _group(signals, v)
        if not g:
            continue
        ax[0, 0].plot(g["time"], g["F_treat"][:, 2], lw=0.6, label=v)
        ax[1, 0].plot(g["time"], np.hypot(g["F_treat"][:, 0], g["F_treat"][:, 1]), lw=0.6, label=v)
        ax[2, 0].plot(g["time"], g["phi1"][:, 1], lw=0.6, label=v)
    band = eq24_bands(cfg)[0]
    for y in (cfg.level1.F_z_ref - band, cfg.level1.F_z_ref + band):
        ax[0, 0].axhline(y, color="k", ls="--", lw=0.7)
    ax[1, 0].axhline(cfg.level1.F_xy_max, color="k", ls="--", lw=0.7)
    ax[0, 0].set_ylabel("F_t,z [N]")
    ax[1, 0].set_ylabel("|F_t,xy| [N]")
    ax[2, 0].set_ylabel("phi1,alpha [N m]")
    for r in range(3):
        ax[r, 0].legend(fontsize=7, loc="upper right")
    label_time_axes(ax[:, 0], alpha=0.3)
    out.append(save_figure(fig, fig_dir / "forces.png"))
    return out
