"""The guided cell's configuration (001 §7.2 values by the paper's symbols): defaults, and bad
values name their dotted key."""

import math

import pytest

from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.config import ConfigError, apply_overrides


def test_defaults_are_the_papers_values():
    cfg = GuidedCellConfig()
    cfg.validate()
    assert (cfg.T_s, cfg.level1.F_z_ref, cfg.level1.u1_plus) == (0.02, -10.0, 0.06)
    assert cfg.level1.W1_bar == [0.75, 12.0, 12.0] and cfg.level1.K_1 == [0.15] * 3
    assert (cfg.level2.F_l0, cfg.level2.u2_plus, cfg.level2.K_2) == (3.0, 0.2, 0.075)
    assert (cfg.level3.K_3v, cfg.level3.u3_plus, cfg.level4.K_4v, cfg.level4.K_4p) == (0.01, 1.1, 4.5, 0.75)
    assert cfg.q0()[3] == pytest.approx(math.radians(95.24))
    assert cfg.guide_sensor.cutoff_hz == 73.0 and not cfg.guide_sensor.compensate_weight
    assert cfg.level1.switching.name == "sign"


@pytest.mark.parametrize("override, key", [
    ("level2.F_l0=-1", "level2.F_l0"),
    ("level1.u1_plus=0", "level1.u1_plus"),
    ("level4.q0_deg=[1, 2, 3]", "level4.q0_deg"),
    ("level1.switching.name=bang_bang", "level1.switching.name"),
    ("level3.switching.name=super_twisting", "level3.switching.k1"),
    ("guide_sensor.cutoff_hz=-5", "guide_sensor.cutoff_hz"),
    ("contact.head_stiffness=-1", "contact.head_stiffness"),
    ("plate.held_kp=[1500, 1500, 0, 20, 20, 20]", "plate.held_kp"),
    ("plate.held_q=[0, 0, 0.06]", "plate.held_q"),
    ("operator.speed_scale=0", "operator.speed_scale"),
    ("operator.table_strokes=[[0.1, 0.0, 0.0]]", r"operator.table_strokes\[0\]"),
    ("path.radius=0", "path.radius"),
    ("path.bump_height=0.05", "path.bump_height"),
    ("level1.phi_scale=[1, 0, 1]", "level1.phi_scale"),
    ("faults.treatment_sensor.kind=stuck", "faults.treatment_sensor.kind"),
])
def test_bad_values_name_their_key(override, key):
    cfg = apply_overrides(GuidedCellConfig(), [override])
    with pytest.raises(ConfigError, match=rf"^{key}:"):
        cfg.validate()


def test_the_yaml_is_the_dataclass_defaults():
    """diagrams/guided_cell.yaml (the cell's configuration) holds exactly the §7.2 defaults."""
    from hrc_drake.config import config_to_dict, load_config
    from hrc_drake.paths import diagram_config

    cfg = load_config(GuidedCellConfig, diagram_config("guided_cell"))
    cfg.validate()
    assert config_to_dict(cfg) == config_to_dict(GuidedCellConfig())
