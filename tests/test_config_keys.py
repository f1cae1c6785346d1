"""Every configuration key of every cell is validated (hrc_drake/config.py, the cells' config.py).

For one experiment of each registered cell, every numeric leaf of its configuration (int and float
fields, and numeric lists, set as a whole to a list of the same shape filled with the value) is
set with `--set key=value` to 0, -1, nan and inf, and every text leaf to an unknown word. Each
value must either be rejected by resolve_config with a ConfigError whose message names the key,
or be listed in VALID_BY_DESIGN with the reason the simulation takes it. Any other exception
fails, naming cell, key and value. Booleans are not swept. Validation only (each experiment's
default configuration is loaded once and copied for each case): nothing is simulated, except for
a few 0.05 s runs that show listed values running with finite signals.
"""

import copy
import dataclasses
import io
import math

import pytest
import yaml

from hrc_drake.cli import main
from hrc_drake.config import ConfigError
from hrc_drake.experiments.registry import cells
from hrc_drake.experiments.runner import resolve_config, run_experiment

#: the swept numbers by label (written as YAML: NaN and infinity are .nan and .inf)
NUMBERS = {"0": 0, "-1": -1, "nan": math.nan, "inf": math.inf}
UNKNOWN_WORD = "foo_unknown"

#: (cell, key, value label) -> why the simulation takes the value (read off the code that uses it)
VALID_BY_DESIGN: dict[tuple[str, str, str], str] = {
    # ---------------------------------------------------------------- dc_motor (dc-motor-smc)
    ("dc_motor", "motor.b_m", "0"): "no viscous friction: Eq 42 has no division by b_m",
    ("dc_motor", "motor.K_m_e", "0"): "no back-EMF: Eq 43 has no division by K_m_e",
    ("dc_motor", "motor.R_m", "0"): "a superconducting winding: Eq 43 divides by L_m only",
    ("dc_motor", "motor.omega0", "0"): "initial speed: the motor at rest (the default)",
    ("dc_motor", "motor.omega0", "-1"): "initial speed: any finite value, the motor turns backwards",
    ("dc_motor", "motor.i0", "0"): "initial current: none (the default)",
    ("dc_motor", "motor.i0", "-1"): "initial current: any finite value",
    ("dc_motor", "controller.K_eq_m", "0"): "gain 0: φ_eq = e, the derivative term switched off",
    ("dc_motor", "controller.K_in_m", "0"): "gain 0: φ_in = |e| − e_max, the derivative term switched off",
    ("dc_motor", "reference.offset", "0"): "ω_ref offset: any finite speed",
    ("dc_motor", "reference.offset", "-1"): "ω_ref offset: any finite speed (backwards)",
    ("dc_motor", "reference.amplitude", "0"): "a constant reference ω_ref = offset",
    ("dc_motor", "reference.amplitude", "-1"): "the sinusoid's sign flipped",
    ("dc_motor", "reference.frequency_factor", "0"): "a constant reference ω_ref = offset",
    ("dc_motor", "reference.frequency_factor", "-1"): "sin(−x) = −sin(x): the sinusoid's sign flipped",

    # ------------------------------------------------------- sanding_cell (sanding-approach)
    ("sanding_cell", "level1.K_d1", "0"): "gain 0: φ_d = ε_d − d without the rate term; the predictive "
                                          "rows use T_s + K_d1 > 0",
    ("sanding_cell", "level1.K_b1", "0"): "gain 0: φ_b = σ_b without the rate term; the predictive rows "
                                          "use T_s + K_b1 > 0",
    ("sanding_cell", "level1.u1_plus", "0"): "switching gain 0: a violated row is held, not driven back",
    ("sanding_cell", "level1.follow_acceleration", "0"): "0: a violated row comes back at 000's u1+ alone "
                                                         "(docs/constraints.md)",
    ("sanding_cell", "level2.K_p2", "0"): "gain 0: Eq 19 without the proportional term (K_p/K_d = 0)",
    ("sanding_cell", "level2.u2_plus", "0"): "switching gain 0: Eq 19 is a plain PD",
    ("sanding_cell", "level3.C3", "0"): "no admittance damping: M3 ẍ = F, no division by C3",
    ("sanding_cell", "level3.F_th", "0"): "threshold 0: any force on the tool means manual mode",
    ("sanding_cell", "level3.u3m_plus", "0"): "switching gain 0: Eq 22 without the switching term",
    ("sanding_cell", "level3.u3a_plus", "0"): "switching gain 0: Eq 23 is a plain PD",
    ("sanding_cell", "level3.K_p3", "0"): "gain 0: Eq 23 without the proportional term (K_p/K_d = 0)",
    ("sanding_cell", "automatic.points", "0"): "both points at the crown of the skin, inside the boundary",
    ("sanding_cell", "automatic.approach_distance", "0"): "the approach point is the surface point "
                                                          "(a zero-length stage takes no time)",
    ("sanding_cell", "automatic.dwell_time", "0"): "no dwell: the cycle goes on at once",
    ("sanding_cell", "automatic.reach_distance", "0"): "0 = time-based stages (documented)",
    ("sanding_cell", "automatic.reach_timeout", "0"): "no wait for the tool: the dwell starts when the "
                                                      "motion ends",
    ("sanding_cell", "robot.kp", "0"): "servo gain 0: the joints are only damped (kd), no stiffness",
    ("sanding_cell", "robot.kd", "0"): "servo gain 0: an undamped joint PD (SAP integrates it implicitly)",
    ("sanding_cell", "robot.qdd_max", "0"): "<= 0 = no bound on |q̈_c| (documented)",
    ("sanding_cell", "robot.qdd_max", "-1"): "<= 0 = no bound on |q̈_c| (documented)",
    ("sanding_cell", "robot.R_WN_rpy", "0"): "the reference of the angle parametrization: any rotation "
                                             "(angle errors are wrapped; the start is not at β = ±90°)",
    ("sanding_cell", "robot.R_WN_rpy", "-1"): "the reference of the angle parametrization: any rotation "
                                              "(angle errors are wrapped; the start is at β = −57°)",
    ("sanding_cell", "guidance_sensor.noise_std", "0"): "a noise-free sensor (the default)",
    ("sanding_cell", "guidance_sensor.bias", "0"): "bias 0 = no bias (the default)",
    ("sanding_cell", "guidance_sensor.bias", "-1"): "a constant offset of −1 N / −1 N m: a biased sensor",
    ("sanding_cell", "workpiece.X_mount_O_xyz_rpy", "0"): "the panel frame on the mount frame; the start "
                                                          "IK is checked (SandingExperiment.derive)",
    ("sanding_cell", "workpiece.stand_kp", "0"): "stiffness 0: the stand is held by its gravity "
                                                 "feed-forward and damping only",
    ("sanding_cell", "workpiece.stand_kd", "0"): "damping 0: an undamped stand PD (SAP, implicit)",
    ("sanding_cell", "hand.stiffness", "0"): "a hand that pulls with no spring force (damping only)",
    ("sanding_cell", "hand.damping", "0"): "a spring-only hand",
    ("sanding_cell", "hand.max_force", "0"): "the hand's force saturated at 0 (r = 0 / |F|, |F| > 0)",
    ("sanding_cell", "hand.max_torque", "0"): "the yaw torque clipped to 0",
    ("sanding_cell", "operator.weight_mass", "0"): "0 = no weight (documented)",
    ("sanding_cell", "operator.weight_time", "0"): "the weight placed at the start",
    ("sanding_cell", "operator.push_scale", "0"): "0 = the hand stops at the faces without pushing "
                                                  "(documented)",
    ("sanding_cell", "vision.cameras.ring.center", "0"): "the ring around the world origin: a camera "
                                                         "placement (too little of the panel seen = stale "
                                                         "estimate, the robot holds)",
    ("sanding_cell", "vision.cameras.ring.center", "-1"): "cameras at z = 0.1 m around a point below the "
                                                          "floor: a placement; no panel in view = stale",
    ("sanding_cell", "vision.cameras.ring.height", "0"): "horizontal optical axes (vertical ones are rejected)",
    ("sanding_cell", "vision.cameras.ring.azimuths_deg", "0"): "three cameras at one place: redundant views",
    ("sanding_cell", "vision.cameras.ring.azimuths_deg", "-1"): "three cameras at one place: redundant views",
    ("sanding_cell", "vision.cameras.noise.sigma_0", "0"): "no constant axial noise",
    ("sanding_cell", "vision.cameras.noise.sigma_quad", "0"): "axial noise independent of range",
    ("sanding_cell", "vision.cameras.noise.z_0", "0"): "σ(z) = σ_0 + σ_quad z²: any finite reference depth",
    ("sanding_cell", "vision.cameras.noise.z_0", "-1"): "any finite reference depth of σ(z)",
    ("sanding_cell", "vision.cameras.noise.bias", "0"): "bias 0 = no bias (the default)",
    ("sanding_cell", "vision.cameras.noise.bias", "-1"): "a miscalibrated range: the cloud does not fit "
                                                         "the model, the registration is rejected (stale)",
    ("sanding_cell", "vision.cameras.noise.quantization", "0"): "0 = no quantisation (apply_depth_noise)",
    ("sanding_cell", "vision.cameras.noise.dropout", "0"): "no random dropout",
    ("sanding_cell", "vision.cameras.noise.edge_dropout", "0"): "no edge dropout",
    ("sanding_cell", "vision.cameras.noise.seed", "0"): "a seed (the default)",
    ("sanding_cell", "vision.cameras.calibration_error.position_std", "0"): "the cameras mounted exactly where "
                                                                            "the cell believes",
    ("sanding_cell", "vision.cameras.calibration_error.rotation_std_deg", "0"): "the cameras mounted exactly "
                                                                                "where the cell believes",
    ("sanding_cell", "vision.cameras.calibration_error.seed", "0"): "a seed (the default)",
    ("sanding_cell", "vision.cameras.calibration.seed", "0"): "a seed (the default)",
    ("sanding_cell", "vision.cameras.calibration.refine.min_eigenvalue", "0"): "any conditioning is refined "
                                                                               "(min_inliers still applies)",
    ("sanding_cell", "vision.cameras.work_volume_center", "0"): "the crop box around the origin: fewer "
                                                                "than min_points = no data, stale",
    ("sanding_cell", "vision.cameras.work_volume_center", "-1"): "a crop box below the floor: no points, "
                                                                 "no data, stale (the robot holds)",
    ("sanding_cell", "vision.cameras.registration.coarse_iterations", "0"): "no coarse ICP stage "
                                                                           "(tracker_params drops it)",
    ("sanding_cell", "vision.cameras.registration.fitness_min", "0"): "acceptance gate 0: not applied",
    ("sanding_cell", "vision.cameras.registration.min_coverage", "0"): "acceptance gate 0: min_inliers only",
    ("sanding_cell", "vision.cameras.registration.min_eigenvalue", "0"): "acceptance gate 0: not applied",
    ("sanding_cell", "vision.cameras.registration.global_retry_period", "0"): "global registration retried "
                                                                             "at every lost frame",
    ("sanding_cell", "vision.cameras.registration.seed", "0"): "a seed (the default)",
    ("sanding_cell", "vision.cameras.workpiece_render_triangles", "0"): "0 = the mesh as is (documented)",
    ("sanding_cell", "vision.operator_hand.forearm_direction_W", "-1"): "a non-zero direction (normalised)",
    ("sanding_cell", "vision.pose_smoothing", "0"): "0 = no smoothing filter (documented)",
    ("sanding_cell", "vision.pose_lead_baseline", "0"): "0 = the smoother without its lead (documented)",

    # -------------------------------------------------------- guided_cell (guided-treatment)
    ("guided_cell", "level1.F_z_ref", "0"): "touch without pressing: σ_1,z = F_t,z (F_z,ref is never "
                                            "divided by with on_sensor_loss = hold)",
    ("guided_cell", "level1.F_z_ref", "-1"): "a push of 1 N",
    ("guided_cell", "level1.contact_lost_fraction", "0"): "0 = 001's Level 1 without the contact-loss rule "
                                                          "(documented)",
    ("guided_cell", "level1.W1_bar", "0"): "weights 0: Eq 33 without the switching term (φ̇_1 kept)",
    ("guided_cell", "level1.K_1", "0"): "gain 0: A = K_1 H_1 J_n = 0, the solver drops the rows "
                                        "(Level 1 off)",
    ("guided_cell", "level1.F_xy_max", "0"): "<= 0 = no lateral-force row (the default)",
    ("guided_cell", "level1.F_xy_max", "-1"): "<= 0 = no lateral-force row",
    ("guided_cell", "level1.W1_xy_bar", "0"): "weight 0 of the lateral row (absent with F_xy_max <= 0)",
    ("guided_cell", "level2.F_l0", "0"): "threshold 0: any lateral hand force guides (|F| < 1e-9 N: "
                                         "no direction, row inactive)",
    ("guided_cell", "level2.u2_plus", "0"): "switching gain 0: a violated row is held, not driven back",
    ("guided_cell", "level2.K_2", "0"): "gain 0: L_g φ_2 = 0, the solver drops the row (Level 2 off)",
    ("guided_cell", "level2.W2_bar", "0"): "weight 0: Eq 38 without the switching term",
    ("guided_cell", "level3.K_3v", "0"): "gain 0: Eq 40 without the damping term",
    ("guided_cell", "level3.u3_plus", "0"): "switching gain 0: Eq 40 without the switching term",
    ("guided_cell", "level4.K_4v", "0"): "gain 0: Eq 41 without the damping term",
    ("guided_cell", "level4.K_4p", "0"): "gain 0: Eq 41 without the position term",
    ("guided_cell", "level4.q0_deg", "0"): "a home configuration within the joint ranges",
    ("guided_cell", "level4.q0_deg", "-1"): "a home configuration within the joint ranges",
    ("guided_cell", "robot.q0", "0"): "the start configuration itself (no IK), within the joint ranges",
    ("guided_cell", "robot.q0", "-1"): "the start configuration itself (no IK), within the joint ranges",
    ("guided_cell", "robot.kp", "0"): "a pure velocity loop (documented, sawyer_arm)",
    ("guided_cell", "robot.kd", "0"): "velocity gain 0: the PI loop's integral term only, an undamped "
                                      "position servo (SAP, implicit)",
    ("guided_cell", "robot.qdd_max", "0"): "<= 0 = no bound on |q̈_c| (documented)",
    ("guided_cell", "robot.qdd_max", "-1"): "<= 0 = no bound on |q̈_c| (documented)",
    ("guided_cell", "robot.R_WN_rpy", "0"): "the reference of the angle parametrization: any rotation "
                                            "(angle errors are wrapped)",
    ("guided_cell", "robot.R_WN_rpy", "-1"): "the reference of the angle parametrization: any rotation "
                                             "(angle errors are wrapped)",
    ("guided_cell", "guide_sensor.noise_std", "0"): "a noise-free sensor (the default)",
    ("guided_cell", "guide_sensor.bias", "0"): "bias 0 = no bias (the default)",
    ("guided_cell", "guide_sensor.bias", "-1"): "a constant offset of −1 N / −1 N m: a biased sensor",
    ("guided_cell", "treatment_sensor.noise_std", "0"): "a noise-free sensor (the default)",
    ("guided_cell", "treatment_sensor.bias", "0"): "bias 0 = no bias (the default)",
    ("guided_cell", "treatment_sensor.bias", "-1"): "a constant offset of −1 N / −1 N m: a biased sensor",
    ("guided_cell", "hand.stiffness", "0"): "a hand that pulls with no spring force (damping only)",
    ("guided_cell", "hand.damping", "0"): "a spring-only hand",
    ("guided_cell", "hand.max_force", "0"): "the hand's force saturated at 0 (r = 0 / |F|, |F| > 0)",
    ("guided_cell", "hand.max_torque", "0"): "the yaw torque clipped to 0",
    ("guided_cell", "plate.held_q", "0"): "held at the resting pose (within the support's joint ranges)",
    ("guided_cell", "plate.held_kd", "0"): "an undamped support PD (SAP, implicit)",
    ("guided_cell", "operator.t_attach", "0"): "the hand grabs the handle at the start",
    ("guided_cell", "operator.regrab_delay", "0"): "the hand grabs again as soon as the plate is held",
    ("guided_cell", "operator.table_strokes", "0"): "strokes of length 0: the hand holds still "
                                                    "(times advance by the corner pauses)",
    ("guided_cell", "operator.held_strokes", "0"): "strokes of length 0: the hand holds still",
    ("guided_cell", "faults.treatment_sensor.t_start", "0"): "the default (kind none: no fault)",
    ("guided_cell", "faults.treatment_sensor.t_end", "-1"): "< 0 = until the end (the default)",
    ("guided_cell", "faults.guide_sensor.t_start", "0"): "the default (kind none: no fault)",
    ("guided_cell", "faults.guide_sensor.t_end", "-1"): "< 0 = until the end (the default)",
    ("guided_cell", "path.t_start", "0"): "t_start 0 = the circle from the start",
    ("guided_cell", "path.kp", "0"): "gain 0: the path PD without the position term",
    ("guided_cell", "path.kd", "0"): "gain 0: the path PD without the damping term (no division by kd)",
    ("guided_cell", "path.bump_height", "0"): "0 = no bump (documented)",
    ("guided_cell", "path.bump_angle", "0"): "the bump at any angle on the circle",
    ("guided_cell", "path.bump_angle", "-1"): "the bump at any angle on the circle",

    # --------------------------------------------------- bimanual_cell (bimanual-wr-boundary)
    ("bimanual_cell", "wr.level2.K_w2", "0"): "gain 0: φ_w2 = σ_w2; the predictive rows use T_s + K_w2 > 0",
    ("bimanual_cell", "wr.level2.W_w2", "0"): "weights 0: a violated row is held, not driven back",
    ("bimanual_cell", "wr.level3.K_w3p", "0"): "gain 0: Eq 43 without the position term (K_p/K_v = 0)",
    ("bimanual_cell", "wr.level3.u_w3_plus", "0"): "switching gain 0: Eq 43 is a plain PD",
    ("bimanual_cell", "wr.level4.K_w4v", "0"): "gain 0: Eq 44 without the damping term",
    ("bimanual_cell", "wr.level4.K_w4p", "0"): "gain 0: Eq 44 without the position term",
    ("bimanual_cell", "wr.arm.kp", "0"): "servo gain 0: the joints are only damped (kd), no stiffness",
    ("bimanual_cell", "wr.arm.kd", "0"): "servo gain 0: an undamped joint PD (SAP, implicit)",
    ("bimanual_cell", "wr.arm.qdd_max", "0"): "<= 0 = no bound on |q̈_c| (documented)",
    ("bimanual_cell", "wr.arm.qdd_max", "-1"): "<= 0 = no bound on |q̈_c| (documented)",
    ("bimanual_cell", "wr.arm.R_WN_rpy", "0"): "not used: the WR's R_WN is the board's start orientation",
    ("bimanual_cell", "wr.arm.R_WN_rpy", "-1"): "not used: the WR's R_WN is the board's start orientation",
    ("bimanual_cell", "wr.teleop.nan_from", "0"): "fault injection: a NaN reference from the start, the "
                                                  "levels hold",
    ("bimanual_cell", "wr.teleop.nan_from", "-1"): "< 0 = no NaN window (the default)",
    ("bimanual_cell", "wr.teleop.nan_to", "0"): "end of a NaN window that is off (nan_from < 0)",
    ("bimanual_cell", "wr.teleop.nan_to", "-1"): "< 0 = the NaN window to the end (the default)",
    ("bimanual_cell", "wr.teleop.jump_time", "0"): "a jump from the start (no jump vector: zero)",
    ("bimanual_cell", "wr.teleop.jump_time", "-1"): "< 0 = no jump (the default)",
    ("bimanual_cell", "str.level2.K_s2", "0"): "gain 0: A = K_s2 H J = 0, the solver drops the rows "
                                               "(Level 2 off)",
    ("bimanual_cell", "str.level2.W_s2_bar", "0"): "weights 0: Eq 56 without the switching term",
    ("bimanual_cell", "str.level3.K_s3p", "0"): "gain 0: Eq 58 without the position term (K_p/K_v = 0)",
    ("bimanual_cell", "str.level3.u_s3_plus", "0"): "switching gain 0: Eq 58 is a plain PD",
    ("bimanual_cell", "str.arm.kp", "0"): "servo gain 0: the joints are only damped (kd), no stiffness",
    ("bimanual_cell", "str.arm.kd", "0"): "servo gain 0: an undamped joint PD (SAP, implicit)",
    ("bimanual_cell", "str.arm.qdd_max", "0"): "<= 0 = no bound on |q̈_c| (documented)",
    ("bimanual_cell", "str.arm.qdd_max", "-1"): "<= 0 = no bound on |q̈_c| (documented)",
    ("bimanual_cell", "str.arm.R_WN_rpy", "0"): "the reference of the angle parametrization: any rotation "
                                                "(angle errors are wrapped)",
    ("bimanual_cell", "str.arm.R_WN_rpy", "-1"): "the reference of the angle parametrization: any rotation "
                                                 "(angle errors are wrapped)",
    ("bimanual_cell", "str.sensor.noise_std", "0"): "a noise-free sensor (the default)",
    ("bimanual_cell", "str.sensor.bias", "0"): "bias 0 = no bias (the default)",
    ("bimanual_cell", "str.sensor.bias", "-1"): "a constant offset of −1 N / −1 N m: a biased sensor",
    ("bimanual_cell", "str.teleop.nan_from", "0"): "fault injection: a NaN reference from the start, the "
                                                   "levels hold",
    ("bimanual_cell", "str.teleop.nan_from", "-1"): "< 0 = no NaN window (the default)",
    ("bimanual_cell", "str.teleop.nan_to", "0"): "end of a NaN window that is off (nan_from < 0)",
    ("bimanual_cell", "str.teleop.nan_to", "-1"): "< 0 = the NaN window to the end (the default)",
    ("bimanual_cell", "str.teleop.jump_time", "0"): "a jump from the start (no jump vector: zero)",
    ("bimanual_cell", "str.teleop.jump_time", "-1"): "< 0 = no jump (the default)",
    ("bimanual_cell", "str.start_gap", "0"): "the brush touching the board at the start (the IK is checked)",
    ("bimanual_cell", "scene.board_yaw", "0"): "the default heading of the board",
    ("bimanual_cell", "scene.board_yaw", "-1"): "the board turned by −1 rad; the start IK is checked "
                                                "(BimanualExperiment.derive)",
    ("bimanual_cell", "faults.treatment_sensor.t_start", "0"): "the default (kind none: no fault)",
    ("bimanual_cell", "faults.treatment_sensor.t_end", "-1"): "< 0 = until the end (the default)",
}

