"""The sanding cell's configuration (hrc_drake/cells/sanding/config.py, diagrams/sanding_cell.yaml):
the paper's values, validation naming the offending key."""

from __future__ import annotations

import pytest

from hrc_drake.cells.sanding.config import SandingCellConfig
from hrc_drake.config import ConfigError, apply_overrides, load_config
from hrc_drake.paths import diagram_config


def test_yaml_defaults_are_the_papers_values():
    cfg = load_config(SandingCellConfig, diagram_config("sanding_cell"))
    # The YAML runs the experiments with the camera network; the dataclass default (used by the
    # unit tests that build the cell directly) takes the plant's pose. Everything else is equal.
    assert cfg.vision.mode == "cameras"
    defaults = SandingCellConfig()
    defaults.vision.mode = "cameras"
    assert cfg == defaults
    cfg.validate()
    l1, l2, l3 = cfg.level1, cfg.level2, cfg.level3
    assert (cfg.T_s, l1.eps_d, l1.K_d1, l1.K_b1, l1.u1_plus, l1.m, l1.W, l1.H, l1.M) == \
        (0.01, 0.002, 2.5, 1.6, 0.65, 4.0, 0.2, 0.25, 0.35)
    assert (l2.K_p2, l2.K_d2, l2.u2_plus) == (1.5, 1.8, 0.01)
    assert (l3.M3, l3.C3, l3.F_th, l3.u3m_plus, l3.u3a_plus, l3.K_p3, l3.K_d3) == \
        (10.0, 70.0, 1.0, 0.01, 0.01, 2.0, 4.2)


@pytest.mark.parametrize("override, message", [
    ("level1.W=-1", "level1.W: must be > 0 (got -1"),
    ("level1.H=0", "level1.H: must be > 0"),
    ("level1.M=-0.3", "level1.M: must be > 0"),
    ("level1.m=1.0", "level1.m: must be > 1"),
    ("T_s=0", "T_s: must be > 0"),
    ("level1.K_d1=-2.5", "level1.K_d1: must be >= 0"),
    ("level1.u1_plus=-0.1", "level1.u1_plus: must be >= 0"),
    ("level2.u2_plus=-1", "level2.u2_plus: must be >= 0"),
    ("level3.F_th=-1", "level3.F_th: must be >= 0"),
    ("level3.u3a_plus=-0.01", "level3.u3a_plus: must be >= 0"),
    ("automatic.points=[[-0.22,-0.02,-0.006],[0.5,0.0,0.0]]", "automatic.points[1]"),
    ("vision.mode=lidar", "vision.mode"),
    ("faults.force_nan=[[3.0,1.0]]", "faults.force_nan[0]"),
    ("level1.switching.name=bang_bang", "level1.switching.name: unknown switching"),
    ("level2.switching.name=bang_bang", "level2.switching.name: unknown switching"),
    ("level3.switching.name=bang_bang", "level3.switching.name: unknown switching"),
    ("level2.switching.name=super_twisting", "level2.switching.k1: must be > 0"),
    ("level3.switching.width=-0.1", "level3.switching.width: must be finite and >= 0"),
])
def test_config_validation_names_the_offending_key(override, message):
    cfg = apply_overrides(SandingCellConfig(), [override])
    with pytest.raises(ConfigError) as e:
        cfg.validate()
    assert str(e.value).startswith(message.split(":")[0])
    assert message in str(e.value)


def test_config_rejects_unknown_keys():
    with pytest.raises(ConfigError):
        apply_overrides(SandingCellConfig(), ["level1.radius=3"])


def test_vision_modes_are_the_pose_sources():
    """vision.mode accepts exactly the cell's pose sources (hrc_drake/cells/sanding/pose_sources.py)."""
    from hrc_drake.cells.sanding.config import VISION_MODES
    from hrc_drake.cells.sanding.pose_sources import POSE_SOURCES

    assert VISION_MODES == tuple(POSE_SOURCES) == ("ground_truth", "cameras")


def test_block_configs_name_their_keys():
    """The guidance sensor's and the arm's configs (beside their blocks) report the dotted key."""
    import pytest

    from hrc_drake.cells.sanding.config import SandingCellConfig
    from hrc_drake.config import ConfigError

    cfg = SandingCellConfig()
    cfg.validate()
    cfg.guidance_sensor.noise_std = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]
    with pytest.raises(ConfigError, match=r"^guidance_sensor\.noise_std: must be >= 0"):
        cfg.validate()
    cfg = SandingCellConfig()
    cfg.robot.kd = [1.0] * 5
    with pytest.raises(ConfigError, match=r"^robot\.kd: must be 6 numbers"):
        cfg.validate()


def test_level_switching_defaults_to_sign_and_reaches_the_levels():
    """level1-3.switching (001_920554ab7f6b80e6.txt §7.4) default to the paper's sign (pos on
    Level 1's one-side rows of 000 Eq 17: no state) and are passed to the cell's levels."""
    from pydrake.math import RollPitchYaw, RotationMatrix

    from hrc_drake.cells.sanding.cell import sanding_levels
    from hrc_drake.control.switching import SwitchingConfig

    def state_sizes(cfg):
        cfg.validate()
        levels = sanding_levels(cfg, RotationMatrix(RollPitchYaw(cfg.robot.R_WN_rpy)))
        out = []
        for _, lvl in levels:
            ctx = lvl.CreateDefaultContext()
            out.append(ctx.get_discrete_state_vector().size() if ctx.num_discrete_state_groups() else 0)
        return out

    cfg = SandingCellConfig()
    assert cfg.level1.switching == cfg.level2.switching == cfg.level3.switching == SwitchingConfig()
    assert state_sizes(cfg) == [0, 5, 15]
    cfg = apply_overrides(SandingCellConfig(), [
        "level1.switching={name: super_twisting, k1: 2.0, k2: 5.0}",
        "level2.switching={name: twisting, r1: 4.0, r2: 2.0}",
        "level3.switching={name: tanh, width: 0.05}"])
    assert cfg.level1.switching.name == "super_twisting" and cfg.level3.switching.width == 0.05
    assert state_sizes(cfg) == [2, 5 + 4, 15]        # memories: 2 rows; [s, φ_prev] of 2 rows
