"""The three experiments of 000_a0458bdf489b65e5.txt §5.3 on the simulated sanding cell.

Each experiment = the cell's YAML defaults (000 §5.2 controller values, unchanged) + overrides of
values 000 does not give (start pose, automatic points) + a scripted operator (HandModel) + a
scripted relocation of the workpiece stand + a duration. The checks and figures are
listed in each class (CHECKS, FIGURES: hrc_drake/cells/sanding/checks.py, figures.py), computed from the logged signals only.

What is designed here (000 gives none of it; every choice is listed in the class docstrings):
the operator's hand path and forces, the relocation moves, the start poses and the run lengths.
Nothing in the controller is tuned per experiment.
"""

from __future__ import annotations

import copy
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from hrc_drake.cells.common.runtime import Cell, meshcat_if_needed
from hrc_drake.cells.sanding.cell import build_sanding_cell
from hrc_drake.cells.common.live_session import LiveAction
from hrc_drake.cells.sanding.camera_checks import camera_checks, camera_metrics, camera_notes
from hrc_drake.cells.sanding.camera_figures import extrinsics_figure
from hrc_drake.cells.sanding.checks import (
    approach_checks,
    boundary_checks,
    free_guidance_checks,
    manual_auto_checks,
    outside_region,
)
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.config import ConfigError
from hrc_drake.cells.sanding.constraint_figures import constraints_figure
from hrc_drake.cells.sanding.figures import approach_figures, boundary_figures, manual_auto_figures
from hrc_drake.cells.sanding.vision_faults import worker_metrics, worker_notes
from hrc_drake.experiments.base import Experiment, RunContext
from hrc_drake.systems.operator.hand_model import HandSegment, HandWaypoint, OperatorScript, PlacedWeight
from hrc_drake.systems.operator.meshcat_hand import mapping_text
from hrc_drake.systems.references.workpiece_stand import RelocationMove, RelocationScript

PAPER = "000_a0458bdf489b65e5.txt"


def _common_metrics(signals: dict[str, np.ndarray]) -> dict[str, float]:
    m: dict[str, float] = {}
    if "robot/d" in signals:
        m["final_distance_m"] = float(signals["robot/d"][-1])
        m["min_distance_true_m"] = float(np.min(signals["robot/d_true"]))
    if "robot/boundary_sigma" in signals:
        m["boundary_sigma_max"] = float(np.max(signals["robot/boundary_sigma"]))
    if "robot/outside_region" in signals:
        m["outside_region_max_m"] = float(np.max(signals["robot/outside_region"]))
    if "robot/pad_contact_force" in signals:
        m["pad_contact_force_max_N"] = float(np.max(signals["robot/pad_contact_force"]))
    if "robot/approach_phi" in signals:
        m["approach_phi_max"] = float(np.nanmax(signals["robot/approach_phi"]))
    for row in ("approach", "boundary"):
        e = held_row_excess(signals, row)
        if e is not None:
            m[f"{row}_held_phi_excess_max"] = e
    if "robot/tracking_error" in signals:
        m["tracking_error_max_rad"] = float(np.max(np.abs(signals["robot/tracking_error"])))
    if "robot/hold" in signals:
        m["hold_ticks"] = float(np.sum(signals["robot/hold"] > 0.5))
    m.update(pose_estimate_metrics(signals))
    return m


def held_row_excess(signals: dict[str, np.ndarray], row: str) -> float | None:
    """The measured one-tick prediction error e of docs/constraints.md (P3): over the ticks at
    which the `row` ("approach" or "boundary") of Level 1 was active while satisfied (φ_k <= 0,
    so the row asked φ_{k+1} = 0), the largest φ_{k+1} > 0 logged at the next tick (0 if none)."""
    key_a, key_p = f"robot/{row}_active", f"robot/{row}_phi"
    if key_a not in signals or key_p not in signals or len(signals[key_p]) < 2:
        return None
    phi = np.asarray(signals[key_p], dtype=float)
    held = (np.asarray(signals[key_a]) > 0.5)[:-1] & (phi[:-1] <= 0.0)
    nxt = phi[1:][held]
    nxt = nxt[np.isfinite(nxt)]
    return float(max(0.0, np.max(nxt))) if nxt.size else 0.0


def constraint_notes(metrics: dict[str, float], cfg: SandingCellConfig) -> list[str]:
    """Summary notes where Level 1's constraints are not kept as 000 claims (the tool never
    touches the surface, 000 §1.3.3; σ_b < 0 throughout, Fig. 10), with the activation law used."""
    notes = []
    mode = cfg.level1.activation
    band = cfg.T_s * cfg.level1.u1_plus
    d_min = metrics.get("min_distance_true_m")
    if d_min is not None and d_min <= 0.0:
        notes.append(f"differs from 000 §1.3.3 (the approach speed is zero at contact): the tool's rigid "
                     f"tip reached {1e3 * d_min:.2f} mm from the door (level1.activation = {mode})")
    s_max = metrics.get("boundary_sigma_max")
    if s_max is not None and s_max > band:
        notes.append(
            f"differs from 000 Fig. 10 (sigma_b < 0 throughout): sigma_b max = {s_max:.4f} > T_s u1+ = "
            f"{band:.4f}, the tool up to {1e3 * metrics.get('outside_region_max_m', float('nan')):.1f} mm "
            f"outside the region (level1.activation = {mode}"
            + ("; with 000 Eq 17 each tick at which phi_b <= 0 lets Level 3's admittance push the tool "
               "out for one period, see docs/constraints.md)" if mode == "paper" else ")"))
    return notes


