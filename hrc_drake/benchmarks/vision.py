"""Bench cases and measurements of the camera network and the pose estimator (000 §2.1, §5.1).

Scene (`build_scene`): the KR6 with the sanding tool at the world origin (capsule/cylinder
visuals, the arm over the panel), the door panel as a free body at the sanding cell's pose
(x = 0.75 m, skin crown 0.28 m), a stand column and the floor; the three default cameras
(hrc_drake/perception/vision_config.py) and `add_vision`. Gravity is off so that the panel stays
put or keeps a velocity that is set.

Cases (`cases`, timed per call by `hrc-drake bench`, group "vision"):
  render 3 Kinect depth images (VTK), with and without the perception proxies / decimated panel;
  cloud from 3 images (back-projection + crop + noise + merge + 1 cm voxel), stride 2 and 1;
  ICP tracking update (warm start 4 mm / 0.3° off); tracker step (ICP + acceptance);
  one whole camera frame in the diagram (render + cloud + ICP + 33 plant steps);
  global registration (FPFH + RANSAC + ICP; not in --quick).

Sanding-cell cases: one camera frame of the cell's vision pipeline (the worker's work: render
3 depth images + cloud + ICP, cell camera settings, boundary-experiment scene), and the ICP
methods "fast" (default) and "open3d" (registration_icp) on the same cell cloud.

`report(quick)` (for `hrc-drake bench`): per sanding experiment, its operator script on the
cell with vision.mode = cameras, once with the panel still and once while the stand relocates it
(the experiment's own relocation target; approach has none and uses the boundary one): pose error
vs the ground truth (mm, deg: median / p95 / max), the wall time of each camera update (render +
cloud, ICP, and what the simulation waited for the worker: median / p95 / max), and the
simulated seconds per wall second with vision on (cameras) and off (ground truth), against the
goals (≤ 1 mm, ≤ 0.5°, ≤ 33 ms per update, ≥ 1× real time).

`python -m hrc_drake.benchmarks.vision [--quick]` runs `measure`: a static, a moving and a
faulted run of the bench scene, and prints pose errors (vs the truth at the image's capture
time, and vs the current truth), conditioning, and wall times per camera frame (median / p95)
against the goals; `--sensitivity` adds `sensitivity`: the static error against extrinsic
calibration error, depth bias and noise level; `--sanding` runs `report`.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

import numpy as np
from pydrake.geometry import Box, Mesh
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from hrc_drake.benchmarks.base import BenchCase
from hrc_drake.perception.add_vision import add_vision
from hrc_drake.perception.camera_network import tracker_params
from hrc_drake.vision.depth_noise import frame_rng
from hrc_drake.perception.vision_config import CameraFaultConfig, VisionConfig
from hrc_drake.perception.workpiece_pose_estimator import DIAGNOSTIC_INDEX as _D
from hrc_drake.vision.cloud import CameraProjector, voxel_downsample
from hrc_drake.vision.global_registration import global_register, rotation_angle_deg
from hrc_drake.vision.icp import conditioning, icp, so3_exp
from hrc_drake.vision.mesh_obj import write_obj_with_normals
from hrc_drake.vision.tracker import TrackerState, tracker_step
from hrc_drake.workpieces.door_panel import door_panel

GROUP = "vision"
#: Goals of the camera-network bench: 000 §5.1 (maximum position error about 1 mm), 0.5 deg, one
#: Kinect frame (30 Hz) per update, and the vision-on experiment at least at real time.
GOALS = {"pos_mm": 1.0, "rot_deg": 0.5, "update_ms": 33.0, "realtime_factor": 1.0}
X_PANEL = RigidTransform([0.75, 0.0, 0.28])
#: KR6 joints placing the sander ~0.2 m above the panel's near half (an occluder for the cameras).
KR6_Q_OVER_PANEL = np.array([0.0, -1.2, 1.9, 0.0, 0.9, 0.0])


@dataclass
class Scene:
    diagram: object
    plant: object
    panel: object
    ports: dict
    sensors: list
    network: object
    estimator: object
    cfg: VisionConfig


_TMP = tempfile.TemporaryDirectory(prefix="hrc_vision_bench_")


def _panel_obj() -> Path:
    path = Path(_TMP.name) / "door_panel.obj"
    if not path.exists():
        m = door_panel()
        write_obj_with_normals(m.vertices, m.triangles, path)
    return path


def build_scene(cfg: VisionConfig | None = None, with_robot: bool = True, log_period: float | None = None) -> Scene:
    """The bench scene (module docstring); `log_period` adds loggers of the vision outputs."""
    cfg = cfg or VisionConfig()
    b = DiagramBuilder()
    plant, sg = AddMultibodyPlantSceneGraph(b, 0.001)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    robot = None
    if with_robot:
        from hrc_drake.benchmarks.systems import add_kr6_with_sanding_tool

        robot, _ = add_kr6_with_sanding_tool(plant)   # base welded at the world origin
    panel = plant.AddRigidBody("panel", plant.AddModelInstance("panel"),
                               SpatialInertia.SolidBoxWithMass(12.0, 1.0, 0.8, 0.05))
    plant.RegisterVisualGeometry(panel, RigidTransform(), Mesh(str(_panel_obj())), "panel", np.array([.6, .6, .7, 1]))
    w = plant.world_body()
    plant.RegisterVisualGeometry(w, RigidTransform([0.3, 0, -0.01]), Box(3, 3, 0.02), "floor", np.array([.5, .5, .5, 1]))
    plant.RegisterVisualGeometry(w, RigidTransform([0.75, 0, 0.1]), Box(0.08, 0.08, 0.16), "column",
                                 np.array([.5, .5, .5, 1]))
    plant.Finalize()
    plant.SetDefaultFloatingBaseBodyPose(panel, X_PANEL)
    if robot is not None:
        plant.SetDefaultPositions(robot, KR6_Q_OVER_PANEL)
    ports = add_vision(b, plant, sg, panel, door_panel(), cfg)
    if log_period:
        names = ["pose", "diagnostics", "valid", "stale", "age", "fitness", "X_true", "pose_error", "camera_wall_ms",
                 "num_points", "camera_ok"]
        ports = dict(ports, logs={n: LogVectorOutput(ports[n], b, log_period) for n in names})
    d = b.Build()
    net = ports["cloud"].get_system()
    sensors = [d.GetSubsystemByName(f"rgbd_{c.name}") for c in cfg.camera_list()]
    return Scene(d, plant, panel, ports, sensors, net, ports["X_WO"].get_system(), cfg)


# ----------------------------------------------------------------------------- bench cases
def _render_case(proxies: bool) -> BenchCase:
    """Three depth renders; `proxies` False also renders the full 27 000-triangle panel mesh."""
    sc = build_scene(replace(VisionConfig(), perception_proxies=proxies,
                             workpiece_render_triangles=VisionConfig().workpiece_render_triangles if proxies else 0))
    ctx = sc.diagram.CreateDefaultContext()
    pc = sc.plant.GetMyContextFromRoot(ctx)
    sctx = [s.GetMyContextFromRoot(ctx) for s in sc.sensors]
    k = [0]

    def fn():
        k[0] += 1
        sc.plant.SetFreeBodyPose(pc, sc.panel, RigidTransform([0.75 + 1e-4 * (k[0] % 7), 0.0, 0.28]))
        for s, c in zip(sc.sensors, sctx):
            s.depth_image_32F_output_port().Eval(c)

    what = "low-poly perception proxies, panel at 5000 triangles" if proxies else "full-resolution geometry"
    return BenchCase(f"render 3 Kinect depth images 512x424 (VTK; KR6 + panel; {what})",
                     fn, calls=60, group=GROUP)


def _images(sc: Scene) -> tuple[list[np.ndarray], object]:
    ctx = sc.diagram.CreateDefaultContext()
    return [np.asarray(s.depth_image_32F_output_port().Eval(s.GetMyContextFromRoot(ctx)).data).reshape(
        s.depth_image_32F_output_port().Eval(s.GetMyContextFromRoot(ctx)).height(), -1).copy()
        for s in sc.sensors], ctx


def _cloud_case(sc: Scene, images: list[np.ndarray], stride: int) -> BenchCase:
    cfg = sc.cfg
    lo, hi = cfg.work_volume()
    projs = [CameraProjector(sc.network._intr, c.X_WC_calibrated, lo, hi, stride) for c in sc.network.cameras]
    k = [0]

    def fn():
        k[0] += 1
        pts = [p.points(im, cfg.noise, frame_rng(cfg.noise.seed, i, k[0])) for i, (p, im) in enumerate(zip(projs, images))]
        return voxel_downsample(np.vstack(pts), cfg.registration.voxel)

    return BenchCase(f"cloud from 3 images (crop, noise, merge, 1 cm voxel), pixel stride {stride}", fn, calls=100,
                     group=GROUP)


def _cloud(sc: Scene, images: list[np.ndarray], frame: int = 0) -> np.ndarray:
    cfg = sc.cfg
    lo, hi = cfg.work_volume()
    projs = [CameraProjector(sc.network._intr, c.X_WC_calibrated, lo, hi, cfg.depth_camera.pixel_stride)
             for c in sc.network.cameras]
    pts = [p.points(im, cfg.noise, frame_rng(cfg.noise.seed, i, frame)) for i, (p, im) in enumerate(zip(projs, images))]
    return voxel_downsample(np.vstack(pts), cfg.registration.voxel)


def _perturbed(X: np.ndarray, trans: float, rot_deg: float, rng: np.random.Generator) -> np.ndarray:
    a, d = rng.standard_normal(3), rng.standard_normal(3)
    P = np.eye(4)
    P[:3, :3] = so3_exp(np.deg2rad(rot_deg) * a / np.linalg.norm(a))
    P[:3, 3] = trans * d / np.linalg.norm(d)
    return P @ X


def cases(quick: bool) -> list[BenchCase]:
    out = [_render_case(True), _render_case(False)]
    sc = build_scene()
    images, _ = _images(sc)
    out += [_cloud_case(sc, images, 2), _cloud_case(sc, images, 1)]
    P = _cloud(sc, images)
    model = sc.estimator.model
    params = tracker_params(sc.cfg)
    X = X_PANEL.GetAsMatrix4()
    rng = np.random.default_rng(0)
    starts = [np.linalg.inv(_perturbed(X, 0.004, 0.3, rng)) for _ in range(16)]
    k = [0]

    def icp_fn():
        k[0] += 1
        return icp(model, P, starts[k[0] % 16], params.stages, params.tolerance)

    out.append(BenchCase(f"ICP tracking update ({len(P)} points, warm start 4 mm / 0.3 deg off)", icp_fn, calls=200,
                         group=GROUP))
    from hrc_drake.vision.cloud import PointCloudFrame

    cams = np.array([c.X_WC_calibrated[:3, 3] for c in sc.network.cameras])
    s0 = TrackerState(X_WO=np.linalg.inv(starts[0]), has_estimate=True, t_estimate=0.0)

    def step_fn():
        k[0] += 1
        return tracker_step(model, params, s0, PointCloudFrame(points=P, t_capture=sc.cfg.period, frame=k[0],
                                                               camera_positions=cams), t_now=2 * sc.cfg.period)

    out.append(BenchCase("tracker step (ICP + acceptance + conditioning)", step_fn, calls=200, group=GROUP))

    sim = Simulator(sc.diagram)
    sim.Initialize()
    sim.AdvanceTo(2 * sc.cfg.period)   # acquired (global registration) before timing

    def frame_fn():
        sim.AdvanceTo(sim.get_context().get_time() + sc.cfg.period)

    out.append(BenchCase("one camera frame in the diagram (render + cloud + ICP + 33 plant steps)", frame_fn,
                         calls=60, group=GROUP))
    if not quick:
        def global_fn():
            k[0] += 1
            return global_register(model, P, cams, params.global_params, seed=k[0])

        out.append(BenchCase("global registration (FPFH + RANSAC + ICP; start-up / lost)", global_fn, calls=10,
                             group=GROUP))
    out += sanding_cases(quick)
    return out


# ----------------------------------------------------------------------------- sanding cell
def _sanding_cell(exp, sets=(), relocation=None):
    from hrc_drake.cells.sanding.cell import build_sanding_cell
    from hrc_drake.config import apply_overrides

    cfg = apply_overrides(exp.default_config(), list(sets))
    return cfg, build_sanding_cell(cfg, operator_script=exp.operator_script(cfg),
                                   relocation_script=relocation or exp.relocation_script())


def sanding_cases(quick: bool) -> list[BenchCase]:
    """One camera frame of the sanding cell's vision worker, and the two ICP methods on its cloud."""
    from hrc_drake.cells.sanding.experiments import SandingBoundary
    from hrc_drake.perception.vision_worker import FramePipeline
    from hrc_drake.vision.icp import icp_open3d

    cfg, cell = _sanding_cell(SandingBoundary(), ["vision.mode=cameras", "vision.cameras.pipeline=process"])
    vp = cell.diagram.GetSubsystemByName("vision_pipeline")
    ctx = cell.create_context()
    fp = FramePipeline(replace(vp._spec, return_points=True))
    req = vp._request(vp.GetMyContextFromRoot(ctx), vp.tracker_state(vp.GetMyContextFromRoot(ctx)), 1.0)
    period = cfg.camera_config().period
    k = [0]

    def frame_fn():   # a new frame (noise seeds) each call: the next camera instant, same poses
        k[0] += 1
        return fp.process(replace(req, frame=req.frame + k[0], t_capture=req.t_capture + k[0] * period))

    cam = cfg.camera_config()
    d = cam.depth_camera
    out = [BenchCase(f"sanding cell camera frame, worker (render 3 x {d.width}x{d.height} + cloud + ICP)", frame_fn,
                     calls=60, group=GROUP)]
    res = fp.process(req)
    P = res.cloud.points
    rng = np.random.default_rng(1)
    starts = [np.linalg.inv(_perturbed(res.state.X_WO, 0.004, 0.3, rng)) for _ in range(16)]
    params = fp.params

    def fast_fn():
        k[0] += 1
        return icp(fp.model, P, starts[k[0] % 16], params.stages, params.tolerance)

    def o3d_fn():
        k[0] += 1
        return icp_open3d(fp.model, P, starts[k[0] % 16], params.stages, params.tolerance)

    out.append(BenchCase(f"sanding cell ICP update, method fast (grid; {len(P)} points, 4 mm / 0.3 deg off)",
                         fast_fn, calls=100, group=GROUP))
    out.append(BenchCase("sanding cell ICP update, method open3d (registration_icp p2plane Tukey, same stages)",
                         o3d_fn, calls=40, group=GROUP))
    out += calibration_cases(fp, req, res, cell, cfg)
    return out


