"""Calibration of the camera network's extrinsics with the robot as the known object, before
work starts (VisionConfig.calibration.mode = "robot"; `hrc-drake calibrate`).

000 §5.1 reaches "around 1 mm" with three calibrated Kinects; this is the calibration such a
cell runs. The procedure, in the cell's own scene (its perception geometry, rendered by the
same VTK cameras from their true poses, with the depth noise model):

1. Poses. `candidates` joint configurations of the arm are drawn around the cell's start
   configuration (each joint uniformly within ±spread rad, inside its limits); one is kept
   when every part of the arm and tool is at least `clearance` from the rest of the cell
   (floor, table, stand, workpiece: distances to their meshes). Each kept candidate is
   rendered; its information for each camera is the point-to-plane information of that
   camera's points that land on the arm (a 3 cm gate at the believed pose). `poses` of them are
   chosen greedily, each maximising the sum over the cameras of log det of the camera's
   information so far (D-optimal: the set that constrains all six degrees of freedom of every
   camera best), then ordered nearest-first in joint space from the start configuration; a
   pose whose straight joint-space path from the previous one comes closer than clearance/2 to
   the cell is dropped. (Self-collision of the arm is not checked: the draws stay within
   ±spread of a working configuration.)
2. Data. Per pose and camera: the depth image's points in the camera frame (every
   pixel_stride-th pixel, depth noise applied, at most max_points evenly strided), without the
   points within 3 cm of the static cell at the believed pose (floor, table, stand: known
   geometry that is not the reference).
3. Solve (hrc_drake/vision/extrinsic_calibration.py). First every camera against the arm
   alone (coarse to fine, from the believed poses); then the workpiece, standing in the cell,
   is registered in the merged cloud of the first pose (ICP from its nominal pose) and the
   cameras and the workpiece pose are solved jointly against the arm at every pose and the
   workpiece: the workpiece couples the cameras (each sees it), the arm fixes them in the
   robot's frame.

The result (`CalibrationReport`) has every camera's calibrated pose, rms residual, inliers,
information eigenvalues, condition number and 1-σ uncertainty; in simulation also the
calibrated-minus-true and believed-minus-true errors. `write_extrinsics` / `read_extrinsics`:
the YAML that VisionConfig.calibration.mode = "file" loads.
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydrake.geometry import Box, Convex, Mesh, Role, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, RigidBody

from hrc_drake.bounded_cache import BoundedCache
from hrc_drake.config import ConfigError
from hrc_drake.perception.camera_network import CameraSpec, intrinsics, model_params, tracker_params
from hrc_drake.perception.perception_proxies import proxy_mesh
from hrc_drake.perception.vision_config import VisionConfig
from hrc_drake.perception.vision_worker import FramePipeline, PipelineSpec, perception_geometries
from hrc_drake.vision.cloud import CameraProjector
from hrc_drake.vision.depth_noise import frame_rng
from hrc_drake.vision.extrinsic_refinement import ReferenceMesh
from hrc_drake.vision.extrinsic_calibration import (CALIBRATION_STAGES, GridSurface, MeshSurface, Observation,
                                                    pose_difference, solve_extrinsics)
from hrc_drake.vision.icp import icp
from hrc_drake.vision.tracker import so3_log
from hrc_drake.vision.mesh_obj import parse_obj
from hrc_drake.vision.synthetic import box_mesh, transform_points
from hrc_drake.vision.workpiece_model import cached_model, sample_triangles

#: Gate of the points counted as "on the arm" when the candidates are scored (m).
SELECTION_GATE = 0.03
#: Points closer than this to the static cell (at the believed camera pose) are not used (m).
STATIC_MARGIN = 0.03
#: Frame index of the noise draws of the calibration images (apart from the run's frames).
NOISE_FRAME_BASE = 1_000_000


@dataclass
class CalibrationReference:
    """What the calibration moves and knows: the arm's model instance `robot` (its joints move),
    the model instances whose geometry is the known reference (the arm and its tool), the start
    configuration q_center, and the positions of other instances during the calibration (e.g.
    the workpiece stand)."""

    robot: ModelInstanceIndex
    instances: list[ModelInstanceIndex]
    q_center: np.ndarray
    other_positions: list[tuple[ModelInstanceIndex, np.ndarray]] = field(default_factory=list)


@dataclass
class CameraCalibration:
    """One camera's result. Lengths in m, angles in rad; error_* only in simulation (truth)."""

    name: str
    X_WC: np.ndarray
    rmse: float
    inliers: int
    condition: float
    eigenvalues: list[float]
    sigma_position: float
    sigma_rotation: float
    error_before_position: float = float("nan")
    error_before_rotation: float = float("nan")
    error_position: float = float("nan")
    error_rotation: float = float("nan")
    error_vector: list[float] = field(default_factory=list)


