"""The experiments of 001_920554ab7f6b80e6.txt §7.3-7.4 on the simulated guided cell.

`guided-treatment` (§7.3, Figs. 6-8): the operator guides the tool over the plate resting on the
table, lets go, the plate is lifted and held above the table (pose and support stiffness change),
the operator guides again and lets go again. The controller keeps the §7.2 values of
diagrams/guided_cell.yaml unchanged; what is designed here (001 gives none of it) is the
operator's strokes, the timeline and the held pose (the cell config's operator and plate
sections). Checks: hrc_drake/cells/guided/checks.py; figures: figures.py.
"""

from __future__ import annotations

import copy

import numpy as np

from hrc_drake.cells.common.live_session import LiveAction
from hrc_drake.cells.common.runtime import Cell, meshcat_if_needed
from hrc_drake.cells.guided.cell import build_guided_cell
from hrc_drake.cells.guided.checks import (axis_angle_deg, chattering_ratio_check, contact_checks,
                                           first_contact_time, force_band, free_guidance_checks, guidance_checks,
                                           held_stiffness,
                                           level_checks, plate_frame_path, stop_checks)
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.cells.guided.figures import constraints_figure, levels_figure, path_figure
from hrc_drake.cells.guided.operator_scripts import STOP_TIME, TreatmentTimeline, lift_time_after_table_phase
from hrc_drake.config import ConfigError
from hrc_drake.experiments.base import Experiment, RunContext
from hrc_drake.systems.operator.hand_model import OperatorScript
from hrc_drake.systems.operator.meshcat_hand import mapping_text

PAPER = "001_920554ab7f6b80e6.txt"


