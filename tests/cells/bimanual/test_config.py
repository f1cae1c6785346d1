"""The bimanual cell's configuration (003 §6.2 values by the paper's symbols): defaults, and bad
values name their dotted key."""


import pytest

from hrc_drake.cells.bimanual.config import BimanualCellConfig
from hrc_drake.config import ConfigError, apply_overrides


def test_defaults_are_the_papers_values():
    cfg = BimanualCellConfig()
    cfg.validate()
    w, s = cfg.wr, cfg.str
    assert w.T_w == 0.005 and s.T_s == pytest.approx(1 / 75)
    assert (w.level1.K_w1, w.level1.u_w1_plus, w.level1.W, w.level1.H, w.level1.M, w.level1.m) == (1.0, 4.0, 0.06, 0.06, 0.06, 4.0)
    assert w.level2.K_w2 == [0.5, 0.5, 2.0] and w.level2.W_w2 == [1.0] * 3 and w.level2.u_w2_plus == 1.0
    assert w.level2.angle_max_deg == [15.0] * 3
    assert (w.level3.K_w3v, w.level3.K_w3p, w.level3.u_w3_plus) == (1.5, 1.0, 0.001)
    assert (w.level4.K_w4v, w.level4.K_w4p) == (0.8, 0.5)
    assert (s.level1.K_s1, s.level1.u_s1_plus, s.level1.W, s.level1.H, s.level1.m) == (0.6, 6.0, 0.07, 0.12, 4.0)
    assert s.level2.K_s2 == [1.5, 2.0, 2.0] and s.level2.W_s2_bar == [0.4, 0.6, 0.6]
    assert (s.level2.u_s2_plus, s.level2.F_z_ref) == (1.0, 20.0)
    assert (s.level3.K_s3v, s.level3.K_s3p, s.level3.u_s3_plus) == (1.8, 1.3, 0.01)
    assert s.level2.switching.name == "sign"


@pytest.mark.parametrize("override, key", [
    ("wr.level1.K_w1=-1", "wr.level1.K_w1"),
    ("wr.level1.m=1", "wr.level1.m"),
    ("wr.level1.activation=sometimes", "wr.level1.activation"),
    ("wr.level2.angle_max_deg=[15, 15]", "wr.level2.angle_max_deg"),
    ("wr.level2.K_w2=[0.5, -0.5, 2]", "wr.level2.K_w2"),
    ("wr.level3.K_w3v=0", "wr.level3.K_w3v"),
    ("wr.arm.q0=[0, 0, 0]", "wr.arm.q0"),
    ("wr.teleop.waypoints=[[1.0, 0.1]]", r"wr.teleop.waypoints\[0\]"),
    ("str.T_s=0", "str.T_s"),
    ("str.level1.W=-0.07", "str.level1.W"),
    ("str.level2.F_z_ref=-20", "str.level2.F_z_ref"),
    ("str.level2.switching.name=bang_bang", "str.level2.switching.name"),
    ("str.level3.max_ref_speed=0", "str.level3.max_ref_speed"),
    ("str.teleop.waypoints=[[2.0, 0.0, 0.0], [1.0, 0.1, 0.0]]", r"str.teleop.waypoints\[1\]"),
    ("scene.board_torque_stiffness=[150, 0, 300]", "scene.board_torque_stiffness"),
    ("faults.treatment_sensor.kind=stuck", "faults.treatment_sensor.kind"),
    ("script_time_scale=0", "script_time_scale"),
])
def test_bad_values_name_their_key(override, key):
    cfg = apply_overrides(BimanualCellConfig(), [override])
    with pytest.raises(ConfigError, match=rf"^{key}:"):
        cfg.validate()


def test_the_yaml_is_the_dataclass_defaults():
    from hrc_drake.config import config_to_dict, load_config
    from hrc_drake.paths import diagram_config

    cfg = load_config(BimanualCellConfig, diagram_config("bimanual_cell"))
    cfg.validate()
    assert config_to_dict(cfg) == config_to_dict(BimanualCellConfig())


def test_cli_bad_value_exits_2_without_simulating(tmp_path):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "hrc_drake.cli", "run", "bimanual-teleop", "--out", str(tmp_path / "x"),
                        "--set", "wr.level1.u_w1_plus=-4"], capture_output=True, text=True)
    assert r.returncode == 2 and "wr.level1.u_w1_plus" in r.stderr
    assert not (tmp_path / "x" / "signals.npz").exists()
