"""`add_vision`: the whole vision pipeline of a workpiece added to a diagram (000 §1.3.2, §2.1,
§5.1): the depth cameras, the camera network and the workpiece pose estimator, either in the
diagram (VisionConfig.pipeline = "inline": RgbdSensors + CameraNetwork,
hrc_drake/perception/camera_network.py, + WorkpiecePoseEstimator,
hrc_drake/perception/workpiece_pose_estimator.py) or as one VisionPipeline that does the same
rendering, cloud and registration in a worker process (pipeline = "process",
hrc_drake/perception/vision_worker.py), plus the ground-truth PoseErrorMonitor for logging.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RigidBody
from pydrake.systems.framework import DiagramBuilder, OutputPort

from hrc_drake.config import ConfigError
from hrc_drake.perception.camera_calibration import (CalibrationReference, calibrate_cameras, read_extrinsics,
                                                    reference_meshes)
from hrc_drake.perception.camera_network import (add_camera_network, camera_specs, model_params, refine_params,
                                                 tracker_params, true_camera_poses)
from hrc_drake.perception.perception_proxies import replace_body_mesh, replace_round_primitives
from hrc_drake.perception.vision_config import VisionConfig
from hrc_drake.perception.vision_worker import PipelineSpec, VisionPipeline, perception_geometries
from hrc_drake.perception.workpiece_pose_estimator import (ExtrinsicErrorMonitor, PoseErrorMonitor,
                                                           WorkpiecePoseEstimator)
from hrc_drake.vision.workpiece_model import cached_model


def mesh_arrays(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of a mesh given as an object with .vertices/.triangles (e.g.
    DoorPanelMesh, open3d TriangleMesh) or a (vertices, triangles) pair."""
    if isinstance(mesh, tuple):
        v, t = mesh
    else:
        v, t = mesh.vertices, mesh.triangles
    return np.asarray(v, float), np.asarray(t, np.int64)


def nominal_pose(plant: MultibodyPlant, body: RigidBody, cfg: VisionConfig) -> RigidTransform:
    if cfg.nominal_pose:
        p = np.asarray(cfg.nominal_pose, float)
        return RigidTransform(RollPitchYaw(p[3:]), p[:3])
    ctx = plant.CreateDefaultContext()
    return plant.EvalBodyPoseInWorld(ctx, body)