#: 000 §5.1: the camera network's maximum position error was "around 1 mm".
PAPER_POSE_ERROR_M = 1e-3


def pose_estimate_metrics(signals: dict[str, np.ndarray]) -> dict[str, float]:
    """The workpiece pose the controller used against the plant's truth (group "workpiece", at
    T_s, where the estimate was usable) and, with the camera network (group "vision", one row per
    frame after the start-up acquisition), its registrations and wall time per update (over the
    frames that got an image: not those lost with a dead worker process; render + cloud + ICP +
    the extrinsics refinement), and the worker
    process's deaths and restarts (hrc_drake/cells/sanding/vision_faults.py). The wall times are
    diagnostics of this machine, not simulated quantities."""
    m: dict[str, float] = {}
    if "workpiece/pose_error" in signals and "workpiece/est_valid" in signals:
        ok = signals["workpiece/est_valid"] > 0.5
        m["pose_usable_fraction"] = float(np.mean(ok)) if ok.size else float("nan")
        e = signals["workpiece/pose_error"][ok]
        if len(e):
            pos_mm, rot_deg = 1e3 * e[:, 0], np.degrees(e[:, 1])
            m["pose_error_median_mm"] = float(np.median(pos_mm))
            m["pose_error_p95_mm"] = float(np.percentile(pos_mm, 95))
            m["pose_error_max_mm"] = float(np.max(pos_mm))
            m["pose_error_rot_max_deg"] = float(np.max(rot_deg))
    if "vision/frame" in signals:
        run = signals["vision/time"] > 0.0
        busy = run & ~(signals["vision/worker_down"] > 0.5) if "vision/worker_down" in signals else run
        total = signals["vision/render_cloud_ms"][busy] + signals["vision/icp_ms"][busy]
        if "vision/refine_ms" in signals:
            total = total + signals["vision/refine_ms"][busy]
        m["vision_frames"] = float(np.sum(run))
        if total.size:
            m["vision_registered_fraction"] = float(np.mean(signals["vision/registered"][run] > 0.5))
            m["vision_global_registrations"] = float(np.max(signals["vision/num_global"]))
            m["vision_update_ms_median"] = float(np.median(total))
            m["vision_update_ms_p95"] = float(np.percentile(total, 95))
            m["vision_updates_over_33ms_fraction"] = float(np.mean(total > 33.0))
    m.update(worker_metrics(signals))
    return m


def pose_estimate_notes(metrics: dict[str, float]) -> list[str]:
    """Summary notes where the pose estimate is worse than 000 §5.1's camera network."""
    worst = metrics.get("pose_error_max_mm")
    if worst is None or worst <= 1e3 * PAPER_POSE_ERROR_M:
        return []
    return [f"differs from 000 §5.1 (maximum position error about 1 mm): the pose estimate used by the "
            f"controller was up to {worst:.2f} mm off (median {metrics['pose_error_median_mm']:.2f} mm)"]


