"""The seven experiments of 003_add137451ab957de.txt §6.3 on the simulated bimanual cell.

003 teleoperates with an Xbox controller and gives the experiments in words and figures; the
scripts below (the cell config's wr.teleop / str.teleop, so `--set` and `show-config` see them)
are this project's, written to do what each experiment describes, at stick speeds a person
uses (≤ 0.1 m/s, ≤ 0.25 rad/s). Each run is shorter than the paper's (e.g. 40 s against 180 s
for Exp 1); the claims checked are the paper's (hrc_drake/cells/bimanual/checks.py).

Differences from 003, written down before the runs:
- Exp 4 moves the board ±12 cm along its x axis: the WR boundary of §6.2 (W = H = M = 6 cm)
  would stop it at 6 cm, so the experiment enlarges it to 15 cm (003 does not say how).
- Exp 6 turns the board by 15° (roll, pitch) and 30° (yaw): §6.2's ±15° limits would clip the
  yaw and touch the others, so the experiment sets them to 35°.
- Exp 4 has "no reference position for the STR tool ... the STR tries to keep the treatment tool
  still" (Fig. 15): the STR reference is the start point fixed in the world, expressed in the
  board frame (the board's scripted motion, negated).
"""

from __future__ import annotations

import copy
import math

import numpy as np

from hrc_drake.cells.bimanual.cell import build_bimanual_cell, start_configurations
from hrc_drake.cells.bimanual.checks import (SETTLE, anticipation_checks, contact_signal, finite_checks, first_contact,
                                             force_checks, perpendicular_checks, str_boundary_checks,
                                             tool_angles_checks, tool_board_angle_deg, torque_checks,
                                             free_teleop_checks, wr_boundary_checks, wr_orientation_checks)
from hrc_drake.cells.bimanual.config import BimanualCellConfig
from hrc_drake.cells.bimanual.figures import (levels_figure, str_boundary_figure, str_force_figure,
                                              str_region_figure, str_tool_angles_figure, wr_angles_figure,
                                              wr_boundary_figure, wr_path_figure)
from hrc_drake.cells.common.runtime import Cell, meshcat_if_needed
from hrc_drake.config import ConfigError
from hrc_drake.experiments.base import Experiment, RunContext
from hrc_drake.systems.operator.meshcat_teleop import MODES, mapping_text
from hrc_drake.systems.operator.teleop_reference import SinusoidConfig

PAPER = "003_add137451ab957de.txt"
#: The keys the start configurations of both arms depend on (BimanualExperiment.derive).
START_KEYS = ("wr.arm.q0", "str.arm.q0", "scene.board_center_W", "scene.board_yaw", "scene.wr_base_xyz_yaw",
              "str.start_gap")
D = math.radians


def _wr(*rows: tuple) -> list[list[float]]:
    """WR waypoints [t, dx, dy, dz (m), dα, dβ, dγ (deg)] → [t, Δ (m, rad)]."""
    out = []
    for r in rows:
        v = list(r) + [0.0] * (7 - len(r))
        out.append([float(v[0]), *map(float, v[1:4]), *(D(a) for a in v[4:7])])
    return out


class BimanualExperiment(Experiment):
    """Common frame: the cell, its config, the signals' metrics."""

    paper = PAPER
    cell = "bimanual_cell"
    config_type = BimanualCellConfig
    has_scene = True
    teleop_modes = MODES
    FIGURES = (levels_figure,)
    #: `--interactive`: both arms from the page (gamepad, or keys by default)
    interactive = True
    FREE_CHECKS = (free_teleop_checks,)
    FREE_FIGURES = (levels_figure,)

    def duration_for(self, cfg: BimanualCellConfig) -> float:
        """default_duration on the scripts' clock (script_time_scale; shortened runs)."""
        return self.default_duration * cfg.script_time_scale

    def derive(self, cfg: BimanualCellConfig, overridden) -> BimanualCellConfig:
        """Nothing is derived; when a key the start configurations depend on is set (START_KEYS),
        ConfigError naming it unless Drake's IK of the build (start_configurations) finds them."""
        changed = [key for key in START_KEYS if overridden(key)]
        if changed:
            cfg.validate()
            try:
                start_configurations(cfg)
            except RuntimeError as e:
                raise ConfigError(f"{changed[0]}: no start configuration: {e} (Drake's IK from the guesses "
                                  f"wr.arm.q0, str.arm.q0, with the board at scene.board_center_W, "
                                  f"scene.board_yaw, the WR base at scene.wr_base_xyz_yaw and the brush "
                                  f"str.start_gap above the board)") from e
        return cfg

    def build(self, ctx: RunContext) -> Cell:
        if ctx.teleop is not None:
            print(f"[teleop] {mapping_text(ctx.teleop)}", flush=True)
        return build_bimanual_cell(ctx.config, meshcat=meshcat_if_needed(ctx.replay, ctx.live_meshcat), seed=ctx.seed,
                                   teleop=ctx.teleop)

    def derive_signals(self, signals, cfg) -> None:
        signals["str/contact"] = contact_signal(signals)
        signals["str/tool_board_angle_deg"] = tool_board_angle_deg(signals)

    def metrics(self, signals, cfg: BimanualCellConfig) -> dict[str, float]:
        t, F = signals["str/time"], signals["str/F"]
        t_c = first_contact(signals, cfg)
        m = {"first_contact_s": t_c}
        after = t >= t_c
        settled = t >= t_c + SETTLE
        if after.any():
            m.update(F_z_mean_N=float(F[after, 2].mean()),
                     tool_board_angle_max_deg=float(np.max(signals["str/tool_board_angle_deg"][after])))
        if settled.any():        # 003 Exp 5 reports 2.33-52.51 N
            m.update(F_z_min_settled_N=float(F[settled, 2].min()), F_z_max_settled_N=float(F[settled, 2].max()),
                     torque_alpha_max_Nm=float(np.max(np.abs(F[settled, 3]))),
                     torque_beta_max_Nm=float(np.max(np.abs(F[settled, 4]))))
        for g in ("wr", "str"):
            m[f"{g}_level1_active_fraction"] = float(np.mean(np.asarray(signals[f"{g}/active1"]) > 0.5))
            m[f"{g}_sigma1_max"] = float(np.max(signals[f"{g}/sigma1"]))
            m[f"{g}_hold_ticks"] = float(np.sum(signals[f"{g}/hold"] > 0.5))
        return m