def calibration_cases(fp, req, res, cell, cfg) -> list[BenchCase]:
    """The online refinement of the extrinsics on one of the cell's frames (the arm's mesh posed,
    every camera registered on the arm and the door), and the whole calibration with the robot
    (hrc_drake/perception/camera_calibration.py, uncached)."""
    from hrc_drake.perception import camera_calibration as cc
    from hrc_drake.vision.extrinsic_refinement import (ExtrinsicRefinementConfig, WorkpieceReference, reference_surface,
                                                       refine_extrinsics)

    frame = fp.capture(req.t_capture, req.X_WF, req.capture_extrinsics)
    params = fp.refine or ExtrinsicRefinementConfig()
    n = sum(len(p) for p in frame.camera_points_C)

    def refine_fn():
        arm = reference_surface(fp.spec.reference, frame.reference_poses)
        wp = WorkpieceReference(fp.model.grid, res.state.X_WO)
        return refine_extrinsics(req.extrinsics, params, 1.0, frame.camera_points_C, arm, wp)

    out = [BenchCase(f"extrinsics refinement step (3 cameras, {n} points, arm + door; every "
                     f"{params.period:g} s)", refine_fn, calls=40, group=GROUP)]
    rep = cell.systems.get("camera_calibration")
    if rep is not None:
        from hrc_drake.cells.sanding.experiments import SandingBoundary

        exp = SandingBoundary()

        def calibrate_fn():
            cc._CACHE.clear()
            _sanding_cell(exp, ["vision.mode=cameras", "vision.cameras.pipeline=process"])

        out.append(BenchCase(f"camera calibration with the robot + cell build ({cfg.camera_config().calibration.poses} "
                             f"poses of {cfg.camera_config().calibration.candidates})", calibrate_fn, calls=2,
                             group=GROUP))
    return out


