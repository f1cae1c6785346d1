"""The three experiments of 000_a0458bdf489b65e5.txt §5.3 on the simulated sanding cell.

Each experiment = the cell's YAML defaults (000 §5.2 controller values, unchanged) + overrides of
values 000 does not give (start pose, automatic points) + a scripted operator (HandModel) + a
scripted relocation of the workpiece stand + a duration. The checks and figures are
hrc_drake.experiments.sanding_checks / sanding_figures, computed from the logged signals only.

What is designed here (000 gives none of it; every choice is listed in the class docstrings):
the operator's hand path and forces, the relocation moves, the start poses and the run lengths.
Nothing in the controller is tuned per experiment.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.sanding import SandingCell, build_sanding_cell
from hrc_drake.cells.sanding_config import SandingCellConfig
from hrc_drake.experiments.base import Check, Experiment, RunContext, RunResult
from hrc_drake.simulation import advance_with_progress
from hrc_drake.systems.hand_model import HandSegment, HandWaypoint, OperatorScript, PlacedWeight
from hrc_drake.systems.workpiece_stand import RelocationMove, RelocationScript

PAPER = "000_a0458bdf489b65e5.txt"


def _meshcat_for(ctx: RunContext) -> Meshcat | None:
    """A Meshcat only when a replay or a live view is asked for (never otherwise: it costs)."""
    if not (ctx.replay or getattr(ctx, "live_meshcat", False)):
        return None
    return Meshcat(MeshcatParams())


def run_sanding(cell: SandingCell, ctx: RunContext, notes: list[str] | None = None) -> RunResult:
    """Simulates `cell` for ctx.duration and returns the signals (+ replay when asked)."""
    import time

    simulator = Simulator(cell.diagram, cell.create_context())
    rate = float(getattr(ctx, "realtime_rate", 0.0) or 0.0)
    if rate > 0:
        simulator.set_target_realtime_rate(rate)
    simulator.Initialize()
    if ctx.replay and cell.meshcat is not None:
        cell.start_recording()
    wall0 = time.perf_counter()
    advance_with_progress(simulator, ctx.duration, ctx.progress,
                          chunks=max(1, int(np.ceil(ctx.duration / 5.0))))
    wall = time.perf_counter() - wall0
    html = cell.finish_recording() if (ctx.replay and cell.meshcat is not None) else None
    signals = cell.collect(simulator.get_context())
    metrics = {"sim_wall_seconds": wall, "realtime_factor": ctx.duration / wall if wall > 0 else float("inf")}
    return RunResult(signals=signals, replay_html=html, metrics=metrics, notes=list(notes or []))


def _checks_module():
    from hrc_drake.experiments import sanding_checks

    return sanding_checks


def _figures(kind: str, signals, cfg, fig_dir: Path, **kw) -> list[Path]:
    from hrc_drake.experiments import sanding_figures

    return list(getattr(sanding_figures, f"{kind}_figures")(signals, cfg, fig_dir, **kw))


def _common_metrics(signals: dict[str, np.ndarray]) -> dict[str, float]:
    m: dict[str, float] = {}
    if "robot/d" in signals:
        m["final_distance_m"] = float(signals["robot/d"][-1])
        m["min_distance_true_m"] = float(np.min(signals["robot/d_true"]))
    if "robot/boundary_sigma" in signals:
        m["boundary_sigma_max"] = float(np.max(signals["robot/boundary_sigma"]))
    if "robot/tracking_error" in signals:
        m["tracking_error_max_rad"] = float(np.max(np.abs(signals["robot/tracking_error"])))
    if "robot/hold" in signals:
        m["hold_ticks"] = float(np.sum(signals["robot/hold"] > 0.5))
    m.update(pose_estimate_metrics(signals))
    return m


#: 000 §5.1: the camera network's maximum position error was "around 1 mm".
PAPER_POSE_ERROR_M = 1e-3


def pose_estimate_metrics(signals: dict[str, np.ndarray]) -> dict[str, float]:
    """The workpiece pose the controller used against the plant's truth (group "workpiece", at
    T_s, where the estimate was usable) and, with the camera network (group "vision", one row per
    frame after the start-up acquisition), its registrations and wall time per update. The wall
    times are diagnostics of this machine, not simulated quantities."""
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
        total = signals["vision/render_cloud_ms"][run] + signals["vision/icp_ms"][run]
        m["vision_frames"] = float(np.sum(run))
        if total.size:
            m["vision_registered_fraction"] = float(np.mean(signals["vision/registered"][run] > 0.5))
            m["vision_global_registrations"] = float(np.max(signals["vision/num_global"]))
            m["vision_update_ms_median"] = float(np.median(total))
            m["vision_update_ms_p95"] = float(np.percentile(total, 95))
            m["vision_updates_over_33ms_fraction"] = float(np.mean(total > 33.0))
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
    RELOCATION_TARGET is None), run by `run_sanding` with the common metrics (`extend_result` adds
    an experiment's own), and the checks and figures sanding_checks.<KIND>_checks /
    sanding_figures.<KIND>_figures (given the relocation time when there is one)."""

    paper = PAPER
    cell = "sanding_cell"
    config_type = SandingCellConfig
    has_scene = True

    KIND: str = ""
    AUTOMATIC: bool = False
    START_O_XY: tuple[float, float] = (-0.15, 0.0)
    START_HEIGHT: float = 0.25
    RELOCATION_START: float = 0.0
    RELOCATION_DURATION: float = 5.0
    RELOCATION_TARGET: list[float] | None = None

    def configure(self, cfg: SandingCellConfig) -> SandingCellConfig:
        cfg = copy.deepcopy(cfg)
        cfg.automatic.enabled = self.AUTOMATIC
        cfg.robot.start_tool_position_W = list(_world_above_skin(cfg, *self.START_O_XY, self.START_HEIGHT))
        return cfg

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        raise NotImplementedError

    def relocation_script(self) -> RelocationScript:
        if self.RELOCATION_TARGET is None:
            return RelocationScript()
        return RelocationScript(moves=[RelocationMove(t_start=self.RELOCATION_START,
                                                      duration=self.RELOCATION_DURATION,
                                                      target=list(self.RELOCATION_TARGET))])

    def run(self, ctx: RunContext) -> RunResult:
        cell = build_sanding_cell(ctx.config, meshcat=_meshcat_for(ctx),
                                  operator_script=self.operator_script(ctx.config),
                                  relocation_script=self.relocation_script(), seed=ctx.seed)
        res = run_sanding(cell, ctx)
        res.metrics.update(_common_metrics(res.signals))
        res.notes.extend(pose_estimate_notes(res.metrics))
        self.extend_result(res, ctx)
        return res

    def extend_result(self, res: RunResult, ctx: RunContext) -> None:
        """Experiment-specific metrics and notes (none by default)."""

    def _relocation_kw(self) -> dict[str, float]:
        return {} if self.RELOCATION_TARGET is None else {"relocation_time": self.RELOCATION_START}

    def checks(self, signals: dict[str, np.ndarray], cfg: Any) -> list[Check]:
        return getattr(_checks_module(), f"{self.KIND}_checks")(signals, cfg, **self._relocation_kw())

    def figures(self, signals, cfg, fig_dir: Path) -> list[Path]:
        return _figures(self.KIND, signals, cfg, fig_dir, **self._relocation_kw())