@dataclass
class CalibrationReport:
    """The calibration's outcome: cameras, joint configurations used, candidates kept, the
    workpiece pose found (or None) and wall time."""

    cameras: list[CameraCalibration]
    poses: list[list[float]]
    candidates: int
    workpiece_found: bool
    workpiece_error_position: float
    wall_seconds: float

    def believed(self) -> dict[str, np.ndarray]:
        return {c.name: c.X_WC for c in self.cameras}

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly summary (mm and degrees)."""
        cams = []
        for c in self.cameras:
            cams.append({
                "name": c.name, "rmse_mm": float(1e3 * c.rmse), "inliers": int(c.inliers),
                "condition": float(c.condition),
                "sigma_position_mm": float(1e3 * c.sigma_position),
                "sigma_rotation_deg": float(math.degrees(c.sigma_rotation)),
                "error_before_mm": float(1e3 * c.error_before_position),
                "error_before_deg": float(math.degrees(c.error_before_rotation)),
                "error_after_mm": float(1e3 * c.error_position), "error_after_deg": float(math.degrees(c.error_rotation)),
                "calibrated_minus_true_xyz_mm": [float(1e3 * v) for v in c.error_vector[:3]],
                "calibrated_minus_true_rotvec_deg": [float(math.degrees(v)) for v in c.error_vector[3:]]})
        return {"cameras": cams, "poses": len(self.poses), "candidates": int(self.candidates),
                "workpiece_found": bool(self.workpiece_found),
                "workpiece_error_mm": float(1e3 * self.workpiece_error_position),
                "wall_seconds": float(self.wall_seconds)}


# ------------------------------------------------------------------------------ geometry
def shape_mesh(shape, segments: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) in the geometry frame of a Drake shape: Box, the round primitives
    (hrc_drake/perception/perception_proxies.py proxy_mesh) and OBJ Mesh / Convex (in memory or
    a file, scaled). Raises ValueError for other shapes."""
    if isinstance(shape, Box):
        h = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
        return box_mesh(-h, h)
    m = proxy_mesh(shape, segments)
    if m is not None:
        return m
    if isinstance(shape, (Mesh, Convex)):
        src = shape.source()
        if src.is_in_memory():
            text = src.in_memory().mesh_file.contents()
            text = text.decode() if isinstance(text, bytes) else text
        else:
            text = Path(src.path()).read_text()
        v, t = parse_obj(text)
        if len(t) == 0:
            raise ValueError(f"mesh {src.description()} has no triangles")
        return v * np.asarray(shape.scale3(), float), t
    raise ValueError(f"no triangle mesh for a {type(shape).__name__}")


