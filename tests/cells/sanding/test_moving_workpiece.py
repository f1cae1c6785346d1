"""Level 1 against a door that moves while the tool is held on a constraint (level1.moving_workpiece,
hrc_drake/systems/signals/pose_velocity.py; 000 Eqs 11 and 14 assume the workpiece still).

Two pushes of sanding-random-push, pose from the plant (the rates alone are under test; the
camera network's lag is the campaigns'): (a) the operator holds the tool against a face with 20 N
and a 0.74 kg weight while the door is relocated away from it (4.5 cm, 0.03 rad in 2.5 s); (b) the
operator presses the tool down onto the door with 20 N while the door rises 3 cm in 1.5 s (2 cm/s,
25 times ε_d / K_d1). Limits fixed before the runs, 000 §3.2 and the cell's checks: the rigid tip's
true distance > 0, at most 1 mm outside the region, σ_b ≤ T_s u1⁺. With 000's still-workpiece rates
the same pushes break them (asserted, so the scenarios are known to test something)."""

import json

import pytest

from hrc_drake.cli import main

COMMON = ["--no-figures", "--set", "vision.mode=ground_truth"]
RECEDING = ["--duration", "5", "--set", "scenario.anchor_O=[-0.25,-0.15]", "--set", "scenario.anchor_height=0.16",
            "--set", "scenario.push_azimuth_deg=-170", "--set", "scenario.push_elevation_deg=-63",
            "--set", "scenario.face_gap=0.037", "--set", "scenario.hand_speed=0.11", "--set", "scenario.push_time=0.77",
            "--set", "scenario.push_hold=1.9", "--set", "scenario.push_force=20",
            "--set", "operator.weight_mass=0.74", "--set", "operator.weight_time=1.6",
            "--set", "scenario.relocation=[0.016,-0.022,-0.036,0.029]", "--set", "scenario.relocation_start=2.2",
            "--set", "scenario.relocation_duration=2.5"]
RISING = ["--duration", "3.5", "--set", "scenario.anchor_O=[-0.15,-0.10]", "--set", "scenario.anchor_height=0.05",
          "--set", "scenario.push_elevation_deg=-90", "--set", "scenario.face_gap=0.02",
          "--set", "scenario.hand_speed=0.2", "--set", "scenario.push_time=0.3", "--set", "scenario.push_hold=2.5",
          "--set", "scenario.push_force=20", "--set", "scenario.relocation=[0.0,0.0,0.03,0.0]",
          "--set", "scenario.relocation_start=1.0", "--set", "scenario.relocation_duration=1.5"]


def _checks(tmp_path, name, args, moving):
    out = tmp_path / name
    main(["run", "sanding-random-push", *COMMON, *args, "--set", f"level1.moving_workpiece={moving}",
          "--out", str(out)])
    summary = json.loads((out / "summary.json").read_text())
    return {c["name"]: c for c in summary["checks"]}


@pytest.mark.parametrize("name, args, broken_without", [
    ("receding", RECEDING, ("free_outside_region", "free_sigma_max")),
    ("rising", RISING, ("free_distance_positive",)),
])
def test_constraints_hold_on_a_moving_door(tmp_path, name, args, broken_without):
    checks = _checks(tmp_path, name + "_moving", args, "true")
    for key in ("free_distance_positive", "free_outside_region", "free_sigma_max"):
        assert checks[key]["passed"], (key, checks[key]["value"])
    still = _checks(tmp_path, name + "_still", args, "false")
    for key in broken_without:
        assert not still[key]["passed"], (key, still[key]["value"])