# The shared switching blocks (hrc_drake/control/switching.py): with the default name "sign" a
# parameter 0 is its default and unused; the switchings that use one reject 0.
for _cell, _levels in (("sanding_cell", ("level1", "level2", "level3")),
                       ("guided_cell", ("level1", "level2", "level3")),
                       ("bimanual_cell", ("str.level2",))):
    for _level in _levels:
        for _k in ("width", "k1", "k2", "r1", "r2"):
            VALID_BY_DESIGN[(_cell, f"{_level}.switching.{_k}", "0")] = (
                "the default, unused by switching 'sign' (> 0 required by the switchings that use it)")


def _experiments() -> dict:
    """cell name -> its first experiment."""
    return {name: cell.experiments()[0] for name, cell in cells().items()}


def _leaves(obj, prefix: str = ""):
    """(dotted key, field type, value) of every leaf of a configuration dataclass tree."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            yield from _leaves(value, f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", f.type, value


def _filled(value, x):
    """`value` (a number or a nested list of numbers) with every number replaced by x."""
    return [_filled(v, x) for v in value] if isinstance(value, list) else x


def _is_numeric_list(value) -> bool:
    if isinstance(value, list):
        return bool(value) and all(_is_numeric_list(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _cases():
    """pytest params (cell, key, label, YAML text) of every swept (key, value)."""
    out = []
    for cell, exp in _experiments().items():
        for key, typ, value in _leaves(exp.default_config()):
            if typ is bool:
                continue
            if typ is str:
                values = {UNKNOWN_WORD: UNKNOWN_WORD}
            elif typ in (int, float):
                values = {label: yaml.safe_dump(x).split("\n")[0] for label, x in NUMBERS.items()}
            elif _is_numeric_list(value):
                values = {label: yaml.safe_dump(_filled(value, x), default_flow_style=True).strip()
                          for label, x in NUMBERS.items()}
            else:
                # Lists of dataclasses (vision.cameras.cameras, vision.cameras.faults, faults.cameras,
                # wr.teleop.sinusoids) are empty by default and a dotted key cannot address their
                # elements; empty numeric lists (automatic.normals, robot.start_tool_position_W of
                # the guided and bimanual arms, ...) have no same-length value to set. Skipped.
                continue
            out += [pytest.param(cell, key, label, text, id=f"{cell}:{key}={label}")
                    for label, text in values.items()]
    return out


CASES = _cases()


@pytest.fixture(scope="module")
def default_configs() -> dict:
    """cell -> its experiment's default configuration, loaded once (each case copies it)."""
    return {cell: exp.default_config() for cell, exp in _experiments().items()}


