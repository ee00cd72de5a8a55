"""The base task of the WBC: the centroidal wrench that tracks the CoM and orientation references.

In the spirit of Focchi et al. 2016 (the WBC of the paper's Fig. "control scheme"), the desired
wrench about the CoM, world axes, is

    w_des = [ m (c̈_ref + Kp (c_ref − c) + Kd (ċ_ref − ċ) − g) ;
              I_W ω̇_des + ω × I_W ω ],

    ω̇_des = T(Θ_ref) Θ̈_ref + Ṫ(Θ_ref, Θ̇_ref) Θ̇_ref
            + R (Kp_rot ⊙ log(Rᵀ R_ref) + Kd_rot ⊙ Rᵀ (ω_ref − ω)),      ω_ref = T(Θ_ref) Θ̇_ref,

with R = R_base_to_world, R_ref = rotation_zyx(Θ_ref), ``log`` the rotation-matrix logarithm
(axis × angle, base axes: no Euler-angle differences, no wrap-around at ±π) and the orientation
gains applied about the base axes. The contact forces f produce ``A f`` with
``A = [I … I; [p_1 − c]× … [p_k − c]×]`` (the paper's eq. 1 about the CoM;
:func:`footholds.feasibility.model.dynamics.contact_matrix` of the feet relative to the CoM).
"""

from __future__ import annotations

import math

import numpy as np

from .rigid_body import RobotState
from .setpoints import BaseReference
from .settings import WbcSettings

_SMALL_ANGLE_RAD = 1e-8
_NEAR_PI_RAD = 1e-4


def rotation_log(rotation: np.ndarray) -> np.ndarray:
    """log(R) as a rotation vector θ n [rad] (|θ| <= π) with exp([θ n]×) = R, also near θ = π."""
    r = np.asarray(rotation, dtype=float)
    # Python floats and math: numpy's scalar clip/arccos and small-array operations cost
    # microseconds each at the controller's rate.
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r.tolist()
    cos_angle = min(1.0, max(-1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    angle = math.acos(cos_angle)
    antisymmetric = (r21 - r12, r02 - r20, r10 - r01)  # 2 sin θ n
    if angle < _SMALL_ANGLE_RAD:
        return 0.5 * np.array(antisymmetric)
    if np.pi - angle > _NEAR_PI_RAD:
        return angle / (2.0 * math.sin(angle)) * np.array(antisymmetric)
    # Near π, sin θ vanishes: take n from the symmetric part, (R + Rᵀ)/2 = cos θ I + (1 − cos θ) n nᵀ,
    # and its sign from the antisymmetric part.
    outer = (0.5 * (r + r.T) - cos_angle * np.eye(3)) / (1.0 - cos_angle)
    k = int(np.argmax(np.diag(outer)))
    axis = outer[:, k] / math.sqrt(max(outer[k, k], 1e-300))
    axis /= np.linalg.norm(axis)
    if axis @ np.array(antisymmetric) < 0.0:
        axis = -axis
    return angle * axis


def euler_terms(rpy, rpy_rate) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rotation_zyx(rpy), T(rpy), Ṫ(rpy, rpy_rate))`` (3, 3) each, the formulas of
    :func:`~footholds.feasibility.model.dynamics.rotation_zyx`,
    :func:`~footholds.feasibility.model.dynamics.euler_rate_matrix` and
    :func:`~footholds.feasibility.model.dynamics.euler_rate_matrix_dot` for one orientation,
    in Python floats (those are vectorized over orientations: many small array operations)."""
    roll, pitch, yaw = rpy.tolist() if isinstance(rpy, np.ndarray) else rpy
    _, dp, dy = rpy_rate.tolist() if isinstance(rpy_rate, np.ndarray) else rpy_rate
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rotation = (
        (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        (-sp, cp * sr, cp * cr),
    )
    rate = ((cy * cp, -sy, 0.0), (sy * cp, cy, 0.0), (-sp, 0.0, 1.0))
    rate_dot = (
        (-sy * cp * dy - cy * sp * dp, -cy * dy, 0.0),
        (cy * cp * dy - sy * sp * dp, -sy * dy, 0.0),
        (-cp * dp, 0.0, 0.0),
    )
    return np.array(rotation), np.array(rate), np.array(rate_dot)


def desired_angular_acceleration_w(state: RobotState, reference: BaseReference, settings: WbcSettings) -> np.ndarray:
    """ω̇_des [rad/s²], world frame: feed-forward of the Euler references plus PD (module docstring)."""
    rotation = state.R_base_to_world
    rotation_ref, t_ref, t_dot_ref = euler_terms(reference.rpy, reference.rpy_rate)
    omega_ref_w = t_ref @ reference.rpy_rate
    feed_forward = t_ref @ reference.rpy_acc + t_dot_ref @ reference.rpy_rate
    error_b = rotation_log(rotation.T @ rotation_ref)
    rate_error_b = rotation.T @ (omega_ref_w - state.base_ang_vel_w)
    return feed_forward + rotation @ (settings.kp_rot * error_b + settings.kd_rot * rate_error_b)


def desired_wrench_w(
    state: RobotState, reference: BaseReference, settings: WbcSettings, mass_kg: float, gravity_w: np.ndarray
) -> np.ndarray:
    """w_des (6,): force [N] and moment about the CoM [N m], world axes (module docstring)."""
    com_acc_w = (
        reference.com_acc_w
        + settings.kp_com * (reference.com_w - state.com_w)
        + settings.kd_com * (reference.com_vel_w - state.com_vel_w)
    )
    inertia, omega = state.inertia_com_w, state.base_ang_vel_w
    (wx, wy, wz), (lx, ly, lz) = omega.tolist(), (inertia @ omega).tolist()
    gyroscopic = (wy * lz - wz * ly, wz * lx - wx * lz, wx * ly - wy * lx)  # ω × I ω
    wrench = np.empty(6)
    wrench[:3] = mass_kg * (com_acc_w - gravity_w)
    wrench[3:] = inertia @ desired_angular_acceleration_w(state, reference, settings)
    wrench[3:] += gyroscopic
    return wrench
