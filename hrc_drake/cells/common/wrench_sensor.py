"""A cell's force/torque sensor chain: the weld-reaction sensor, its scripted fault, the
stale-reading guard and the sign flip to the wrench the robot side exerts.

The treatment sensors of 001 (§7.1, two Nano25) and 003 (§6.1, an Axia80) are the same chain:

    weld reaction ─► ForceTorqueSensor ─► SensorFault ─► StaleReadingGuard ─► −1 ─► levels
                     (wrench on the body      (scripted      (a bit-identical
                      below, about the tool    nan/frozen)     reading = lost: NaN)
                      point, control axes)

The levels read the wrench the robot side exerts on what it touches (−1 × the sensor's
"external wrench on the tool"): hrc_drake/levels/treatment_force.py states the convention.
"""

from __future__ import annotations

from typing import Sequence

from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Gain

from hrc_drake.systems.sensors.force_torque_sensor import (ForceTorqueSensor, ForceTorqueSensorConfig,
                                                           add_force_torque_sensor)
from hrc_drake.systems.sensors.sensor_fault import SensorFaultConfig, add_sensor_fault
from hrc_drake.systems.sensors.stale_reading_guard import add_stale_guard


def add_guarded_wrench_sensor(builder: DiagramBuilder, plant: MultibodyPlant, instance: ModelInstanceIndex,
                              weld: str, body: str, tcp_frame: str, X_tcp_control: RigidTransform,
                              cfg: ForceTorqueSensorConfig, name: str, seed: int, fault: SensorFaultConfig,
                              T_s: float, stale_repeats: int, carried: Sequence[str] = ()
                              ) -> tuple[ForceTorqueSensor, OutputPort, OutputPort]:
    """The chain of the module docstring on the weld `weld` of `instance` (child body `body`),
    reporting about the frame `tcp_frame` turned by X_tcp_control (the control frame's axes);
    `carried`: bodies of `instance` hanging on `body` through soft joints, compensated with it.

    Returns (sensor, exerted wrench port, stale flag port)."""
    B = plant.GetBodyByName(body, instance)
    X_B_tcp = plant.GetFrameByName(tcp_frame, instance).CalcPose(plant.CreateDefaultContext(), B.body_frame())
    X_B_out = X_B_tcp.multiply(X_tcp_control)
    ft = add_force_torque_sensor(builder, plant, name, plant.GetJointByName(weld, instance), B,
                                 X_B_out.translation(), cfg, seed, R_tool_body_to_tool=X_B_out.rotation(),
                                 carried_bodies=[plant.GetBodyByName(c, instance) for c in carried])
    reading = add_sensor_fault(builder, f"{name}_fault", ft.GetOutputPort("wrench"), fault, T_s)
    guarded, stale = add_stale_guard(builder, f"{name}_stale_guard", reading, T_s, stale_repeats)
    flip = builder.AddNamedSystem(f"{name}_exerted", Gain(-1.0, 6))
    builder.Connect(guarded, flip.get_input_port())
    return ft, flip.get_output_port(), stale