class WRBoundary(BimanualExperiment):
    """Exp 1 (Figs 5-6): the WR reference leaves the superellipsoid again and again."""

    name = "bimanual-wr-boundary"
    figure = "Figs. 5-6"
    summary = "the WR reference leaves the 6 cm superellipsoid; WR Level 1 keeps the board centre inside"
    default_duration = 34.0
    CHECKS = (wr_boundary_checks, force_checks, finite_checks)
    FIGURES = (wr_boundary_figure, wr_path_figure, levels_figure)

    def configure(self, cfg):
        cfg = copy.deepcopy(cfg)
        cfg.wr.teleop.waypoints = _wr((2, 0, 0, 0), (6, 0.10, 0, 0), (10, 0.10, 0.10, 0), (14, -0.10, 0.10, 0.05),
                                      (18, -0.10, -0.10, -0.08), (22, 0, 0, 0), (26, 0, -0.12, 0.02),
                                      (30, 0.09, 0.09, 0.09), (33, 0, 0, 0))
        return cfg


class WROrientation(BimanualExperiment):
    """Exp 2 (Figs 7-8): angular references beyond ±15°: pitch twice, roll twice, yaw, then all."""

    name = "bimanual-wr-orientation"
    figure = "Figs. 7-8"
    summary = "the WR angular references go beyond +-15 deg; WR Level 2 keeps roll, pitch and yaw within"
    default_duration = 44.0
    CHECKS = (wr_orientation_checks, force_checks, finite_checks)
    FIGURES = (wr_angles_figure, levels_figure)

    def configure(self, cfg):
        cfg = copy.deepcopy(cfg)
        cfg.wr.teleop.waypoints = _wr(
            (2, 0, 0, 0), (5, 0, 0, 0, 0, 25, 0), (8, 0, 0, 0, 0, 0, 0), (11, 0, 0, 0, 0, -25, 0),
            (14, 0, 0, 0, 0, 0, 0), (17, 0, 0, 0, 25, 12, 0), (20, 0, 0, 0, 0, 14, 0), (23, 0, 0, 0, -25, 14, 0),
            (26, 0, 0, 0, 0, 14, 0), (29, 0, 0, 0, 0, 14, 25), (32, 0, 0, 0, 0, 0, 0),
            (36, 0, 0, 0, 22, 22, -22), (40, 0, 0, 0, 0, 0, 0))
        return cfg


def _str_strokes(cfg, rows) -> None:
    cfg.str.teleop.waypoints = [[float(r[0]), float(r[1]), float(r[2])] for r in rows]


class STRBoundary(BimanualExperiment):
    """Exp 3 (Figs 9-12): the STR reference tries to take the brush off the board."""

    name = "bimanual-str-boundary"
    figure = "Figs. 9-12"
    summary = "the STR reference pushes the brush off the board; STR Level 1 keeps it on, Level 2 keeps 20 N"
    default_duration = 36.0
    CHECKS = (str_boundary_checks, force_checks, finite_checks)
    FIGURES = (str_boundary_figure, str_region_figure, str_force_figure, levels_figure)

    def configure(self, cfg):
        cfg = copy.deepcopy(cfg)
        _str_strokes(cfg, [(4, 0, 0), (8, 0.11, 0), (12, 0.11, 0.17), (17, -0.11, 0.17), (22, -0.11, -0.17),
                           (27, 0.11, -0.17), (31, 0.11, 0), (35, 0, 0)])
        return cfg


