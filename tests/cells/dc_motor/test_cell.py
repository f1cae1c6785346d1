"""The DC-motor cell of 001 §5 (hrc_drake/cells/dc_motor/cell.py): runs and logs consistent rows."""

import numpy as np
from pydrake.systems.analysis import Simulator

from hrc_drake.cells.dc_motor.cell import build_dc_motor_cell
from hrc_drake.cells.dc_motor.config import DcMotorConfig


def test_cell_runs_and_logs_consistent_rows():
    cell = build_dc_motor_cell(DcMotorConfig())
    sim = Simulator(cell.diagram)
    sim.Initialize()
    sim.AdvanceTo(0.5)
    s = {}
    for r in cell.recorders:
        s.update(r.collect(sim.get_context()))
    t = s["conventional/time"]
    assert np.allclose(np.diff(t), 1e-3)
    # Row k: the error is computed from ω measured at t_k (held samples shifted by SignalRecorder).
    assert np.allclose(s["conventional/error"], s["conventional/omega_ref"] - s["conventional/omega"], atol=1e-12)
    assert s["one_side/u"][0] == 30.0  # e(0) = 0.05 > e_max: pushes immediately
