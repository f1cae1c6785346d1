"""The camera network and pose estimator as Drake systems (000 §1.3.2, §2.1, §5.1): headless VTK
depth rendering, the one-frame delay, accuracy on a static and a moving panel, one camera
blocked, all cameras blocked (stale) and re-acquisition by global registration, the extrapolated
output, perception proxies and the configuration."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.geometry import Box, Capsule, Mesh, Sphere
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from hrc_drake.config import ConfigError
from hrc_drake.perception.add_vision import add_vision
from hrc_drake.perception.camera_network import add_camera_network, camera_specs, intrinsics, tracker_params
from hrc_drake.perception.vision_config import CameraConfig, CameraFaultConfig, VisionConfig
from hrc_drake.perception.workpiece_pose_estimator import DIAGNOSTICS, WorkpiecePoseEstimator
from hrc_drake.perception.perception_proxies import replace_round_primitives
from hrc_drake.vision.pinhole import raycast_depth
from hrc_drake.vision.mesh_obj import write_obj_with_normals
from hrc_drake.vision.tracker import MODE_GLOBAL, MODE_TRACK
from hrc_drake.workpieces.door_panel import door_panel

T_CAM = 1.0 / 30.0
X0 = RigidTransform([0.75, 0.0, 0.28])          # the sanding cell's panel pose
V_MOVE = np.array([0.10, 0.05, 0.0])            # m/s during [1, 2) s
W_MOVE = 0.2                                    # rad/s about the vertical
X_JUMP = RigidTransform(RollPitchYaw(0.0, 0.0, np.deg2rad(25.0)), [0.87, -0.10, 0.28])  # at 2.6 s
D = {n: i for i, n in enumerate(DIAGNOSTICS)}


def _panel_plant(builder, obj_path, extra_visuals=()):
    plant, sg = AddMultibodyPlantSceneGraph(builder, 0.001)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    body = plant.AddRigidBody("panel", SpatialInertia.SolidBoxWithMass(12.0, 1.0, 0.8, 0.05))
    plant.RegisterVisualGeometry(body, RigidTransform(), Mesh(str(obj_path)), "panel", np.array([.6, .6, .7, 1]))
    w = plant.world_body()
    plant.RegisterVisualGeometry(w, RigidTransform([0.3, 0, -0.01]), Box(3, 3, 0.02), "floor", np.array([.5, .5, .5, 1]))
    plant.RegisterVisualGeometry(w, RigidTransform([0.75, 0, 0.1]), Box(0.08, 0.08, 0.16), "column", np.array([.5, .5, .5, 1]))
    for name, X, shape in extra_visuals:
        plant.RegisterVisualGeometry(w, X, shape, name, np.array([.4, .4, .4, 1]))
    plant.Finalize()
    plant.SetDefaultFloatingBaseBodyPose(body, X0)
    return plant, sg, body


@pytest.fixture(scope="module")
def obj_path(tmp_path_factory):
    m = door_panel()
    return write_obj_with_normals(m.vertices, m.triangles, tmp_path_factory.mktemp("panel") / "door_panel.obj")


# ----------------------------------------------------------------------------- rendering
def test_vtk_depth_renders_headless_and_matches_the_pinhole_model(obj_path):
    """Drake's VTK depth image (no display) equals an exact ray cast with our pixel convention."""
    import open3d as o3d

    b = DiagramBuilder()
    plant, sg, body = _panel_plant(b, obj_path)
    cfg = VisionConfig()
    net, sensors = add_camera_network(b, sg, cfg)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    m = door_panel()
    X = X0.GetAsMatrix4()
    scene = o3d.t.geometry.RaycastingScene()
    tm = o3d.t.geometry.TriangleMesh()
    tm.vertex.positions = o3d.core.Tensor((m.vertices @ X[:3, :3].T + X[:3, 3]).astype(np.float32))
    tm.triangle.indices = o3d.core.Tensor(m.triangles.astype(np.int32))
    scene.add_triangles(tm)
    intr = intrinsics(cfg)
    for s, spec in zip(sensors, camera_specs(cfg)):
        img = np.asarray(s.depth_image_32F_output_port().Eval(s.GetMyContextFromRoot(ctx)).data).reshape(424, 512)
        ref = raycast_depth(scene, intr, spec.X_WC)
        both = np.isfinite(ref) & np.isfinite(img) & (ref > 0)
        assert both.sum() > 10000
        assert np.percentile(np.abs(img[both] - ref[both]), 99) < 2e-4


