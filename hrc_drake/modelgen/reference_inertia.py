"""Reference joint inertias behind the generated PD gains (uses pydrake).

For each robot, the generator's ``REFERENCE_INERTIA`` is the diagonal of the mass matrix
(including reflected rotor inertia, where the model has it) at ``REFERENCE_CONFIGURATION`` with a
reference payload ``REFERENCE_PAYLOAD`` = (mass, radius, length): a uniform solid cylinder whose
axis is the tool axis, starting at the payload mounting face (``PAYLOAD_MOUNT``). The gains are
p = I ω², d = 2 ζ I ω (``from_data.pd_actuator``).

``python -m hrc_drake.modelgen.reference_inertia`` prints the values computed from a fresh
generation, to paste into the generators after a change of masses; tests/modelgen/test_models.py checks
that the committed values still match.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia, UnitInertia

from hrc_drake.modelgen.generate import ROBOT_GENERATORS
from hrc_drake.modelgen.urdf import to_urdf
from hrc_drake.robots.robot_data import actuated_joint_names

#: Robot -> (frame whose z axis is the tool axis, offset of the mounting face along it, m).
PAYLOAD_MOUNT: dict[str, tuple[str, float]] = {
    "kr6": ("tool0", 0.0),
    "iiwa14": ("iiwa_adapter_face", 0.0),
    "sawyer": ("right_hand", 0.0),
}

_BASE = {"kr6": "base_link", "iiwa14": "base", "sawyer": "base"}


def reference_inertia(robot: str) -> dict[str, float]:
    """Mass-matrix diagonal (kg·m²) per actuated joint at the reference configuration with the
    reference payload, from a fresh generation of ``robot``'s model."""
    module = ROBOT_GENERATORS[robot]
    plant = MultibodyPlant(0.0)
    (instance,) = Parser(plant).AddModelsFromString(to_urdf(module.build()), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(_BASE[robot], instance))
    mass, radius, length = module.REFERENCE_PAYLOAD
    payload = plant.AddRigidBody(
        "reference_payload",
        instance,
        SpatialInertia(mass, np.zeros(3), UnitInertia.SolidCylinder(radius, length, [0.0, 0.0, 1.0])),
    )
    frame, offset = PAYLOAD_MOUNT[robot]
    plant.WeldFrames(
        plant.GetFrameByName(frame, instance), payload.body_frame(), RigidTransform([0.0, 0.0, offset + length / 2])
    )
    plant.Finalize()
    context = plant.CreateDefaultContext()
    joints = [plant.GetJointByName(name, instance) for name in actuated_joint_names(robot)]
    q = np.zeros(plant.num_positions())
    for joint, value in zip(joints, module.REFERENCE_CONFIGURATION):
        q[joint.position_start()] = value
    plant.SetPositions(context, q)
    M = plant.CalcMassMatrix(context)
    return {joint.name(): float(M[joint.velocity_start(), joint.velocity_start()]) for joint in joints}


def main() -> None:
    for robot in ROBOT_GENERATORS:
        values = reference_inertia(robot)
        print(f"{robot}: REFERENCE_INERTIA = {{")
        for name, value in values.items():
            print(f'    "{name}": {float(f"{value:.3g}")!r},')
        print("}")


if __name__ == "__main__":
    main()