class SandingExperiment(Experiment):
    """What the three 000 §5.3 experiments share: the configuration (automatic mode on or off, the
    tool START_HEIGHT above the skin point START_O_XY), the sanding cell with the experiment's
    operator script and relocation (RELOCATION_START / _DURATION / _TARGET; none when
    RELOCATION_TARGET is None), the distance outside the region derived after the run, the common
    metrics and notes, and each experiment's CHECKS and FIGURES (given the relocation time when
    there is one), plus the Level 1 constraints figure of every run."""

    paper = PAPER
    cell = "sanding_cell"
    config_type = SandingCellConfig
    has_scene = True

    AUTOMATIC: bool = False
    START_O_XY: tuple[float, float] = (-0.15, 0.0)
    START_HEIGHT: float = 0.25
    RELOCATION_START: float = 0.0
    RELOCATION_DURATION: float = 5.0
    RELOCATION_TARGET: list[float] | None = None
    #: interactive runs (`--interactive`): the person at the page is the operator; the page's
    #: relocation button moves the stand between home and LIVE_RELOCATION_TARGET
    interactive = True
    FREE_CHECKS = (free_guidance_checks,)
    LIVE_RELOCATION_TARGET = [0.05, 0.06, 0.0, 0.15]

    def configure(self, cfg: SandingCellConfig) -> SandingCellConfig:
        cfg = copy.deepcopy(cfg)
        cfg.automatic.enabled = self.AUTOMATIC
        cfg.robot.start_tool_position_W = list(_world_above_skin(cfg, *self.START_O_XY, self.START_HEIGHT))
        return cfg

    def derive(self, cfg: SandingCellConfig, overridden) -> SandingCellConfig:
        """The start follows the workpiece (e.g. --set workpiece.stand_xyz_yaw=[...]), unless
        robot.start_tool_position_W is set."""
        if not overridden("robot.start_tool_position_W"):
            cfg.workpiece.validate("workpiece")     # the placement the start is derived from
            cfg.robot.start_tool_position_W = list(_world_above_skin(cfg, *self.START_O_XY, self.START_HEIGHT))
        changed = [key for key in START_KEYS if overridden(key)]
        if changed and cfg.robot.start_tool_position_W:
            cfg.validate()
            check_start_configuration(cfg, self.relocation_script().initial, changed[0])
        return cfg

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        raise NotImplementedError

    def relocation_script(self) -> RelocationScript:
        if self.RELOCATION_TARGET is None:
            return RelocationScript()
        return RelocationScript(moves=[RelocationMove(t_start=self.RELOCATION_START,
                                                      duration=self.RELOCATION_DURATION,
                                                      target=list(self.RELOCATION_TARGET))])

    def build(self, ctx: RunContext) -> Cell:
        if ctx.interactive:         # the operator is the person at the page; the door stands still
            return build_sanding_cell(ctx.config, meshcat=meshcat_if_needed(ctx.replay, True),
                                      seed=ctx.seed, live_hand=True)
        return build_sanding_cell(ctx.config, meshcat=meshcat_if_needed(ctx.replay, ctx.live_meshcat),
                                  operator_script=self.operator_script(ctx.config),
                                  relocation_script=self.relocation_script(), seed=ctx.seed)

    def live_actions(self, cell: Cell, ctx: RunContext) -> list[LiveAction]:
        """"relocate the door (R)": the stand moves the door (minimum jerk, RELOCATION_DURATION s)
        to LIVE_RELOCATION_TARGET, or back home if it is away."""
        stand = cell.systems["stand"]

        def relocate(root_context) -> str:
            target = stand.toggle(root_context.get_time(), self.LIVE_RELOCATION_TARGET, self.RELOCATION_DURATION)
            return "the door is still moving: ignored" if target is None else f"the stand moves to {target}"

        return [LiveAction("relocate the door / move it back (R)", "KeyR", relocate)]

    def live_help(self, cell: Cell, ctx: RunContext) -> list[str]:
        auto = ("the automatic cycle (000 §3.4.2) takes the tool whenever nobody pushes (H hands over)"
                if ctx.config.automatic.enabled else
                "automatic mode holds the tool where you leave it (automatic.enabled = false; "
                "sanding-manual-auto runs the cycle)")
        return [mapping_text(), "the grip frame's axes: z along the tool axis (towards the pad), x and y "
                "in the pad's plane; " + auto]

    def free_figures(self, signals, cfg, fig_dir: Path) -> list[Path]:
        return [constraints_figure({cfg.level1.activation: signals}, cfg, Path(fig_dir) / "constraints.png",
                                   f"{self.name} (interactive): Level 1 constraints")]

    def derive_signals(self, signals: dict[str, np.ndarray], cfg: SandingCellConfig) -> None:
        # Derived after the run (vectorized closest-point bisection, on the true workpiece pose).
        signals["robot/outside_region"] = outside_region(signals, cfg)

    def metrics(self, signals: dict[str, np.ndarray], cfg: SandingCellConfig) -> dict[str, float]:
        return {**_common_metrics(signals), **camera_metrics(signals, cfg)}

    def notes(self, signals, metrics: dict[str, float], cfg: SandingCellConfig) -> list[str]:
        return (constraint_notes(metrics, cfg) + pose_estimate_notes(metrics) + worker_notes(signals)
                + camera_notes(signals, cfg))

    def calibrate_cameras(self, cfg: SandingCellConfig, log):
        """Builds the cell with the camera network and the calibration with the robot on, and
        returns the calibration's report (hrc_drake/perception/camera_calibration.py)."""
        cfg = copy.deepcopy(cfg)
        cfg.vision.mode = "cameras"
        cfg.vision.cameras.calibration.mode = "robot"
        cfg.validate()
        cell = build_sanding_cell(cfg, operator_script=self.operator_script(cfg),
                                  relocation_script=self.relocation_script(), calibration_log=log)
        return cell.systems["camera_calibration"]

    def checks(self, signals: dict[str, np.ndarray], cfg: SandingCellConfig) -> list:
        """The experiment's CHECKS, then the camera network's (hrc_drake/cells/sanding/camera_checks.py)."""
        return super().checks(signals, cfg) + camera_checks(signals, cfg)

    def check_kwargs(self) -> dict[str, float]:
        return {} if self.RELOCATION_TARGET is None else {"relocation_time": self.RELOCATION_START}

    def figures(self, signals, cfg, fig_dir: Path) -> list[Path]:
        paths = super().figures(signals, cfg, fig_dir)
        paths.append(constraints_figure({cfg.level1.activation: signals}, cfg,
                                        Path(fig_dir) / "constraints.png",
                                        f"{self.name}: Level 1 constraints (level1.activation = "
                                        f"{cfg.level1.activation})"))
        paths += extrinsics_figure(signals, cfg, Path(fig_dir) / "camera_extrinsics.png",
                                   f"{self.name}: the cameras' believed poses and the workpiece estimate "
                                   f"(calibration.mode = {cfg.vision.cameras.calibration.mode})")
        return paths