def test_perception_proxies_keep_the_silhouette_and_depth():
    def render(proxy: bool) -> np.ndarray:
        b = DiagramBuilder()
        plant, sg = AddMultibodyPlantSceneGraph(b, 0.001)
        plant.RegisterVisualGeometry(plant.world_body(), RigidTransform([0.75, 0.0, 0.3]), Sphere(0.08), "s",
                                     np.array([.5, .5, .5, 1]))
        plant.RegisterVisualGeometry(plant.world_body(), RigidTransform(RotationMatrix.MakeXRotation(1.2), [0.7, 0.3, 0.4]),
                                     Capsule(0.05, 0.3), "c", np.array([.5, .5, .5, 1]))
        plant.Finalize()
        if proxy:
            assert replace_round_primitives(sg, plant.get_source_id(), 32) == 2
        _, sensors = add_camera_network(b, sg, VisionConfig())
        d = b.Build()
        ctx = d.CreateDefaultContext()
        s = sensors[0]
        return np.asarray(s.depth_image_32F_output_port().Eval(s.GetMyContextFromRoot(ctx)).data).reshape(424, 512)

    a, p = render(False), render(True)
    ha, hp = np.isfinite(a), np.isfinite(p)
    assert ha.sum() > 2000
    assert np.sum(ha != hp) < 0.02 * ha.sum()           # silhouettes agree to a thin rim
    both = ha & hp
    assert np.median(np.abs(a[both] - p[both])) < 5e-4 and np.percentile(np.abs(a[both] - p[both]), 95) < 2e-3


# ----------------------------------------------------------------------------- the scenario
@pytest.fixture(scope="module")
def scenario(obj_path):
    """Static [0, 1) s, moving [1, 2), cam0 blocked [2, 2.5), all blocked [2.5, 3.0) while the panel
    is moved (2.6 s), re-acquisition [3.0, 3.7)."""
    b = DiagramBuilder()
    plant, sg, body = _panel_plant(b, obj_path)
    cfg = VisionConfig(faults=[CameraFaultConfig(camera="cam0", t_start=2.0, t_end=2.5),
                               CameraFaultConfig(camera="all", t_start=2.5, t_end=3.0)])
    ports = add_vision(b, plant, sg, body, door_panel(), cfg)
    est = ports["X_WO"].get_system()
    ex = b.AddSystem(WorkpiecePoseEstimator(est.model, tracker_params(cfg), cfg.period, cfg.stale_time, X0,
                                            extrapolate=True))
    b.Connect(ports["cloud"], ex.GetInputPort("cloud"))
    names = ["pose", "diagnostics", "valid", "stale", "usable", "age", "fitness", "X_true", "pose_error",
             "camera_ok", "num_points", "camera_wall_ms"]
    logs = {n: LogVectorOutput(ports[n], b, T_CAM) for n in names}
    logs["pose_extrapolated"] = LogVectorOutput(ex.GetOutputPort("pose"), b, T_CAM)
    d = b.Build()
    sim = Simulator(d)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyContextFromRoot(ctx)
    sim.AdvanceTo(1.0)
    plant.SetFreeBodySpatialVelocity(context=pc, body=body, V_JpJc=SpatialVelocity([0, 0, W_MOVE], V_MOVE))
    sim.AdvanceTo(2.0)
    plant.SetFreeBodySpatialVelocity(context=pc, body=body, V_JpJc=SpatialVelocity(np.zeros(3), np.zeros(3)))
    X_stop = plant.EvalBodyPoseInWorld(pc, body)
    sim.AdvanceTo(2.6)
    plant.SetFreeBodyPose(pc, body, X_JUMP)
    sim.AdvanceTo(3.7)
    out = {n: lg.FindLog(ctx).data().T for n, lg in logs.items()}
    out["t"] = logs["pose"].FindLog(ctx).sample_times()
    out["X_stop"] = X_stop
    return out