def _stats(x: np.ndarray) -> list[float]:
    x = np.asarray(x, float)
    if x.size == 0:
        return [float("nan")] * 3
    return [float(np.median(x)), float(np.percentile(x, 95)), float(np.max(x))]


def _sanding_run(exp, sets, duration: float, relocation=None) -> dict:
    from pydrake.systems.analysis import Simulator

    cfg, cell = _sanding_cell(exp, sets, relocation)
    ctx = cell.create_context()          # includes the acquisition before the run (cameras)
    sim = Simulator(cell.diagram, ctx)
    sim.Initialize()
    t0 = time.perf_counter()
    sim.AdvanceTo(duration)
    wall = time.perf_counter() - t0
    return {"signals": cell.collect(sim.get_context()), "realtime_factor": duration / wall, "cfg": cfg}


def report(quick: bool = False, stream=sys.stdout, duration: float | None = None,
           names: Sequence[str] | None = None) -> dict:
    """Per sanding experiment: pose errors (still / moving panel), per-update wall times and the
    realtime factor with vision on and off (module docstring). quick: 3 s runs (the relocation
    compressed to 2.5 s), else 8 s (the experiment's 5 s relocation). `duration` (s) shortens the
    runs (the move keeps its speed; the moving window ends with the run); `names` selects
    experiments (default: the three sanding ones)."""
    from hrc_drake.cells.sanding.experiments import SandingApproach, SandingBoundary, SandingManualAuto
    from hrc_drake.systems.references.workpiece_stand import RelocationMove, RelocationScript

    t_move = 0.5
    rows = {}
    exps = [e for e in (SandingApproach(), SandingBoundary(), SandingManualAuto()) if names is None or e.name in names]
    if not exps:
        raise ValueError(f"no sanding experiment among {names!r}")
    run_s = duration if duration is not None else (3.0 if quick else 8.0)
    if not (np.isfinite(run_s) and run_s > t_move + 0.2):
        raise ValueError(f"duration must be > {t_move + 0.2} s, got {duration!r}")
    for exp in exps:
        duration = run_s
        target = list(exp.RELOCATION_TARGET or SandingBoundary.RELOCATION_TARGET)
        move_dur = 2.5 if quick else float(exp.RELOCATION_DURATION)
        moving = RelocationScript(moves=[RelocationMove(t_start=t_move, duration=move_dur, target=target)])
        on = _sanding_run(exp, ["vision.mode=cameras"], duration)
        mv = _sanding_run(exp, ["vision.mode=cameras"], duration, moving)
        off = _sanding_run(exp, ["vision.mode=ground_truth"], duration)
        row: dict = {"realtime_factor_vision_on": on["realtime_factor"],
                     "realtime_factor_vision_moving": mv["realtime_factor"],
                     "realtime_factor_vision_off": off["realtime_factor"],
                     "relocation": {"target": target, "duration": move_dur}}
        windows = (("static", on, (0.0, duration)), ("moving", mv, (t_move, min(t_move + move_dur, duration))))
        for label, run, window in windows:
            s = run["signals"]
            t = s["workpiece/time"]
            m = (t >= window[0]) & (t < window[1]) & (s["workpiece/est_valid"] > 0.5)
            e = s["workpiece/pose_error"][m]
            row[label] = {"pos_mm": _stats(1e3 * e[:, 0]), "rot_deg": _stats(np.degrees(e[:, 1])),
                          "usable_fraction": float(np.mean(s["workpiece/est_valid"][(t >= window[0]) & (t < window[1])]))}
        # Per camera update (one row per frame; the first rows hold the acquisition before the run),
        # with the panel still (the "on" run) and while it moves.
        row["update_ms"] = _update_stats(on["signals"])
        row["update_ms_moving"] = _update_stats(mv["signals"])
        row["goal_update_p99"] = goal_update_p99(row)
        rows[exp.name] = row
    _print_report(rows, quick, stream)
    out = dict(rows)
    g = [r["goal_update_p99"] for r in rows.values()]
    worst = max(g, key=lambda q: q["p99_ms"])
    out[SUMMARY_KEY] = dict(
        worst, experiment=[n for n, r in rows.items() if r["goal_update_p99"] is worst][0],
        pos_mm_max=max(q["pos_mm_max"] for q in g), rot_deg_max=max(q["rot_deg_max"] for q in g),
        verdict="pass" if all(q["verdict"] == "pass" for q in g) else "fail",
        accuracy_verdict="pass" if all(q["accuracy_verdict"] == "pass" for q in g) else "fail")
    return out


