"""The one registry of cells (hrc_drake/experiments/registry.py): every cell's experiments come from
it, and a cell module that fails to import is an error that names the cell."""

import sys
import types

import pytest

from hrc_drake.experiments import registry
from hrc_drake.experiments.cell_entry import CellEntry


def test_every_registered_cell_loads_with_its_experiments():
    cells = registry.cells()
    assert list(cells) == list(registry.CELL_MODULES)
    names = list(registry.experiments())
    assert names == ["dc-motor-smc", "sanding-approach", "sanding-boundary", "sanding-manual-auto", "sanding-random-push",
                     "sanding-camera-bump",
                     "guided-treatment", "guided-chattering", "bimanual-wr-boundary", "bimanual-wr-orientation",
                     "bimanual-str-boundary", "bimanual-moving-boundary", "bimanual-push", "bimanual-tilt",
                     "bimanual-teleop"]
    for exp in registry.experiments().values():
        assert exp.cell in cells
        assert exp.CHECKS, f"{exp.name} has no checks"


def test_a_broken_cell_module_is_an_error_naming_the_cell(monkeypatch):
    broken = types.ModuleType("hrc_drake_test_broken_cell")
    monkeypatch.setitem(sys.modules, "hrc_drake_test_broken_cell", None)  # import of it raises
    with pytest.raises(registry.CellImportError, match=r"cell 'broken'.*hrc_drake_test_broken_cell"):
        registry._load("broken", "hrc_drake_test_broken_cell")
    monkeypatch.setitem(sys.modules, "hrc_drake_test_no_entry", broken)
    with pytest.raises(registry.CellImportError, match=r"cell 'other'.*must define CELL"):
        registry._load("other", "hrc_drake_test_no_entry")


def test_registry_reports_the_broken_cell_instead_of_hiding_it(monkeypatch):
    monkeypatch.setitem(registry.CELL_MODULES, "ghost", "hrc_drake.cells.ghost.entry")
    registry.cells.cache_clear()
    registry.experiments.cache_clear()
    try:
        with pytest.raises(registry.CellImportError, match="cell 'ghost'"):
            registry.experiments()
    finally:
        registry.cells.cache_clear()
        registry.experiments.cache_clear()


def test_an_entry_with_the_wrong_name_is_refused(monkeypatch):
    mod = types.ModuleType("hrc_drake_test_misnamed")
    mod.CELL = CellEntry(name="a", experiments=lambda: [], diagram=lambda: None)
    monkeypatch.setitem(sys.modules, "hrc_drake_test_misnamed", mod)
    with pytest.raises(registry.CellImportError, match="name='b'"):
        registry._load("b", "hrc_drake_test_misnamed")


def test_cli_names_a_broken_cell_and_exits_3(monkeypatch, capsys):
    from hrc_drake.cli import EXIT_BROKEN_CELL, main

    monkeypatch.setitem(registry.CELL_MODULES, "ghost", "hrc_drake.cells.ghost.entry")
    registry.cells.cache_clear()
    registry.experiments.cache_clear()
    try:
        assert main(["list"]) == EXIT_BROKEN_CELL == 3
        assert "cell 'ghost'" in capsys.readouterr().err
    finally:
        registry.cells.cache_clear()
        registry.experiments.cache_clear()


def test_derived_values_follow_the_overrides():
    """Values an experiment derives from others are derived again after --set, unless set."""
    from hrc_drake.cells.guided.operator_scripts import lift_time_after_table_phase
    from hrc_drake.experiments.runner import get_experiment, resolve_config

    exp = get_experiment("guided-treatment")
    base = resolve_config(exp)
    later = resolve_config(exp, ["operator.t_attach=5"])
    assert later.plate.lift_time == lift_time_after_table_phase(later) == base.plate.lift_time + 3.0
    assert resolve_config(exp, ["operator.t_attach=5", "plate.lift_time=40"]).plate.lift_time == 40.0

    exp = get_experiment("sanding-boundary")
    base = resolve_config(exp)
    sx, sy, sz, syaw = base.workpiece.stand_xyz_yaw
    moved = resolve_config(exp, [f"workpiece.stand_xyz_yaw=[{sx + 0.1}, {sy}, {sz}, {syaw}]"])
    assert moved.robot.start_tool_position_W[0] - base.robot.start_tool_position_W[0] == pytest.approx(0.1)
    kept = resolve_config(exp, [f"workpiece.stand_xyz_yaw=[{sx + 0.1}, {sy}, {sz}, {syaw}]",
                                "robot.start_tool_position_W=[0.6, 0.0, 0.5]"])
    assert kept.robot.start_tool_position_W == [0.6, 0.0, 0.5]
