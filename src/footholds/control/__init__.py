"""The control block (paper Fig. "control scheme"): whole-body controller, swing trajectories, IK.

* :mod:`.wbc`: :class:`WholeBodyController` — stance forces from a QP that tracks the CoM and
  orientation references (:mod:`.wrench`, :mod:`.grf`), swing legs by IK and joint impedance
  (:mod:`.swing_leg`);
* :mod:`.swing`: :func:`swing_trajectory` — lift-off → foothold with clearance over the terrain;
* :mod:`.references`: :class:`BaseReference`, :class:`SwingTarget` — what the planner hands over;
* :mod:`.rigid_body`: the pinocchio model and :data:`JOINT_NAMES`, the joint order of every
  12-vector (shared with the simulator; pinocchio's own order differs and is mapped by name).

``import footholds.control`` does not import pinocchio or the QP backends; constructing a
:class:`WholeBodyController` does.
"""

from .rigid_body import JOINT_NAMES, RigidBodyModel, RobotState
from .setpoints import BaseReference, SwingTarget
from .settings import WbcSettings
from .swing import SwingCurve, swing_trajectory
from .wbc import ControlOutput, WholeBodyController

__all__ = [
    "JOINT_NAMES",
    "BaseReference",
    "ControlOutput",
    "RigidBodyModel",
    "RobotState",
    "SwingCurve",
    "SwingTarget",
    "WbcSettings",
    "WholeBodyController",
    "swing_trajectory",
]
