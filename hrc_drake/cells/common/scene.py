"""A cell's scene ("the furniture") as data: Drake model directives (``*.dmd.yaml``).

A scene file lists ``add_model`` (a robot, tool or workpiece model with its instance name),
``add_weld`` (parent frame -> child frame at X_PC) and ``add_frame`` directives, processed in
order by ``pydrake.multibody.parsing.ProcessModelDirectives``; the order of the ``add_model``
directives is the order of the plant's model instances (and so of its bodies, joints and state).
Files live in models/scenes/ and refer to models as ``package://hrc_drake_models/...``
(models/package.xml; everything is local, nothing is downloaded). The sanding cell's scene of
000_a0458bdf489b65e5.txt §5.1 / Fig. 3 is models/scenes/sanding_cell.dmd.yaml
(hrc_drake/cells/sanding/scene.py).

Poses that come from a cell's configuration (e.g. where a workpiece stand stands) are written
in the file with their nominal values and replaced before processing:

    directives = load_directives(SCENES_DIR / "my_cell.dmd.yaml")
    set_weld_pose(directives, "world", "stand::base", X_WS)       # from the configuration
    instances = add_scene(plant, directives)                     # {"stand": ..., ...}
"""

from __future__ import annotations

import os
from pathlib import Path

from pydrake.common.schema import Transform
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import (FlattenModelDirectives, LoadModelDirectives, ModelDirectives,
                                       Parser, ProcessModelDirectives)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from hrc_drake.paths import MODELS_DIR
from hrc_drake.robots.loading import add_package, package_map

#: Folder of the scene directive files (package URL ``package://hrc_drake_models/scenes/``).
SCENES_DIR = MODELS_DIR / "scenes"


def load_directives(path: str | os.PathLike, flatten: bool = True) -> ModelDirectives:
    """Read a ``.dmd.yaml`` file (a path, or a ``package://hrc_drake_models/...`` URL).

    With ``flatten`` (default), nested ``add_directives`` are inlined
    (``FlattenModelDirectives``; semantically identical, same order), so that
    ``set_weld_pose`` also finds the welds of included files.
    """
    packages = package_map()
    text = os.fspath(path)
    filename = packages.ResolveUrl(text) if text.startswith(("package://", "file://")) else text
    if not Path(filename).is_file():
        raise FileNotFoundError(f"no model directives file {filename}")
    directives = LoadModelDirectives(filename)
    if flatten:
        directives = FlattenModelDirectives(directives, packages)
    return directives


def _weld_indices(directives: ModelDirectives, parent: str, child: str) -> list[int]:
    return [i for i, d in enumerate(directives.directives)
            if d.add_weld is not None and d.add_weld.parent == parent and d.add_weld.child == child]


def _require_one_weld(directives: ModelDirectives, parent: str, child: str) -> list[int]:
    found = _weld_indices(directives, parent, child)
    if len(found) != 1:
        welds = [f"{d.add_weld.parent} -> {d.add_weld.child}" for d in directives.directives
                 if d.add_weld is not None]
        raise KeyError(f"expected one add_weld {parent} -> {child}, found {len(found)} "
                       f"(welds: {', '.join(welds) or 'none'})")
    return found


def get_weld_pose(directives: ModelDirectives, parent: str, child: str) -> RigidTransform:
    """X_PC of the (unique) ``add_weld`` parent -> child (identity when the file gives none)."""
    (i,) = _require_one_weld(directives, parent, child)
    return directives.directives[i].add_weld.X_PC.GetDeterministicValue()


def set_weld_pose(directives: ModelDirectives, parent: str, child: str,
                  X_PC: RigidTransform | Transform) -> ModelDirectives:
    """Replace X_PC of the (unique) ``add_weld`` parent -> child in ``directives`` (in place; also
    returned). Names as written in the file, e.g. "world", "workpiece_stand::stand_base".

    Raises KeyError if there is no such weld (or several). Note: the schema stores a rotation as
    roll-pitch-yaw in degrees, so a general rotation comes back from the plant within ~1e-16.
    """
    (i,) = _require_one_weld(directives, parent, child)
    # pybind returns copies of the list, the directive and the weld: modify and write back.
    items = list(directives.directives)
    directive = items[i]
    weld = directive.add_weld
    weld.X_PC = X_PC if isinstance(X_PC, Transform) else Transform(X_PC)
    directive.add_weld = weld
    items[i] = directive
    directives.directives = items
    return directives


def add_scene(plant: MultibodyPlant, directives: ModelDirectives,
              parser: Parser | None = None) -> dict[str, ModelInstanceIndex]:
    """Process ``directives`` into the not yet finalized ``plant`` (and its SceneGraph, if one is
    registered) and return the added model instances by name, in the order they were added.

    Args:
        plant: the plant to add to (not finalized).
        directives: e.g. from ``load_directives`` (then ``set_weld_pose`` for configured poses).
        parser: a Parser of ``plant`` to use (default: a new one); package ``hrc_drake_models``
            is registered on it.
    """
    if parser is None:
        parser = Parser(plant)
    elif parser.plant() is not plant:
        raise ValueError("parser does not belong to plant")
    add_package(parser)
    infos = ProcessModelDirectives(directives, parser)
    instances: dict[str, ModelInstanceIndex] = {}
    for info in infos:
        if info.model_name in instances:
            raise RuntimeError(f"model instance {info.model_name!r} added twice")
        instances[info.model_name] = info.model_instance
    return instances


__all__ = ["SCENES_DIR", "load_directives", "get_weld_pose", "set_weld_pose", "add_scene"]
