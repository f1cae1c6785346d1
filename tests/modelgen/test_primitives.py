"""Shape primitives of the generated models (hrc_drake/modelgen/primitives.py): inertias, volumes,
axis orientations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw
from pydrake.multibody.tree import UnitInertia

from hrc_drake.modelgen.model import Shape
from hrc_drake.modelgen.primitives import axis_rpy, shape_volume, solid_principal_inertia


@pytest.mark.parametrize(
    "shape, unit",
    [
        (Shape("box", size=(0.3, 0.2, 0.1)), UnitInertia.SolidBox(0.3, 0.2, 0.1)),
        (Shape("cylinder", radius=0.05, length=0.3), UnitInertia.SolidCylinder(0.05, 0.3, [0, 0, 1])),
        (Shape("capsule", radius=0.09, length=0.455), UnitInertia.SolidCapsule(0.09, 0.455, [0, 0, 1])),
        (Shape("sphere", radius=0.121), UnitInertia.SolidSphere(0.121)),
    ],
)
def test_solid_inertia_matches_drake(shape, unit):
    mass = 2.5
    moments = np.array(solid_principal_inertia(shape, mass))
    np.testing.assert_allclose(moments, mass * np.diag(unit.CopyToFullMatrix3()), rtol=1e-12)


def test_volumes_and_axis_rpy():
    assert shape_volume(Shape("capsule", radius=1.0, length=2.0)) == pytest.approx(2 * math.pi + 4 / 3 * math.pi)
    rng = np.random.default_rng(0)
    for u in [(1, 0, 0), (0, -1, 0), (0, 0, -1)] + [tuple(rng.normal(size=3)) for _ in range(5)]:
        rpy = [float(v) for v in axis_rpy(u)]
        z = RollPitchYaw(rpy).ToRotationMatrix().matrix()[:, 2]
        np.testing.assert_allclose(z, np.array(u) / np.linalg.norm(u), atol=1e-12)