class MovingBoundary(BimanualExperiment):
    """Exp 4 (Figs 13-15): the WR moves the board ±12 cm along its x axis (period 30 s); the STR
    keeps its tool still in the world, the boundary comes to it."""

    name = "bimanual-moving-boundary"
    figure = "Figs. 13-15"
    summary = "the board moves +-12 cm under a still brush; STR Level 1 anticipates and pushes the brush along"
    default_duration = 62.0
    CHECKS = (str_boundary_checks, anticipation_checks, force_checks, finite_checks)
    FIGURES = (str_boundary_figure, str_region_figure, str_force_figure, levels_figure)
    AMPLITUDE, PERIOD, T0 = 0.12, 30.0, 2.0

    def configure(self, cfg):
        cfg = copy.deepcopy(cfg)
        for k in ("W", "H", "M"):
            setattr(cfg.wr.level1, k, 0.15)
        a = self.AMPLITUDE
        cfg.wr.teleop.sinusoids = [SinusoidConfig(amplitude=[a, 0, 0, 0, 0, 0], period=self.PERIOD, t_start=self.T0)]
        cfg.str.teleop.sinusoids = [SinusoidConfig(amplitude=[-a, 0], period=self.PERIOD, t_start=self.T0)]
        return cfg


class Push(BimanualExperiment):
    """Exp 5 (Figs 16-19): the WR moves the board ±5 cm along its normal (period 20 s), against
    the brush, while the STR is teleoperated."""

    name = "bimanual-push"
    figure = "Figs. 16-19"
    summary = "the board pushes +-5 cm against the teleoperated brush; STR Level 2 keeps contact and 20 N"
    default_duration = 42.0
    CHECKS = (force_checks, tool_angles_checks, str_boundary_checks, finite_checks)
    FIGURES = (str_force_figure, str_tool_angles_figure, str_region_figure, levels_figure)

    def configure(self, cfg):
        cfg = copy.deepcopy(cfg)
        cfg.wr.teleop.sinusoids = [SinusoidConfig(amplitude=[0, 0, 0.05, 0, 0, 0], period=20.0, t_start=2.0)]
        _str_strokes(cfg, [(4, 0, 0), (9, 0.05, 0.08), (15, -0.05, 0.08), (21, -0.05, -0.08), (27, 0.05, -0.08),
                           (31, 0.09, 0.0), (36, 0, 0)])
        return cfg


class Tilt(BimanualExperiment):
    """Exp 6 (Figs 20-22): the WR turns the board 15° in roll and pitch and 30° in yaw (period
    40 s) while the STR is teleoperated, once towards the boundary."""

    name = "bimanual-tilt"
    figure = "Figs. 20-22"
    summary = "the board turns 15/15/30 deg under the teleoperated brush; STR Level 2 keeps it perpendicular"
    default_duration = 42.0
    CHECKS = (force_checks, torque_checks, perpendicular_checks, str_boundary_checks, finite_checks)
    FIGURES = (str_force_figure, str_region_figure, levels_figure)

    def configure(self, cfg):
        cfg = copy.deepcopy(cfg)
        cfg.wr.level2.angle_max_deg = [35.0, 35.0, 35.0]
        cfg.wr.teleop.sinusoids = [SinusoidConfig(amplitude=[0, 0, 0, D(15), D(15), D(30)], period=40.0, t_start=2.0)]
        _str_strokes(cfg, [(4, 0, 0), (10, 0.04, 0.06), (16, -0.04, 0.06), (22, -0.04, -0.06), (28, 0.0, -0.16),
                           (34, 0.0, 0.0)])
        return cfg


class Teleop(BimanualExperiment):
    """Exp 7 (Figs 23-29): both arms teleoperated at once by a script that tries to break every
    limit: the board beyond its boundary and its angles, the brush beyond the board."""

    name = "bimanual-teleop"
    figure = "Figs. 23-29"
    summary = "both arms teleoperated at once against every limit; all constraints hold, contact and 20 N kept"
    default_duration = 46.0
    CHECKS = (lambda s, c: wr_boundary_checks(s, c, outside_fraction=0.1, min_intervals=1),
              lambda s, c: wr_orientation_checks(s, c, require_each=False),
              str_boundary_checks, force_checks, torque_checks, perpendicular_checks, finite_checks)
    FIGURES = (wr_boundary_figure, wr_path_figure, wr_angles_figure, str_boundary_figure, str_region_figure,
               str_force_figure, levels_figure)

    def configure(self, cfg):
        cfg = copy.deepcopy(cfg)
        cfg.wr.teleop.waypoints = _wr(
            (3, 0, 0, 0), (8, 0.09, 0.0, 0.03, 0, 10, 0), (13, 0.09, 0.09, 0.0, 20, 10, 0),
            (18, -0.05, 0.09, -0.04, 20, -20, 10), (23, -0.09, -0.05, 0.0, 0, -10, 25), (28, 0.0, -0.09, 0.08, -20, 0, 0),
            (33, 0.08, 0.0, 0.0, 0, 20, -20), (38, 0, 0, 0))
        _str_strokes(cfg, [(3, 0, 0), (8, 0.11, 0.05), (13, 0.05, 0.17), (18, -0.11, 0.10), (23, -0.11, -0.17),
                           (28, 0.05, -0.17), (33, 0.11, 0.0), (38, 0, 0)])
        return cfg


def experiments() -> list[BimanualExperiment]:
    return [WRBoundary(), WROrientation(), STRBoundary(), MovingBoundary(), Push(), Tilt(), Teleop()]