@pytest.mark.parametrize("cell, key, label, text", CASES)
def test_every_key_is_validated(cell, key, label, text, default_configs, monkeypatch):
    exp = _experiments()[cell]
    monkeypatch.setattr(exp, "default_config", lambda: copy.deepcopy(default_configs[cell]))
    try:
        resolve_config(exp, [f"{key}={text}"])
    except ConfigError as e:
        assert key in str(e), f"{cell}: --set {key}={label}: the message does not name the key: {e}"
        assert (cell, key, label) not in VALID_BY_DESIGN, (
            f"{cell}: --set {key}={label} is listed in VALID_BY_DESIGN but rejected: {e}")
        return
    except Exception as e:  # noqa: BLE001 - anything but a ConfigError is the failure reported
        pytest.fail(f"{cell}: --set {key}={label}: {type(e).__name__} instead of a ConfigError: {e}")
    assert (cell, key, label) in VALID_BY_DESIGN, (
        f"{cell}: --set {key}={label} is accepted: reject it in validate() or list it in VALID_BY_DESIGN")


def test_valid_by_design_lists_only_swept_values():
    swept = {tuple(p.values[:3]) for p in CASES}
    stale = sorted(set(VALID_BY_DESIGN) - swept)
    assert not stale, f"VALID_BY_DESIGN entries that are not swept (renamed or removed keys?): {stale}"
    assert all(reason.strip() for reason in VALID_BY_DESIGN.values())


