"""The guided-treatment cell (001_920554ab7f6b80e6.txt §4, §6, §7) built from the cell kit: its
diagram builds with every controller input connected, and a short run makes contact and presses
(F_t,z < 0, the push of hrc_drake/levels/treatment_force.py) with every signal finite."""

import numpy as np

from hrc_drake.cells.common.runtime import simulate_cell
from hrc_drake.cells.guided.cell import build_guided_cell
from hrc_drake.cells.guided.config import GuidedCellConfig


def test_guided_cell_builds_and_presses_the_plate():
    cell = build_guided_cell(GuidedCellConfig())
    ctx = cell.create_context()
    unconnected = [(s.get_name(), s.get_input_port(i).get_name())
                   for s in cell.diagram.GetSystems() if s.get_name().startswith("robot.")
                   for i in range(s.num_input_ports())
                   if not s.get_input_port(i).HasValue(s.GetMyContextFromRoot(ctx))]
    assert unconnected == [("robot.command_integrator", "hold")]
    s = simulate_cell(cell, 1.5).signals
    assert all(np.all(np.isfinite(v)) for v in s.values())
    t, F = s["robot/time"], s["robot/F_treat"]
    pressing = F[t >= 0.5, 2]
    assert np.all(pressing < 0.0), "contact lost"
    assert s["robot/hold"].max() == 0.0
    assert s["robot/qdd_level4"].shape == (len(t), 7)