# ============================================================================================
# Experiment 1: approach (Figs. 5-8)

class SandingApproach(SandingExperiment):
    """000 §5.3 first experiment: a weight on the tool, smooth approach to the surface.

    Script (000: "at around 2.3s the operator places the small weight [0.175 kg] in the
    end-effector"; "the distance ... is initially around 250mm"; rest at about 22 s):
    - start: tool point 0.25 m above the skin at O (-0.15, 0, ·) (world (0.60, 0, 0.527)), tool
      axis on n (IK), nobody touches the tool (automatic mode holds the position: experiments 1
      and 2 use "only the manual operation", so automatic.enabled = false);
    - t = 2.3 s: a 0.175 kg mass is placed on the tool axis and stays there; no hand (mass and
      time: operator.weight_mass, operator.weight_time of the cell config).
    - duration 25 s (the paper's graphs span about 25 s).
    Expected from 000's parameters: descent at F/C_3 = 1.72 N / 70 N s/m = 24.5 mm/s; the
    approach constraint φ_d = ε_d − d − K_d1 ḋ becomes active at d ≈ ε_d + K_d1·0.0245 = 63 mm
    (≈ 9.9 s), then d − ε_d decays with time constant K_d1 = 2.5 s.
    Paper difference: 000 reports the activation at about 6.3 s; with its ε_d, K_d1, C_3 and a
    0.175 kg weight the activation distance is 63 mm, reached ~7.6 s after the weight is placed
    from 250 mm (6.3 s would need ~38 mm/s, i.e. ~0.27 kg, or a start at ~160 mm).
    Measured (level1.activation = predictive, the cameras): see the README (Constraints under real
    pushes) for the activation time and the rest distance; the rigid tip comes to rest at ε_d,
    not below it (the one-tick admittance kick of 000 Eq 17, K_d1 F T_s/M_3 = 4.3 mm in φ_d with
    0.175 kg, 25 mm with 1 kg, is what `level1.activation = paper` leaves: there the tool settles
    around ε_d − K_d1 F T_s/(2 M_3) and, from about 1 kg, presses the rigid tip into the door;
    docs/constraints.md).
    """

    name = "sanding-approach"
    figure = "Figs. 5-8"
    summary = "a 0.175 kg weight drives the tool down by admittance; the approach constraint stops it at eps_d"
    default_duration = 25.0

    CHECKS = (approach_checks,)
    FIGURES = (approach_figures,)
    START_O_XY = (-0.15, 0.0)
    START_HEIGHT = 0.25

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        """The placed weight of cfg.operator (weight_mass kg at weight_time s; 000 §5.3:
        0.175 kg at about 2.3 s); no weight when weight_mass is 0."""
        op = cfg.operator
        if op.weight_mass <= 0.0:
            return OperatorScript()
        return OperatorScript(weights=[PlacedWeight(t_on=op.weight_time, t_off=-1.0,
                                                    mass=op.weight_mass)])


#: Tool geometry (models/tools/sanding_tool.sdf): the grip frame is 39 mm behind the tool point
#: along the tool axis (tcp at z = 0.055, grip at z = 0.016 in the sander frame).
GRIP_BEHIND_TCP = 0.039


def workpiece_pose(cfg: SandingCellConfig, stand_q=(0.0, 0.0, 0.0, 0.0)):
    """X_WO of the panel for stand joint values [x y z yaw] (models/workpieces/workpiece_stand.sdf:
    prismatic x, y, z then yaw, mount 0.20 m above the floor; cfg.workpiece placements)."""
    from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

    sx, sy, sz, syaw = cfg.workpiece.stand_xyz_yaw
    X_WS = RigidTransform(RotationMatrix.MakeZRotation(syaw), [sx, sy, sz])
    qx, qy, qz, qyaw = stand_q
    X_SJ = RigidTransform(RotationMatrix.MakeZRotation(qyaw), [qx, qy, qz])
    X_JM = RigidTransform([0.0, 0.0, 0.20])
    v = np.asarray(cfg.workpiece.X_mount_O_xyz_rpy, float)
    X_MO = RigidTransform(RollPitchYaw(v[3:]), v[:3])
    return X_WS @ X_SJ @ X_JM @ X_MO


#: The keys the start configuration depends on: when one is set, derive checks that the IK of the
#: cell's build (hrc_drake/cells/sanding/cell.py) finds the start configuration.
START_KEYS = ("robot.q0", "robot.start_tool_position_W", "workpiece.stand_xyz_yaw",
              "workpiece.X_mount_O_xyz_rpy")


@lru_cache(maxsize=1)
def _start_ik_models():
    """(control plant, tcp frame, closest-point query of the panel) for check_start_configuration."""
    from hrc_drake.cells.sanding.scene import build_control_plant
    from hrc_drake.systems.sensors.surface_proximity import MeshProximityQuery
    from hrc_drake.workpieces.door_panel import door_panel

    mesh = door_panel()
    return (*build_control_plant(), MeshProximityQuery(mesh.vertices, mesh.triangles))


