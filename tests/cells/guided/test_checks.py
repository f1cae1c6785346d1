"""The guided cell's contact checks (hrc_drake/cells/guided/checks.py) on synthetic signals: a
lost treatment reading (NaN or stale) and the SETTLE s after it are not judged against 001 Eq 24's
band; valid readings outside the band still fail it."""

from __future__ import annotations

import numpy as np

from hrc_drake.cells.guided.checks import SETTLE, contact_checks, force_band, readings_settled
from hrc_drake.cells.guided.config import GuidedCellConfig


def _signals(Fz, stale=None, T=0.02):
    n = len(Fz)
    F = np.zeros((n, 6))
    F[:, 2] = Fz
    s = {"robot/time": np.arange(n) * T, "robot/F_treat": F,
         "robot/tool_z_W": np.tile([0.0, 0.0, -1.0], (n, 1)), "plate/X_true": np.zeros((n, 6))}
    if stale is not None:
        s["robot/F_treat_stale"] = np.asarray(stale, float)
    return s


def test_a_lost_reading_and_its_settling_are_not_judged_and_a_bad_valid_reading_is():
    cfg = GuidedCellConfig()
    ref, band = cfg.level1.F_z_ref, force_band(cfg)
    Fz = np.full(500, ref)
    Fz[200:230] = np.nan                         # a NaN fault
    Fz[230:240] = ref + 3 * band                 # the recovery, within SETTLE of the fault's end
    stale = np.zeros(500)
    stale[300:320] = 1.0                         # a frozen reading
    Fz[300:320] = ref + 5 * band
    s = _signals(Fz, stale)
    ok = readings_settled(s, s["robot/time"])
    assert not ok[200:230].any() and not ok[230:240].any() and not ok[300:320].any()
    assert ok[int(230 + SETTLE / 0.02) + 1] and ok[100]
    checks = {c.name: c for c in contact_checks(s, cfg)}
    assert checks["force_within_band"].passed and checks["contact_kept"].passed
    Fz[400] = ref + 2 * band                     # a valid reading outside the band
    checks = {c.name: c for c in contact_checks(_signals(Fz, stale), cfg)}
    assert not checks["force_within_band"].passed
    assert abs(checks["force_within_band"].value - 2 * band) < 1e-9