#: the summary entry of `report`'s result beside the experiments' rows
SUMMARY_KEY = "goal_update_p99"


def _update_stats(s: dict) -> dict:
    """Wall ms of each camera update of one run's "vision" signals (rows after t = 0.1 s):
    median / p95 / max of render, render + cloud, ICP, the extrinsics refinement (0 in the frames
    without one), total (= render + cloud + ICP + refinement) and what the simulation waited, the
    total's p99, the fraction of updates over one frame and the count."""
    rows_v = s["vision/time"] > 0.1
    rc = s["vision/render_cloud_ms"][rows_v]
    icp_ms = s["vision/icp_ms"][rows_v]
    ref_ms = s["vision/refine_ms"][rows_v] if "vision/refine_ms" in s else np.zeros_like(icp_ms)
    total = rc + icp_ms + ref_ms
    return {"render": _stats(s["vision/render_ms"][rows_v]), "render_cloud": _stats(rc),
            "icp": _stats(icp_ms), "refine": _stats(ref_ms), "total": _stats(total),
            "total_p99": float(np.percentile(total, 99)) if total.size else float("nan"),
            "wait": _stats(s["vision/wait_ms"][rows_v]) if "vision/wait_ms" in s else None,
            "over_frame_fraction": float(np.mean(total > GOALS["update_ms"])) if total.size else float("nan"),
            "frames": int(np.sum(rows_v))}


def goal_update_p99(row: dict) -> dict:
    """The issue's per-update goal for one experiment's report row: the p99 of the update wall
    time (render + cloud + ICP), over the still and the moving run, within one Kinect frame
    (GOALS["update_ms"]), with the pose accuracy kept (position max <= GOALS["pos_mm"] and
    rotation max <= GOALS["rot_deg"], still and moving)."""
    g = GOALS
    ups = [row[k] for k in ("update_ms", "update_ms_moving") if k in row]
    p99 = max(u.get("total_p99", u["total"][2]) for u in ups)
    over = max(u["over_frame_fraction"] for u in ups)
    pos = max(row["static"]["pos_mm"][2], row["moving"]["pos_mm"][2])
    rot = max(row["static"]["rot_deg"][2], row["moving"]["rot_deg"][2])
    return {"p99_ms": p99, "limit_ms": g["update_ms"], "verdict": "pass" if p99 <= g["update_ms"] else "fail",
            "over_frame_fraction": over, "pos_mm_max": pos, "rot_deg_max": rot,
            "accuracy_verdict": "pass" if (pos <= g["pos_mm"] and rot <= g["rot_deg"]) else "fail"}


def _print_report(rows: dict, quick: bool, stream) -> None:
    def say(*a):
        print(*a, file=stream)

    def f3(v):
        return " / ".join(f"{x:.3f}" for x in v)

    def f1(v):
        return " / ".join(f"{x:.1f}" for x in v)

    g = GOALS
    say(f"sanding cell with vision (vision.mode = cameras; {'quick, 3 s runs' if quick else '8 s runs'}); "
        f"median / p95 / max; goals: <= {g['pos_mm']:g} mm, <= {g['rot_deg']:g} deg, <= {g['update_ms']:g} ms "
        f"per update, >= {g['realtime_factor']:g}x real time")
    for name, r in rows.items():
        say(f"  {name}:")
        for label in ("static", "moving"):
            e = r[label]
            say(f"    {label:7s} pose error {f3(e['pos_mm'])} mm, {f3(e['rot_deg'])} deg "
                f"(usable {100 * e['usable_fraction']:.0f} %)")
        for key, label in (("update_ms", "still"), ("update_ms_moving", "moving")):
            u = r.get(key)
            if u is None:
                continue
            say(f"    per update, {label} panel ({u['frames']} frames): render {f1(u['render'])} ms, render + cloud "
                f"{f1(u['render_cloud'])} ms, ICP {f1(u['icp'])} ms, refinement {f1(u.get('refine', [0.0, 0.0, 0.0]))} ms, "
                f"total {f1(u['total'])} ms, p99 "
                f"{u.get('total_p99', float('nan')):.1f} ms"
                + (f", simulation waited {f1(u['wait'])} ms" if u["wait"] else "")
                + f"; {100 * u['over_frame_fraction']:.1f} % of the updates over {GOALS['update_ms']:g} ms")
        if "goal_update_p99" in r:
            q = r["goal_update_p99"]
            say(f"    goal p99 update <= {q['limit_ms']:g} ms: p99 {q['p99_ms']:.1f} ms -> {q['verdict']}; "
                f"accuracy (max {q['pos_mm_max']:.3f} mm, {q['rot_deg_max']:.3f} deg) -> {q['accuracy_verdict']}")
        say(f"    sim s / wall s: vision on {r['realtime_factor_vision_on']:.2f} (moving panel "
            f"{r['realtime_factor_vision_moving']:.2f}), vision off {r['realtime_factor_vision_off']:.2f}")
        v = goal_verdicts(r)
        say("    goals: " + ", ".join(f"{k} {'met' if ok else 'NOT met'}" for k, ok in v.items()))


