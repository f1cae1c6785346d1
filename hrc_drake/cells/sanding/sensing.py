"""The sanding cell's sensing (000_a0458bdf489b65e5.txt Fig. 1): the guidance F/T sensor between
flange and sander, and the vision data {d, n} of the tool point against the workpiece mesh at
the pose the controllers use (and, for the checks, at the true pose)."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, OutputPort

from hrc_drake.systems.sensors.force_torque_sensor import ForceTorqueSensor, add_force_torque_sensor
from hrc_drake.systems.sensors.stale_reading_guard import add_stale_guard
from hrc_drake.systems.sensors.surface_proximity import SurfaceProximity
from hrc_drake.systems.signals.min_of import MinOf
from hrc_drake.workpieces.door_panel import DoorPanelMesh


@dataclass
class SandingSensing:
    """The systems between the plant and the levels."""

    sensor: ForceTorqueSensor         # guidance sensor: "wrench", "wrench_true", "valid"
    proximity: SurfaceProximity       # on the pose the controllers use: "d", "n_W", "closest_p_W"
    proximity_true: SurfaceProximity  # on the true pose, "geometric" normal (checks only)
    vision_valid: OutputPort          # (1) proximity valid AND the pose usable
    wrench: OutputPort                # (6) the reading Level 3 uses: NaN when stale (a frozen sensor)
    wrench_stale: OutputPort          # (1) 1 while the reading is stale


def add_sanding_sensing(builder: DiagramBuilder, plant: MultibodyPlant, cfg, tool, mesh: DoorPanelMesh,
                        tool_p_W: OutputPort, X_WO: OutputPort, X_WO_true: OutputPort,
                        pose_valid: OutputPort, seed: int) -> SandingSensing:
    """Adds the guidance sensor (cfg.guidance_sensor, faults of cfg.faults) on the weld
    ft_sensor_weld of model instance `tool` with its stale-reading guard (cfg.faults.stale_repeats
    at T_s), and the two SurfaceProximity systems."""
    sander = plant.GetBodyByName("sander", tool)
    p_BP = plant.GetFrameByName("tcp", tool).GetFixedPoseInBodyFrame().translation()
    s = cfg.guidance_sensor
    faults = [(a, b, "nan") for a, b in cfg.faults.force_nan] + \
             [(a, b, "freeze") for a, b in cfg.faults.force_freeze]
    ft = add_force_torque_sensor(builder, plant, "guidance_sensor", plant.GetJointByName("ft_sensor_weld", tool),
                                 sander, p_BP, s, seed, faults)
    prox = builder.AddNamedSystem("surface_proximity", SurfaceProximity(
        mesh.vertices, mesh.triangles, cfg.workpiece.proximity_normal))
    prox_true = builder.AddNamedSystem("surface_proximity_true", SurfaceProximity(
        mesh.vertices, mesh.triangles, "geometric"))
    for p, X in ((prox, X_WO), (prox_true, X_WO_true)):
        builder.Connect(X, p.GetInputPort("X_WO"))
        builder.Connect(tool_p_W, p.GetInputPort("tool_p_W"))
    valid = builder.AddNamedSystem("vision_valid", MinOf(2))
    builder.Connect(prox.GetOutputPort("valid"), valid.get_input_port(0))
    builder.Connect(pose_valid, valid.get_input_port(1))
    wrench, stale = add_stale_guard(builder, "guidance_sensor_stale_guard", ft.GetOutputPort("wrench"),
                                    cfg.T_s, cfg.faults.stale_repeats)
    return SandingSensing(ft, prox, prox_true, valid.get_output_port(0), wrench, stale)