def check_start_configuration(cfg: SandingCellConfig, stand_q=(0.0, 0.0, 0.0, 0.0), key: str = "robot.q0") -> None:
    """ConfigError("<key>: ...") unless the tool point robot.start_tool_position_W is above the
    floor (z > 0) and Drake's IK finds the start configuration the cell's build solves: the tool
    point there, the tool axis on the panel normal at the closest skin point (the panel placed by
    cfg.workpiece and the stand joints stand_q), from the initial guess robot.q0. cfg must be valid."""
    from hrc_drake.cells.common.start_configuration import solve_start_configuration

    p_W = np.asarray(cfg.robot.start_tool_position_W, float)
    if not p_W[2] > 0.0:
        raise ConfigError(f"{key}: no start configuration: the tool point robot.start_tool_position_W = "
                          f"{p_W.tolist()} must be above the floor, z > 0 m (the start above the panel "
                          f"follows workpiece.stand_xyz_yaw, workpiece.X_mount_O_xyz_rpy unless it is set)")
    control_plant, tcp, query = _start_ik_models()
    X_WO = workpiece_pose(cfg, stand_q)
    _, u_O, _ = query.query(X_WO.inverse().multiply(p_W)[None, :])
    try:
        solve_start_configuration(control_plant, tcp, p_W, X_WO.rotation().matrix() @ u_O[0], cfg.robot.q0)
    except RuntimeError as e:
        raise ConfigError(f"{key}: no start configuration: Drake's IK finds none with the tool point at "
                          f"robot.start_tool_position_W = {p_W.tolist()} on the panel normal from the guess "
                          f"robot.q0 = {list(cfg.robot.q0)} (the panel placed by workpiece.stand_xyz_yaw, "
                          f"workpiece.X_mount_O_xyz_rpy)") from e


def _world_above_skin(cfg: SandingCellConfig, x_O: float, y_O: float, h: float,
                      stand_q=(0.0, 0.0, 0.0, 0.0)) -> tuple[float, float, float]:
    """World point at height h along the skin normal above the skin point (x_O, y_O)."""
    from hrc_drake.workpieces.door_panel import door_panel

    mesh = door_panel()
    p_O = mesh.skin_point(x_O, y_O) + h * mesh.skin_normal(x_O, y_O)
    p = workpiece_pose(cfg, stand_q).multiply(p_O)
    return float(p[0]), float(p[1]), float(p[2])


def _grip_above_skin(cfg: SandingCellConfig, x_O: float, y_O: float, h: float,
                     stand_q=(0.0, 0.0, 0.0, 0.0)) -> list[float]:
    """World position of the grip frame when the tool point is h above the skin at (x_O, y_O)
    with the tool on the normal (for absolute hand waypoints)."""
    return list(_world_above_skin(cfg, x_O, y_O, h + GRIP_BEHIND_TCP, stand_q))


def _segment(t_attach: float, t_detach: float, moves: list[tuple],
             yaw_torque: list[list[float]] | None = None, interpolation: str = "min_jerk") -> HandSegment:
    """A hand segment from (time, displacement) pairs (displacements from the grip at attach) or
    (time, world position, "abs") triples."""
    wps = [HandWaypoint(t=float(m[0]), p=list(map(float, m[1])), absolute=len(m) > 2 and m[2] == "abs")
           for m in moves]
    return HandSegment(t_attach=t_attach, t_detach=t_detach, waypoints=wps,
                       yaw_torque=yaw_torque or [], interpolation=interpolation)


# ============================================================================================
# Experiment 2: boundary (Figs. 9-14)