def goal_verdicts(row: dict) -> dict[str, bool]:
    """Each goal of GOALS against one experiment's report row (maxima for errors, the fraction of
    updates over one frame for time, the slower of still / moving for the realtime factor)."""
    g = GOALS
    return {"position": max(row["static"]["pos_mm"][2], row["moving"]["pos_mm"][2]) <= g["pos_mm"],
            "rotation": max(row["static"]["rot_deg"][2], row["moving"]["rot_deg"][2]) <= g["rot_deg"],
            "every update <= one frame": row["update_ms"]["total"][2] <= g["update_ms"],
            "real time": min(row["realtime_factor_vision_on"], row["realtime_factor_vision_moving"])
            >= g["realtime_factor"]}


# ----------------------------------------------------------------------------- measurements
def _R(rpy) -> np.ndarray:
    return RotationMatrix(RollPitchYaw(rpy)).matrix()


def _angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return rotation_angle_deg(Ra @ Rb.T)


def _run(cfg: VisionConfig, duration: float, velocity: tuple[np.ndarray, float] | None = None,
         t_move: float = 0.5) -> dict:
    sc = build_scene(cfg, log_period=cfg.period)
    sim = Simulator(sc.diagram)
    ctx = sim.get_mutable_context()
    pc = sc.plant.GetMyContextFromRoot(ctx)
    t0 = time.perf_counter()
    if velocity is not None:
        sim.AdvanceTo(t_move)
        v, w = velocity
        sc.plant.SetFreeBodySpatialVelocity(context=pc, body=sc.panel, V_JpJc=SpatialVelocity([0, 0, w], v))
    sim.AdvanceTo(duration)
    wall = time.perf_counter() - t0
    logs = {n: lg.FindLog(ctx) for n, lg in sc.ports["logs"].items()}
    out = {n: lg.data().T for n, lg in logs.items()}
    out["t"] = logs["pose"].sample_times()
    out["wall"] = wall
    out["duration"] = duration
    return out


def _errors(run: dict, mask: np.ndarray) -> dict:
    """Registration error (vs the truth at capture time) and total error (vs the current truth)."""
    T = run["t"][1] - run["t"][0]
    reg, tot = [], []
    for k in np.flatnonzero(mask):
        t_est = run["diagnostics"][k, _D["t_estimate"]]
        m = int(round(t_est / T))
        p, q = run["pose"][k], run["X_true"][m]
        reg.append((1e3 * np.linalg.norm(p[:3] - q[:3]), _angle_deg(_R(p[3:]), _R(q[3:]))))
        tot.append((1e3 * run["pose_error"][k, 0], np.degrees(run["pose_error"][k, 1])))
    return {"registration": np.array(reg), "total": np.array(tot)}