def _posed(geoms, X_WF: np.ndarray, which: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """One mesh in world of the geometries `which` (indices into geoms, with their meshes)."""
    vs, ts, n = [], [], 0
    for i in which:
        g, (v, t) = geoms[i]
        X = (np.eye(4) if g.frame < 0 else X_WF[g.frame]) @ g.X_FG
        vs.append(v @ X[:3, :3].T + X[:3, 3])
        ts.append(t + n)
        n += len(v)
    return np.vstack(vs), np.vstack(ts)


def camera_frame_projector(cfg: VisionConfig) -> CameraProjector:
    """The camera network's back-projection (hrc_drake/vision/cloud.py: stride, valid range, depth
    noise) with the camera at the origin and no crop: a depth image's points in the camera frame."""
    return CameraProjector(intrinsics(cfg), np.eye(4), np.full(3, -np.inf), np.full(3, np.inf),
                           cfg.depth_camera.pixel_stride)


def _information(points_W: np.ndarray, surface: MeshSurface, g: np.ndarray) -> np.ndarray:
    """6×6 point-to-plane information of the points within SELECTION_GATE of the surface
    (rotation about g scaled by 1 m)."""
    if len(points_W) == 0:
        return np.zeros((6, 6))
    c, n, _ = surface.closest(points_W)
    near = np.sum((points_W - c) ** 2, axis=1) <= SELECTION_GATE ** 2
    q, n = points_W[near], n[near]
    J = np.hstack([np.cross(q - g, n), n])
    return J.T @ J


def _logdet(H: np.ndarray, n_ref: float) -> float:
    """log det of an information matrix (normalised by n_ref points, floored at 1e-9)."""
    ev = np.linalg.eigvalsh(0.5 * (H + H.T)) / max(n_ref, 1.0)
    return float(np.sum(np.log(np.maximum(ev, 1e-9))))


def reference_meshes(plant: MultibodyPlant, scene_graph: SceneGraph, instances: list[ModelInstanceIndex]
                     ) -> tuple[list, list[ReferenceMesh]]:
    """(SceneGraph frame ids, meshes) of the perception geometry of the bodies of `instances`
    (the arm and its tool): the known moving geometry of the online refinement, each mesh in
    its frame (ReferenceMesh.frame indexes the returned frame ids)."""
    insp = scene_graph.model_inspector()
    wanted = {int(i) for i in instances}
    fids: list = []
    out: list[ReferenceMesh] = []
    for gid in insp.GetAllGeometryIds(Role.kPerception):
        fid = insp.GetFrameId(gid)
        body = plant.GetBodyFromFrameId(fid)
        if body is None or int(body.model_instance()) not in wanted:
            continue
        v, t = shape_mesh(insp.GetShape(gid), 64)
        X = insp.GetPoseInFrame(gid).GetAsMatrix4()
        if fid not in fids:
            fids.append(fid)
        out.append(ReferenceMesh(fids.index(fid), v @ X[:3, :3].T + X[:3, 3], t))
    return fids, out


# ------------------------------------------------------------------------------ the procedure
#: the reports of the last few calibrations in this process (hrc_drake/bounded_cache.py)
_CACHE: BoundedCache[CalibrationReport] = BoundedCache(16)


def calibrate_cameras(plant: MultibodyPlant, scene_graph: SceneGraph, cfg: VisionConfig, specs: list[CameraSpec],
                      reference: CalibrationReference, workpiece_body: RigidBody, vertices: np.ndarray,
                      triangles: np.ndarray, view_points_O: np.ndarray, X_WO_nominal: np.ndarray,
                      log=None) -> CalibrationReport:
    """Runs the calibration (module docstring) in the scene registered in `scene_graph` (plant
    finalized, perception geometry as the cameras will render it), from the believed poses of
    `specs`. The same inputs give the same report (cached in this process). log: optional
    callable taking progress lines."""
    key = _cache_key(plant, scene_graph, cfg, specs, reference, X_WO_nominal)
    return _CACHE.get_or_build(key, lambda: _calibrate(plant, scene_graph, cfg, specs, reference, workpiece_body,
                                                       vertices, triangles, view_points_O, X_WO_nominal, log))


def _calibrate(plant: MultibodyPlant, scene_graph: SceneGraph, cfg: VisionConfig, specs: list[CameraSpec],
               reference: CalibrationReference, workpiece_body: RigidBody, vertices: np.ndarray,
               triangles: np.ndarray, view_points_O: np.ndarray, X_WO_nominal: np.ndarray,
               log=None) -> CalibrationReport:
    """calibrate_cameras without its memo."""
    t0 = time.perf_counter()
    cal = cfg.calibration
    say = log or (lambda s: None)
    frame_ids, geoms = perception_geometries(scene_graph)
    # Only the plant's geometry takes part (an operator's occluders are not in the cell then).
    bodies: list[RigidBody | None] = [plant.GetBodyFromFrameId(f) for f in frame_ids]
    keep_frames = [i for i, b in enumerate(bodies) if b is not None]
    remap = {old: new for new, old in enumerate(keep_frames)}
    kept = [g for g in geoms if g.frame < 0 or g.frame in remap]
    for g in kept:
        g.frame = remap.get(g.frame, -1)
    bodies = [bodies[i] for i in keep_frames]
    frame_ids = [frame_ids[i] for i in keep_frames]
    meshes = [(g, shape_mesh(g.shape, 64)) for g in kept]
    ref_set = {int(i) for i in reference.instances}
    is_ref = [g.frame >= 0 and int(bodies[g.frame].model_instance()) in ref_set for g in kept]
    is_wp = [g.frame >= 0 and bodies[g.frame].index() == workpiece_body.index() for g in kept]
    ref_idx = [i for i, r in enumerate(is_ref) if r]
    static_idx = [i for i in range(len(kept)) if not is_ref[i] and not is_wp[i]]
    wp_idx = [i for i in range(len(kept)) if is_wp[i]]
    if not ref_idx:
        raise ConfigError("vision.calibration.mode: 'robot' found no perception geometry of the robot to calibrate with")

    ctx = plant.CreateDefaultContext()
    for inst, q in reference.other_positions:
        plant.SetPositions(ctx, inst, np.asarray(q, float))

    def frame_poses(q: np.ndarray) -> np.ndarray:
        plant.SetPositions(ctx, reference.robot, q)
        return np.array([plant.EvalBodyPoseInWorld(ctx, b).GetAsMatrix4() for b in bodies]).reshape(-1, 4, 4)

    X_WF0 = frame_poses(np.asarray(reference.q_center, float))
    static_surface = MeshSurface(*_posed(meshes, X_WF0, static_idx + wp_idx))
    static_only = MeshSurface(*_posed(meshes, X_WF0, static_idx)) if static_idx else None

    samples = {}
    for i in ref_idx:
        g, (v, t) = meshes[i]
        samples[i] = np.vstack([sample_triangles(v, t, 120, seed=0)[0], v]) if len(t) else v

    def distances(X_WF: np.ndarray) -> np.ndarray:
        """Per reference geometry: its distance to the rest of the cell (m)."""
        pts, owner = [], []
        for j, i in enumerate(ref_idx):
            g = meshes[i][0]
            X = (np.eye(4) if g.frame < 0 else X_WF[g.frame]) @ g.X_FG
            pts.append(transform_points(X, samples[i]))
            owner.append(np.full(len(samples[i]), j))
        d = static_surface.distance(np.vstack(pts))
        out = np.full(len(ref_idx), np.inf)
        np.minimum.at(out, np.concatenate(owner), d)
        return out

    # A part already closer than `clearance` at the start configuration (the arm's base on the
    # floor) only has to come no closer than it is there.
    d_start = distances(X_WF0)
    need = np.minimum(cal.clearance, d_start - 1e-3)

    def clear(X_WF: np.ndarray, scale: float = 1.0) -> bool:
        return bool(np.all(distances(X_WF) >= scale * need))

    # 1. candidates
    lo = np.asarray(plant.GetPositionsFromArray(reference.robot, plant.GetPositionLowerLimits()), float)
    hi = np.asarray(plant.GetPositionsFromArray(reference.robot, plant.GetPositionUpperLimits()), float)
    qc = np.asarray(reference.q_center, float)
    lo = np.where(np.isfinite(lo), lo + 0.05, qc - math.pi)
    hi = np.where(np.isfinite(hi), hi - 0.05, qc + math.pi)
    rng = np.random.default_rng(cal.seed)
    cands: list[np.ndarray] = []
    tries = 0
    while len(cands) < cal.candidates and tries < 50 * cal.candidates:
        q = qc if tries == 0 else np.clip(qc + cal.spread * rng.uniform(-1.0, 1.0, len(qc)), lo, hi)
        tries += 1
        if clear(frame_poses(q)):
            cands.append(q)
    if len(cands) < cal.poses:
        raise ConfigError(f"vision.calibration.clearance: only {len(cands)} of {tries} drawn arm configurations "
                          f"are {cal.clearance} m clear of the cell (need calibration.poses = {cal.poses}); "
                          f"lower the clearance or widen calibration.spread")
    say(f"[calibrate] {len(cands)} candidate poses clear of the cell ({tries} drawn)")

    # 2. render the candidates, score them
    spec = PipelineSpec(frames=[str(f) for f in frame_ids], geometries=kept, cfg=cfg, cameras=specs,
                        vertices=vertices, triangles=triangles, view_points_O=view_points_O)
    pipe = FramePipeline(spec)
    K = len(specs)
    X_bel = [s.X_WC_calibrated for s in specs]
    data, infos, arms = [], [], []
    projector = camera_frame_projector(cfg)
    noise_seed = cfg.noise.seed + cal.seed
    for i, q in enumerate(cands):
        X_WF = frame_poses(q)
        depths = pipe.depth_images(0.0, X_WF)
        arm = MeshSurface(*_posed(meshes, X_WF, ref_idx))
        pts = []
        for k, d in enumerate(depths):
            p = projector.points(d, cfg.noise, frame_rng(noise_seed, k, NOISE_FRAME_BASE + i))
            if static_only is not None and len(p):
                p = p[static_only.distance(transform_points(X_bel[k], p)) > STATIC_MARGIN]
            if len(p) > cal.max_points:
                p = p[::int(math.ceil(len(p) / cal.max_points))]
            pts.append(p)
        data.append(pts)
        arms.append(arm)
        infos.append([_information(transform_points(X_bel[k], pts[k]), arm, X_bel[k][:3, 3]) for k in range(K)])
    pipe.close()                            # every image rendered: frees its render diagram

    chosen: list[int] = []
    H = [np.zeros((6, 6)) for _ in range(K)]
    while len(chosen) < cal.poses:
        best, best_score = None, -np.inf
        for i in range(len(cands)):
            if i in chosen:
                continue
            score = sum(_logdet(H[k] + infos[i][k], 1000.0) for k in range(K))
            if score > best_score:
                best, best_score = i, score
        chosen.append(best)
        for k in range(K):
            H[k] = H[k] + infos[best][k]
    order, cur = [], qc
    rest = list(chosen)
    while rest:
        j = min(rest, key=lambda i: float(np.linalg.norm(cands[i] - cur)))
        rest.remove(j)
        path_ok = all(clear(frame_poses(cur + s * (cands[j] - cur)), 0.5) for s in np.linspace(0.0, 1.0, 9)[1:])
        if path_ok:
            order.append(j)
            cur = cands[j]
    if len(order) < 2:
        raise ConfigError("vision.calibration: fewer than 2 calibration poses are reachable on a clear path; "
                          "lower calibration.clearance or change calibration.spread / seed")
    say(f"[calibrate] {len(order)} poses chosen; solving {K} cameras")

    # 3. solve: the arm alone, then jointly with the workpiece
    obs = [Observation(k, data[i][k], arms[i]) for i in order for k in range(K)]
    sol = solve_extrinsics(obs, X_bel, stages=CALIBRATION_STAGES)
    X1 = [c.X_WC for c in sol.cameras]
    model = cached_model(vertices, triangles, view_points_O, model_params(cfg))
    i0 = order[0]
    merged = np.vstack([transform_points(X1[k], data[i0][k]) for k in range(K)])
    T_OW0 = np.linalg.inv(X_WO_nominal)
    res = icp(model, merged, T_OW0, tracker_params(cfg).stages)
    found = res.fitness >= 0.5 and res.num_inliers >= 300
    wp_err = float("nan")
    if found:
        X_WB0 = np.linalg.inv(res.T_OW)
        obs2 = obs + [Observation(k, data[i][k], GridSurface(model.grid), body=0) for i in order for k in range(K)]
        sol = solve_extrinsics(obs2, X1, [X_WB0], stages=CALIBRATION_STAGES[1:])
        X_WO_true = plant.EvalBodyPoseInWorld(ctx, workpiece_body).GetAsMatrix4()
        wp_err = pose_difference(sol.bodies[0], X_WO_true)[0]
    cams = []
    for k, (s, c) in enumerate(zip(specs, sol.cameras)):
        dp0, dr0 = pose_difference(s.X_WC_calibrated, s.X_WC)
        dp, dr = pose_difference(c.X_WC, s.X_WC)
        E = np.linalg.inv(s.X_WC) @ c.X_WC
        vec = list(np.r_[c.X_WC[:3, 3] - s.X_WC[:3, 3], so3_log(E[:3, :3])].astype(float))
        cams.append(CameraCalibration(s.name, c.X_WC, c.rmse, c.inliers, c.condition, list(map(float, c.eigenvalues)),
                                      c.sigma_position, c.sigma_rotation, dp0, dr0, dp, dr, vec))
    report = CalibrationReport(cams, [list(map(float, cands[i])) for i in order], len(cands), bool(found), wp_err,
                               time.perf_counter() - t0)
    return report


def _cache_key(plant, scene_graph, cfg: VisionConfig, specs, reference: CalibrationReference, X_WO_nominal) -> str:
    h = hashlib.sha1()
    h.update(repr((cfg.calibration, cfg.noise, cfg.depth_camera, cfg.registration, cfg.renderer)).encode())
    for s in specs:
        h.update(s.name.encode())
        h.update(np.round(s.X_WC, 9).tobytes())
        h.update(np.round(s.X_WC_calibrated, 9).tobytes())
    h.update(np.round(np.asarray(reference.q_center, float), 9).tobytes())
    for inst, q in reference.other_positions:
        h.update(str(int(inst)).encode())
        h.update(np.round(np.asarray(q, float), 9).tobytes())
    h.update(np.round(np.asarray(X_WO_nominal, float), 9).tobytes())
    insp = scene_graph.model_inspector()
    h.update(str(insp.num_geometries()).encode())
    return h.hexdigest()


def calibration_line(report: CalibrationReport) -> str:
    """One progress line: per camera the rms residual and, in simulation, the errors before and
    after (mm at the camera, degrees)."""
    parts = []
    for c in report.cameras:
        parts.append(f"{c.name} rmse {1e3 * c.rmse:.2f} mm, error {1e3 * c.error_before_position:.1f} mm "
                     f"{math.degrees(c.error_before_rotation):.2f} deg -> {1e3 * c.error_position:.2f} mm "
                     f"{math.degrees(c.error_rotation):.3f} deg")
    return (f"[calibrate] {len(report.poses)} poses, {report.wall_seconds:.1f} s: " + "; ".join(parts))


# ------------------------------------------------------------------------------ file
def write_extrinsics(path: Path, report: CalibrationReport, cell: str) -> Path:
    """The extrinsics YAML (loaded with VisionConfig.calibration.mode = "file"): per camera its
    pose (translation m, rotation matrix rows), rms residual, inliers, condition number and
    1-σ uncertainty; the simulated truth's errors as comments of the report section."""
    import yaml

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {"cell": cell, "frame": "world (the robot's base frame)", "cameras": []}
    for c in report.cameras:
        doc["cameras"].append({
            "name": c.name,
            "translation": [float(x) for x in c.X_WC[:3, 3]],
            "rotation": [[float(x) for x in row] for row in c.X_WC[:3, :3]],
            "rmse_mm": round(float(1e3 * c.rmse), 4), "inliers": int(c.inliers),
            "condition": round(float(c.condition), 3) if math.isfinite(c.condition) else None,
            "sigma_position_mm": round(float(1e3 * c.sigma_position), 4),
            "sigma_rotation_deg": round(float(math.degrees(c.sigma_rotation)), 5)})
    doc["report"] = report.as_dict()
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def read_extrinsics(path: str | Path, names: list[str], key: str = "vision.calibration.file") -> dict[str, np.ndarray]:
    """name -> 4×4 X_WC from a file of `write_extrinsics`; raises ConfigError naming `key` for a
    missing file, a camera of `names` not in it, or a pose that is not a finite rigid transform."""
    import yaml

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{key}: no such file {str(p)!r} (write one with hrc-drake calibrate)")
    try:
        doc = yaml.safe_load(p.read_text())
        entries = {c["name"]: c for c in doc["cameras"]}
    except Exception as e:  # noqa: BLE001 - any malformed file is the same user error
        raise ConfigError(f"{key}: {str(p)!r} is not an extrinsics file ({type(e).__name__}: {e})") from None
    out = {}
    for n in names:
        if n not in entries:
            raise ConfigError(f"{key}: {str(p)!r} has no camera {n!r} (it has {', '.join(entries)})")
        e = entries[n]
        try:
            X = np.eye(4)
            X[:3, :3] = np.asarray(e["rotation"], float).reshape(3, 3)
            X[:3, 3] = np.asarray(e["translation"], float).reshape(3)
        except Exception as err:  # noqa: BLE001
            raise ConfigError(f"{key}: camera {n!r}: bad pose ({err})") from None
        R = X[:3, :3]
        if not np.all(np.isfinite(X)) or np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
            raise ConfigError(f"{key}: camera {n!r}: the pose is not a finite rigid transform")
        out[n] = X
    return out
