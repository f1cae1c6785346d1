"""Sweep of the Level 1 constraints of the sanding cell under weights and hand pushes.

000_a0458bdf489b65e5.txt §3.2 promises the operator that the tool never reaches the surface (the
approach constraint φ_d = ε_d − d − K_d1 ḋ ≤ 0, Eqs 10-12) and never leaves the allowed region
(the superellipsoid boundary φ_b = σ_b + K_b1 σ̇_b ≤ 0, Eqs 13-16), whatever the operator does by
hand. This module runs the cell (hrc_drake.cells.sanding.cell.build_sanding_cell +
hrc_drake.cells.common.runtime.simulate_cell; the workpiece pose from the plant, automatic mode off,
every controller value 000 §5.2's) under a set of short cases:

- weights: a mass of 0.175 (000 §5.3), 0.5, 1 or 2 kg is placed on the tool 0.2 s after the start,
  the tool point (the rigid tip) 4 mm above the skin, the sanding disc already on it; its weight
  m g drives the tool down onto the panel (Level 3 admittance, 000 Eq 20) against the approach
  constraint; 4 s.
- pushes: the hand (HandModel spring, hand.stiffness N/m, its saturation hand.max_force set to the
  push level F) moves its target at 0.3 m/s from where it grabbed the tool, 5 mm inside a face of
  the region (or 4 mm above the skin), to F/stiffness + 3 cm beyond the face (or the surface), so
  that once the tool is stopped the spring saturates and the sustained push is F; it holds the
  push for 2 s and lets go. F in {2, 5, 10, 20, 30} N against the top face (+z of O), a side face
  (±x of O), a front face (±y of O, the sign alternating with F) and down onto the panel.
  The start is that close to the face because both constraints slow the tool down well inside
  (on φ = 0, σ_b and d − ε_d decay with the time constants K_b1 = 1.6 s and K_d1 = 2.5 s): from
  further inside a 2 s push would end before the tool reaches the face and would test the
  approach, not the push against the face.

Per case: the minimum true distance of the tool point to the surface (m, `robot/d_true`), the
largest Euclidean distance of the tool outside the region (m, on the true workpiece pose), the
largest σ_b (000 Eq 13, true workpiece pose) and the
largest hand force (N).

    .venv/bin/python -m hrc_drake.cells.sanding.constraint_sweep --activation paper --out runs/sweep
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hrc_drake.cells.sanding.config import SandingCellConfig

#: Push levels (N) and placed masses (kg) of the sweep.
PUSH_FORCES: tuple[float, ...] = (2.0, 5.0, 10.0, 20.0, 30.0)
WEIGHTS: tuple[float, ...] = (0.175, 0.5, 1.0, 2.0)
#: Speed of the hand target during a push (m/s): faster than a person sanding (tenths of m/s).
HAND_SPEED = 0.3
#: Where a push starts: this far inside the face (m), or this high above the skin (m).
FACE_GAP = 0.005
DOWN_START_HEIGHT = 0.004
WEIGHT_START_HEIGHT = 0.004
#: The hand target goes F/stiffness + PUSH_EXTRA beyond the face (m): the spring saturates.
PUSH_EXTRA = 0.03
#: Timing (s): the hand grabs the tool / the weight is placed at T_START; a push is held
#: PUSH_HOLD after the target stops; RELEASE_TAIL after letting go; weight cases last WEIGHT_DURATION.
T_START = 0.2
PUSH_HOLD = 2.0
RELEASE_TAIL = 0.2
WEIGHT_DURATION = 4.0
#: Skin point of O (m) above which the weight and down cases start.
DOWN_XY_O = (-0.15, -0.05)

#: Directions in O of the faces: unit axis index and sign (+z top, ±x side, ±y front, -z down).
FACES: dict[str, tuple[int, float]] = {"top": (2, 1.0), "+x": (0, 1.0), "-x": (0, -1.0),
                                       "+y": (1, 1.0), "-y": (1, -1.0), "down": (2, -1.0)}


@dataclass(frozen=True)
class Case:
    """One case: kind "weight" (level = mass, kg) or "push" (level = force, N; face in FACES)."""

    name: str
    kind: str
    level: float
    face: str = ""


def cases() -> list[Case]:
    """The sweep's cases: 4 weights and 5 push levels x (top, side, front, down) = 24."""
    out = [Case(f"weight_{m:g}kg", "weight", m, "down") for m in WEIGHTS]
    for i, f in enumerate(PUSH_FORCES):
        side = "+x" if i % 2 == 0 else "-x"
        front = "-y" if i % 2 == 0 else "+y"
        for face in ("top", side, front, "down"):
            out.append(Case(f"push_{f:g}N_{face}", "push", f, face))
    return out