class SandingBoundary(SandingExperiment):
    """000 §5.3 second experiment: the operator guides the tool and repeatedly pushes it out of
    the allowed region; the door is relocated half-way; the operator pushes against the new one.

    Paper timeline (graph time = video time − 6 s): guiding close to the workpiece at ~10 s,
    moving the tool up against the boundary at ~20 s, the boundary "activated during six
    intervals" (Fig. 10), not guiding during 60-75 s (Fig. 12), the door relocated at ~63 s,
    guiding away from the relocated door at ~87 s against the updated boundary.
    Script here (hand targets: the grip above tool-point positions given in O, at the panel's
    home pose and then at its relocated pose; min-jerk legs with peak hand speeds of 0.1-0.2 m/s;
    spring-damper hand of the cell config, K = hand.stiffness = 300 N/m). A push aims
    operator.push_scale · F/K beyond the face of the region (or below the point where the approach
    constraint stops the tool, ε_d above the skin), so that the hand builds up F against the
    stopped tool: F/K = 1.7-6.7 cm for 5-20 N. Like a person who feels the stop and keeps pushing:
    - start: tool 0.12 m above the skin at O (-0.15, -0.05), tool on n; hand attached 1-58 s:
      a yaw twist of 3 N m during 1-5 s (Fig. 11: yaw changed at the beginning), down onto the
      skin pressing with 10 N (~2 s), three sanding strokes along the skin at up to 0.15 m/s
      pressing with 10 N (~3-11 s: "guiding close to the workpiece"), up to 10 cm below the top
      face (~14 s), then five pushes out of the region, each approached at up to 0.2 m/s, held
      3 s and followed by a return well inside: top 10 N (~16-19 s), +x 15 N (~24-27 s),
      −y 20 N (~32-35 s), −x 5 N (~40-43 s), +y 10 N (~48-51 s);
    - 58-75 s nobody guides (automatic mode holds the tool, automatic.enabled = false);
      63-68 s the stand moves the door by (+0.05, +0.06) m and +0.15 rad of yaw;
    - hand attached 75-89.5 s: up, push 6 against the top of the relocated region with 15 N
      (~78-81 s), back in.
    - duration 90 s. operator.speed_scale divides the waypoint times (a faster hand).

    Constraints (docs/constraints.md): with level1.activation = predictive (the default) the
    boundary row activates one tick ahead of a violation and holds φ_b = 0, so σ_b stays below 0
    as 000 Fig. 10 shows, whatever the push. With level1.activation = paper (000 Eq 17 as
    written) it does not: on every tick at which φ_b <= 0 Level 1 is an empty equation and Level
    3's admittance (Eq 22) accelerates the tool outwards by F_out/M_3 for one period, raising φ_b
    by K_b1 |∇σ_b| F_out T_s / M_3 at once, which the one-side SMC removes at the rate u1+ only;
    the band T_s u1+ = 0.0065 then holds only for F_out <= M_3 u1+/(K_b1 |∇σ_b|) = 0.2-0.36 N
    (below F_th = 1 N), and the deceleration the row can command, u1+/(K_b1 |∇σ_b|) ≈ 0.02-0.036
    m/s² at the faces, shrinks outside (|∇σ_b| ∝ distance³ for m = 4), so a hand reaching a face
    at 0.1 m/s makes the tool run away. Both modes are checked against the same fixed limits
    (σ_b <= T_s u1+, at most 1 mm outside); the paper mode fails them, and the run's notes say by
    how much.
    """

    name = "sanding-boundary"
    figure = "Figs. 9-14"
    summary = "the operator pushes the tool out of the allowed region; the boundary holds it, also after relocating the door"
    default_duration = 90.0

    CHECKS = (boundary_checks,)
    FIGURES = (boundary_figures,)
    START_O_XY = (-0.15, -0.05)
    START_HEIGHT = 0.12
    RELOCATION_START = 63.0
    RELOCATION_TARGET = [0.05, 0.06, 0.0, 0.15]

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        # Targets are tool-point positions in O (the panel at its home pose, then at the
        # relocation target); the hand aims at the grip above them (absolute world waypoints).
        # A push aims push_scale F/K beyond the face (or below the ε_d stop on the skin), so the
        # hand's spring (K = hand.stiffness) builds up F against the stopped tool.
        from hrc_drake.control.superellipsoid import superellipsoid_ray_distance
        from hrc_drake.workpieces.door_panel import door_panel

        mesh, l1, op = door_panel(), cfg.level1, cfg.operator
        c = np.asarray(l1.center, float)
        home, moved = (0.0, 0.0, 0.0, 0.0), tuple(self.RELOCATION_TARGET or (0.0, 0.0, 0.0, 0.0))

        def depth(force: float) -> float:
            return op.push_scale * force / cfg.hand.stiffness

        def above(x: float, y: float, h: float) -> np.ndarray:
            return mesh.skin_point(x, y) + h * mesh.skin_normal(x, y)

        def press(x: float, y: float, force: float) -> np.ndarray:
            return above(x, y, l1.eps_d - depth(force))

        def beyond(p: np.ndarray, e: tuple[float, float, float], force: float) -> np.ndarray:
            e = np.asarray(e, float)
            face = superellipsoid_ray_distance(p, e, c, l1.W, l1.H, l1.M, l1.m)   # to σ_b = 0
            return p + (face + depth(force)) * e

        def grip_W(p_O: np.ndarray, q) -> np.ndarray:
            n = mesh.skin_normal(float(p_O[0]), float(p_O[1]))
            return workpiece_pose(cfg, q).multiply(p_O + GRIP_BEHIND_TCP * n)

        def legs(t: float, start_W: np.ndarray, q, plan: list[tuple]) -> list[tuple]:
            """plan: (p_O, peak speed m/s, hold s); min-jerk legs (peak = 1.875 x mean speed)."""
            moves, cur = [], start_W
            for p_O, v, hold in plan:
                g = grip_W(p_O, q)
                t += max(1.875 * float(np.linalg.norm(g - cur)) / v, 0.3)
                moves.append((t, list(g), "abs"))
                if hold > 0:
                    t += hold
                    moves.append((t, list(g), "abs"))
                cur = g
            return moves

        start = above(*self.START_O_XY, self.START_HEIGHT)
        inner = above(-0.15, -0.10, 0.17)                 # between pushes: well inside
        below_top = beyond(above(-0.10, -0.08, 0.0), (0, 0, 1), 0.0) - np.array([0.0, 0.0, 0.10])
        plan_a = [
            (above(-0.15, -0.05, 0.06), 0.10, 0.0),       # down while twisting the yaw
            (press(-0.15, -0.05, 10.0), 0.15, 2.0),       # onto the skin, pressing 10 N
            (press(-0.05, -0.11, 10.0), 0.15, 0.0),       # sanding strokes along the skin
            (press(-0.22, -0.02, 10.0), 0.15, 0.0),
            (press(-0.10, -0.08, 10.0), 0.15, 0.5),
            (below_top, 0.20, 0.0),                       # up, 10 cm below the top face
            (beyond(below_top, (0, 0, 1), 10.0), 0.20, 3.0),   # push 1: top, 10 N
            (inner, 0.20, 0.0),
            (beyond(inner, (1, 0, 0), 15.0), 0.20, 3.0),       # push 2: +x, 15 N
            (inner, 0.20, 0.0),
            (beyond(inner, (0, -1, 0), 20.0), 0.20, 3.0),      # push 3: -y, 20 N
            (inner, 0.20, 0.0),
            (beyond(inner, (-1, 0, 0), 5.0), 0.20, 3.0),       # push 4: -x, 5 N
            (inner, 0.20, 0.0),
            (beyond(inner, (0, 1, 0), 10.0), 0.20, 3.0),       # push 5: +y, 10 N
            (inner, 0.20, 0.0),
        ]
        a = _segment(1.0, 58.0, legs(1.0, grip_W(start, home), home, plan_a),
                     yaw_torque=[[1.0, 0.0], [1.5, 3.0], [4.5, 3.0], [5.0, 0.0]])
        # After the relocation: the hand grabs the tool where the robot held it in world while
        # the door moved (at `inner` of the home pose) and pushes against the relocated top face.
        inner_b = above(-0.15, -0.10, 0.20)
        plan_b = [
            (inner_b, 0.20, 0.0),
            (beyond(inner_b, (0, 0, 1), 15.0), 0.20, 3.0),     # push 6: relocated top, 15 N
            (inner_b, 0.20, 0.0),
        ]
        b = _segment(75.0, 89.5, legs(75.0, grip_W(inner, home), moved, plan_b))
        return OperatorScript(segments=[op.segment(a), op.segment(b)])

    def metrics(self, signals: dict[str, np.ndarray], cfg: SandingCellConfig) -> dict[str, float]:
        return {**super().metrics(signals, cfg), **boundary_overshoot_metrics(signals, cfg)}


