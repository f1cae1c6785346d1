"""The workpiece stand of the sanding cell: PD-driven joints x, y, z, yaw that can relocate the
door panel (000_a0458bdf489b65e5.txt §5.3: the workpiece is moved between the experiments' phases;
models/workpieces/workpiece_stand.sdf)."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, PdControllerGains, RigidBody
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from hrc_drake.systems.references.workpiece_stand import RelocationScript, WorkpieceStandTrajectory

NUM_STAND_JOINTS = 4
#: the stand bodies the z joint lifts (with the panel), for the gravity feed-forward
_LIFTED = ("stand_z", "stand_yaw")


def set_stand_gains(plant: MultibodyPlant, stand: ModelInstanceIndex, kp, kd) -> None:
    """PD gains of the stand's 4 actuators (before the plant's context is made)."""
    actuators = list(plant.GetJointActuatorIndices(stand))
    if len(actuators) != NUM_STAND_JOINTS:
        raise RuntimeError(f"the workpiece stand must have {NUM_STAND_JOINTS} actuators, found {len(actuators)}")
    for a_idx, p, d in zip(actuators, kp, kd):
        plant.get_joint_actuator(a_idx).set_controller_gains(PdControllerGains(p=p, d=d))


def add_stand_drive(builder: DiagramBuilder, plant: MultibodyPlant, stand: ModelInstanceIndex,
                    panel_body: RigidBody, script: RelocationScript) -> WorkpieceStandTrajectory:
    """The scripted joint reference of the stand and the constant gravity feed-forward of its
    lifted mass (z joint); returns the trajectory system ("desired_state", "stand_q")."""
    traj = builder.AddNamedSystem("workpiece_stand", WorkpieceStandTrajectory(script))
    builder.Connect(traj.GetOutputPort("desired_state"), plant.get_desired_state_input_port(stand))
    ff = builder.AddNamedSystem("stand_gravity_feedforward",
                                ConstantVectorSource(stand_gravity_feedforward(plant, stand, panel_body)))
    builder.Connect(ff.get_output_port(), plant.get_actuation_input_port(stand))
    return traj


def stand_gravity_feedforward(plant: MultibodyPlant, stand: ModelInstanceIndex, panel_body: RigidBody) -> np.ndarray:
    """The stand's actuation feed-forward: the weight of what its z joint lifts (the z and yaw
    links and the panel) on the z actuator, zero on x, y and yaw."""
    lift_mass = sum(plant.get_body(b).default_mass() for b in plant.GetBodyIndices(stand)
                    if plant.get_body(b).name() in _LIFTED) + panel_body.default_mass()
    g = float(-plant.gravity_field().gravity_vector()[2])
    return np.array([0.0, 0.0, lift_mass * g, 0.0])
