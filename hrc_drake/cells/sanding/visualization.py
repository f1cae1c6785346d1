"""The sanding cell in Meshcat: the scene (illustration geometry) and the overlays of
hrc_drake/cells/sanding/overlays.py (boundary superellipsoid, n arrow, references, active
constraints turn green)."""

from __future__ import annotations

from pydrake.geometry import Meshcat, SceneGraph
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort

from hrc_drake.cells.common.visualization import add_scene_visualizer
from hrc_drake.cells.sanding.overlays import SandingOverlays
from hrc_drake.systems.controller.priority_controller import PriorityController


def add_sanding_visualization(builder: DiagramBuilder, scene_graph: SceneGraph, meshcat: Meshcat,
                              cfg, X_WO: OutputPort, ctrl: PriorityController,
                              proximity: LeafSystem) -> SandingOverlays:
    """Adds the recordable visualizer and the overlays; returns the overlays system."""
    add_scene_visualizer(builder, scene_graph, meshcat, fps=cfg.visualization.recording_fps)
    l1 = cfg.level1
    ov = builder.AddNamedSystem("overlays", SandingOverlays(
        meshcat, l1.center, l1.W, l1.H, l1.M, l1.m, period=cfg.visualization.overlay_period))
    level3 = ctrl.level(3)
    for port, src in (("X_WO", X_WO), ("tool_p_W", ctrl.port("tool_p_W")),
                      ("n_W", proximity.GetOutputPort("n_W")),
                      ("closest_p_W", proximity.GetOutputPort("closest_p_W")),
                      ("p_ref", level3.GetOutputPort("p_ref")), ("mode", level3.GetOutputPort("mode")),
                      ("constraint_active", ctrl.port("one_side_active"))):
        builder.Connect(src, ov.GetInputPort(port))
    return ov
