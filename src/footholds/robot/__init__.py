"""The robot block: mass, composite inertia and legs (kinematics and limits) of any quadruped.

``import footholds.robot`` is cheap; pinocchio and example-robot-data are imported only by
:func:`from_urdf` and :func:`load`.
"""

from .catalog import DEFAULT_ROBOT, ROBOTS, hyq, load
from .defaults import RobotDefaults, robot_defaults
from .kinematics import (
    LegModel,
    hyq_leg_defaults,
    leg_forward_kinematics,
    leg_inverse_kinematics,
    leg_jacobian,
    leg_knee_position,
)
from .model import (
    DEFAULT_FOOT_FRAMES,
    LEG_NAMES,
    RobotModel,
    from_parameters,
    from_urdf,
)

__all__ = [
    "DEFAULT_FOOT_FRAMES",
    "DEFAULT_ROBOT",
    "LEG_NAMES",
    "ROBOTS",
    "LegModel",
    "RobotDefaults",
    "RobotModel",
    "from_parameters",
    "from_urdf",
    "hyq",
    "hyq_leg_defaults",
    "leg_forward_kinematics",
    "leg_inverse_kinematics",
    "leg_jacobian",
    "leg_knee_position",
    "load",
    "robot_defaults",
]
