"""A simulate folder's replay as data: the robot's base and joints at evenly spaced times of the log,
and the ground it walked on.

log.npz holds the base pose (``base_pos_w``, ``base_quat_wxyz``) and the joints (``joint_pos``, in
:attr:`~footholds.robot.RobotModel.actuated_joints` order) at every control step. A log written
before they were logged has the CoM, the base's ZYX angles and the foot centres only: the base
origin is then rebuilt as ``com − R · com_in_base`` (the CoM offset at standing, so the base is off
by how far the legs moved the CoM) and the joints by the legs' inverse kinematics of the logged
foot centres, and the replay says so.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ...errors import ProblemError
from ...legs import LEGS
from ...robot import RobotModel
from ...terrain import Terrain
from ...validation import read_only
from .mesh import TriangleMesh, terrain_mesh
from .pose import RobotPose, pose_from_joints, pose_on_feet

REPLAY_FPS = 30.0
"""Frames per simulated second of a replay."""
LOGGED_POSE_KEYS = ("base_pos_w", "base_quat_wxyz", "joint_pos")


@dataclass(frozen=True, eq=False)
class ReplayFrames:
    """The robot at evenly spaced log times (arrays read-only).

    Attributes:
        t_s: (F,) gait times [s] of the frames (negative while standing and leading in).
        base_pos_w: (F, 3) base origin [m]. base_wxyz: (F, 4) base orientation (w, x, y, z).
        joint_pos: (F, 12) joints [rad], ``joint_names`` order.
        joint_names: The 12 actuated joints (the robot's URDF names).
        logged: The base and joints are the log's own (False: rebuilt, see the module docstring).
    """

    t_s: np.ndarray
    base_pos_w: np.ndarray
    base_wxyz: np.ndarray
    joint_pos: np.ndarray
    joint_names: tuple[str, ...]
    logged: bool

    def __len__(self) -> int:
        return len(self.t_s)

    def pose(self, frame: int, robot: RobotModel) -> RobotPose:
        """The robot at frame ``frame``."""
        return pose_from_joints(robot, self.base_pos_w[frame], self.base_wxyz[frame], self.joint_pos[frame])

    def frame_at(self, t_s: float) -> int:
        """The last frame at or before gait time ``t_s`` [s] (the first one before the log starts)."""
        return int(np.clip(np.searchsorted(self.t_s, t_s + 1e-9) - 1, 0, len(self.t_s) - 1))


def replay_frames(log: Mapping[str, np.ndarray], robot: RobotModel, fps: float = REPLAY_FPS) -> ReplayFrames:
    """The frames of ``log`` (a log.npz's series), ``fps`` per simulated second; the last row always."""
    t = np.asarray(log["t_s"], dtype=float)
    if t.ndim != 1 or len(t) == 0:
        raise ProblemError("log.t_s", "must be a non-empty series of times [s]")
    wanted = np.arange(t[0], t[-1], 1.0 / fps)
    rows = np.unique(np.append(np.clip(np.searchsorted(t, wanted), 0, len(t) - 1), len(t) - 1))
    logged = all(key in log for key in LOGGED_POSE_KEYS)
    if logged:
        base = np.asarray(log["base_pos_w"], dtype=float)[rows]
        wxyz = np.asarray(log["base_quat_wxyz"], dtype=float)[rows]
        joints = np.asarray(log["joint_pos"], dtype=float)[rows]
    else:
        names, poses = robot.actuated_joints, []
        for row in rows:  # foot centres one radius above the contact points pose_on_feet expects
            contacts = np.asarray(log["feet_w"][row], dtype=float) - [0.0, 0.0, robot.foot_radius_m]
            poses.append(pose_on_feet(robot, log["com"][row], log["rpy"][row], contacts))
        base = np.array([p.base_pos_w for p in poses])
        wxyz = np.array([p.base_wxyz for p in poses])
        joints = np.array([[p.joints_rad[name] for name in names] for p in poses])
    if joints.shape != (len(rows), 3 * len(LEGS)):
        raise ProblemError("log.joint_pos", f"must have 12 joints per row, got shape {joints.shape}")
    return ReplayFrames(
        read_only(t[rows].copy()),
        read_only(base),
        read_only(wxyz),
        read_only(joints),
        robot.actuated_joints,
        logged,
    )


def replay_terrain(terrain: Terrain, log: Mapping[str, np.ndarray], robot: RobotModel) -> TriangleMesh:
    """The ground under the walk: the CoM's path, a leg length and a half around it."""
    com = np.asarray(log["com"], dtype=float)
    reach = 1.5 * robot.leg_length_m
    return terrain_mesh(
        terrain, (com[:, 0].min() - reach, com[:, 0].max() + reach), (com[:, 1].min() - reach, com[:, 1].max() + reach)
    )