def _R(rpy):
    return RotationMatrix(RollPitchYaw(rpy)).matrix()


def _registration_errors(sc, mask):
    """Estimate vs the true pose at the capture time of its image (mm, deg)."""
    t = sc["t"]
    out = []
    for k in np.flatnonzero(mask):
        t_est = sc["diagnostics"][k, D["t_estimate"]]
        m = int(round(t_est / T_CAM))
        assert abs(t[m] - t_est) < 1e-6
        p, q = sc["pose"][k], sc["X_true"][m]
        R = _R(p[3:]) @ _R(q[3:]).T
        out.append((1e3 * np.linalg.norm(p[:3] - q[:3]), np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))))
    return np.array(out)


def test_one_frame_delay_and_camera_rate(scenario):
    t, dg = scenario["t"], scenario["diagnostics"]
    valid = scenario["valid"][:, 0] > 0.5
    # Acquired from the first frame (captured at t = 0) at the second update (t = T).
    k_first = int(np.argmax(valid))
    assert t[k_first] <= 3 * T_CAM + 1e-9
    assert dg[k_first, D["mode"]] == MODE_GLOBAL and dg[k_first, D["t_estimate"]] == pytest.approx(0.0)
    # Every camera frame is processed exactly once, one frame after capture: the logged sample at
    # t_k (taken before the updates at t_k) holds the estimate of the image captured at t_(k-2).
    good = valid & (t < 2.0)
    assert np.allclose(dg[good, D["frame"]], np.round(t[good] / T_CAM) - 2)
    assert np.allclose(scenario["age"][good, 0], 2 * T_CAM, atol=1e-6)
    assert np.all(scenario["stale"][good, 0] == 0) and np.all(scenario["usable"][good, 0] == 1)


def test_static_panel_accuracy(scenario):
    t = scenario["t"]
    mask = (t > 0.2) & (t < 1.0)
    assert np.all(scenario["valid"][mask, 0] == 1)
    e = _registration_errors(scenario, mask)
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)
    assert np.all(scenario["fitness"][mask, 0] > 0.9)
    assert np.all(scenario["diagnostics"][mask, D["eig_min"]] > 0.01)


def test_moving_panel_is_tracked_without_reset(scenario):
    t, dg = scenario["t"], scenario["diagnostics"]
    mask = (t > 1.1) & (t < 2.0)
    assert np.all(scenario["valid"][mask, 0] == 1)
    assert np.all(dg[mask, D["mode"]] == MODE_TRACK) and np.all(dg[mask, D["num_global"]] == 1)
    e = _registration_errors(scenario, mask)
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)
    # Against the current truth the held estimate lags by two frames: ~|v|·2T (7.5 mm here);
    # the extrapolated output removes most of it once the velocity window (4 frames) has seen
    # only the motion (the velocity steps at 1.0 s here).
    lag = 1e3 * scenario["pose_error"][mask, 0]
    speed = np.linalg.norm(V_MOVE)
    assert np.median(lag) == pytest.approx(1e3 * speed * 2 * T_CAM, rel=0.25)
    steady = mask & (t > 1.0 + 7 * T_CAM)
    ext = 1e3 * np.linalg.norm(scenario["pose_extrapolated"][steady, :3] - scenario["X_true"][steady, :3], axis=1)
    assert np.median(ext) < 0.1 * np.median(lag) and ext.max() < 1.0


def test_one_camera_blocked_keeps_tracking(scenario):
    t = scenario["t"]
    mask = (t > 2.1) & (t < 2.5)
    assert np.all(scenario["camera_ok"][mask, 0] == 0) and np.all(scenario["camera_ok"][mask, 1:] == 1)
    assert np.all(scenario["valid"][mask, 0] == 1)
    e = _registration_errors(scenario, mask)
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)


