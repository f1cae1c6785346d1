"""The scene of a cell in Meshcat: Drake's MeshcatVisualizer on the cell's SceneGraph (illustration
geometry), published at the replay's frame rate so that replay.html shows every body."""

from __future__ import annotations

from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.systems.framework import DiagramBuilder

#: frames per second of the visualizer (and of the Cell's replay recording)
DEFAULT_FPS = 30.0


def add_scene_visualizer(builder: DiagramBuilder, scene_graph: SceneGraph, meshcat: Meshcat,
                         fps: float = DEFAULT_FPS) -> MeshcatVisualizer:
    """Clears `meshcat` and adds the visualizer (path prefix "visualizer")."""
    meshcat.Delete()
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, MeshcatVisualizerParams(
        publish_period=1.0 / fps, role=Role.kIllustration, prefix="visualizer"))