class GuidedTreatment(Experiment):
    """001 §7.3: guided treatment on the table and held above it.

    Timeline (defaults; all from the cell config, hrc_drake/cells/guided/operator_scripts.py):
    contact is made from the home configuration q0 (the tool starts 3.8 mm above the plate);
    at operator.t_attach = 2 s the hand grabs the handle and strokes 10 x 3.5 cm over the plate
    (peak 0.1 m/s), lets go (≈ 11 s); the tool stops; 3.5 s later the plate is lifted over
    4 s to 6 cm above the table, tilted 10.8° and held by PD "hands" (1500 N/m: K_t,s,z falls
    from 2900 to 990 N/m); 1.5 s later the hand strokes again (8 x 2.5 cm), lets go, and the
    run ends STOP_TIME s later.

    Level 2 reads the handle's own wrench (level2.force = guide_minus_treatment), not 001's
    guide sensor alone: in this model the treatment contact's friction reaches the guide sensor
    (above the handle) and activates Level 2 with nobody guiding
    (tests/cells/guided/test_cell.py); `--set level2.force=guide` runs the paper's wiring.
    """

    name = "guided-treatment"
    paper = PAPER
    figure = "Figs. 6-8"
    summary = ("the operator guides the tool over the plate on the table and held above it; Level 1 keeps "
               "-10 N and the tool normal, Level 2 follows the hand, Level 3 stops the tool")
    cell = "guided_cell"
    config_type = GuidedCellConfig
    has_scene = True
    CHECKS = (contact_checks, chattering_ratio_check, guidance_checks, stop_checks, level_checks)
    FIGURES = (constraints_figure, path_figure, levels_figure)
    #: `--interactive`: the person at the page pushes the handle (5 N to start: F_l,0 = 3 N); the
    #: plate rests on the table until the page's button lifts it
    interactive = True
    FREE_CHECKS = (free_guidance_checks,)

    def configure(self, cfg: GuidedCellConfig) -> GuidedCellConfig:
        cfg = copy.deepcopy(cfg)
        cfg.level2.force = "guide_minus_treatment"
        cfg.plate.lift_time = lift_time_after_table_phase(cfg)
        return cfg

    default_duration = 29.3         # duration_for(the defaults), tested

    def derive(self, cfg: GuidedCellConfig, overridden) -> GuidedCellConfig:
        """The lift follows the table phase (e.g. --set operator.t_attach=5), unless plate.lift_time
        is set. ConfigError when the timeline is not this experiment's: the plate must be lifted
        (plate.lift_time >= 0) and the held strokes must start after the table strokes end."""
        cfg.operator.validate("operator")        # the table phase the lift is derived from
        if not overridden("plate.lift_time"):
            cfg.plate.lift_time = lift_time_after_table_phase(cfg)
        cfg.plate.validate("plate")
        tl = TreatmentTimeline(cfg)
        if cfg.plate.lift_time < 0.0:
            raise ConfigError(f"plate.lift_time: {self.name} lifts the plate, must be >= 0 s "
                              f"(got {cfg.plate.lift_time})")
        if tl.held.t_attach < tl.table.t_detach:
            raise ConfigError(f"plate.lift_time: the held strokes (from plate.lift_time + plate.lift_duration + "
                              f"operator.regrab_delay = {tl.held.t_attach:.2f} s) must start after the "
                              f"table strokes end ({tl.table.t_detach:.2f} s; got lift_time = {cfg.plate.lift_time})")
        return cfg

    def duration_for(self, cfg: GuidedCellConfig) -> float:
        """The run's length: STOP_TIME + 0.5 s after the last release."""
        return TreatmentTimeline(cfg).releases[1] + STOP_TIME + 0.5

    def build(self, ctx: RunContext) -> Cell:
        if ctx.interactive:
            cfg = copy.deepcopy(ctx.config)
            cfg.plate.lift_time = -1.0             # lifted from the page instead (live_actions)
            return build_guided_cell(cfg, meshcat=meshcat_if_needed(ctx.replay, True), seed=ctx.seed,
                                     live_hand=True)
        tl = TreatmentTimeline(ctx.config)
        return build_guided_cell(ctx.config, meshcat=meshcat_if_needed(ctx.replay, ctx.live_meshcat),
                                 operator_script=OperatorScript(segments=[tl.table, tl.held]), seed=ctx.seed)

    def live_actions(self, cell: Cell, ctx: RunContext) -> list[LiveAction]:
        """"lift the plate / put it back (R)": someone takes the plate off the table and holds it
        (the support unlocked, PD-held, moved to plate.held_q over plate.lift_duration, as at
        lift_time in the scripted run), or puts it back."""
        ref, lock, plate = cell.systems["support_reference"], cell.systems["lock_support"], ctx.config.plate

        def lift(root_context) -> str:
            target = ref.toggle(root_context.get_time(), plate.held_q, plate.lift_duration)
            if target is None:
                return "the plate is still moving: ignored"
            if target != list(ref.script.initial):     # taken off the table: the support gives way
                lock(root_context, False)
                return "someone lifts the plate and holds it"
            return "the plate is put back on the table (held there)"

        return [LiveAction("lift the plate / put it back (R)", "KeyR", lift)]

    def live_help(self, cell: Cell, ctx: RunContext) -> list[str]:
        return [mapping_text(), "the grip frame's axes: z along the tool axis (towards the plate), x and y "
                "across the handle; Level 2 follows pushes above F_l,0 = 3 N; nobody pushing: the tool stops"]

    def metrics(self, signals: dict[str, np.ndarray], cfg: GuidedCellConfig) -> dict[str, float]:
        t, F = signals["robot/time"], signals["robot/F_treat"]
        t_c = first_contact_time(signals, cfg)
        m = {"first_contact_s": t_c, "force_band_table_N": force_band(cfg),
             "force_band_held_N": force_band(cfg, held_stiffness(cfg))}
        sl = t >= t_c + 1.0
        if sl.any():
            m["F_z_min_N"], m["F_z_max_N"] = float(F[sl, 2].min()), float(F[sl, 2].max())
            m["tool_axis_angle_max_deg"] = float(np.max(axis_angle_deg(signals)[sl]))
        p = signals["robot/tool_p_W"]
        m.update({f"tool_path_extent_{a}_m": float(np.ptp(p[:, i])) for i, a in enumerate("xyz")})
        p_O = plate_frame_path(signals)
        m.update({f"tool_path_extent_plate_{a}_m": float(np.ptp(p_O[:, i])) for i, a in enumerate("xy")})
        m["level2_active_fraction"] = float(np.mean(signals["robot/active2"] > 0.5))
        m["hold_ticks"] = float(np.sum(signals["robot/hold"] > 0.5))
        return m

    def notes(self, signals, metrics: dict[str, float], cfg: GuidedCellConfig) -> list[str]:
        ext = max(metrics.get("tool_path_extent_x_m", 0.0), metrics.get("tool_path_extent_y_m", 0.0))
        return [f"differs from 001 Fig. 7 (about 0.3 m covered in x and y, 0.2 m in z): the tool path spans "
                f"{metrics.get('tool_path_extent_x_m', float('nan')):.3f} x "
                f"{metrics.get('tool_path_extent_y_m', float('nan')):.3f} x "
                f"{metrics.get('tool_path_extent_z_m', float('nan')):.3f} m here: the tool stays on the "
                f"190 x 95 mm plate of §7.1 and the held plate is moved by 6 cm and 10.8 deg only"] if ext < 0.25 else []