def add_vision(builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph, workpiece_body: RigidBody,
               mesh: Any, cfg: VisionConfig, reference: CalibrationReference | None = None,
               log=None) -> dict[str, Any]:
    """Camera network + pose estimator for `workpiece_body` (plant finalized).

    `mesh` is the workpiece mesh in the body frame (= frame O; an object with .vertices and
    .triangles, e.g. hrc_drake.workpieces.door_panel.door_panel(), or a (V, T) pair). The body's
    visual geometry must render in VTK: an OBJ needs vertex normals ("vn" lines; see
    hrc_drake.vision.mesh_obj.write_obj_with_normals). Returns the output ports:
    "X_WO" (abstract RigidTransform), "valid", "fitness", "inlier_rmse", "age", "stale",
    "usable" (= 1 − stale), "pose" (6), "diagnostics" (see workpiece_pose_estimator.DIAGNOSTICS),
    "cloud" (abstract PointCloudFrame), "num_points", "camera_ok", "camera_wall_ms", and, from
    the ground truth for logging only, "pose_error" (5) and "X_true" (6).

    Camera extrinsics (cfg.calibration.mode): "none": the believed poses are the true ones moved
    by cfg.calibration_error; "robot": hrc_drake/perception/camera_calibration.py runs first, with
    `reference` (the arm to move; required), in this scene as the cameras will render it, and its
    result is the believed poses (its CalibrationReport is returned as "calibration"; `log`
    takes its progress lines); "file": the poses of cfg.calibration.file.

    A controller's "vision_valid" input should take "usable" (it drops to 0 once the estimate is
    older than cfg.stale_time); "valid" only says whether the last frame was registered.

    "initialize" (not a port): a function of the root context that acquires the workpiece from a
    frame captured at the context's time (global registration) and stores it as the estimate,
    as a camera network that runs before the robot program starts; call it after setting the
    initial state (otherwise there is no estimate, i.e. "usable" = 0, until the first frame has
    been registered, ~1/rate_hz later).

    cfg.pipeline = "process": one VisionPipeline (hrc_drake/perception/vision_worker.py) instead of
    the RgbdSensors, the CameraNetwork and the estimator, with the same ports (its "cloud" carries
    no points) plus "wait_ms" and "worker" (restarts, died, exit code, down: a dead worker process
    is a fault, handled as all cameras blocked, and restarted); the perception geometry is copied
    to the worker here, so register all of it (e.g. moving occluders) before calling add_vision.
    """
    cfg.validate()
    if not plant.is_finalized():
        raise ValueError("add_vision: finalize the plant first (the nominal pose comes from its default context)")
    V, T = mesh_arrays(mesh)
    if cfg.perception_proxies:
        replace_round_primitives(scene_graph, plant.get_source_id(), cfg.proxy_segments)
    if cfg.workpiece_render_triangles > 0:
        replace_body_mesh(scene_graph, plant, workpiece_body, V, T, cfg.workpiece_render_triangles)
    X_WO_nom = nominal_pose(plant, workpiece_body, cfg)
    X_OW = X_WO_nom.inverse()
    specs = camera_specs(cfg)
    view_points_O = np.array([X_OW.multiply(c.X_WC_calibrated[:3, 3]) for c in specs])
    report = None
    if cfg.calibration.mode == "robot":
        if reference is None:
            raise ConfigError("vision.calibration.mode: 'robot' needs a cell that says which robot the calibration "
                              "moves; use 'none' or 'file' here")
        report = calibrate_cameras(plant, scene_graph, cfg, specs, reference, workpiece_body, V, T, view_points_O,
                                   X_WO_nom.GetAsMatrix4(), log)
        specs = camera_specs(cfg, report.believed())
    elif cfg.calibration.mode == "file":
        specs = camera_specs(cfg, read_extrinsics(cfg.calibration.file, [c.name for c in cfg.camera_list()]))
    view_points_O = np.array([X_OW.multiply(c.X_WC_calibrated[:3, 3]) for c in specs])
    ref_fids, ref_meshes = (reference_meshes(plant, scene_graph, reference.instances) if reference is not None
                            else ([], []))
    refine = refine_params(cfg)
    events = []
    if cfg.pipeline == "process":
        frame_ids, geoms = perception_geometries(scene_graph)
        spec = PipelineSpec(frames=[str(f) for f in frame_ids], geometries=geoms, cfg=cfg, cameras=specs,
                            vertices=V, triangles=T, view_points_O=view_points_O,
                            reference_frames=[frame_ids.index(f) for f in ref_fids], reference=ref_meshes)
        est = builder.AddSystem(VisionPipeline(spec, frame_ids, X_WO_nom))
        est.set_name("vision_pipeline")
        builder.Connect(scene_graph.get_query_output_port(), est.GetInputPort("query"))
        net = est
        extra = {"wait_ms": est.GetOutputPort("wait_ms"), "worker": est.GetOutputPort("worker")}
    else:
        net, sensors = add_camera_network(builder, scene_graph, cfg, specs=specs,
                                          reference_frame_ids=ref_fids if refine is not None else None,
                                          extrinsics_input=True)
        model = cached_model(V, T, view_points_O, model_params(cfg))
        est = builder.AddSystem(WorkpiecePoseEstimator(model, tracker_params(cfg), cfg.period, cfg.stale_time,
                                                       X_WO_nom, cfg.extrapolate,
                                                       X_WC=[c.X_WC_calibrated for c in specs], refine=refine,
                                                       reference=ref_meshes))
        est.set_name("workpiece_pose_estimator")
        builder.Connect(net.GetOutputPort("cloud"), est.GetInputPort("cloud"))
        builder.Connect(est.GetOutputPort("extrinsics"), net.GetInputPort("extrinsics"))
        events = _bump_events(cfg, specs, sensors)
        extra = {}
    ext_mon = builder.AddSystem(ExtrinsicErrorMonitor(len(specs), lambda t: true_camera_poses(specs, cfg.faults, t),
                                                      X_WO_nom.translation()))
    ext_mon.set_name("camera_extrinsic_error")
    builder.Connect(est.GetOutputPort("extrinsics"), ext_mon.GetInputPort("extrinsics"))
    mon = builder.AddSystem(PoseErrorMonitor(workpiece_body.index()))
    mon.set_name("workpiece_pose_error")
    builder.Connect(est.GetOutputPort("X_WO"), mon.GetInputPort("X_WO"))
    builder.Connect(plant.get_body_poses_output_port(), mon.GetInputPort("body_poses"))
    ports = {n: est.GetOutputPort(n) for n in ("X_WO", "valid", "fitness", "inlier_rmse", "age", "stale", "usable",
                                               "pose", "diagnostics")}
    if cfg.pipeline == "process":
        def initialize(root_context) -> None:
            est.acquire(est.GetMyMutableContextFromRoot(root_context))
    else:
        def initialize(root_context) -> None:
            nc = net.GetMyMutableContextFromRoot(root_context)
            frame = net.capture(nc)
            net.set_frame(nc, frame)
            est.acquire(est.GetMyMutableContextFromRoot(root_context), frame)
    ports["initialize"] = initialize
    ports.update(cloud=net.GetOutputPort("cloud"), num_points=net.GetOutputPort("num_points"),
                 camera_ok=net.GetOutputPort("camera_ok"), camera_wall_ms=net.GetOutputPort("wall_ms"),
                 pose_error=mon.GetOutputPort("error"), X_true=mon.GetOutputPort("X_true"), **extra)
    ports["calibration"] = report
    ports["cameras"] = specs
    ports["extrinsic_error"] = ext_mon.GetOutputPort("error")
    ports["refine_ms"] = ext_mon.GetOutputPort("refine_ms")
    ports["events"] = events
    return ports


def _bump_events(cfg: VisionConfig, specs, sensors) -> list:
    """(t, callback(root context)) that move the in-diagram RgbdSensors to the bumped true poses
    (camera fault kind "bump"; the vision worker moves its own sensors)."""
    out = []
    for t in sorted({f.t_start for f in cfg.faults if f.kind == "bump"}):
        def move(root_context, t=t) -> None:
            for sensor, X in zip(sensors, true_camera_poses(specs, cfg.faults, t)):
                sensor.SetX_PB(sensor.GetMyMutableContextFromRoot(root_context), RigidTransform(X))
        out.append((float(t), move))
    return out
