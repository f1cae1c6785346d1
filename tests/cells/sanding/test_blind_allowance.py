"""The sanding boundary checks with every camera lost (hrc_drake/cells/sanding/checks.py
judged_outside): a tool held still while the door moves away from it unseen passes; one that
drifts outward while blind, or stays outside after the cameras return instead of coming back at
Level 1's rate, fails; a run without the fault keeps the plain 1 mm limit. Synthetic signals on
the random-push experiment's configuration (campaign seeds 40 and 65 of sweeps/sanding-random-push.yaml:
the door moved 2-5 cm during 1 s without cameras)."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.cells.sanding.checks import OUTSIDE_MAX, free_guidance_checks, judged_outside, outside_region
from hrc_drake.config import apply_overrides
from hrc_drake.experiments.registry import experiments

BLIND = (1.0, 2.0)           # s, every camera lost
DOOR_SPEED = 0.02            # m/s, the door moving in -x of its frame from 0.5 s to 3.5 s
T_END, DT = 6.0, 0.01


def _cfg(blind: bool):
    exp = experiments()["sanding-random-push"]
    sets = [f"faults.cameras=[{{camera: all, t_start: {BLIND[0]}, t_end: {BLIND[1]}}}]"] if blind else []
    cfg = apply_overrides(exp.default_config(), sets)
    cfg.validate()
    return cfg


def _signals(cfg, tool_x_of_t):
    """A door (frame O = W at the start) translating in -x; the tool at the region's +x face, 2 mm
    inside, moved along x by tool_x_of_t(t) (m, world)."""
    l1 = cfg.level1
    t = np.arange(0.0, T_END + 1e-9, DT)
    door_x = -DOOR_SPEED * np.clip(t - 0.5, 0.0, 3.0)
    X = np.zeros((len(t), 6))
    X[:, 0] = door_x
    tool = np.tile(np.asarray(l1.center, float) + np.array([l1.W - 0.002, 0.0, 0.0]), (len(t), 1))
    tool[:, 0] += np.array([tool_x_of_t(ti) for ti in t])
    return {"robot/time": t, "robot/tool_p_W": tool, "workpiece/time": t, "workpiece/X_true": X,
            "robot/boundary_sigma": np.full(len(t), -0.1), "robot/d": np.full(len(t), 0.1),
            "robot/d_true": np.full(len(t), 0.1)}


def _checks(cfg, signals):
    return {c.name: c for c in free_guidance_checks(signals, cfg)}


def _follow_after(t_back: float, tau: float):
    """The tool held until t_back, then following the door back inside with time constant tau."""
    def x(t):
        door = -DOOR_SPEED * np.clip(t - 0.5, 0.0, 3.0)
        held = -DOOR_SPEED * np.clip(BLIND[0] - 0.5, 0.0, 3.0)
        if t < BLIND[0]:
            return door
        if t < t_back:
            return held
        return door + (held - door_at(t_back)) * np.exp(-(t - t_back) / tau)
    door_at = lambda t: -DOOR_SPEED * np.clip(t - 0.5, 0.0, 3.0)    # noqa: E731
    return x


def test_a_held_blind_tool_passes_only_with_the_allowance():
    x = _follow_after(BLIND[1] + 0.05, 0.2)           # held while blind, then back quickly
    plain = _checks(_cfg(False), _signals(_cfg(False), x))
    assert not plain["free_outside_region"].passed and plain["free_outside_region"].value > 0.01
    cfg = _cfg(True)
    sig = _signals(cfg, x)
    t = sig["robot/time"]
    true = outside_region(sig, cfg)
    judged = judged_outside(sig, cfg)
    blind = (t >= BLIND[0]) & (t < BLIND[1])
    assert true[blind].max() > 0.01          # the door went 2 cm away from the held tool unseen ...
    assert np.all(judged[blind] == 0.0)      # ... which stayed inside the region it last saw
    assert np.array_equal(judged[t < BLIND[0]], true[t < BLIND[0]])
    checks = _checks(cfg, sig)
    assert checks["free_outside_region"].passed, checks["free_outside_region"]
    assert checks["free_sigma_max"].passed, checks["free_sigma_max"]


def test_a_tool_drifting_outward_while_blind_fails():
    held = _follow_after(BLIND[1] + 0.05, 0.2)
    drift = lambda t: held(t) + 0.01 * np.clip(t - BLIND[0], 0.0, BLIND[1] - BLIND[0])   # noqa: E731 (1 cm/s out)
    checks = _checks(_cfg(True), _signals(_cfg(True), drift))
    assert not checks["free_outside_region"].passed
    assert checks["free_outside_region"].value > OUTSIDE_MAX + 0.005


def test_a_tool_that_does_not_come_back_after_the_cameras_return_fails():
    cfg = _cfg(True)
    stays = lambda t: -DOOR_SPEED * np.clip(min(t, BLIND[0]) - 0.5, 0.0, 3.0)   # noqa: E731 (held to the end)
    checks = _checks(cfg, _signals(cfg, stays))
    assert not checks["free_outside_region"].passed
    assert not checks["free_sigma_max"].passed
    slow = _follow_after(BLIND[1] + 1.0, 4.0 * cfg.level1.K_b1)    # back, but 4x slower than Level 1
    assert not _checks(cfg, _signals(cfg, slow))["free_outside_region"].passed