def _listed(cell: str, overrides: list[str]) -> bool:
    """Whether every `key=value` (a number, or a list filled with it) is in VALID_BY_DESIGN."""
    def label(v) -> str:
        return label(v[0]) if isinstance(v, list) else str(v)

    return all((cell, item.split("=", 1)[0], label(yaml.safe_load(item.split("=", 1)[1]))) in VALID_BY_DESIGN
               for item in overrides)


# A few 0.05 s runs (cheap cells only) of values listed as valid by design: they run and every
# logged signal is finite.
@pytest.mark.parametrize("name, cell, overrides", [
    ("dc-motor-smc", "dc_motor", ["motor.b_m=0", "motor.K_m_e=0", "motor.R_m=0", "motor.omega0=-1", "motor.i0=-1"]),
    ("dc-motor-smc", "dc_motor", ["controller.K_eq_m=0", "controller.K_in_m=0", "reference.amplitude=-1",
                                  "reference.frequency_factor=0"]),
    ("guided-treatment", "guided_cell", ["robot.q0=[-1, -1, -1, -1, -1, -1, -1]", "robot.kd=[0, 0, 0, 0, 0, 0, 0]",
                                         "robot.R_WN_rpy=[0, 0, 0]", "level1.K_1=[0, 0, 0]", "level2.K_2=0",
                                         "hand.max_force=0", "level3.u3_plus=0"]),
], ids=["dc-motor", "dc-controller-reference", "guided"])
def test_values_valid_by_design_run(tmp_path, name, cell, overrides):
    assert _listed(cell, overrides)
    out = run_experiment(name, tmp_path, duration=0.05, overrides=overrides, figures=False, replay=False,
                         stream=io.StringIO())
    finite = {c.name: c for c in out.checks}["signals_finite"]
    assert finite.passed, finite.detail


@pytest.mark.parametrize("key, value", [("vision.cameras.rate_hz", "0"),
                                        ("vision.cameras.renderer", UNKNOWN_WORD)])
def test_cli_rejects_the_key_and_simulates_nothing(tmp_path, capsys, key, value):
    out = tmp_path / "run"
    code = main(["run", "sanding-approach", "--out", str(out), "--set", f"{key}={value}"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith(f"hrc-drake: error: {key}: "), err
    assert not (out / "signals.npz").exists()


def test_plate_support_limits_are_the_models():
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    from hrc_drake.cells.guided.config import SUPPORT_Q_LIMITS
    from hrc_drake.cells.guided.scene import SUPPORT_JOINTS, SUPPORT_SDF

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(SUPPORT_SDF))
    plant.Finalize()
    joints = [plant.GetJointByName(name) for name in SUPPORT_JOINTS]
    assert [j.position_lower_limits()[0] for j in joints] == pytest.approx(SUPPORT_Q_LIMITS[0])
    assert [j.position_upper_limits()[0] for j in joints] == pytest.approx(SUPPORT_Q_LIMITS[1])
