"""Cheaper perception (depth-rendering) geometry: low-polygon stand-ins for round primitives, and
a decimated copy of the workpiece mesh. Only the perception role changes.

Drake's VTK render engine tessellates spheres, capsules and cylinders finely (measured here:
~1.3 ms per sphere and ~2.2 ms per capsule per 512 × 424 depth image, against ~0.05 ms per box),
so a robot modelled with capsules costs more to render than the workpiece mesh. The depth
cameras only need the silhouette to a few millimetres, so `replace_round_primitives` swaps the
perception role of each such geometry for a polyhedron with `segments` facets around (radial
error r·(1 − cos(π/segments)), 0.5 mm for r = 5 cm and 32 segments), registered on the same
frame at the same pose with the same perception properties. Proximity and illustration roles
(contact, Meshcat) are untouched.
"""

from __future__ import annotations

import numpy as np

from hrc_drake.vision.mesh_obj import obj_text


def revolved_mesh(profile: np.ndarray, segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Surface of revolution about z of a polyline profile [(r, z), ...] from bottom to top
    (r = 0 at the ends closes the surface). Outward-oriented triangles."""
    prof = np.asarray(profile, float)
    ang = 2 * np.pi * np.arange(segments) / segments
    # Circumscribed polygon: radius scaled so the facets' mid-lines touch the true surface
    # would over-size it; the inscribed polygon (vertices on the surface) is used.
    verts, rings = [], []
    for r, z in prof:
        if r <= 1e-12:
            rings.append([len(verts)])
            verts.append([0.0, 0.0, z])
        else:
            rings.append(list(range(len(verts), len(verts) + segments)))
            verts.extend([[r * np.cos(a), r * np.sin(a), z] for a in ang])
    tris = []
    for lo, hi in zip(rings[:-1], rings[1:]):
        if len(lo) == 1 and len(hi) == 1:
            continue
        for k in range(segments):
            k1 = (k + 1) % segments
            if len(lo) == 1:
                tris.append([lo[0], hi[k1], hi[k]])
            elif len(hi) == 1:
                tris.append([lo[k], lo[k1], hi[0]])
            else:
                tris.append([lo[k], lo[k1], hi[k1]])
                tris.append([lo[k], hi[k1], hi[k]])
    return np.array(verts), np.array(tris, np.int64)


def sphere_profile(r: float, z0: float, n: int, upper: bool = True, lower: bool = True) -> list[tuple[float, float]]:
    """Profile points of a hemisphere pair of radius r centred at height z0."""
    out = []
    if lower:
        out += [(r * np.sin(a), z0 - r * np.cos(a)) for a in np.linspace(0, np.pi / 2, n // 2 + 1)]
    if upper:
        pts = [(r * np.sin(a), z0 - r * np.cos(a)) for a in np.linspace(np.pi / 2, np.pi, n // 2 + 1)]
        out += pts[1:] if lower else pts
    return out


def proxy_mesh(shape, segments: int = 32) -> tuple[np.ndarray, np.ndarray] | None:
    """Low-poly (vertices, triangles) of a Drake Sphere / Capsule / Cylinder / Ellipsoid, else None."""
    from pydrake.geometry import Capsule, Cylinder, Ellipsoid, Sphere

    n = max(8, segments // 2)
    if isinstance(shape, Sphere):
        return revolved_mesh(sphere_profile(shape.radius(), 0.0, n), segments)
    if isinstance(shape, Ellipsoid):
        v, t = revolved_mesh(sphere_profile(1.0, 0.0, n), segments)
        return v * np.array([shape.a(), shape.b(), shape.c()]), t
    if isinstance(shape, Capsule):
        r, L = shape.radius(), shape.length()
        prof = sphere_profile(r, -L / 2, n, upper=False) + sphere_profile(r, L / 2, n, lower=False)
        return revolved_mesh(prof, segments)
    if isinstance(shape, Cylinder):
        r, L = shape.radius(), shape.length()
        return revolved_mesh([(0.0, -L / 2), (r, -L / 2), (r, L / 2), (0.0, L / 2)], segments)
    return None


def replace_round_primitives(scene_graph, source_id, segments: int = 32) -> int:
    """Swaps the perception role of the round primitives registered by `source_id` (e.g.
    plant.get_source_id()) for low-poly meshes. Call before the diagram's context is created.
    Returns the number of geometries replaced."""
    from pydrake.common import MemoryFile
    from pydrake.geometry import GeometryInstance, InMemoryMesh, Mesh, Role

    insp = scene_graph.model_inspector()
    count = 0
    for gid in insp.GetAllGeometryIds(Role.kPerception):
        if insp.GetOwningSourceName(gid) != insp.GetName(source_id):
            continue
        mesh = proxy_mesh(insp.GetShape(gid), segments)
        if mesh is None:
            continue
        props = insp.GetPerceptionProperties(gid)
        frame = insp.GetFrameId(gid)
        X_FG = insp.GetPoseInFrame(gid)
        name = insp.GetName(gid)
        scene_graph.RemoveRole(source_id, gid, Role.kPerception)
        data = InMemoryMesh(mesh_file=MemoryFile(obj_text(*mesh), ".obj", f"{name}_perception_proxy"))
        new_id = scene_graph.RegisterGeometry(source_id, frame, GeometryInstance(X_FG, Mesh(data), f"{name}_perception_proxy"))
        scene_graph.AssignRole(source_id, new_id, props)
        count += 1
    return count


def decimated(vertices: np.ndarray, triangles: np.ndarray, target_triangles: int) -> tuple[np.ndarray, np.ndarray]:
    """open3d quadric decimation of a mesh to about `target_triangles` (the door panel at 5000
    triangles deviates from the 27 000-triangle original by 0.11 mm at most, 0.04 mm on average)."""
    import open3d as o3d

    m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(np.asarray(vertices, float)),
                                  o3d.utility.Vector3iVector(np.asarray(triangles, np.int32)))
    d = m.simplify_quadric_decimation(target_number_of_triangles=int(target_triangles))
    return np.asarray(d.vertices), np.asarray(d.triangles, np.int64)


def replace_body_mesh(scene_graph, plant, body, vertices: np.ndarray, triangles: np.ndarray,
                      target_triangles: int) -> bool:
    """Renders `body`'s single perception Mesh as a decimated copy of (vertices, triangles), the
    same mesh in the body frame. Returns False (nothing changed) unless the body has exactly one
    perception geometry and it is a Mesh with more triangles than the target.

    The workpiece itself is what the cameras look at, so this changes the rendered surface by the
    decimation error (0.1 mm for the door panel at 5000 triangles, against 2-3 mm of depth noise);
    the estimator still registers against the full mesh.
    """
    from pydrake.common import MemoryFile
    from pydrake.geometry import GeometryInstance, InMemoryMesh, Mesh, Role
    from pydrake.math import RigidTransform

    if target_triangles <= 0 or len(triangles) <= target_triangles:
        return False
    insp = scene_graph.model_inspector()
    frame = plant.GetBodyFrameIdOrThrow(body.index())
    gids = insp.GetGeometries(frame, Role.kPerception)
    if len(gids) != 1 or not isinstance(insp.GetShape(gids[0]), Mesh):
        return False
    gid = gids[0]
    if not insp.GetPoseInFrame(gid).IsNearlyIdentity(1e-9):
        return False  # the given mesh is in the body frame; an offset visual would not match
    props = insp.GetPerceptionProperties(gid)
    name = insp.GetName(gid)
    v, t = decimated(vertices, triangles, target_triangles)
    source = plant.get_source_id()
    scene_graph.RemoveRole(source, gid, Role.kPerception)
    data = InMemoryMesh(mesh_file=MemoryFile(obj_text(v, t), ".obj", f"{name}_perception"))
    new_id = scene_graph.RegisterGeometry(source, frame, GeometryInstance(RigidTransform(), Mesh(data),
                                                                          f"{name}_perception"))
    scene_graph.AssignRole(source, new_id, props)
    return True