def base_config(activation: str | None = None) -> SandingCellConfig:
    """diagrams/sanding_cell.yaml with the workpiece pose from the plant and automatic mode off;
    level1.activation as in the YAML unless `activation` is given."""
    from hrc_drake.config import load_config
    from hrc_drake.paths import diagram_config

    cfg = load_config(SandingCellConfig, diagram_config("sanding_cell"))
    cfg.vision.mode = "ground_truth"
    cfg.automatic.enabled = False
    if activation is not None:
        cfg.level1.activation = activation
    return cfg


def _start_and_push(cfg: SandingCellConfig, case: Case) -> tuple[np.ndarray, np.ndarray, float]:
    """(tool start in W, unit push direction in W, distance from the start to where the tool
    must stop: the face or ε_d above the skin) for a case."""
    from hrc_drake.control.superellipsoid import superellipsoid_ray_distance
    from hrc_drake.cells.sanding.experiments import workpiece_pose
    from hrc_drake.workpieces.door_panel import door_panel

    mesh = door_panel()
    X_WO = workpiece_pose(cfg)
    R_WO = X_WO.rotation().matrix()
    l1 = cfg.level1
    c = np.asarray(l1.center, float)
    semi = np.array([l1.W, l1.H, l1.M], float)
    axis, sign = FACES[case.face]
    if case.face == "down":
        x, y = DOWN_XY_O
        n = mesh.skin_normal(x, y)
        h = WEIGHT_START_HEIGHT if case.kind == "weight" else DOWN_START_HEIGHT
        p_O = mesh.skin_point(x, y) + h * n
        return X_WO.multiply(p_O), -(R_WO @ n), h - l1.eps_d
    p_O = c.copy()
    p_O[axis] = c[axis] + sign * (semi[axis] - FACE_GAP)
    if axis != 2:   # side and front faces: 0.10 m above the skin there
        p_O[2] = mesh.skin_point(p_O[0], p_O[1])[2] + 0.10
    e = np.zeros(3)
    e[axis] = sign
    gap = superellipsoid_ray_distance(p_O, e, c, l1.W, l1.H, l1.M, l1.m)   # to the face σ_b = 0
    return X_WO.multiply(p_O), R_WO @ e, gap


def case_setup(case: Case, cfg: SandingCellConfig) -> tuple[SandingCellConfig, Any, float]:
    """(configuration, OperatorScript, duration s) of a case on top of `cfg`."""
    from hrc_drake.systems.operator.hand_model import HandSegment, HandWaypoint, OperatorScript, PlacedWeight

    cfg = copy.deepcopy(cfg)
    start_W, dir_W, gap = _start_and_push(cfg, case)
    cfg.robot.start_tool_position_W = [float(v) for v in start_W]
    if case.kind == "weight":
        return cfg, OperatorScript(weights=[PlacedWeight(t_on=T_START, t_off=-1.0, mass=case.level)]), \
            WEIGHT_DURATION
    cfg.hand.max_force = float(case.level)
    travel = gap + case.level / cfg.hand.stiffness + PUSH_EXTRA
    t_stop = T_START + travel / HAND_SPEED
    t_detach = t_stop + PUSH_HOLD
    seg = HandSegment(t_attach=T_START, t_detach=t_detach, interpolation="linear",
                      waypoints=[HandWaypoint(t=t_stop, p=[float(v) for v in travel * dir_W])])
    return cfg, OperatorScript(segments=[seg]), t_detach + cfg.hand.release_time + RELEASE_TAIL


def outside_region(signals: dict[str, np.ndarray], cfg: SandingCellConfig) -> tuple[np.ndarray, np.ndarray]:
    """(distance outside the region (m, 0 inside), σ_b) of the tool on the true workpiece pose
    (hrc_drake/cells/sanding/checks.py: Euclidean distance to the superellipsoid)."""
    from hrc_drake.cells.sanding import checks as sanding_checks

    return sanding_checks.outside_region(signals, cfg), sanding_checks.sigma_true(signals, cfg)[0]


