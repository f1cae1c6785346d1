"""Shared by the perception tests: the door panel at the sanding cell's pose (X0) on a plant with a
floor and the stand's column (`_panel_plant`), and its OBJ file (`obj_path`, once per session)."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Box, Mesh
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia

from hrc_drake.vision.mesh_obj import write_obj_with_normals
from hrc_drake.workpieces.door_panel import door_panel


X0 = RigidTransform([0.75, 0.0, 0.28])          # the sanding cell's panel pose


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


@pytest.fixture(scope="session", name="X0")
def x0_fixture():
    return X0


@pytest.fixture(scope="session", name="_panel_plant")
def panel_plant_fixture():
    return _panel_plant


@pytest.fixture(scope="session")
def obj_path(tmp_path_factory):
    m = door_panel()
    return write_obj_with_normals(m.vertices, m.triangles, tmp_path_factory.mktemp("panel") / "door_panel.obj")
