"""`guided-chattering`: the chattering-free comparison of 001_920554ab7f6b80e6.txt §7.4 (Fig. 9).

001 §7.4: Levels 2 and 3 replaced by a reference-tracking controller on a circular path, the
plate resting on the table, a fixed obstacle on the path, and the extra one-side row
σ_1,xy = √(F_t,x² + F_t,y²) − F_xy,max ≤ 0 (F_xy,max = 15 N) in Level 1; run with the standard
sign switching and with chattering-free variants (tanh, quasi-continuous, twisting,
super-twisting: "the best results"). None of the path, the obstacle or the variants' parameters
is in 001; chosen here (the cell config's path section, VARIANTS below):

- circle of radius 2.5 cm, period 6 s, starting at the tool's position at q0 at t = 1.5 s (angular
  rate ramped over 1 s), tracked by a PD level (kp 25 1/s², kd 10 1/s); one lap;
- the obstacle: a rigid spherical cap 3 mm high (sphere radius 2 cm, 21 mm across) on the plate,
  on the circle opposite the start;
- the switching of Level 1 (all its rows) reads φ_1,i / Δφ_1,i, Δφ_1,i = T_s u1⁺ W̄_1,i K_t,s,i the
  band of 001 Eq 24 with the modelled stiffnesses (level1.phi_scale: one width or one set of
  gains fits the N and N m rows; sign is unaffected); in these units the switching's gain on φ̇
  is g = 1/T_s, and the super-twisting gains follow Levant's rule (control/super_twisting.py)
  with C = g/DRIFT_TIME (0.1 s): k1 = 1.5 √C / g = 0.67, k2 = 1.1 C / g = 11 1/s; the twisting
  ones twisting_gains(C, g);
  tanh and quasi-continuous have width 1 (one band: 001 Eq 24's band is where they converge
  without oscillation, control/switching.py).

Signals: the cell's groups per variant, renamed `robot_<variant>/…` (and `plate_…`,
`operator_…`). Checks and figure: hrc_drake/cells/guided/chattering_checks.py.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from hrc_drake.cells.common.runtime import meshcat_if_needed, simulate_cell
from hrc_drake.cells.guided.cell import build_guided_cell
from hrc_drake.cells.guided.chattering_checks import (chattering_checks, chattering_figure, eq24_bands,
                                                      variant_metrics)
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.control.super_twisting import super_twisting_gains, twisting_gains
from hrc_drake.experiments.base import Experiment, RunContext, RunResult

#: the compared switchings of Level 1, in this order (the first is the paper's standard law)
VARIANTS = ("sign", "super_twisting", "tanh", "quasi_continuous", "twisting")
#: the drift bound of Levant's rule, C = g / DRIFT_TIME (s): the equivalent control may change by
#: a full switching amplitude within DRIFT_TIME (riding over the obstacle: with 1 s the
#: super-twisting integral lags the bump's force change and the tool lifts off behind it)
DRIFT_TIME = 0.1
#: the variant whose run is recorded for replay.html
REPLAY_VARIANT = "super_twisting"


def variant_overrides(name: str, cfg: GuidedCellConfig) -> dict[str, Any]:
    """The level1.switching of variant `name` (module docstring), in band units."""
    g = 1.0 / cfg.T_s
    C = g / DRIFT_TIME
    if name == "sign":
        return {"name": "sign"}
    if name == "super_twisting":
        k1, k2 = super_twisting_gains(C, g)
        return {"name": name, "k1": float(k1), "k2": float(k2)}
    if name == "twisting":
        r1, r2 = twisting_gains(C, g)
        return {"name": name, "r1": float(r1), "r2": float(r2)}
    if name in ("tanh", "quasi_continuous"):
        return {"name": name, "width": 1.0}
    raise ValueError(f"unknown variant {name!r}; known: {', '.join(VARIANTS)}")


def variant_config(cfg: GuidedCellConfig, name: str) -> GuidedCellConfig:
    """cfg with Level 1's switching of variant `name`."""
    out = copy.deepcopy(cfg)
    sw = out.level1.switching
    for key, value in {"width": 0.0, "k1": 0.0, "k2": 0.0, "r1": 0.0, "r2": 0.0,
                       **variant_overrides(name, cfg)}.items():
        setattr(sw, key, value)
    return out


class GuidedChattering(Experiment):
    """001 §7.4, Fig. 9: sign against the chattering-free switchings on a circle over a bump
    (module docstring). `--set` overrides apply to every variant (the switching itself is the
    experiment's); `variants` (class attribute) lists which run."""

    name = "guided-chattering"
    paper = "001_920554ab7f6b80e6.txt"
    figure = "Fig. 9"
    summary = ("a circle over a bump on the plate, Level 1 with sign and with chattering-free switchings: "
               "super-twisting chatters less")
    cell = "guided_cell"
    config_type = GuidedCellConfig
    has_scene = True
    default_duration = 8.5
    variants: tuple[str, ...] = VARIANTS
    CHECKS = (chattering_checks,)
    FIGURES = (chattering_figure,)

    def configure(self, cfg: GuidedCellConfig) -> GuidedCellConfig:
        cfg = copy.deepcopy(cfg)
        cfg.path.enabled = True
        cfg.path.bump_height = 0.003
        cfg.level1.F_xy_max = 15.0                 # 001 §7.4
        cfg.level1.phi_scale = list(eq24_bands(cfg))
        # 001 Table line 4's one-tick force difference, as in §7.4's comparison: the cell's two-tick
        # default (docs/two_tick_cycle.md) lags the 3 mm bump by half a tick more, and the sign and
        # twisting variants then leave Eq 24's band on it (3.0 and 5.6 N against 2.67 N)
        cfg.level1.derivative_ticks = 1
        return cfg

    def run(self, ctx: RunContext) -> RunResult:
        signals: dict[str, np.ndarray] = {}
        html, metrics = None, {}
        for i, name in enumerate(self.variants):
            cfg = variant_config(ctx.config, name)
            replay = ctx.replay and name == REPLAY_VARIANT
            cell = build_guided_cell(cfg, meshcat=meshcat_if_needed(replay, ctx.live_meshcat and i == 0),
                                     seed=ctx.seed)
            sim = simulate_cell(cell, ctx.duration, ctx.progress, replay=replay, realtime_rate=ctx.realtime_rate,
                                release=True)
            for key, v in sim.signals.items():
                group, sig = key.split("/", 1)
                signals[f"{group}_{name}/{sig}"] = v
            html = sim.replay_html or html
            metrics[f"sim_wall_seconds_{name}"] = sim.wall_seconds
            if sim.stopped is not None:     # Ctrl-C or an error: the variants so far are kept
                return RunResult(signals=signals, replay_html=html, metrics=metrics,
                                 notes=[f"the run ended early in variant {name}: {sim.stopped}"],
                                 simulated_seconds=sim.duration, stopped=f"{name}: {sim.stopped}",
                                 interrupted=sim.interrupted)
        metrics.update(variant_metrics(signals, ctx.config, self.variants))
        return RunResult(signals=signals, replay_html=html, metrics=metrics)

    def check_kwargs(self) -> dict[str, Any]:
        return {"variants": self.variants}
