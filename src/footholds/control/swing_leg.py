"""Swing legs: a world-frame foot target → joint references (IK) → joint-impedance torques.

For a swing leg with target ``(p_des, ṗ_des[, p̈_des])`` (world frame):

* ``q_des = leg_inverse_kinematics(leg, Rᵀ (p_des − p_base))`` with the current base pose, so
  the foot follows the world-frame curve whatever the base does. If the target is out of reach
  (outside the workspace or the joint limits), it is moved along the segment from the current
  foot position (the current joints clipped to their limits) toward the target to the farthest
  reachable point found, and the leg is reported as clamped (for joints whose range is wider
  than a turn the inverse kinematics takes the angles nearest the standing ones);
* ``q̇_des = J_leg⁺ (ṗ_des − J_base v_base)`` (damped least squares; zero when clamped), with J
  the foot's linear Jacobian (LOCAL_WORLD_ALIGNED) split into the base and leg columns;
* ``τ = Kp (q_des − q) + Kd (q̇_des − q̇) + h_leg(q, v) [+ M_leg q̈_des]``, the last term when the
  target has an acceleration: ``q̈_des = J_leg⁺ (p̈_des − J̇ v)`` with the base acceleration
  taken as zero.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..robot.kinematics import LegModel, leg_forward_kinematics, leg_inverse_kinematics
from .setpoints import SwingTarget

_CLAMP_SAMPLES = 33
_CLAMP_BISECTIONS = 12


@dataclass(frozen=True, eq=False)
class SwingJointReference:
    """Joint references of one swing leg (HAA, HFE, KFE).

    Attributes:
        joints_rad: q_des [rad], inside the joint limits.
        joint_vel_rad_s: q̇_des [rad/s].
        foot_in_base: The foot position q_des reaches, base frame [m] (the target unless clamped).
        clamped: True if the target was out of reach and ``foot_in_base`` is the nearest reachable
            point found on the way to it.
        inverse_kinematics_time_s: Wall time of finding ``joints_rad`` (the inverse kinematics,
            and the search along the way when clamped) [s].
    """

    joints_rad: np.ndarray
    joint_vel_rad_s: np.ndarray
    foot_in_base: np.ndarray
    clamped: bool
    inverse_kinematics_time_s: float = 0.0


def reachable_joints(leg: LegModel, target_in_base: np.ndarray, current_joints_rad: np.ndarray):
    """``(joints_rad, foot_in_base, clamped)``: the IK of the target, or of a reachable point toward it."""
    joints, ok = leg_inverse_kinematics(leg, target_in_base)
    if bool(ok):
        return joints, np.asarray(target_in_base, dtype=float), False
    anchor_joints = np.clip(current_joints_rad, leg.joint_lower_rad, leg.joint_upper_rad)
    anchor = leg_forward_kinematics(leg, anchor_joints)
    direction = np.asarray(target_in_base, dtype=float) - anchor
    s = np.linspace(0.0, 1.0, _CLAMP_SAMPLES)
    candidates, ok = leg_inverse_kinematics(leg, anchor + s[:, None] * direction)
    ok = ok.copy()
    ok[0] = True  # the anchor is reachable by construction (its IK may pick another branch)
    best = int(np.flatnonzero(ok)[-1])
    joints = candidates[best] if best > 0 else anchor_joints
    low, high = s[best], s[min(best + 1, _CLAMP_SAMPLES - 1)]
    for _ in range(_CLAMP_BISECTIONS if best < _CLAMP_SAMPLES - 1 else 0):
        mid = 0.5 * (low + high)
        trial, trial_ok = leg_inverse_kinematics(leg, anchor + mid * direction)
        if bool(trial_ok):
            low, joints = mid, trial
        else:
            high = mid
    return joints, leg_forward_kinematics(leg, joints), True


def damped_solve(jacobian: np.ndarray, rhs: np.ndarray, damping_m: float) -> np.ndarray:
    """x = (JᵀJ + λ² I)⁻¹ Jᵀ rhs: least-squares inverse of a 3×3 leg Jacobian, damped near singularities.

    The 3×3 system is solved by its adjugate in Python floats (``np.linalg.solve``'s call costs
    more than the arithmetic); JᵀJ + λ² I is symmetric positive definite for λ > 0.
    """
    normal = jacobian.T @ jacobian
    (a, b, c), (_, d, e), (_, _, f) = normal.tolist()  # symmetric: the upper triangle
    damping = damping_m * damping_m
    a, d, f = a + damping, d + damping, f + damping
    u, v, w = (jacobian.T @ rhs).tolist()
    # The adjugate of the symmetric [[a, b, c], [b, d, e], [c, e, f]].
    m00, m01, m02 = d * f - e * e, c * e - b * f, b * e - c * d
    m11, m12, m22 = a * f - c * c, b * c - a * e, a * d - b * b
    det = a * m00 + b * m01 + c * m02
    return np.array(
        [
            (m00 * u + m01 * v + m02 * w) / det,
            (m01 * u + m11 * v + m12 * w) / det,
            (m02 * u + m12 * v + m22 * w) / det,
        ]
    )


def swing_joint_reference(
    leg: LegModel,
    target: SwingTarget,
    base_pos_w: np.ndarray,
    R_base_to_world: np.ndarray,
    current_joints_rad: np.ndarray,
    foot_jacobian_w: np.ndarray,
    leg_columns: np.ndarray,
    v: np.ndarray,
    damping_m: float,
) -> SwingJointReference:
    """q_des and q̇_des of one swing leg (module docstring). ``foot_jacobian_w`` is (3, nv)."""
    target_in_base = R_base_to_world.T @ (target.foot_pos_w - base_pos_w)
    start = time.perf_counter()
    joints, reached, clamped = reachable_joints(leg, target_in_base, current_joints_rad)
    ik_time_s = time.perf_counter() - start
    if clamped:
        joint_vel = np.zeros(3)
    else:
        base_part_w = foot_jacobian_w[:, :6] @ v[:6]
        joint_vel = damped_solve(foot_jacobian_w[:, leg_columns], target.foot_vel_w - base_part_w, damping_m)
    return SwingJointReference(joints, joint_vel, reached, clamped, ik_time_s)