def measure(quick: bool = False, stream=sys.stdout) -> dict:
    """Static, moving and faulted runs; prints a report and returns the numbers."""
    def say(*a):
        print(*a, file=stream)

    cfg = VisionConfig()
    res: dict = {}
    dur = 1.5 if quick else 4.0
    static = _run(cfg, dur)
    t = static["t"]
    ok = (t > 0.2) & (static["valid"][:, 0] > 0.5)
    e = _errors(static, ok)["registration"]
    dg = static["diagnostics"][ok]
    cam_ms = static["camera_wall_ms"][ok]
    cam_cpu = static["camera_wall_ms"][ok][:, 2:]
    icp_cpu = dg[:, _D["update_cpu_ms"]]
    icp_ms = dg[:, _D["update_wall_ms"]]
    tot_ms = cam_ms[:, 1] + icp_ms
    res["static"] = dict(max_mm=e[:, 0].max(), mean_mm=e[:, 0].mean(), max_deg=e[:, 1].max(),
                         eig_min=np.median(dg[:, _D["eig_min"]]), condition=np.median(dg[:, _D["condition"]]),
                         render_ms=np.percentile(cam_ms[:, 0], [50, 95]),
                         cloud_ms=np.percentile(cam_ms[:, 1] - cam_ms[:, 0], [50, 95]),
                         icp_ms=np.percentile(icp_ms, [50, 95]), total_ms=np.percentile(tot_ms, [50, 95]),
                         pipeline_ms=np.percentile(tot_ms - cam_ms[:, 0], [50, 95]),
                         render_cpu_ms=np.percentile(cam_cpu[:, 0], [50, 95]),
                         pipeline_cpu_ms=np.percentile(cam_cpu[:, 1] - cam_cpu[:, 0] + icp_cpu, [50, 95]),
                         total_cpu_ms=np.percentile(cam_cpu[:, 1] + icp_cpu, [50, 95]),
                         realtime_factor=static["duration"] / static["wall"])
    speed = np.array([0.10, 0.05, 0.0])
    moving = _run(cfg, dur, velocity=(speed, 0.2), t_move=0.5)
    mm = (moving["t"] > 0.6) & (moving["valid"][:, 0] > 0.5)
    em = _errors(moving, mm)
    moving_x = _run(replace(cfg, extrapolate=True), dur, velocity=(speed, 0.2), t_move=0.5)
    # The velocity steps at t_move: skip the frames until the 4-frame velocity window sees only motion.
    emx = _errors(moving_x, (moving_x["t"] > 0.5 + 7 * cfg.period) & (moving_x["valid"][:, 0] > 0.5))
    res["moving"] = dict(speed=np.linalg.norm(speed), omega=0.2,
                         reg_max_mm=em["registration"][:, 0].max(), reg_max_deg=em["registration"][:, 1].max(),
                         lag_median_mm=np.median(em["total"][:, 0]), lag_max_mm=em["total"][:, 0].max(),
                         extrapolated_median_mm=np.median(emx["total"][:, 0]),
                         extrapolated_max_mm=emx["total"][:, 0].max(),
                         tracked_fraction=float(np.mean(moving["valid"][moving["t"] > 0.6, 0])),
                         globals=int(moving["diagnostics"][-1, _D["num_global"]]))
    faults = [CameraFaultConfig(camera="cam0", t_start=0.5, t_end=0.9), CameraFaultConfig(camera="all", t_start=0.9, t_end=1.3)]
    fr = _run(replace(cfg, faults=faults), 1.8)
    t = fr["t"]
    one = (t > 0.55) & (t < 0.9)
    e1 = _errors(fr, one)["registration"]
    back = np.flatnonzero((t > 1.3) & (fr["valid"][:, 0] > 0.5))
    dgf = fr["diagnostics"]
    g_ms = dgf[back[0], _D["update_wall_ms"]] if len(back) else float("nan")
    res["faults"] = dict(one_blocked_max_mm=e1[:, 0].max(), one_blocked_max_deg=e1[:, 1].max(),
                         stale_from=float(t[np.argmax((t > 0.9) & (fr["stale"][:, 0] > 0.5))]),
                         reacquired_at=float(t[back[0]]) if len(back) else float("nan"),
                         global_update_ms=g_ms)
    # Conditioning of the registration at the true pose: all cameras, and each one blocked.
    sc = build_scene(cfg)
    images, _ = _images(sc)
    X_OW = np.linalg.inv(X_PANEL.GetAsMatrix4())
    cond = {}
    for drop in (None, 0, 1, 2):
        imgs = [np.full_like(im, np.inf) if i == drop else im for i, im in enumerate(images)]
        c = conditioning(icp(sc.estimator.model, _cloud(sc, imgs), X_OW))
        weakest = c.eigenvectors[:, 0]
        cond["all cameras" if drop is None else f"cam{drop} blocked"] = dict(
            eigenvalues=c.eigenvalues, condition=c.condition, std_translation_mm=1e3 * c.std_translation,
            std_rotation_deg=np.degrees(c.std_rotation),
            weakest="rotation" if np.linalg.norm(weakest[:3]) > np.linalg.norm(weakest[3:]) else "translation",
            weakest_axis_O=(weakest[:3] if np.linalg.norm(weakest[:3]) > np.linalg.norm(weakest[3:]) else weakest[3:]))
    res["conditioning"] = cond
    s, m, f = res["static"], res["moving"], res["faults"]
    say("vision measurements (door panel, 3 Kinect-v2-like cameras, defaults of VisionConfig)")
    say(f"  static : max {s['max_mm']:.3f} mm (mean {s['mean_mm']:.3f}), max {s['max_deg']:.3f} deg   goal <= 1 mm, 0.5 deg")
    say(f"           conditioning: smallest normalised eigenvalue {s['eig_min']:.3f}, condition {s['condition']:.1f}")
    say(f"  moving : {m['speed']:.3f} m/s + {m['omega']} rad/s: registration max {m['reg_max_mm']:.3f} mm, "
        f"{m['reg_max_deg']:.3f} deg; vs current truth median {m['lag_median_mm']:.2f} / max {m['lag_max_mm']:.2f} mm "
        f"(held), {m['extrapolated_median_mm']:.2f} / {m['extrapolated_max_mm']:.2f} mm (extrapolated, after the "
        f"velocity window filled); "
        f"tracked {100 * m['tracked_fraction']:.0f} %, global registrations {m['globals']}")
    say(f"  faults : one camera blocked max {f['one_blocked_max_mm']:.3f} mm / {f['one_blocked_max_deg']:.3f} deg; all "
        f"blocked at 0.9 s -> stale at {f['stale_from']:.3f} s; re-acquired at {f['reacquired_at']:.3f} s "
        f"(global registration update {f['global_update_ms']:.0f} ms)")
    for key, label in (("render_ms", "render 3 depth images"), ("cloud_ms", "cloud (crop/noise/merge/voxel)"),
                       ("icp_ms", "estimator update (ICP)"), ("pipeline_ms", "pipeline = cloud + ICP"),
                       ("total_ms", "total = render + cloud + ICP"), ("render_cpu_ms", "render, process CPU time"),
                       ("pipeline_cpu_ms", "pipeline, process CPU time"), ("total_cpu_ms", "total, process CPU time")):
        say(f"  {label:32s} median {s[key][0]:6.1f} ms  p95 {s[key][1]:6.1f} ms   goal <= 33 ms")
    say(f"  static run realtime factor {s['realtime_factor']:.2f} (1 ms plant, KR6 + panel)")
    say("  conditioning of point-to-plane ICP at the true pose (normalised information eigenvalues, rotation")
    say("  scaled by the rms lever arm; predicted noise-only 1-sigma errors):")
    for name, c in cond.items():
        ax = np.round(c["weakest_axis_O"] / np.linalg.norm(c["weakest_axis_O"]), 2)
        say(f"    {name:12s} eig {np.array2string(c['eigenvalues'], precision=3)}  cond {c['condition']:5.1f}  "
            f"weakest: {c['weakest']} ~{ax} (O)  std t {np.array2string(c['std_translation_mm'], precision=3)} mm  "
            f"std r {np.array2string(c['std_rotation_deg'], precision=4)} deg")
    return res


