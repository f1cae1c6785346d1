"""OperatorHandGeometry: the operator's hand and forearm as geometry the depth cameras see.

000 §1.3.2: "when the robot or human operator occlude the field of view of a camera, the
remaining cameras are able to properly locate the workpiece". The operator of the simulated cell
(hrc_drake/systems/operator/hand_model.py) is a force model without geometry; this system gives it a body
for the cameras: while a hand segment of the operator script holds the tool, a hand (box centred
on the tool's grip frame) and a forearm (capsule from the hand towards the operator's elbow)
follow the grip; otherwise they are parked 5 m below the floor (out of every camera's view and of
the crop box). None of this is in 000; the sizes are those of an adult hand and forearm.

It is a SceneGraph geometry source of its own (one frame, posed by the "geometry_pose" output),
registered in the perception role (the cameras) and the illustration role (Meshcat), never in
the proximity role: the operator does not collide with anything, the hand force is applied by
HandModel. The forearm is a low-polygon mesh (hrc_drake/perception/perception_proxies.py), cheap to
render.

Input "body_poses" (the plant's body poses); output "geometry_pose" (FramePoseVector).
The pose is discrete state (the grip position) updated every `period` (default the
sanding controller period, 10 ms), so the SceneGraph's pose update at every plant step reads a
cached value instead of converting all body poses to Python (which cost ~0.1 ms per step).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from pydrake.common import MemoryFile
from pydrake.common.value import AbstractValue, Value
from pydrake.geometry import (Box, Capsule, FramePoseVector, GeometryFrame, GeometryInstance,
                              InMemoryMesh, MakePhongIllustrationProperties, Mesh,
                              PerceptionProperties, RenderLabel, Rgba, SceneGraph)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, DiagramBuilder, LeafSystem

from hrc_drake.perception.perception_proxies import proxy_mesh
from hrc_drake.vision.mesh_obj import obj_text

#: Render label of the operator geometry (any value distinct from the plant's body labels).
OPERATOR_LABEL = 30000
PARKED = RigidTransform([0.0, 0.0, -5.0])
SKIN = Rgba(0.85, 0.68, 0.55, 1.0)


class OperatorHandGeometry(LeafSystem):
    """See module docstring.

    Args:
        scene_graph: where the geometry is registered (before the diagram is built).
        grip_frame: the tool frame the hand holds (a frame of `plant`).
        intervals: [(t_attach, t_detach), ...] while the hand holds the tool (s).
        hand_size: box dimensions (m); forearm_radius, forearm_length (m);
        forearm_direction_W: from the grip towards the elbow, in world (normalised here).
        segments: facets around the forearm mesh.
    """

    def __init__(self, scene_graph: SceneGraph, grip_frame, intervals: Sequence[Sequence[float]],
                 hand_size: Sequence[float] = (0.10, 0.09, 0.045), forearm_radius: float = 0.04,
                 forearm_length: float = 0.28, forearm_direction_W: Sequence[float] = (0.0, -0.8, 0.6),
                 segments: int = 16, period: float = 0.01) -> None:
        super().__init__()
        self._intervals = [(float(a), float(b)) for a, b in intervals]
        self._body_index = int(grip_frame.body().index())
        self._X_BG = grip_frame.GetFixedPoseInBodyFrame()
        self.source_id = scene_graph.RegisterSource("operator_hand")
        self.frame_id = scene_graph.RegisterFrame(self.source_id, GeometryFrame("operator_hand"))
        d = np.asarray(forearm_direction_W, float)
        d = d / np.linalg.norm(d)
        hs = np.asarray(hand_size, float)
        # Capsule axis (its z) along d, starting at the hand's surface.
        z = np.array([0.0, 0.0, 1.0])
        axis = np.cross(z, d)
        if np.linalg.norm(axis) < 1e-9:
            R = RotationMatrix() if d[2] > 0 else RotationMatrix.MakeXRotation(np.pi)
        else:
            from pydrake.common.eigen_geometry import AngleAxis

            R = RotationMatrix(AngleAxis(float(np.arccos(np.clip(d @ z, -1.0, 1.0))), axis / np.linalg.norm(axis)))
        L = float(forearm_length)
        start = 0.5 * float(np.min(hs))
        X_forearm = RigidTransform(R, d * (start + 0.5 * L + forearm_radius))
        v, t = proxy_mesh(Capsule(float(forearm_radius), L), segments)
        forearm = Mesh(InMemoryMesh(mesh_file=MemoryFile(obj_text(v, t), ".obj", "operator_forearm")))
        for name, X, shape in (("operator_hand_box", RigidTransform(), Box(*hs)),
                               ("operator_forearm", X_forearm, forearm)):
            gid = scene_graph.RegisterGeometry(self.source_id, self.frame_id, GeometryInstance(X, shape, name))
            props = PerceptionProperties()
            props.AddProperty("label", "id", RenderLabel(OPERATOR_LABEL))
            props.AddProperty("phong", "diffuse", SKIN)
            scene_graph.AssignRole(self.source_id, gid, props)
            scene_graph.AssignRole(self.source_id, gid, MakePhongIllustrationProperties(SKIN.rgba))
        self._poses = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self._xd = self.DeclareDiscreteState(PARKED.translation())   # p_WH: the grip, or parked
        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, self._update)
        self.DeclareAbstractOutputPort("geometry_pose", lambda: Value(FramePoseVector()), self._calc,
                                       prerequisites_of_calc={self.xd_ticket()})

    def attached(self, t: float) -> bool:
        return any(a <= t < b for a, b in self._intervals)

    def _update(self, context: Context, discrete_state) -> None:
        if self.attached(context.get_time()):
            X_WB = self._poses.Eval(context)[self._body_index]
            x = X_WB.multiply(self._X_BG).translation()
        else:
            x = PARKED.translation()
        discrete_state.get_mutable_vector(self._xd).SetFromVector(x)

    def _calc(self, context: Context, output) -> None:
        fpv = output.get_mutable_value()
        fpv.clear()
        x = context.get_discrete_state(self._xd).get_value()
        fpv.set_value(self.frame_id, RigidTransform(x))   # world-aligned at the grip, or parked


def add_operator_hand_geometry(builder: DiagramBuilder, scene_graph: SceneGraph, plant: MultibodyPlant,
                               grip_frame, intervals, **kwargs) -> OperatorHandGeometry:
    """Adds an OperatorHandGeometry and connects it to the plant and the scene graph."""
    sys = builder.AddSystem(OperatorHandGeometry(scene_graph, grip_frame, intervals, **kwargs))
    sys.set_name("operator_hand_geometry")
    builder.Connect(plant.get_body_poses_output_port(), sys.GetInputPort("body_poses"))
    builder.Connect(sys.GetOutputPort("geometry_pose"), scene_graph.get_source_pose_port(sys.source_id))
    return sys
