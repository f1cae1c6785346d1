"""The camera network (hrc_drake/perception/camera_network.py): Kinect-like intrinsics, headless VTK
depth rendering matching the pinhole model, camera faults blocking and masking pixels."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.perception.camera_network import add_camera_network, camera_specs, intrinsics
from hrc_drake.perception.vision_config import CameraFaultConfig, VisionConfig
from hrc_drake.vision.pinhole import raycast_depth
from hrc_drake.workpieces.door_panel import door_panel


CFG = VisionConfig()


def test_kinect_intrinsics_field_of_view():
    intr = intrinsics(CFG)
    assert (intr.width, intr.height) == (512, 424)
    assert np.degrees(intr.fov_x) == pytest.approx(70.0, abs=0.5)
    assert np.degrees(intr.fov_y) == pytest.approx(60.0, abs=0.5)
    # The centre of the image (between the two middle pixels) is the optical axis.
    assert np.allclose(intr.rays[211:213, 255:257, :2].mean(axis=(0, 1)), 0.0, atol=1e-12)


def test_vtk_depth_renders_headless_and_matches_the_pinhole_model(obj_path, _panel_plant, X0):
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