def boundary_overshoot_metrics(signals: dict[str, np.ndarray], cfg: SandingCellConfig) -> dict[str, float]:
    """The one-tick admittance kick that the paper's activation leaves (SandingBoundary docstring).

    kick(t) = K_b1 |∇σ_b| F_out⁺ T_s / M_3 with F_out the guidance force along the outward
    gradient; returns its maximum, a diagnostic of the run (the checks' limits never use it).
    """
    from hrc_drake.control.superellipsoid import superellipsoid_gradient
    from hrc_drake.cells.sanding.checks import rpy_to_rotation, workpiece_pose_at

    l1, l3 = cfg.level1, cfg.level3
    t = signals["robot/time"]
    p_O = signals["robot/tool_p_boundary"]
    c = np.asarray(l1.center, float)
    g_O = np.array([superellipsoid_gradient(p, c, l1.W, l1.H, l1.M, l1.m) for p in p_O])
    _, R_WO = workpiece_pose_at(signals, t)
    g_W = np.einsum("nij,nj->ni", R_WO, g_O)
    gn = np.linalg.norm(g_W, axis=1)
    R_WT = rpy_to_rotation(signals["robot/tool_rpy_W"])
    F_W = np.einsum("nij,nj->ni", R_WT, signals["robot/F_guide"][:, :3])
    F_out = np.einsum("ni,ni->n", F_W, g_W / np.maximum(gn, 1e-12)[:, None])
    kick = l1.K_b1 * gn * np.maximum(F_out, 0.0) * cfg.T_s / l3.M3
    return {"boundary_kick_max": float(np.max(kick))}


# ============================================================================================
# Experiment 3: manual and automatic operation (Fig. 15)

