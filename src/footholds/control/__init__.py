"""The control block (paper Fig. "control scheme"): whole-body controller, swing trajectories, IK.

* :mod:`.wbc`: :class:`WholeBodyController` — stance forces from a QP that tracks the CoM and
  orientation references (:mod:`.wrench`, :mod:`.grf`), swing legs by IK and joint impedance
  (:mod:`.swing_leg`);
* :mod:`.swing`: :func:`swing_trajectory` — lift-off → foothold with clearance over the terrain;
* :mod:`.setpoints`: :class:`BaseReference`, :class:`SwingTarget` — what the planner hands over;
* :mod:`.settings`: :class:`WbcSettings`, the gains and limits, derived from the robot by
  :meth:`WbcSettings.for_robot`;
* :mod:`.rigid_body`: the pinocchio model and :func:`joint_names`, the joint order of every
  12-vector (shared with the simulator; pinocchio's own order differs and is mapped by name;
  HyQ's is :data:`JOINT_NAMES`).

``import footholds.control`` does not import pinocchio or qpsolvers (only DAQP, the force QP's
default backend, a dependency of the package); constructing a :class:`WholeBodyController` does.
"""

from .rigid_body import JOINT_NAMES, RigidBodyModel, RobotState, joint_names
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
    "joint_names",
    "swing_trajectory",
]