def sensitivity(seeds: int = 4, stream=sys.stdout) -> list[tuple[str, float, float, float]]:
    """Static pose error against extrinsic calibration error, depth bias and noise level (open3d
    rendering of the same cameras, no Drake; the estimator's model is built from the calibrated
    camera poses as in add_vision). Rows: (case, mean mm, max mm, max deg)."""
    from hrc_drake.perception.camera_network import camera_specs, intrinsics, model_params
    from hrc_drake.perception.vision_config import CalibrationErrorConfig
    from hrc_drake.vision.synthetic import SyntheticNetwork, box_mesh
    from hrc_drake.vision.workpiece_model import cached_model

    m = door_panel()
    X = X_PANEL.GetAsMatrix4()
    X_OW = np.linalg.inv(X)
    base = VisionConfig()

    def run(cfg: VisionConfig) -> tuple[float, float, float]:
        E, A = [], []
        for s in range(seeds):
            c = replace(cfg, calibration_error=replace(cfg.calibration_error, seed=s), noise=replace(cfg.noise, seed=s))
            specs = camera_specs(c)
            lo, hi = c.work_volume()
            net = SyntheticNetwork(m.vertices, m.triangles, [sp.X_WC for sp in specs], intr=intrinsics(c),
                                   noise=c.noise, box_lo=lo, box_hi=hi, voxel=c.registration.voxel,
                                   stride=c.depth_camera.pixel_stride, calibrated=[sp.X_WC_calibrated for sp in specs],
                                   clutter=[box_mesh([-1, -1.5, -0.02], [2, 1.5, 0])])
            vp = np.array([X_OW[:3, :3] @ sp.X_WC_calibrated[:3, 3] + X_OW[:3, 3] for sp in specs])
            model = cached_model(m.vertices, m.triangles, vp, model_params(c))
            r = icp(model, net.frame(X, frame=s).points, X_OW)
            Xe = np.linalg.inv(r.T_OW)
            E.append(1e3 * np.linalg.norm(Xe[:3, 3] - X[:3, 3]))
            A.append(_angle_deg(Xe[:3, :3], X[:3, :3]))
        return float(np.mean(E)), float(np.max(E)), float(np.max(A))

    rows = []
    for ps, rs in ((0.0, 0.0), (0.0005, 0.05), (0.001, 0.1), (0.002, 0.2)):
        rows.append((f"calibration error {1e3 * ps:.1f} mm / {rs:.2f} deg (1 sigma)",
                     *run(replace(base, calibration_error=CalibrationErrorConfig(ps, rs)))))
    for bias in (0.002, 0.005):
        rows.append((f"depth bias {1e3 * bias:.0f} mm", *run(replace(base, noise=replace(base.noise, bias=bias)))))
    rows.append(("depth noise x2", *run(replace(base, noise=replace(base.noise, sigma_0=2 * base.noise.sigma_0,
                                                                   sigma_quad=2 * base.noise.sigma_quad)))))
    print("static pose error vs sensor errors (door panel at the cell pose):", file=stream)
    for name, mean, mx, deg in rows:
        print(f"  {name:44s} mean {mean:6.3f} mm  max {mx:6.3f} mm  max {deg:5.3f} deg", file=stream)
    return rows


# ----------------------------------------------------------------------------- scaling
#: Camera azimuths (deg, on the sanding cell's ring) of the scaling runs with 1..6 cameras: the
#: cell's three (0 = facing the robot across the door, ±135 = the corners behind the robot),
#: then between them (±67.5) and behind the robot (180).
SCALING_AZIMUTHS_DEG = (0.0, 135.0, -135.0, 67.5, -67.5, 180.0)


def _linear_verdict(x: Sequence[float], y: Sequence[float], what: str, unit: str, tol: float = 0.15,
                    yunit: str = "ms", per: float = 1.0, floor: float = 0.5) -> dict:
    """Least-squares line y = a + b x and whether the points lie on it (every residual within
    tol of its value, or `floor`); names the worst point otherwise. The slope is printed per
    `per` units of x."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 2 or np.ptp(x) == 0:
        return {"what": what, "intercept_ms": float(y.mean()) if len(y) else float("nan"), "slope_ms": 0.0,
                "max_rel_dev": 0.0, "linear": True, "verdict": f"{what}: one point only"}
    b, a = np.polyfit(x, y, 1)
    res = y - (a + b * x)
    rel = np.abs(res) / np.maximum(np.abs(y), 1e-9)
    ok = (np.abs(res) <= np.maximum(tol * np.abs(y), floor))
    k = int(np.argmax(rel))
    per_txt = f"{per:g} {unit}s" if per != 1 else unit
    text = f"{what}: {a:.1f} {yunit} + {b * per:.3g} {yunit} per {per_txt}"
    if ok.all():
        text += f", linear (within {100 * rel.max():.0f} %)"
    else:
        text += (f", not linear: at {x[k]:g} {unit}(s) {y[k]:.1f} {yunit} against {a + b * x[k]:.1f} of the line "
                 f"({'above' if res[k] > 0 else 'below'} it by {100 * rel[k]:.0f} %)")
    return {"what": what, "intercept_ms": float(a), "slope_ms": float(b), "max_rel_dev": float(rel.max()),
            "linear": bool(ok.all()), "verdict": text}


def _worker_frames(client, sid: str, spec, req, frames: int, period: float, X_true: np.ndarray) -> dict:
    """`frames` + 2 (warm-up) camera frames of one scene through the vision worker (tracking from
    req.prior, the panel still); medians of the worker's wall times and the pose error."""
    from hrc_drake.perception.vision_worker import _KEYS

    state = req.prior
    rec = {k: [] for k in ("render", "cloud", "icp", "total", "points", "pos_mm", "accepted")}
    for k in range(frames + 2):
        r = replace(req, key=(sid, next(_KEYS)), frame=req.frame + 1 + k, t_capture=req.t_capture + (1 + k) * period,
                    t_now=req.t_capture + (2 + k) * period, prior=state)
        res = client.result(sid, spec, r)
        state = res.state if res.state.valid else state
        if k < 2:
            continue
        c = res.cloud
        rec["render"].append(1e3 * c.render_wall_time)
        rec["cloud"].append(1e3 * (c.wall_time - c.render_wall_time))
        rec["icp"].append(1e3 * res.state.wall_time)
        rec["total"].append(1e3 * (c.wall_time + res.state.wall_time))
        rec["points"].append(res.state.num_points)
        rec["accepted"].append(bool(res.state.valid))
        rec["pos_mm"].append(1e3 * float(np.linalg.norm(state.X_WO[:3, 3] - X_true[:3, 3])))
    t = np.array(rec["total"])
    return {"points": int(np.median(rec["points"])), "render_ms": float(np.median(rec["render"])),
            "cloud_ms": float(np.median(rec["cloud"])), "icp_ms": float(np.median(rec["icp"])),
            "total_ms": float(np.median(t)), "total_p95_ms": float(np.percentile(t, 95)),
            "pos_mm_max": float(np.max(rec["pos_mm"])), "accepted_fraction": float(np.mean(rec["accepted"])),
            "frames": frames}


