"""What a closed-loop run achieved, from its log: the metrics.json contract of ``footholds simulate``."""

from __future__ import annotations

import numpy as np

from ..feasibility.model.dynamics import euler_rate_matrix
from ..robot import RobotModel, robot_defaults
from ..robot.defaults import round_to
from ..terrain.scenarios import STAIRS_START_X_M  # noqa: F401 (HyQ's stairs start; others: robot_defaults)
from .simulate import LoopResult

STAIRS_CLEAR_M = 0.5
"""HyQ's CoM has crossed the stairs this far past their last riser (the hind feet over it) [m]."""


def stairs_clear_m(robot: RobotModel | None = None) -> float:
    """How far past the last riser [m] ``robot``'s CoM must get: :data:`STAIRS_CLEAR_M` × its leg
    length over HyQ's (``robot_defaults(robot).length_scale``); HyQ's 0.5 m for None."""
    return STAIRS_CLEAR_M if robot is None else round_to(STAIRS_CLEAR_M * robot_defaults(robot).length_scale)


def stairs_goal_x_m(stairs, risers: int | None = None, robot: RobotModel | None = None) -> float:
    """The CoM x [m] that counts as crossing ``stairs`` (or its first ``risers`` risers): the last
    riser crossed plus :func:`stairs_clear_m` of ``robot`` (HyQ's 0.5 m for None)."""
    crossed = stairs.risers_x_m if risers is None else stairs.risers_x_m[:risers]
    return float(crossed[-1]) + stairs_clear_m(robot)


def pitch_rates(rpy: np.ndarray, ang_vel_w: np.ndarray) -> np.ndarray:
    """Theta_dot from the world angular velocity: T(Theta)^-1 omega, per row; the pitch column."""
    return np.array([np.linalg.solve(euler_rate_matrix(theta), w)[1] for theta, w in zip(rpy, ang_vel_w)])


def foot_slip(feet_w: np.ndarray, contact: np.ndarray) -> dict:
    """How far the feet slid while on the ground: per stance (a run of contact samples of one
    foot, (time, leg) boolean ``contact``), the horizontal distance [m] between where the foot
    centre (``feet_w``, (time, leg, 3)) was at its first and its last sample; their mean and
    max, and how many stances there were."""
    slips = []
    for leg in range(contact.shape[1]):
        edges = np.flatnonzero(np.diff(np.r_[0, contact[:, leg].astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2]):
            slips.append(float(np.linalg.norm(feet_w[stop - 1, leg, :2] - feet_w[start, leg, :2])))
    return {
        "mean": float(np.mean(slips)) if slips else 0.0,
        "max": float(np.max(slips)) if slips else 0.0,
        "stances": len(slips),
    }


def metrics(result: LoopResult, *, goal_x_m: float | None = None, duration_s: float | None = None) -> dict:
    """The run's figures. ``goal_x_m``: the base must get past this x (crossing the stairs);
    without it, a run succeeds if it does not fall (trunk on the ground, the base below the
    run's ``fall_height_m``, or off the terrain's map: ``left_map``) and covers its whole
    ``duration_s``. ``loop_time_split_s`` is where
    the wall time went (:class:`~footholds.closed_loop.simulate.LoopTiming`). The commands'
    figures compare the CoM velocity and the base heading with the commanded ones, from the
    first second of the gait on for the velocity (the start-up aside); ``foot_slip_m`` is
    :func:`foot_slip`."""
    log = result.log
    walking = log["t_s"] >= 0.0
    if not walking.any():
        raise ValueError("the run has no walking samples")
    t = log["t_s"][walking]
    com, com_ref = log["com"][walking], log["com_ref"][walking]
    rpy, rpy_ref = log["rpy"][walking], log["rpy_ref"][walking]
    height = log["base_height"][walking]
    fell = bool(result.trunk_contact or height.min() < result.fall_height_m or result.left_map)
    distance = float(com[-1, 0] - com[0, 0])
    full_time = duration_s is None or t[-1] >= duration_s - 0.01
    reached = True if goal_x_m is None else bool(com[-1, 0] >= goal_x_m)
    pitch_rate = pitch_rates(rpy, log["ang_vel"][walking])
    settled = t >= min(1.0, t[-1])  # the start-up transient aside
    lateral = log["com_vel"][walking][settled, 1]
    planning = np.array([p.planning_time_s for p in result.plans]) if result.plans else np.zeros(1)
    yaw = np.unwrap(rpy[:, 2])
    heading = np.column_stack([np.cos(yaw), np.sin(yaw)])
    velocity_xy = log["com_vel"][walking][:, :2]
    commands = {}
    if "vel_cmd" in log:  # logs of older runs have no commands
        error = velocity_xy[settled] - log["vel_cmd"][walking][settled]
        heading_error = np.angle(np.exp(1j * (yaw - log["yaw_cmd"][walking])))
        commands = {
            "velocity_tracking_rms_m_s": float(np.sqrt(np.mean(np.sum(error**2, axis=1)))) if error.size else 0.0,
            "heading_tracking_rms_rad": float(np.sqrt(np.mean(heading_error**2))),
            "foot_slip_m": foot_slip(log["feet_w"][walking], log["contact"][walking] > 0.5),
        }
    return {
        "success": bool(not fell and reached and full_time),
        "fell": fell,
        "trunk_contact": bool(result.trunk_contact),
        "left_map": bool(result.left_map),
        "leg_contact_s": float(result.leg_contact_s),
        "distance_m": distance,
        "duration_s": float(t[-1]),
        "com_tracking_rms_m": float(np.sqrt(np.mean(np.sum((com - com_ref) ** 2, axis=1)))),
        "pitch_tracking_rms_rad": float(np.sqrt(np.mean((rpy[:, 1] - rpy_ref[:, 1]) ** 2))),
        "peak_pitch_rate_rad_s": float(np.max(np.abs(pitch_rate))),
        "pitch_rate_rms_rad_s": float(np.sqrt(np.mean(pitch_rate**2))),
        "lateral_velocity_amplitude_m_s": float(0.5 * (lateral.max() - lateral.min())) if lateral.size else 0.0,
        "mean_forward_velocity_m_s": float(np.mean(np.sum(velocity_xy * heading, axis=1))),
        "yaw_change_rad": float(yaw[-1] - yaw[0]),
        **commands,
        "min_base_height_m": float(height.min()),
        "planner_time_per_step_s": {"median": float(np.median(planning)), "max": float(np.max(planning))},
        "planning_steps": len(result.plans),
        "fallback_steps": int(sum(p.fallback for p in result.plans)),
        "unverified_steps": int(sum(p.leg is not None and not p.verified for p in result.plans)),
        "moved_steps": int(sum(step.moved_by_check for p in result.plans for step in p.swings)),
        "real_time_factor": float(result.sim_time_s / result.wall_time_s) if result.wall_time_s > 0 else None,
        "loop_time_split_s": result.timing.as_dict(),
    }