# ============================================================================================
# Experiment 1: approach (Figs. 5-8)

class SandingApproach(SandingExperiment):
    """000 §5.3 first experiment: a weight on the tool, smooth approach to the surface.

    Script (000: "at around 2.3s the operator places the small weight [0.175 kg] in the
    end-effector"; "the distance ... is initially around 250mm"; rest at about 22 s):
    - start: tool point 0.25 m above the skin at O (-0.15, 0, ·) (world (0.60, 0, 0.527)), tool
      axis on n (IK), nobody touches the tool (automatic mode holds the position: experiments 1
      and 2 use "only the manual operation", so automatic.enabled = false);
    - t = 2.3 s: a 0.175 kg mass is placed on the tool axis and stays there; no hand.
    - duration 25 s (the paper's graphs span about 25 s).
    Expected from 000's parameters: descent at F/C_3 = 1.72 N / 70 N s/m = 24.5 mm/s; the
    approach constraint φ_d = ε_d − d − K_d1 ḋ becomes active at d ≈ ε_d + K_d1·0.0245 = 63 mm
    (≈ 9.9 s), then d − ε_d decays with time constant K_d1 = 2.5 s.
    Paper difference: 000 reports the activation at about 6.3 s; with its ε_d, K_d1, C_3 and a
    0.175 kg weight the activation distance is 63 mm, reached ~7.6 s after the weight is placed
    from 250 mm (6.3 s would need ~38 mm/s, i.e. ~0.27 kg, or a start at ~160 mm).
    Measured: activation at 10.07 s, d < 5 mm at 19.6 s and < 4 mm at 21.9 s (000: "at about
    22s the robot arm approximately reaches the security distance"), d = 3.6 mm at 25 s, still
    creeping down by < 0.1 mm/s. The rest distance is not exactly ε_d: while the weight keeps
    pushing, every tick with φ_d <= 0 lets the admittance add F T_s/M_3 = 1.7 mm/s of approach
    speed (a kick of K_d1 F T_s/M_3 = 4.3 mm in φ_d, inside the band T_s u1+ = 6.5 mm); the
    saw-tooth makes d tend to ε_d − K_d1 F T_s/(2 M_3) ≈ −0.15 mm (light pad contact, which the
    sensor then measures) over a much longer run than the paper's.
    """

    name = "sanding-approach"
    figure = "Figs. 5-8"
    summary = "a 0.175 kg weight drives the tool down by admittance; the approach constraint stops it at eps_d"
    default_duration = 25.0

    KIND = "approach"
    WEIGHT_TIME = 2.3
    WEIGHT_MASS = 0.175
    START_O_XY = (-0.15, 0.0)
    START_HEIGHT = 0.25

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        return OperatorScript(weights=[PlacedWeight(t_on=self.WEIGHT_TIME, t_off=-1.0,
                                                    mass=self.WEIGHT_MASS)])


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
    Script here (hand displacements from where the hand grabbed the tool, world frame; at the
    start the workpiece axes are the world axes; spring-damper hand of the cell config):
    - start: tool 0.12 m above the skin at O (-0.15, -0.05), tool on n; hand attached 1-58 s:
      a yaw twist of 3 N m during 1-5 s (Fig. 11: yaw changed at the beginning), down to the
      skin (the hand aims 2 cm below it: the approach constraint stops the tool at ε_d), a
      sanding stroke along the skin, then three pushes out of the region, each followed by a
      return inside: up (+z), along +x, along −y;
    - 58-75 s nobody guides (automatic mode holds the tool, automatic.enabled = false);
      62-67 s the stand moves the door by (+0.05, +0.06) m and +0.15 rad of yaw;
    - hand attached 75-89.5 s: up, slowly against the top of the relocated region, back in.
    - duration 90 s.
    (The exact waypoints are in `operator_script`: each push approaches the face at <= 3.3 cm/s
    and aims 1.7-2 cm beyond it, ~2-4 N at the sensor; faster or harder pushes than this make
    the tool leave the region, see below.)

    Where the simulation disagrees with 000 (reported in the run's notes and metrics):
    000 (Fig. 10) reports σ_b < 0 during the whole run; the simulation does not reach that, nor
    σ_b <= T_s u1+ = 0.0065 (Eq 24 with the SMC's own action only), which no operator script that
    pushes in manual mode can reach with 000's parameters. In the simulation, while the operator keeps pushing outwards against the boundary,
    σ_b settles at σ_b ≈ K_b1 |∇σ_b| F_out T_s / (2 M_3) > 0: on every tick at which φ_b <= 0
    Level 1 is an empty equation (000 Eq 17) and Level 3's admittance (Eq 22) accelerates the
    tool outwards by F_out/M_3 during T_s; this raises φ_b = σ_b + K_b1 σ̇_b by
    K_b1 |∇σ_b| F_out T_s / M_3 at once, which the one-side SMC then removes at the rate u1+
    (whatever u1+ is, the saw-tooth averages half the kick, and φ_b ≈ 0 on average means σ_b
    settles at that average). With 000's values (K_b1 = 1.6 s, M_3 = 10, T_s = 0.01 s) and
    |∇σ_b| = m/W, m/H, m/M = 20, 16, 11.4 1/m on the faces, the band holds only for
    F_out <= M_3 u1+/(K_b1 |∇σ_b|) = 0.2-0.36 N, below F_th = 1 N, i.e. below what switches
    the manual mode on. Measured here: pushes of 1.8-3.8 N give σ_b max 0.016-0.046, i.e. the
    tool 1.4-2.8 mm outside the superellipsoid (σ_b/|∇σ_b|), matching the estimate within 20 %.
    The boundary does hold in the physical sense (the tool stops within ~3 mm of the surface
    σ_b = 0 and does not follow the force, check "boundary_blocks_outward_force"), but not
    within the φ_b band. Faster approaches are worse: the Cartesian deceleration the SMC can
    command is u1+/(K_b1 |∇σ_b|) ≈ 0.02-0.036 m/s² at the faces and shrinks as |∇σ_b| grows
    outside (∝ distance³ for m = 4), so a tool reaching the face at ~0.1 m/s runs away
    (seen with a faster script: σ_b > 10).
    The check "boundary_sigma_max" therefore uses 001 Eq 24 in its general form,
    Δφ = T_s |L_g φ_b q̈_c| with the acceleration actually commanded on the switching ticks
    (hrc_drake.experiments.sanding_checks.applied_band): it holds (σ_b max 0.046 against a band
    of ~0.17, the tool at most ~3 mm outside), and it fails for a run-away like the fast script.
    The strict paper value is in the metrics (boundary_sigma_max vs T_s u1+, boundary_outside_max_m).
    """

    name = "sanding-boundary"
    figure = "Figs. 9-14"
    summary = "the operator pushes the tool out of the allowed region; the boundary holds it, also after relocating the door"
    default_duration = 90.0

    KIND = "boundary"
    START_O_XY = (-0.15, -0.05)
    START_HEIGHT = 0.12
    RELOCATION_START = 63.0
    RELOCATION_TARGET = [0.05, 0.06, 0.0, 0.15]

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        # Displacements of the hand from where it grabbed the tool (world = O axes at the start).
        # The region around the start (O (-0.15, -0.05), 0.12 m above the skin): top face 0.28 m
        # above, x faces 0.20 m either side, y faces 0.32 m (-y) and 0.18 m (+y) away. Each push
        # aims 2-4 cm beyond the face (a person who feels the stop and keeps pushing lightly:
        # 300 N/m x 3 cm ≈ 10 N), hand speeds below 0.1 m/s.
        a = _segment(1.0, 58.0, [
            (5.0, (0.0, 0.0, -0.06)),
            (9.0, (0.0, 0.0, -0.112)),          # down to ~5 mm above the skin
            (15.0, (0.10, -0.06, -0.105)),      # a sanding stroke along the skin
            (20.0, (0.10, -0.06, 0.22)),        # up, to 5 cm below the top face
            (24.0, (0.10, -0.06, 0.29)),        # push 1: slowly out through the top
            (27.0, (0.10, -0.06, 0.29)),
            (31.0, (0.0, 0.0, 0.05)),           # back inside
            (34.0, (0.15, 0.0, 0.05)),
            (38.0, (0.22, 0.0, 0.05)),          # push 2: +x
            (41.0, (0.22, 0.0, 0.05)),
            (44.0, (0.0, 0.0, 0.05)),
            (48.0, (0.0, -0.27, 0.05)),
            (52.0, (0.0, -0.34, 0.05)),         # push 3: -y
            (55.0, (0.0, -0.34, 0.05)),
            (58.0, (0.0, 0.0, 0.05)),
        ], yaw_torque=[[1.0, 0.0], [1.5, 3.0], [4.5, 3.0], [5.0, 0.0]])
        b = _segment(75.0, 89.5, [
            (79.0, (0.0, 0.0, 0.17)),           # up, to 6 cm below the relocated top face
            (83.0, (0.0, 0.0, 0.25)),           # push 4: slowly out through the new top
            (86.0, (0.0, 0.0, 0.25)),
            (89.5, (0.0, 0.0, 0.10)),
        ])
        return OperatorScript(segments=[a, b])

    def extend_result(self, res: RunResult, ctx: RunContext) -> None:
        res.metrics.update(boundary_overshoot_metrics(res.signals, ctx.config))
        m = res.metrics
        if m["boundary_sigma_max"] <= ctx.config.T_s * ctx.config.level1.u1_plus:
            return
        res.notes.append(
            f"differs from 000 Fig. 10 (sigma_b < 0 throughout): sigma_b max = "
            f"{m['boundary_sigma_max']:.4f} > T_s u1+ = {ctx.config.T_s * ctx.config.level1.u1_plus:.4f}, "
            f"the tool up to {1000 * m['boundary_outside_max_m']:.1f} mm outside the superellipsoid "
            "while the operator pushes outwards: each tick at which phi_b <= 0 lets Level 3's "
            "admittance push the tool out by F/M3 for one period (kick bound "
            f"{m['boundary_sigma_kick_bound']:.3f}); the check uses 001 Eq 24 with the applied "
            "acceleration, see SandingBoundary docstring")


def boundary_overshoot_metrics(signals: dict[str, np.ndarray], cfg: SandingCellConfig) -> dict[str, float]:
    """σ_b excess explained by the one-tick admittance kick (SandingBoundary docstring).

    kick(t) = K_b1 |∇σ_b| F_out⁺ T_s / M_3 with F_out the guidance force along the outward
    gradient; returns the max σ_b, the max kick, the bound T_s u1+ + max kick and the largest
    distance outside the superellipsoid, σ_b/|∇σ_b| (m).
    """
    from hrc_drake.control.superellipsoid import superellipsoid_gradient
    from hrc_drake.experiments.sanding_checks import rpy_to_rotation, workpiece_pose_at

    l1, l3 = cfg.level1, cfg.level3
    t = signals["robot/time"]
    sigma = signals["robot/boundary_sigma"]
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
    outside = np.where(sigma > 0, sigma / np.maximum(gn, 1e-12), 0.0)
    band = cfg.T_s * l1.u1_plus
    return {"boundary_sigma_max": float(np.max(sigma)),
            "boundary_kick_max": float(np.max(kick)),
            "boundary_sigma_kick_bound": float(band + np.max(kick)),
            "boundary_outside_max_m": float(np.max(outside))}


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
    - hand attached 63-100 s: lifts the tool, takes it to another region (around O (-0.14, 0.02)),
      strokes there 6 mm above the skin, lifts it and lets go: the cycle resumes its stage;
    - 176-181 s the stand moves the door by (+0.04, −0.05) m and −0.12 rad of yaw while the
      automatic cycle runs (the cycle follows the moved points);
    - hand attached 200-210 s: guides the tool down towards another region of the moved door.
    - duration 210 s.

    SandingManualAuto(short=True) is the same experiment compressed to 105 s for the test suite
    (automatic.approach_distance 0.04 m instead of 0.08 m, two strokes instead of seven, manual
    at 38-56 s and 98-105 s, relocation at 80-85 s); the full run is the registered one. The
    dwell is not shortened: with K_d1 = 2.5 s the approach constraint lets d − ε_d decay with a
    2.5 s time constant, and a 2 s dwell ends with the tool still 14 mm from the point.
    """

    name = "sanding-manual-auto"
    figure = "Fig. 15"
    summary = "automatic sanding of two points, interrupted by manual guidance, resumed; door relocated; manual again"
    default_duration = 210.0

    KIND = "manual_auto"
    AUTOMATIC = True
    START_O_XY = (-0.15, -0.12)
    START_HEIGHT = 0.15
    MANUAL_1 = (63.0, 100.0)
    RELOCATION_START = 176.0
    RELOCATION_TARGET = [0.04, -0.05, 0.0, -0.12]
    MANUAL_2 = (200.0, 210.0)
    STROKES = 7

    def __init__(self, short: bool = False) -> None:
        self.short = bool(short)
        if self.short:
            self.default_duration = 105.0
            self.MANUAL_1 = (38.0, 56.0)
            self.RELOCATION_START = 80.0
            self.MANUAL_2 = (98.0, 105.0)
            self.STROKES = 2

    def configure(self, cfg: SandingCellConfig) -> SandingCellConfig:
        cfg = super().configure(cfg)
        if self.short:
            cfg.automatic.approach_distance = 0.04
        return cfg

    def operator_script(self, cfg: SandingCellConfig) -> OperatorScript:
        # Manual 1: the operator grabs the tool (wherever the cycle has it), lifts it, takes it to
        # another region and strokes there 6 mm above the skin at 3-4 cm/s, lifts it and lets go.
        # Every leg is a continuous motion of at least 3 cm/s: the operator's force is then
        # C_3 v >= 2 N, clear of F_th = 1 N (a hand moving at 1.4 cm/s would exert F_th and the
        # mode would flip between manual and automatic at every tick: 000 has no hysteresis).
        # Absolute waypoints are grip positions above given skin points of the panel at its home
        # pose (manual 1 is before the relocation).
        t0, t1 = self.MANUAL_1
        g = lambda x, y, h, q=(0.0, 0.0, 0.0, 0.0): _grip_above_skin(cfg, x, y, h, q)  # noqa: E731
        A, B, C, D = (-0.08, 0.02), (-0.20, 0.06), (-0.08, -0.04), (-0.20, 0.04)
        h = 0.006
        strokes = [B, C, D, A, B, C, D][: self.STROKES]
        moves = [(t0 + 1.5, (0.0, 0.0, 0.05)),             # lift off the point being treated
                 (t0 + 6.5, g(*A, 0.05), "abs"),            # to another region
                 (t0 + 8.0, g(*A, h), "abs")]               # down to 6 mm above the skin
        tk = t0 + 8.0
        for P in strokes:                                   # strokes at 3-4 cm/s
            tk += 4.0
            moves.append((tk, g(*P, h), "abs"))
        moves.append((t1 - 0.5, g(*strokes[-1], 0.05), "abs"))  # lift, then let go
        a = _segment(t0, t1, moves, interpolation="linear")
        # Manual 2 (after the relocation): towards another region of the moved door.
        s0, s1 = self.MANUAL_2
        q = tuple(self.RELOCATION_TARGET)
        b = _segment(s0, s1 + 1.0, [
            (s0 + 4.0, g(-0.25, -0.20, 0.05, q), "abs"),
            (s0 + 5.5, g(-0.25, -0.20, h, q), "abs"),
            (s1 + 1.0, g(-0.12, -0.26, h, q), "abs"),
        ], interpolation="linear")
        return OperatorScript(segments=[a, b])