def vision_scaling(quick: bool = True, cameras: Sequence[int] | None = None, voxels: Sequence[float] | None = None,
                   frames: int | None = None, stream=sys.stdout) -> list[dict]:
    """Wall time of one camera update of the sanding cell's vision worker (render + cloud + ICP,
    the panel still, tracking) against the number of cameras and the number of points given to
    ICP (the registration voxel), with a verdict per axis on whether it grows linearly.

    Cameras: 1..6 (`cameras`) on the cell's ring at SCALING_AZIMUTHS_DEG[:n], each a sanding-
    boundary cell built with them (its worker scene and model, acquisition by global
    registration). Points: the 3-camera cell with registration voxel `voxels` (default 6-20 mm;
    quick 8 / 10 / 15 mm). `frames` per setting (default 20; quick 8) after 2 warm-up frames.
    The worker runs single-threaded on the other core while this process waits, so the numbers
    are the worker's work without the simulation's contention.

    Returns rows: {"axis": "cameras" | "points", the setting ("cameras", "azimuths_deg" or
    "voxel"), "points" (merged cloud), "render_ms", "cloud_ms", "icp_ms", "total_ms" (medians),
    "total_p95_ms", "pos_mm_max" (held estimate vs the true pose), "accepted_fraction", "frames"},
    then one {"axis": ..., "kind": "verdict", "fits": [...], "verdict": text} per axis."""
    from hrc_drake.cells.sanding.experiments import SandingBoundary
    from hrc_drake.perception.vision_worker import worker_client

    cams = list(cameras) if cameras is not None else list(range(1, len(SCALING_AZIMUTHS_DEG) + 1))
    if any(not 1 <= n <= len(SCALING_AZIMUTHS_DEG) for n in cams):
        raise ValueError(f"cameras: 1..{len(SCALING_AZIMUTHS_DEG)} (got {cams})")
    vox = list(voxels) if voxels is not None else ([0.008, 0.01, 0.015] if quick else [0.006, 0.008, 0.01, 0.014, 0.02])
    nf = int(frames) if frames is not None else (8 if quick else 20)
    client = worker_client()
    exp = SandingBoundary()
    rows: list[dict] = []

    built: dict = {}

    def cell_request(az):
        if tuple(az) in built:
            return built[tuple(az)]
        sets = ["vision.mode=cameras", "vision.cameras.pipeline=process",
                "vision.cameras.ring.azimuths_deg=[" + ",".join(f"{a:g}" for a in az) + "]"]
        cfg, cell = _sanding_cell(exp, sets)
        ctx = cell.create_context()          # acquisition (global registration) in the worker
        vp = cell.diagram.GetSubsystemByName("vision_pipeline")
        vctx = vp.GetMyContextFromRoot(ctx)
        mon = cell.diagram.GetSubsystemByName("workpiece_pose_error")
        p = mon.GetOutputPort("X_true").Eval(mon.GetMyContextFromRoot(ctx))
        X_true = RigidTransform(RollPitchYaw(p[3:]), p[:3]).GetAsMatrix4()
        req = vp._request(vctx, vp.tracker_state(vctx), vctx.get_time())
        built[tuple(az)] = (vp, req, X_true, cfg.camera_config().period)
        return built[tuple(az)]

    for n in cams:
        az = SCALING_AZIMUTHS_DEG[:n]
        vp, req, X_true, period = cell_request(az)
        r = _worker_frames(client, vp._sid, vp._spec, req, nf, period, X_true)
        rows.append({"axis": "cameras", "cameras": n, "azimuths_deg": list(az), **r})
    if vox:
        vp, req, X_true, period = cell_request(SCALING_AZIMUTHS_DEG[:3])
        for v in vox:
            cfg = vp._spec.cfg
            spec = replace(vp._spec, cfg=replace(cfg, registration=replace(cfg.registration, voxel=float(v))))
            sid = f"{vp._sid}-voxel{v:g}"
            client.init(sid, spec)
            r = _worker_frames(client, sid, spec, req, nf, period, X_true)
            rows.append({"axis": "points", "voxel": float(v), **r})
    cam_rows = [r for r in rows if r["axis"] == "cameras"]
    pt_rows = sorted((r for r in rows if r["axis"] == "points"), key=lambda r: r["points"])
    if cam_rows:
        x = [r["cameras"] for r in cam_rows]
        fits = [_linear_verdict(x, [r[k] for r in cam_rows], k.replace("_ms", ""), "camera")
                for k in ("total_ms", "render_ms", "cloud_ms", "icp_ms")]
        fits.append(_linear_verdict(x, [r["points"] for r in cam_rows], "merged points", "camera", yunit="points",
                                    floor=200.0))
        rows.append({"axis": "cameras", "kind": "verdict", "fits": fits,
                     "verdict": "; ".join(f["verdict"] for f in fits)})
    if pt_rows:
        x = [r["points"] for r in pt_rows]
        fits = [_linear_verdict(x, [r[k] for r in pt_rows], k.replace("_ms", ""), "point", per=1000.0)
                for k in ("icp_ms", "cloud_ms", "total_ms")]
        rows.append({"axis": "points", "kind": "verdict", "fits": fits,
                     "verdict": "; ".join(f["verdict"] for f in fits)})
    _print_scaling(rows, stream)
    return rows


def scaling_verdict(rows: list[dict]) -> str:
    """The axes' verdicts of `vision_scaling`'s rows, one line each."""
    return "\n".join(f"{r['axis']}: {r['verdict']}" for r in rows if r.get("kind") == "verdict")


def _print_scaling(rows: list[dict], stream) -> None:
    def say(*a):
        print(*a, file=stream)

    say("vision scaling: one camera update of the sanding cell's worker (render + cloud + ICP; medians, ms)")
    for r in rows:
        if r.get("kind") == "verdict":
            say(f"  verdict ({r['axis']}): {r['verdict']}")
            continue
        what = f"{r['cameras']} camera(s)" if r["axis"] == "cameras" else f"voxel {1e3 * r['voxel']:g} mm"
        say(f"  {what:16s} {r['points']:6d} points: render {r['render_ms']:5.1f}, cloud {r['cloud_ms']:5.1f}, "
            f"ICP {r['icp_ms']:5.1f}, total {r['total_ms']:5.1f} (p95 {r['total_p95_ms']:5.1f}); "
            f"max error {r['pos_mm_max']:.3f} mm, accepted {100 * r['accepted_fraction']:.0f} %")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--sensitivity", action="store_true", help="also the calibration / bias / noise table")
    ap.add_argument("--sanding", action="store_true", help="only the sanding-cell report")
    ap.add_argument("--scaling", action="store_true", help="only vision_scaling (cameras, points)")
    a = ap.parse_args(argv)
    if a.sanding:
        report(a.quick)
        return 0
    if a.scaling:
        vision_scaling(a.quick)
        return 0
    measure(a.quick)
    if a.sensitivity:
        sensitivity()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
