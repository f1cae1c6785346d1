"""The guided-treatment cell (001_920554ab7f6b80e6.txt §4, §6, §7) built from the cell kit: its
diagram builds with every controller input connected, and a short run makes contact and presses
(F_t,z < 0, the push of hrc_drake/levels/treatment_force.py) with every signal finite (Level 1's
lateral-force row is off by default, level1.F_xy_max = 0, and then not logged)."""

import numpy as np
import pytest

from hrc_drake.cells.common.runtime import simulate_cell
from hrc_drake.cells.guided.cell import build_guided_cell
from hrc_drake.cells.guided.config import GuidedCellConfig
from hrc_drake.config import apply_overrides


def test_guided_cell_builds_with_the_controller_inputs_connected():
    cell = build_guided_cell(GuidedCellConfig())
    ctx = cell.create_context()
    unconnected = [(s.get_name(), s.get_input_port(i).get_name())
                   for s in cell.diagram.GetSystems() if s.get_name().startswith("robot.")
                   for i in range(s.num_input_ports())
                   if not s.get_input_port(i).HasValue(s.GetMyContextFromRoot(ctx))]
    assert unconnected == [("robot.command_integrator", "hold")]


@pytest.mark.parametrize("force, activates", [("guide", True), ("guide_minus_treatment", False)])
def test_treatment_friction_reaches_level2_only_through_the_guide_sensor(force, activates):
    """Nobody guides: with the paper's guide sensor (above the handle) the friction of the
    treatment contact reaches Level 2 and activates it (F_l > F_l,0 = 3 N); with the handle's own
    wrench (guide minus treatment) Level 2 stays inactive."""
    cfg = apply_overrides(GuidedCellConfig(), [f"level2.force={force}"])
    s = simulate_cell(build_guided_cell(cfg), 2.0).signals
    assert all(np.all(np.isfinite(v)) for v in s.values())
    assert cfg.level1.F_xy_max == 0.0 and "robot/active1_xy" not in s     # no lateral-force row
    t = s["robot/time"]
    assert np.all(s["robot/F_treat"][t >= 0.5, 2] < 0.0), "contact lost"   # pressing: F_t,z < 0
    assert s["robot/hold"].max() == 0.0 and s["robot/qdd_level4"].shape == (len(t), 7)
    late = t >= 1.0
    F_l = np.hypot(s["robot/F_level2"][late, 0], s["robot/F_level2"][late, 1])
    assert (s["robot/active2"][late].max() == 1.0) == activates, F_l.max()
    assert (F_l.max() > 3.0) == activates
