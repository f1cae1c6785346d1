"""Perception proxies (hrc_drake/perception/perception_proxies.py): round primitives replaced for
the depth cameras keep the silhouette and the depth."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Capsule, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.perception.camera_network import add_camera_network
from hrc_drake.perception.perception_proxies import replace_round_primitives
from hrc_drake.perception.vision_config import VisionConfig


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
