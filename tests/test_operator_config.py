"""The scripted operator as configuration (`operator` of diagrams/sanding_cell.yaml,
hrc_drake/systems/operator/hand_model.py OperatorConfig): settable with --set, shown by show-config, read by
the experiments' operator scripts (000_a0458bdf489b65e5.txt §5.3)."""

import numpy as np
import pytest

from hrc_drake.cli import main
from hrc_drake.config import apply_overrides
from hrc_drake.cells.sanding.experiments import SandingApproach, SandingBoundary, SandingManualAuto


def test_yaml_defaults_are_the_papers_weight():
    cfg = SandingApproach().default_config()
    op = cfg.operator
    assert (op.weight_mass, op.weight_time, op.push_scale, op.speed_scale) == (0.175, 2.3, 1.0, 1.0)
    (w,) = SandingApproach().operator_script(cfg).weights
    assert (w.mass, w.t_on) == (0.175, 2.3)


def test_set_operator_weight_changes_the_script():
    exp = SandingApproach()
    cfg = apply_overrides(exp.default_config(), ["operator.weight_mass=1", "operator.weight_time=4.5"])
    cfg.validate()
    (w,) = exp.operator_script(cfg).weights
    assert (w.mass, w.t_on) == (1.0, 4.5)
    cfg = apply_overrides(exp.default_config(), ["operator.weight_mass=0"])
    assert exp.operator_script(cfg).weights == []


def _abs_targets(script):
    return [np.asarray(w.p) for s in script.segments for w in s.waypoints if w.absolute]


@pytest.mark.parametrize("exp", [SandingBoundary(), SandingManualAuto(short=True)], ids=lambda e: e.name)
def test_speed_and_push_scales_change_the_hand_script(exp):
    base = exp.default_config()
    s0 = exp.operator_script(base)
    fast = exp.operator_script(apply_overrides(exp.default_config(), ["operator.speed_scale=2"]))
    for a, b in zip(s0.segments, fast.segments):
        assert (a.t_attach, a.t_detach) == (b.t_attach, b.t_detach)
        for wa, wb in zip(a.waypoints, b.waypoints):
            assert wb.t - b.t_attach == pytest.approx((wa.t - a.t_attach) / 2.0)
    hard = exp.operator_script(apply_overrides(exp.default_config(), ["operator.push_scale=2"]))
    moved = [float(np.linalg.norm(p - q)) for p, q in zip(_abs_targets(s0), _abs_targets(hard))]
    assert max(moved) > 0.01     # the push targets go further beyond the stops


def test_show_config_lists_the_operator(capsys):
    assert main(["show-config", "sanding-boundary", "--set", "operator.push_scale=1.5"]) == 0
    out = capsys.readouterr().out
    assert "operator:" in out and "push_scale: 1.5" in out and "weight_mass: 0.175" in out


@pytest.mark.parametrize("setting, needle", [
    ("operator.weight_mass=-1", "operator.weight_mass: must be >= 0"),
    ("operator.weight_time=-0.5", "operator.weight_time: must be >= 0"),
    ("operator.push_scale=-2", "operator.push_scale: must be >= 0"),
    ("operator.speed_scale=0", "operator.speed_scale: must be > 0"),
    ("operator.speed_scale=fast", "speed_scale"),
    ("operator.weight=1", "operator.weight: unknown key"),
])
def test_bad_operator_value_exits_2_naming_the_key(setting, needle, tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["run", "sanding-approach", "--set", setting, "--out", str(out), "--no-figures",
                 "--no-replay"]) == 2
    assert needle in capsys.readouterr().err
    assert not (out / "signals.npz").exists()