def run_case(case: Case, activation: str | None = None) -> dict[str, Any]:
    """Builds and runs one case; returns its row (SI units)."""
    from hrc_drake.cells.common.runtime import simulate_cell
    from hrc_drake.cells.sanding.cell import build_sanding_cell

    wall0 = time.perf_counter()
    cfg, script, duration = case_setup(case, base_config(activation))
    s = simulate_cell(build_sanding_cell(cfg, operator_script=script), duration, release=True).signals
    out, sigma = outside_region(s, cfg)
    F = np.linalg.norm(s["operator/F_hand_W"][:, :3], axis=1) if "operator/F_hand_W" in s else np.zeros(1)
    finite = all(bool(np.all(np.isfinite(v))) for v in s.values())
    return {**asdict(case), "activation": cfg.level1.activation, "duration_s": duration,
            "d_true_min_m": float(np.min(s["robot/d_true"])),
            "outside_max_m": float(np.max(out)),
            "sigma_b_max": float(np.max(sigma)),
            "F_hand_max_N": float(np.max(F)),
            "finite": finite,
            "wall_s": time.perf_counter() - wall0}


def _run_one(args: tuple[Case, str | None]) -> dict[str, Any]:
    return run_case(*args)


def run_all(activation: str | None = None, workers: int = 2,
            selection: list[Case] | None = None) -> list[dict[str, Any]]:
    """Runs every case (in `workers` spawned processes when > 1); rows in case order."""
    todo = list(selection if selection is not None else cases())
    if workers <= 1:
        return [run_case(c, activation) for c in todo]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as ex:
        return list(ex.map(_run_one, [(c, activation) for c in todo]))


def _level(row: dict[str, Any]) -> str:
    return f"weight {row['level']:g} kg" if row["kind"] == "weight" else f"push {row['level']:g} N"


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """One row per case, then the worst case per weight / push level."""
    head = ("| case | min d_true (mm) | max outside (mm) | max σ_b | max hand force (N) |\n"
            "|---|---|---|---|---|\n")

    def line(name: str, r: dict[str, Any]) -> str:
        return (f"| {name} | {1e3 * r['d_true_min_m']:.2f} | {1e3 * r['outside_max_m']:.2f} | "
                f"{r['sigma_b_max']:.4f} | {r['F_hand_max_N']:.1f} |\n")

    text = "activation: " + ", ".join(sorted({r["activation"] for r in rows})) + "\n\n" + head
    text += "".join(line(r["name"], r) for r in rows)
    text += ("\nWorst case per level (min d_true and max outside over the level's cases):\n\n"
             "| level | min d_true (mm) | max outside (mm) | max σ_b | max hand force (N) |\n"
             "|---|---|---|---|---|\n")
    levels: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        levels.setdefault(_level(r), []).append(r)
    for name, rs in levels.items():
        worst = {"d_true_min_m": min(r["d_true_min_m"] for r in rs),
                 "outside_max_m": max(r["outside_max_m"] for r in rs),
                 "sigma_b_max": max(r["sigma_b_max"] for r in rs),
                 "F_hand_max_N": max(r["F_hand_max_N"] for r in rs)}
        text += line(name, worst)
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hrc_drake.cells.sanding.constraint_sweep",
                                 description="Level 1 constraints under weights and hand pushes")
    ap.add_argument("--activation", default=None,
                    help="level1.activation (paper | predictive); default: as in the YAML")
    ap.add_argument("--out", type=Path, default=Path("runs/constraint_sweep"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", default="", help="run the cases whose name contains this text")
    a = ap.parse_args(argv)
    sel = [c for c in cases() if a.only in c.name]
    wall0 = time.perf_counter()
    rows = run_all(a.activation, workers=a.workers, selection=sel)
    text = markdown_table(rows)
    print(text)
    print(f"{len(rows)} cases in {time.perf_counter() - wall0:.1f} s wall")
    a.out.mkdir(parents=True, exist_ok=True)
    mode = rows[0]["activation"] if rows else "none"
    (a.out / f"sweep_{mode}.md").write_text(text)
    (a.out / f"sweep_{mode}.json").write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