def test_all_cameras_blocked_goes_stale_then_reacquires(scenario):
    t, dg = scenario["t"], scenario["diagnostics"]
    stale = scenario["stale"][:, 0] > 0.5
    blocked = (t > 2.5 + 2.5 * T_CAM) & (t < 3.0)
    assert np.all(scenario["valid"][blocked, 0] == 0) and np.all(scenario["camera_ok"][blocked] == 0)
    # Stale exactly once the held estimate is older than stale_time (0.2 s).
    age = scenario["age"][:, 0]
    assert np.array_equal(stale[blocked], age[blocked] > 0.2)
    assert stale[(t > 2.8) & (t < 3.0)].all() and not stale[(t > 2.1) & (t < 2.55)].any()
    assert np.all(scenario["usable"][stale, 0] == 0)
    # The estimate is held while blocked (the panel was moved at 2.6 s: it is now wrong, and stale).
    held = scenario["pose"][blocked]
    assert np.ptp(held, axis=0).max() < 1e-9
    assert np.linalg.norm(held[0, :3] - scenario["X_stop"].translation()) < 1e-3
    # Re-acquired by global registration within a few frames of the cameras coming back.
    after = t >= 3.0
    k = np.flatnonzero(after & (scenario["valid"][:, 0] > 0.5))[0]
    assert t[k] < 3.0 + 5 * T_CAM
    assert dg[k, D["mode"]] == MODE_GLOBAL and dg[k, D["num_global"]] == 2
    mask = after & (t > t[k])
    assert np.all(scenario["valid"][mask, 0] == 1) and not stale[mask].any()
    e = _registration_errors(scenario, mask & (t > 3.2))
    assert e[:, 0].max() < 1.0 and e[:, 1].max() < 0.5, e.max(axis=0)
    jump = scenario["pose"][mask][-1, :3] - X_JUMP.translation()
    assert np.linalg.norm(jump) < 1e-3


# ----------------------------------------------------------------------------- configuration
def test_vision_config_yaml_and_validation():
    text = yaml_dump_typed(VisionConfig())
    cfg = yaml_load_typed(schema=VisionConfig, data=text, defaults=VisionConfig())
    cfg.validate()
    assert len(cfg.camera_list()) == 3
    cfg = yaml_load_typed(schema=VisionConfig, data="""
cameras:
  - {name: left, position: [0.5, 1.4, 1.3], target: [0.75, 0, 0.25]}
  - {name: right, position: [0.5, -1.4, 1.3], target: [0.75, 0, 0.25]}
faults:
  - {camera: left, t_start: 1.0, t_end: 2.0}
  - {camera: all, t_start: 3.0, t_end: 3.5, kind: mask, region: [0.0, 0.0, 0.5, 1.0]}
""", defaults=VisionConfig())
    cfg.validate()
    assert [c.name for c in cfg.camera_list()] == ["left", "right"]

    def bad(key: str, **kw) -> None:
        c = VisionConfig(**{k: v for k, v in kw.items() if k in VisionConfig.__dataclass_fields__})
        for k, v in kw.items():
            if "." in k:
                obj, attr = k.split(".")
                setattr(getattr(c, obj), attr, v)
        with pytest.raises(ConfigError, match=key):
            c.validate()

    bad("vision.rate_hz", rate_hz=0.0)
    bad("vision.stale_time", stale_time=0.01)
    bad("vision.faults\\[0\\].camera", faults=[CameraFaultConfig(camera="nope")])
    bad("vision.faults\\[0\\].region", faults=[CameraFaultConfig(kind="mask", region=[0.5, 0, 0.2, 1])])
    bad("vision.cameras\\[0\\]", cameras=[CameraConfig(name="a", position=[0.75, 0, 2.0], target=[0.75, 0, 0.25])])
    bad("vision.noise.dropout", **{"noise.dropout": 1.5})
    bad("vision.registration.coarse_gate/fine_gate", **{"registration.fine_gate": 0.05})
    bad("vision.registration.min_coverage", **{"registration.min_coverage": 2.0})


