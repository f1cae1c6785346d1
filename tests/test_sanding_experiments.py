"""The three sanding experiments of 000 §5.3, run and checked (checks from sanding_checks.py).

- sanding-approach: the full 25 s run.
- sanding-boundary: the full 90 s run, the operator pushing the faces with 5-20 N at up to
  0.2 m/s; with the default level1.activation (predictive, docs/constraints.md) σ_b stays below
  the fixed band T_s u1+ and the tool never leaves the region.
- sanding-manual-auto: the documented shortened run (SandingManualAuto(short=True), 105 s); the
  full 210 s run is `hrc-drake run sanding-manual-auto`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hrc_drake.experiments.base import RunContext
from hrc_drake.cells.sanding.experiments import SandingApproach, SandingBoundary, SandingManualAuto

pytestmark = pytest.mark.slow


def _run(exp, tmp_path: Path):
    cfg = exp.default_config()
    cfg.validate()
    res = exp.run(RunContext(config=cfg, duration=exp.default_duration, seed=0, out_dir=tmp_path,
                             replay=False))
    for k, v in res.signals.items():
        assert np.all(np.isfinite(v)), k
    return cfg, res, {c.name: c for c in exp.checks(res.signals, cfg)}


def test_sanding_approach(tmp_path):
    cfg, res, checks = _run(SandingApproach(), tmp_path)
    failed = [f"{c.name}={c.value:.4g} ({c.limit})" for c in checks.values() if not c.passed]
    assert not failed, failed
    assert len(checks) == 7
    s = res.signals
    t = s["robot/time"]
    # The weight is placed at 2.3 s: automatic (hold) before, manual after.
    assert np.all(s["robot/mode"][t < 2.25] == 0.0) and np.all(s["robot/mode"][t > 2.5] == 1.0)
    # The tool starts ~0.25 m above the panel and ends at rest between eps_d and eps_d + band.
    assert s["robot/d"][0] == pytest.approx(0.25, abs=1e-3)
    assert cfg.level1.eps_d <= s["robot/d"][-1] <= cfg.level1.eps_d + cfg.T_s * cfg.level1.u1_plus
    # At rest the rigid tip keeps its margin and the sanding disc is pressed on the door.
    assert np.all(s["robot/d_true"] > 0.0) and not np.any(s["robot/rigid_contact"] > 0.5)
    assert np.all(s["robot/pad_contact_force"][t > t[-1] - 1.0] > 0.05)


def test_sanding_boundary(tmp_path):
    exp = SandingBoundary()
    cfg, res, checks = _run(exp, tmp_path)
    assert cfg.level1.activation == "predictive"
    failed = [f"{c.name}={c.value:.4g} ({c.limit})" for c in checks.values() if not c.passed]
    assert not failed, failed
    m = res.metrics
    assert m["boundary_sigma_max"] <= cfg.T_s * cfg.level1.u1_plus
    assert m["outside_region_max_m"] == 0.0
    assert checks["boundary_active_intervals"].value >= 6         # 000 Fig. 10: six intervals
    # The operator pushed: the hand force reached the scripted 5-20 N while the boundary held.
    F = np.linalg.norm(res.signals["operator/F_hand_W"][:, :3], axis=1)
    assert np.max(F) >= 18.0
    assert not any(n.startswith("differs from 000 Fig. 10") for n in res.notes), res.notes


def test_sanding_manual_auto_short(tmp_path):
    cfg, res, checks = _run(SandingManualAuto(short=True), tmp_path)
    failed = [f"{c.name}={c.value:.4g} ({c.limit})" for c in checks.values() if not c.passed]
    assert not failed, failed
    s = res.signals
    t = s["robot/time"]
    manual = s["robot/mode"] > 0.5
    assert manual[(t > 40) & (t < 55)].mean() > 0.95      # the operator's guidance is manual
    assert not manual[(t > 60) & (t < 97)].any()          # automatic again, through the relocation
