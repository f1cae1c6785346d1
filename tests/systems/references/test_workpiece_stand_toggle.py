"""WorkpieceStandTrajectory.toggle (an interactive run's relocation button): away from the initial
pose, then back; ignored while a move is under way; the output follows the new move."""

import numpy as np
import pytest

from hrc_drake.systems.references.workpiece_stand import RelocationScript, WorkpieceStandTrajectory


def _q(stand: WorkpieceStandTrajectory, t: float) -> np.ndarray:
    ctx = stand.CreateDefaultContext()
    ctx.SetTime(t)
    return stand.GetOutputPort("stand_q").Eval(ctx)


def test_toggle_goes_away_and_back():
    stand = WorkpieceStandTrajectory(RelocationScript(initial=[0.0, 0.0, 0.0, 0.0]))
    away = [0.05, 0.06, 0.0, 0.15]
    assert stand.toggle(1.0, away, 2.0) == away
    assert stand.toggle(2.0, away, 2.0) is None                  # still moving: nothing changes
    assert _q(stand, 2.0) == pytest.approx(np.multiply(away, 0.5))   # minimum jerk: half way at mid-time
    assert _q(stand, 3.0) == pytest.approx(away)
    assert stand.toggle(5.0, away, 2.0) == [0.0, 0.0, 0.0, 0.0]   # away: back to the initial pose
    assert _q(stand, 7.5) == pytest.approx([0.0, 0.0, 0.0, 0.0])
    assert stand.toggle(8.0, away, 2.0) == away                   # home again: away again
