"""sanding-random-push: the sanding cell of 000_a0458bdf489b65e5.txt under one randomized push,
the trial of its robustness campaign (`hrc-drake sweep sanding-random-push`, sweeps/
sanding-random-push.yaml).

000 §3.2 promises that the tool never reaches the surface and never leaves the allowed region
whatever the operator does; §5.3 shows it for three scripted operators. This experiment is a
scripted operator whose every choice is a configuration key (`scenario`), so that a campaign can
draw it: the tool starts `face_gap` inside a face of the region (or above the door, if the push
direction meets the door first) on the ray from an anchor point along the push direction; at
`push_time` the hand grabs the tool and drives it along that direction at the peak speed
`hand_speed` (a min-jerk leg) to `push_force` / hand.stiffness beyond the face, so that the hand
spring builds up `push_force` against the stopped tool (saturated at hand.max_force), holds it
for `push_hold`, brings the tool back and lets go. A weight may rest on the tool
(operator.weight_mass at operator.weight_time, the cell's keys) and the stand may move the door
by `relocation` ([dx, dy, dz, dyaw] of the stand joints, m and rad) from `relocation_start`
during `relocation_duration`. Controller values: 000 §5.2, unchanged; automatic mode holds the
tool when nobody guides it (automatic.enabled = false, as in 000's experiments 1-2).

Checks (free_guidance_checks, the same as an interactive run's, limits fixed before the run):
the tool-door distance stays positive, σ_b <= T_s u1+, at most 1 mm outside the region.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclasses' annotations as types.

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from hrc_drake.cells.sanding.checks import free_guidance_checks
from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.cells.sanding.experiments import (
    GRIP_BEHIND_TCP,
    SandingExperiment,
    _segment,
    workpiece_pose,
)
from hrc_drake.config import ConfigError, require_finite, require_nonnegative, require_positive, require_vector
from hrc_drake.systems.operator.hand_model import OperatorScript, PlacedWeight
from hrc_drake.systems.references.workpiece_stand import RelocationMove, RelocationScript


@dataclass
class PushScenarioConfig:
    """One randomized push (module docstring). Defaults: a 20 N push at 0.2 m/s against the
    +x face. Angles in degrees (azimuth in O's x-y plane from +x; elevation +90 = up to the top
    face, -90 = straight down onto the door)."""

    anchor_O: list[float] = field(default_factory=lambda: [-0.15, -0.10])   # m, on the skin in O
    anchor_height: float = 0.12       # m above the skin
    push_azimuth_deg: float = 0.0
    push_elevation_deg: float = 0.0
    face_gap: float = 0.05            # m: the start is this far inside the face along the push
    push_force: float = 20.0          # N
    hand_speed: float = 0.2           # m/s, peak of each min-jerk leg
    push_time: float = 0.5            # s: the hand grabs the tool
    push_hold: float = 1.5            # s
    relocation: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    relocation_start: float = 1.0     # s
    relocation_duration: float = 3.0  # s

    def validate(self, prefix: str = "scenario") -> None:
        require_vector(f"{prefix}.anchor_O", self.anchor_O, 2)
        require_positive(f"{prefix}.anchor_height", self.anchor_height)
        require_finite(f"{prefix}.push_azimuth_deg", self.push_azimuth_deg)
        require_finite(f"{prefix}.push_elevation_deg", self.push_elevation_deg)
        if not -90.0 <= self.push_elevation_deg <= 90.0:
            raise ConfigError(f"{prefix}.push_elevation_deg: in [-90, 90] (got {self.push_elevation_deg})")
        require_positive(f"{prefix}.face_gap", self.face_gap)
        require_nonnegative(f"{prefix}.push_force", self.push_force)
        require_positive(f"{prefix}.hand_speed", self.hand_speed)
        require_nonnegative(f"{prefix}.push_time", self.push_time)
        require_nonnegative(f"{prefix}.push_hold", self.push_hold)
        require_vector(f"{prefix}.relocation", self.relocation, 4)
        require_nonnegative(f"{prefix}.relocation_start", self.relocation_start)
        require_positive(f"{prefix}.relocation_duration", self.relocation_duration)


@dataclass
class SandingRandomPushConfig(SandingCellConfig):
    """The sanding cell's configuration and the push of sanding-random-push."""

    scenario: PushScenarioConfig = field(default_factory=PushScenarioConfig)

    def validate(self) -> None:
        super().validate()
        self.scenario.validate("scenario")
        a = self.scenario
        from hrc_drake.control.superellipsoid import superellipsoid_sigma

        anchor = _anchor(self)
        l1 = self.level1
        if superellipsoid_sigma(anchor, l1.center, l1.W, l1.H, l1.M, l1.m) >= 0.0:
            raise ConfigError(f"scenario.anchor_O: the anchor {list(a.anchor_O)} at {a.anchor_height} m is "
                              f"outside the boundary superellipsoid of level1")


def push_direction_O(s: PushScenarioConfig) -> np.ndarray:
    az, el = math.radians(s.push_azimuth_deg), math.radians(s.push_elevation_deg)
    return np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])


def _anchor(cfg: SandingRandomPushConfig) -> np.ndarray:
    from hrc_drake.workpieces.door_panel import door_panel

    mesh, s = door_panel(), cfg.scenario
    x, y = map(float, s.anchor_O)
    return mesh.skin_point(x, y) + s.anchor_height * mesh.skin_normal(x, y)


