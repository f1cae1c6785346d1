"""Loading the robot models (hrc_drake/robots/loading.py): the package and its URLs, poses, names and
several instances."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from hrc_drake.modelgen.generate import DEFAULT_MODELS_DIR, PACKAGE_NAME
from hrc_drake.robots.loading import ROBOTS, add_package, add_robot, package_map_path


def test_package_xml_and_urls():
    assert package_map_path() == DEFAULT_MODELS_DIR / "package.xml"
    assert f"<name>{PACKAGE_NAME}</name>" in package_map_path().read_text()
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    add_package(parser)
    add_package(parser)  # idempotent
    for info in ROBOTS.values():
        assert Path(parser.package_map().ResolveUrl(info.url)).is_file()


def test_add_robot_pose_name_and_two_instances():
    plant = MultibodyPlant(0.001)
    parser = Parser(plant)
    X_WB = RigidTransform(RollPitchYaw(0, 0, 0.5), [1.0, 2.0, 0.3])
    a = add_robot(plant, parser, "kr6", X_WB=X_WB)
    b = add_robot(plant, parser, "kr6", name="kr6_second")
    c = add_robot(plant, parser, "iiwa14", name="wr")
    plant.Finalize()
    assert plant.GetModelInstanceName(a) == "kr6_r900_sixx"
    assert plant.GetModelInstanceName(b) == "kr6_second"
    assert plant.GetModelInstanceName(c) == "wr"
    context = plant.CreateDefaultContext()
    X = plant.CalcRelativeTransform(context, plant.world_frame(), plant.GetFrameByName("base_link", a))
    np.testing.assert_allclose(X.GetAsMatrix4(), X_WB.GetAsMatrix4(), atol=1e-15)
    assert plant.num_positions() == 6 + 6 + 7
    with pytest.raises(ValueError):
        add_robot(MultibodyPlant(0.0), Parser(MultibodyPlant(0.0)), "ur5")
