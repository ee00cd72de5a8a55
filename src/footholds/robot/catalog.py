"""The quadrupeds of example-robot-data by name: :func:`load` builds one from its URDF and SRDF."""

from __future__ import annotations

import functools
import os
from collections.abc import Mapping
from types import MappingProxyType

from ..errors import RobotModelError
from .model import RobotModel, from_urdf

_INSTALL = "pip install pin example-robot-data-loaders example-robot-data"

ROBOTS: Mapping[str, str] = MappingProxyType(
    {
        "hyq": "HyQ (IIT)",
        "go1": "Unitree Go1",
        "go2": "Unitree Go2",
        "a1": "Unitree A1",
        "b1": "Unitree B1",
        "laikago": "Unitree Laikago",
        "anymal": "ANYmal B (ANYbotics)",
        "anymal_c": "ANYmal C (ANYbotics)",
        "solo12": "Solo-12 (ODRI)",
    }
)
"""The robots :func:`load` knows, by example-robot-data's name, with what each is."""

DEFAULT_ROBOT = "hyq"
"""The robot of the paper, used wherever none is named."""


def robot_files(name: str) -> tuple[str, str | None]:
    """The URDF and (if it ships one) SRDF of example-robot-data's robot ``name``."""
    if name not in ROBOTS:
        raise RobotModelError(f"robot must be one of {sorted(ROBOTS)}, got {name!r}; for another robot use from_urdf")
    try:
        import example_robot_data  # heavy: loads pinocchio
        from example_robot_data.robots_loader import ROBOTS as LOADERS
        from example_robot_data.robots_loader import RobotLoader, getModelPath
    except ImportError as exc:
        raise RobotModelError(f"the {name} model needs example-robot-data: {_INSTALL}") from exc
    del example_robot_data  # imported for the error message when it is missing
    loader = LOADERS[name]
    if loader.__init__ is RobotLoader.__init__ and loader.urdf_filename and not loader.sdf_filename:
        # The paths as the loader makes them, from its class: an instance would build the robot
        # with its meshes first (0.2-5.5 s), and from_urdf reads the URDF itself.
        urdf = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        root = loader.model_path or getModelPath(urdf)
        urdf, srdf = os.path.join(root, urdf), None
        if loader.srdf_filename:
            srdf = os.path.join(root, loader.path, loader.srdf_subpath, loader.srdf_filename)
    else:  # a loader of its own making: its instance says where its files are
        instance = loader()
        urdf, srdf = instance.df_path, getattr(instance, "srdf_path", None)
    return urdf, (srdf if srdf and os.path.isfile(srdf) else None)


@functools.lru_cache(maxsize=len(ROBOTS))
def load(name: str = DEFAULT_ROBOT) -> RobotModel:
    """Robot ``name`` (one of :data:`ROBOTS`) from example-robot-data, built once and cached.

    The URDF gives mass, inertia, CoM, legs, limits and foot radius (see
    :func:`~footholds.robot.from_urdf`); the SRDF's "standing" posture is the standing pose
    where the robot ships one (all but laikago, which uses from_urdf's standing rule). The
    feet are the four body frames whose name ends in "foot", put on LF/RF/LH/RH by position.

    Raises:
        RobotModelError: an unknown name (the message lists the known ones), or
            example-robot-data is not installed.
    """
    urdf, srdf = robot_files(name)
    return from_urdf(urdf, name=name, srdf_path=srdf)


def hyq() -> RobotModel:
    """HyQ from example-robot-data (URDF + SRDF "standing" posture): ``load("hyq")``."""
    return load("hyq")
