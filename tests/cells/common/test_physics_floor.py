"""The physics floors of the cells (hrc_drake/cells/common/physics_floor.py): the same plant and
scene as the cell, no controller, and a replayed joint command that moves the arms as the run's
controllers did."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.common.runtime import simulate_cell
from hrc_drake.experiments.base import RunContext
from hrc_drake.experiments.registry import cells
from hrc_drake.experiments.runner import get_experiment, resolve_config

SECONDS = 0.3
FLOORED = [c for c in cells().values() if c.physics_floor is not None]


def _scene_signature(plant):
    bodies = [plant.get_body(BodyIndex(b)) for b in range(plant.num_bodies())]
    return (plant.num_model_instances(), plant.num_joints(), plant.num_actuators(), plant.num_positions(),
            plant.time_step(), sorted(f"{plant.GetModelInstanceName(b.model_instance())}/{b.name()}" for b in bodies))


def test_every_robot_cell_has_a_floor():
    assert {c.name for c in FLOORED} == {"sanding_cell", "guided_cell", "bimanual_cell"}
    for c in FLOORED:
        assert c.floor_experiment in {e.name for e in c.experiments()}


@pytest.mark.parametrize("entry", FLOORED, ids=lambda c: c.name)
def test_floor_is_the_cells_plant_without_controllers_and_replays_the_arms(entry, tmp_path: Path):
    exp = get_experiment(entry.floor_experiment)
    cfg = resolve_config(exp, list(entry.floor_overrides))
    cell = exp.build(RunContext(config=cfg, duration=SECONDS, seed=0, out_dir=tmp_path, replay=False))
    run = simulate_cell(cell, SECONDS)
    floor = entry.physics_floor(cfg, cell, run.signals)
    assert _scene_signature(floor.plant) == _scene_signature(cell.plant)
    names = [s.get_name() for s in floor.diagram.GetSystems()]
    assert not any(k in n for n in names for k in ("kinematics", "task_priority_solver", "command_integrator",
                                                    "level", "log_", "sample_")), names
    # the arms follow the replayed commands as they followed the controllers': the joint
    # positions at the end agree with the run's to the servo's tracking error (mrad)
    sim = Simulator(floor.diagram, floor.create_context())
    sim.Initialize()
    sim.AdvanceTo(SECONDS)
    pc = floor.plant.GetMyContextFromRoot(sim.get_context())
    for group, instance in _arms(cell).items():
        assert f"{group}.replayed_command" in names
        q_run = np.atleast_2d(run.signals[f"{group}/q"])[-1]
        np.testing.assert_allclose(floor.plant.GetPositions(pc, instance), q_run, atol=3e-3)
    # without the run's signals each arm gets the constant command [q0, 0] instead
    still = [s.get_name() for s in entry.physics_floor(cfg, cell).diagram.GetSystems()]
    for group in _arms(cell):
        assert f"{group}.constant_command" in still and f"{group}.replayed_command" not in still


def _arms(cell) -> dict:
    """Controller group -> the arm's model instance."""
    if "scene" in cell.systems:   # bimanual
        return {"wr": cell.systems["scene"].wr_robot, "str": cell.systems["scene"].str_robot}
    return {"robot": cell.systems["robot"]}