class SandingManualAuto(SandingExperiment):
    """000 §5.3 third experiment: automatic sanding of two pre-established points, interrupted by
    manual guidance, automatic again, a relocation of the door, manual again.

    Paper timeline (video, Fig. 15): automatic at 0m43s ("two pre-established points ... were
    cyclically used"), manual guidance in 1m03s-1m12s, automatic again at 2m22s, the door
    relocated at 3m00s, manual guidance at 3m25s.
    Script here:
    - start: tool 0.15 m above the skin at O (-0.15, -0.12) (the boundary centre), tool on n;
      automatic from t = 0 over the two default points of automatic.points (cell config);
    - hand attached 63-100 s: lifts the tool 5 cm, takes it to another region (around
      O (-0.14, 0.02)) at up to 0.2 m/s, presses it onto the skin there with 10 N (the hand aims
      operator.push_scale · 10 N / hand.stiffness = 3.3 cm below the ε_d stop) and sands with
      back-and-forth strokes at 0.1 m/s until 0.5 s before letting go, lifts it and lets go: the
      cycle resumes its stage;
    - 176-181 s the stand moves the door by (+0.04, −0.05) m and −0.12 rad of yaw while the
      automatic cycle runs (the cycle follows the moved points);
    - hand attached 200-210 s: guides the tool to another region of the moved door, presses it
      onto the skin with 10 N and strokes there at 0.1 m/s.
    - duration 210 s. operator.speed_scale divides the waypoint times (a faster hand).

    SandingManualAuto(short=True) is the same experiment compressed to 105 s for the test suite
    (automatic.approach_distance 0.04 m instead of 0.08 m, manual at 38-56 s and 98-105 s,
    relocation at 80-85 s); the full run is the registered one. The
    dwell is not shortened: with K_d1 = 2.5 s the approach constraint lets d − ε_d decay with a
    2.5 s time constant, and a 2 s dwell ends with the tool still 14 mm from the point.
    Treatment (000 §1.2, §3.4 stage 3): the cycle starts each dwell once the rigid tip is within
    automatic.reach_distance = 5 mm of the point (hrc_drake/systems/references/automatic_cycle.py), so the
    disc, protruding 10 mm beyond the tip, is pressed on the door during every dwell (checks
    pad_contact_in_dwell, rigid_parts_never_touch).
    """

    name = "sanding-manual-auto"
    figure = "Fig. 15"
    summary = "automatic sanding of two points, interrupted by manual guidance, resumed; door relocated; manual again"
    default_duration = 210.0

    CHECKS = (manual_auto_checks,)
    FIGURES = (manual_auto_figures,)
    AUTOMATIC = True
    START_O_XY = (-0.15, -0.12)
    START_HEIGHT = 0.15
    MANUAL_1 = (63.0, 100.0)
    RELOCATION_START = 176.0
    RELOCATION_TARGET = [0.04, -0.05, 0.0, -0.12]
    MANUAL_2 = (200.0, 210.0)

    def __init__(self, short: bool = False) -> None:
        self.short = bool(short)
        if self.short:
            self.default_duration = 105.0
            self.MANUAL_1 = (38.0, 56.0)
            self.RELOCATION_START = 80.0
            self.MANUAL_2 = (98.0, 105.0)

    def configure(self, cfg: SandingCellConfig) -> SandingCellConfig:
        cfg = super().configure(cfg)
        if self.short:
            cfg.automatic.approach_distance = 0.04
        return cfg

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        # Manual 1: the operator grabs the tool (wherever the cycle has it), lifts it, takes it to
        # another region, presses it onto the skin there with 10 N (the hand aims
        # push_scale F/K below the ε_d stop, K = hand.stiffness) and sands with back-and-forth
        # strokes at 0.1 m/s until shortly before letting go, lifts it and lets go: the cycle
        # resumes its stage. Legs at constant speed ("linear"): while pressing, the force stays
        # far above F_th = 1 N and the mode stays manual (000 has no hysteresis on F_th).
        # Absolute waypoints are grip positions above given skin points of the panel (manual 1
        # at its home pose, manual 2 at the relocated one).
        op = cfg.operator
        h_press = cfg.level1.eps_d - op.push_scale * 10.0 / cfg.hand.stiffness
        g = lambda x, y, h, q=(0.0, 0.0, 0.0, 0.0): np.asarray(_grip_above_skin(cfg, x, y, h, q))  # noqa: E731

        def linear(t: float, cur: np.ndarray, plan: list[tuple], t_end: float = math.inf):
            """plan: (grip position, speed m/s); stops before a leg that would end after t_end."""
            moves = []
            for p, v in plan:
                dt = max(float(np.linalg.norm(p - cur)) / v, 0.2)
                if t + dt > t_end:
                    break
                t += dt
                moves.append((t, list(p), "abs"))
                cur = p
            return moves, t, cur

        t0, t1 = self.MANUAL_1
        A, B, C, D = (-0.08, 0.02), (-0.20, 0.06), (-0.08, -0.04), (-0.20, 0.04)
        moves = [(t0 + 0.5, (0.0, 0.0, 0.05))]              # lift off the point being treated
        t, cur = t0 + 2.0, g(*A, 0.05)                       # to another region (<= 0.2 m/s)
        moves.append((t, list(cur), "abs"))
        m, t, cur = linear(t, cur, [(g(*A, h_press), 0.1)])  # down onto the skin
        moves += m
        lift_time = (0.05 - h_press) / 0.1
        m, t, cur = linear(t, cur, [(g(*P, h_press), 0.1) for P in [B, C, D, A] * 40],
                           t_end=t1 - 0.5 - lift_time)       # strokes at 0.1 m/s, 10 N
        moves += m
        x_last, y_last = ([A] + [B, C, D, A] * 40)[len(m)]
        moves.append((t1 - 0.5, list(g(x_last, y_last, 0.05)), "abs"))   # lift, then let go
        a = _segment(t0, t1, moves, interpolation="linear")
        # Manual 2 (after the relocation): towards another region of the moved door, down onto
        # it and sanding strokes there.
        s0, s1 = self.MANUAL_2
        q = tuple(self.RELOCATION_TARGET)
        t, cur = s0 + 1.5, g(-0.25, -0.20, 0.05, q)
        moves = [(t, list(cur), "abs")]
        m, t, cur = linear(t, cur, [(g(-0.25, -0.20, h_press, q), 0.1)]
                           + [(g(*P, h_press, q), 0.1) for P in [(-0.12, -0.26), (-0.25, -0.20)] * 20],
                           t_end=s1 + 1.0)
        moves += m
        b = _segment(s0, s1 + 1.0, moves, interpolation="linear")
        return OperatorScript(segments=[op.segment(a), op.segment(b)])
