"""Where the viewer puts the robot: its base pose and joint angles, from planned contact points
(leg inverse kinematics) or from a simulator log row."""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from ...feasibility.model.dynamics import rotation_zyx
from ...legs import LEGS
from ...robot import RobotModel, leg_inverse_kinematics


class RobotPose(NamedTuple):
    """The robot in the world: base origin [m], base orientation as a unit quaternion (w, x, y, z),
    and each actuated joint's angle [rad] by its URDF name. ``reachable`` is False when a foot
    could not be put where asked (its leg then takes the inverse kinematics' nearest solution)."""

    base_pos_w: np.ndarray
    base_wxyz: np.ndarray
    joints_rad: Mapping[str, float]
    reachable: bool = True


def quat_wxyz_from_rpy(rpy) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of ZYX angles (roll, pitch, yaw) [rad], R = Rz Ry Rx
    (:func:`~footholds.feasibility.model.dynamics.rotation_zyx`)."""
    roll, pitch, yaw = (0.5 * float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def pose_on_feet(robot: RobotModel, com_w, rpy, contacts_w) -> RobotPose:
    """The robot with its CoM at ``com_w`` [m], its base at ZYX angles ``rpy`` [rad] and each foot
    sphere resting on its contact point ``contacts_w`` [m] ((4, 3), :data:`~footholds.legs.LEGS`
    order; the sphere's centre one foot radius above the point).

    The base origin is ``com_w − R · robot.com_in_base`` (the CoM offset at the standing
    configuration), and each leg's joints come from
    :func:`~footholds.robot.leg_inverse_kinematics` of its foot centre in the base frame.
    """
    R_base_to_world = rotation_zyx(np.asarray(rpy, dtype=float))
    base_w = np.asarray(com_w, dtype=float) - R_base_to_world @ robot.com_in_base
    contacts = np.asarray(contacts_w, dtype=float)
    joints, reachable = {}, True
    for k, leg in enumerate(LEGS):
        foot_w = contacts[k] + np.array([0.0, 0.0, robot.foot_radius_m])
        angles, ok = leg_inverse_kinematics(robot.legs[leg], R_base_to_world.T @ (foot_w - base_w))
        if not np.all(np.isfinite(angles)):  # out of the workspace: the leg stands as it would standing
            angles = robot.legs[leg].standing_joints_rad
        reachable = reachable and bool(ok)
        joints.update(zip(robot.joint_names[leg], (float(a) for a in angles)))
    return RobotPose(base_w, quat_wxyz_from_rpy(rpy), joints, reachable)


def standing_pose(robot: RobotModel, base_xy_w, ground_height_m: float, yaw_rad: float = 0.0) -> RobotPose:
    """The robot standing (its standing joints) with its base origin over ``base_xy_w`` [m], at the
    standing height above ``ground_height_m`` [m], heading ``yaw_rad``."""
    x, y = (float(v) for v in base_xy_w)
    joints = {
        name: float(a) for leg in LEGS for name, a in zip(robot.joint_names[leg], robot.legs[leg].standing_joints_rad)
    }
    base = np.array([x, y, ground_height_m + robot.standing_base_height_m])
    return RobotPose(base, quat_wxyz_from_rpy((0.0, 0.0, yaw_rad)), joints)


def pose_from_joints(robot: RobotModel, base_pos_w, base_wxyz, joint_pos_rad) -> RobotPose:
    """A logged pose: base origin [m], quaternion (w, x, y, z) and the 12 joints [rad] in
    :attr:`~footholds.robot.RobotModel.actuated_joints` order."""
    joints = dict(zip(robot.actuated_joints, (float(a) for a in joint_pos_rad)))
    return RobotPose(np.asarray(base_pos_w, dtype=float), np.asarray(base_wxyz, dtype=float), joints)