def distance_to_stop(cfg: SandingRandomPushConfig, p_O: np.ndarray, u: np.ndarray) -> float:
    """Distance (m) from p_O along u to where Level 1 stops the tool: the boundary σ_b = 0
    (000 Eq 13) or the approach stop ε_d above the skin (Eq 10), whichever comes first."""
    from hrc_drake.control.superellipsoid import superellipsoid_ray_distance
    from hrc_drake.workpieces.door_panel import door_panel

    l1 = cfg.level1
    face = superellipsoid_ray_distance(p_O, u, l1.center, l1.W, l1.H, l1.M, l1.m)
    if u[2] >= 0.0:
        return face
    mesh = door_panel()
    for s in np.arange(0.0, face, 0.001):      # the first point within ε_d of the skin
        q = p_O + s * u
        if q[2] - mesh.skin_point(float(q[0]), float(q[1]))[2] <= l1.eps_d:
            return float(s)
    return face


def start_point_O(cfg: SandingRandomPushConfig) -> np.ndarray:
    """The tool point's start in O: face_gap before the stop on the ray from the anchor along
    the push direction (the anchor itself when the stop is nearer than face_gap)."""
    u = push_direction_O(cfg.scenario)
    a = _anchor(cfg)
    L = distance_to_stop(cfg, a, u)
    return a + max(L - cfg.scenario.face_gap, 0.0) * u


class SandingRandomPush(SandingExperiment):
    """One randomized push against Level 1's constraints (module docstring)."""

    name = "sanding-random-push"
    figure = "§3.2"
    summary = "one drawn push (direction, force, hand speed), weight and door relocation; the constraints hold"
    default_duration = 8.0
    config_type = SandingRandomPushConfig
    CHECKS = (free_guidance_checks,)
    FIGURES = ()
    interactive = False

    def configure(self, cfg: SandingRandomPushConfig) -> SandingRandomPushConfig:
        cfg = copy.deepcopy(cfg)
        cfg.automatic.enabled = False
        cfg.operator.weight_mass = 0.0
        return self.derive(cfg, lambda key: False)

    def derive(self, cfg: SandingRandomPushConfig, overridden) -> SandingRandomPushConfig:
        """The start follows the scenario and the workpiece unless robot.start_tool_position_W is set."""
        if not overridden("robot.start_tool_position_W"):
            try:
                p = workpiece_pose(cfg).multiply(start_point_O(cfg))
            except (ValueError, IndexError, ZeroDivisionError) as e:
                raise ConfigError(f"scenario: cannot place the start ({type(e).__name__}: {e})") from e
            if not np.all(np.isfinite(p)):
                raise ConfigError("scenario: the start point is not finite (check scenario.* values)")
            cfg.robot.start_tool_position_W = [float(v) for v in p]
        return cfg

    def relocation_script(self, cfg: "SandingRandomPushConfig | None" = None) -> RelocationScript:
        s = cfg.scenario if cfg is not None else PushScenarioConfig()
        if not np.any(np.asarray(s.relocation, float)):
            return RelocationScript()
        return RelocationScript(moves=[RelocationMove(t_start=s.relocation_start, duration=s.relocation_duration,
                                                      target=[float(v) for v in s.relocation])])

    def build(self, ctx):
        from hrc_drake.cells.common.runtime import meshcat_if_needed
        from hrc_drake.cells.sanding.cell import build_sanding_cell

        return build_sanding_cell(ctx.config, meshcat=meshcat_if_needed(ctx.replay, ctx.live_meshcat),
                                  operator_script=self.operator_script(ctx.config),
                                  relocation_script=self.relocation_script(ctx.config), seed=ctx.seed)

    def operator_script(self, cfg: SandingRandomPushConfig) -> OperatorScript:
        """The push: displacements of the hand from the grip at attach, in world (the door's
        pose at the start: a relocation during the push moves the face under the hand)."""
        s, op = cfg.scenario, cfg.operator
        u_O = push_direction_O(s)
        R_WO = workpiece_pose(cfg).rotation().matrix()
        u_W = R_WO @ u_O
        start = start_point_O(cfg)
        reach = distance_to_stop(cfg, start, u_O) + s.push_force / cfg.hand.stiffness
        leg = max(1.875 * reach / s.hand_speed, 0.3)
        t0 = s.push_time
        moves = [(t0 + leg, list(reach * u_W)), (t0 + leg + s.push_hold, list(reach * u_W)),
                 (t0 + 2 * leg + s.push_hold, [0.0, 0.0, 0.0])]
        seg = _segment(t0, t0 + 2 * leg + s.push_hold + 0.3, moves)
        weights = ([PlacedWeight(t_on=op.weight_time, t_off=-1.0, mass=op.weight_mass)]
                   if op.weight_mass > 0.0 else [])
        return OperatorScript(segments=[seg], weights=weights)

    def check_kwargs(self) -> dict[str, float]:
        return {}

    def figures(self, signals, cfg, fig_dir):
        from pathlib import Path

        from hrc_drake.cells.sanding.constraint_figures import constraints_figure

        return [constraints_figure({cfg.level1.activation: signals}, cfg, Path(fig_dir) / "constraints.png",
                                   f"{self.name}: Level 1 constraints (level1.activation = {cfg.level1.activation})")]


__all__ = ["SandingRandomPush", "SandingRandomPushConfig", "PushScenarioConfig", "GRIP_BEHIND_TCP"]