# ----------------------------------------------------------------------------- faults, noise system
def _constant_image_network(cfg: VisionConfig):
    """CameraNetwork fed a constant flat depth image (1.5 m) on every camera input."""
    from pydrake.common.value import Value
    from pydrake.systems.primitives import ConstantValueSource
    from pydrake.systems.sensors import ImageDepth32F

    from hrc_drake.perception.camera_network import CameraNetwork

    img = ImageDepth32F(512, 424)
    img.mutable_data[:] = 1.5
    b = DiagramBuilder()
    specs = camera_specs(cfg)
    net = b.AddSystem(CameraNetwork(specs, intrinsics(cfg), cfg.noise, (np.full(3, -10.0), np.full(3, 10.0)), 0.0,
                                    cfg.period, 1, cfg.faults))
    for i in range(len(specs)):
        src = b.AddSystem(ConstantValueSource(Value(img)))
        b.Connect(src.get_output_port(), net.depth_input_port(i))
    d = b.Build()
    sim = Simulator(d)
    return net, sim


def test_camera_faults_block_and_mask_pixels():
    from hrc_drake.vision.depth_noise import DepthNoiseConfig

    cfg = VisionConfig(noise=DepthNoiseConfig(enabled=False),
                       faults=[CameraFaultConfig(camera="cam1", t_start=0.1, t_end=0.2),
                               CameraFaultConfig(camera="cam2", t_start=0.1, t_end=0.2, kind="mask",
                                                 region=[0.0, 0.0, 0.5, 1.0])])
    net, sim = _constant_image_network(cfg)
    sim.AdvanceTo(0.05)
    n0 = np.asarray(net.GetOutputPort("num_points").Eval(net.GetMyContextFromRoot(sim.get_context())))
    assert np.all(n0[1:] == 512 * 424)                  # flat image, no crop, no noise: every pixel
    sim.AdvanceTo(0.15)
    ctx = net.GetMyContextFromRoot(sim.get_context())
    n1 = np.asarray(net.GetOutputPort("num_points").Eval(ctx))
    ok = np.asarray(net.GetOutputPort("camera_ok").Eval(ctx))
    assert n1[1] == 512 * 424 and n1[2] == 0 and n1[3] == 256 * 424
    assert list(ok) == [1.0, 0.0, 1.0]
    sim.AdvanceTo(0.25)
    n2 = np.asarray(net.GetOutputPort("num_points").Eval(net.GetMyContextFromRoot(sim.get_context())))
    assert np.all(n2[1:] == 512 * 424)


def test_depth_noise_system_on_an_image():
    from pydrake.common.value import Value
    from pydrake.systems.primitives import ConstantValueSource
    from pydrake.systems.sensors import ImageDepth32F

    from hrc_drake.perception.depth_noise import DepthNoise
    from hrc_drake.vision.depth_noise import DepthNoiseConfig

    img = ImageDepth32F(64, 48)
    img.mutable_data[:] = 2.0
    img.mutable_data[:, :10] = np.inf
    b = DiagramBuilder()
    src = b.AddSystem(ConstantValueSource(Value(img)))
    cfg = DepthNoiseConfig(edge_dropout=0.0, quantization=0.0, dropout=0.1)
    dn = b.AddSystem(DepthNoise(cfg, 64, 48))
    b.Connect(src.get_output_port(), dn.get_input_port())
    d = b.Build()
    ctx = d.CreateDefaultContext()
    out = np.asarray(dn.get_output_port().Eval(dn.GetMyContextFromRoot(ctx)).data).reshape(48, 64)
    assert np.all(np.isinf(out[:, :10]))
    meas = out[:, 10:]
    lost = meas == 0.0
    assert 0.05 < lost.mean() < 0.15
    assert np.std(meas[~lost] - 2.0) == pytest.approx(cfg.sigma(2.0), rel=0.15)
