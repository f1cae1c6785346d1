"""Loading the generated robot models (``models/``, package ``hrc_drake_models``) into Drake.

Robots: "kr6" (KUKA KR 6 R900 sixx), "iiwa14" (KUKA LBR iiwa 14 R820), "sawyer" (Rethink Sawyer,
right arm on its pedestal). Joint values are the canonical convention (manufacturer axis angles,
the robot data's URDF values); the papers' DH tables map onto them in ``hrc_drake.robots.dh``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pydrake.math import RigidTransform
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from hrc_drake.paths import MODELS_DIR

#: ROS-style package name of models/.
PACKAGE_NAME = "hrc_drake_models"

# --- frame names ------------------------------------------------------------------------------
#: KR6: robot base (floor), flange, KUKA tool frame (z out of the flange), DH end frames.
KR6_BASE = "base_link"
KR6_FLANGE = "flange"
KR6_TOOL0 = "tool0"
KR6_DH000_END = "dh000_end"  # 000 Table 2 end frame = tool0 · Tz(0.08)
KR6_DH003_END = "dh003_end"  # 003 Table 3 end frame = tool0 · Tz(0.06) · Rz(π)
#: iiwa: base, flange (z out of the flange), Drake's tool frame (x out), adapter body, adapter
#: mounting face (flange · Tz(0.026), z out), 003 DH end frame (face · Rx(π/2)).
IIWA_BASE = "base"
IIWA_FLANGE = "iiwa_link_ee_kuka"
IIWA_EE = "iiwa_link_ee"
IIWA_ADAPTER = "iiwa_adapter"
IIWA_ADAPTER_FACE = "iiwa_adapter_face"
IIWA_ADAPTER_END = "iiwa_adapter_end"  # 003 Table 4 end frame = flange · Tz(0.026) · Rx(π/2)
#: Sawyer: base (top of the pedestal; the pedestal feet end at z = −0.913 m in it), flange,
#: end-effector mounting frame (z out of the flange).
SAWYER_BASE = "base"
SAWYER_FLANGE = "right_l6"
SAWYER_RIGHT_HAND = "right_hand"
#: Name of the KR6 tool mounting frame (KUKA $TOOL, z out of the flange); the sanding tool is welded here.
TOOL0 = KR6_TOOL0


@dataclass(frozen=True)
class RobotInfo:
    """What a caller needs to know about one generated robot model.

    Attributes:
        key: robot key ("kr6", "iiwa14", "sawyer").
        url: package URL of the URDF.
        model_name: default model instance name (the URDF robot name).
        base_frame: frame welded to the world by ``add_robot``.
        flange_frame: the manufacturer's flange frame (z out of the flange except the KR6,
            whose URDF flange has x out).
        tool_frame: tool/workpiece mounting frame, z out of the flange.
        joint_names: actuated joints in canonical order (= plant position order of the instance).
        dh_end_frames: papers' DH end frames, by ``hrc_drake.robots.dh.DH_TABLES`` key.
    """

    key: str
    url: str
    model_name: str
    base_frame: str
    flange_frame: str
    tool_frame: str
    joint_names: tuple[str, ...]
    dh_end_frames: dict[str, str]


ROBOTS: dict[str, RobotInfo] = {
    "kr6": RobotInfo(
        "kr6",
        f"package://{PACKAGE_NAME}/kr6_r900_sixx/kr6_r900_sixx.urdf",
        "kr6_r900_sixx",
        KR6_BASE,
        KR6_FLANGE,
        KR6_TOOL0,
        tuple(f"joint_a{i}" for i in range(1, 7)),
        {"kr6_000": KR6_DH000_END, "kr6_003": KR6_DH003_END},
    ),
    "iiwa14": RobotInfo(
        "iiwa14",
        f"package://{PACKAGE_NAME}/iiwa14_r820/iiwa14_r820.urdf",
        "iiwa14_r820",
        IIWA_BASE,
        IIWA_FLANGE,
        IIWA_ADAPTER_FACE,
        tuple(f"iiwa_joint_{i}" for i in range(1, 8)),
        {"iiwa_003": IIWA_ADAPTER_END},
    ),
    "sawyer": RobotInfo(
        "sawyer",
        f"package://{PACKAGE_NAME}/sawyer/sawyer.urdf",
        "sawyer",
        SAWYER_BASE,
        SAWYER_FLANGE,
        SAWYER_RIGHT_HAND,
        tuple(f"right_j{i}" for i in range(7)),
        {},
    ),
}


def models_dir() -> Path:
    """The repository's models/ folder (``hrc_drake.paths.MODELS_DIR``)."""
    return MODELS_DIR


def package_map_path() -> Path:
    """Path of models/package.xml (package ``hrc_drake_models``)."""
    return models_dir() / "package.xml"


def package_map() -> PackageMap:
    """A new PackageMap holding only package ``hrc_drake_models`` (no Drake packages, nothing
    remote); e.g. to resolve ``package://hrc_drake_models/...`` URLs without a Parser."""
    packages = PackageMap.MakeEmpty()
    packages.AddPackageXml(str(package_map_path()))
    return packages


def add_package(parser: Parser) -> None:
    """Register package ``hrc_drake_models`` with ``parser``'s package map (idempotent)."""
    package_map = parser.package_map()
    if package_map.Contains(PACKAGE_NAME):
        if Path(package_map.GetPath(PACKAGE_NAME)).resolve() != models_dir().resolve():
            raise RuntimeError(
                f"package {PACKAGE_NAME!r} is already registered at {package_map.GetPath(PACKAGE_NAME)}, "
                f"not at {models_dir()}"
            )
        return
    package_map.AddPackageXml(str(package_map_path()))


def robot_info(robot: str) -> RobotInfo:
    """The ``RobotInfo`` of ``robot`` ("kr6", "iiwa14" or "sawyer")."""
    try:
        return ROBOTS[robot]
    except KeyError:
        raise ValueError(f"unknown robot {robot!r}; expected one of {sorted(ROBOTS)}") from None


def add_robot(
    plant: MultibodyPlant,
    parser: Parser,
    robot: str,
    X_WB: RigidTransform | None = None,
    name: str | None = None,
) -> ModelInstanceIndex:
    """Add ``robot`` to ``plant`` with ``parser`` and weld its base frame to the world at X_WB.

    Args:
        plant: a not yet finalized plant (the parser's plant).
        parser: parser of ``plant``; package ``hrc_drake_models`` is registered on it if needed.
        robot: "kr6", "iiwa14" or "sawyer".
        X_WB: pose of the robot base frame (``RobotInfo.base_frame``) in the world; identity if None.
        name: model instance name (default: the URDF robot name, e.g. "kr6_r900_sixx").
    Returns:
        the new model instance.
    """
    info = robot_info(robot)
    add_package(parser)
    if name is None:
        (instance,) = parser.AddModelsFromUrl(info.url)
    else:
        # Parse under a temporary unique name, then rename (two robots of the same kind).
        auto_renaming = parser.GetAutoRenaming()
        parser.SetAutoRenaming(True)
        try:
            (instance,) = parser.AddModelsFromUrl(info.url)
        finally:
            parser.SetAutoRenaming(auto_renaming)
        if name != plant.GetModelInstanceName(instance):
            plant.RenameModelInstance(instance, name)
    plant.WeldFrames(
        plant.world_frame(),
        plant.GetFrameByName(info.base_frame, instance),
        X_WB if X_WB is not None else RigidTransform(),
    )
    return instance
