"""The robot block: mass, composite inertia and HyQ-type legs (kinematics and limits).

``import footholds.robot`` is cheap; pinocchio and example-robot-data are imported only by
:func:`from_urdf` and :func:`hyq`.
"""

from .kinematics import LegModel, hyq_leg_defaults, leg_forward_kinematics
from .model import (
    DEFAULT_FOOT_FRAMES,
    LEG_NAMES,
    RobotModel,
    from_parameters,
    from_urdf,
    hyq,
)

__all__ = [
    "DEFAULT_FOOT_FRAMES",
    "LEG_NAMES",
    "LegModel",
    "RobotModel",
    "from_parameters",
    "from_urdf",
    "hyq",
    "hyq_leg_defaults",
    "leg_forward_kinematics",
]
