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
    return np.array(_log_of_rows(np.asarray(rotation, dtype=float).tolist()))


def _log_of_rows(rows) -> tuple[float, float, float]:
    """:func:`rotation_log` of R given as three rows of floats (Python floats and math: numpy's
    scalar clip/arccos and small-array operations cost microseconds each at the control rate)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rows
    cos_angle = min(1.0, max(-1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    angle = math.acos(cos_angle)
    x, y, z = r21 - r12, r02 - r20, r10 - r01  # 2 sin θ n
    if angle < _SMALL_ANGLE_RAD:
        return 0.5 * x, 0.5 * y, 0.5 * z
    if np.pi - angle > _NEAR_PI_RAD:
        scale = angle / (2.0 * math.sin(angle))
        return scale * x, scale * y, scale * z
    # Near π, sin θ vanishes: take n from the symmetric part, (R + Rᵀ)/2 = cos θ I + (1 − cos θ) n nᵀ,
    # and its sign from the antisymmetric part.
    r = np.array(rows)
    outer = (0.5 * (r + r.T) - cos_angle * np.eye(3)) / (1.0 - cos_angle)
    k = int(np.argmax(np.diag(outer)))
    axis = outer[:, k] / math.sqrt(max(outer[k, k], 1e-300))
    axis /= np.linalg.norm(axis)
    if axis @ np.array([x, y, z]) < 0.0:
        axis = -axis
    return tuple((angle * axis).tolist())


def euler_terms(rpy, rpy_rate) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rotation_zyx(rpy), T(rpy), Ṫ(rpy, rpy_rate))`` (3, 3) each, the formulas of
    :func:`~footholds.feasibility.model.dynamics.rotation_zyx`,
    :func:`~footholds.feasibility.model.dynamics.euler_rate_matrix` and
    :func:`~footholds.feasibility.model.dynamics.euler_rate_matrix_dot` for one orientation
    (those are vectorized over orientations: many small array operations)."""
    return tuple(np.array(rows) for rows in _euler_rows(np.asarray(rpy).tolist(), np.asarray(rpy_rate).tolist()))


def _euler_rows(rpy, rpy_rate):
    """:func:`euler_terms` as rows of Python floats."""
    roll, pitch, yaw = rpy
    _, dp, dy = rpy_rate
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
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
    return rotation, rate, rate_dot


def _times(m, x) -> tuple[float, float, float]:
    """m x for m 3 rows of 3 floats."""
    x0, x1, x2 = x
    return tuple(r0 * x0 + r1 * x1 + r2 * x2 for r0, r1, r2 in m)


def _transposed_times(m, x) -> tuple[float, float, float]:
    """mᵀ x."""
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = m
    x0, x1, x2 = x
    return a0 * x0 + b0 * x1 + c0 * x2, a1 * x0 + b1 * x1 + c1 * x2, a2 * x0 + b2 * x1 + c2 * x2


def desired_angular_acceleration_w(state: RobotState, reference: BaseReference, settings: WbcSettings) -> np.ndarray:
    """ω̇_des [rad/s²], world frame: feed-forward of the Euler references plus PD (module docstring).

    In Python floats: the 3-vectors and 3×3 products of one orientation cost less so than as
    arrays.
    """
    rotation = state.R_base_to_world.tolist()
    rate = reference.rpy_rate.tolist()
    rotation_ref, t_ref, t_dot_ref = _euler_rows(reference.rpy.tolist(), rate)
    omega_ref_w = _times(t_ref, rate)
    feed_forward = [a + b for a, b in zip(_times(t_ref, reference.rpy_acc.tolist()), _times(t_dot_ref, rate))]
    columns = [_transposed_times(rotation, column) for column in zip(*rotation_ref)]  # of Rᵀ R_ref
    error_b = _log_of_rows(tuple(zip(*columns)))
    omega_w = state.base_ang_vel_w.tolist()
    rate_error_b = _transposed_times(rotation, [a - b for a, b in zip(omega_ref_w, omega_w)])
    pd_b = [
        kp * e + kd * r
        for kp, kd, e, r in zip(settings.kp_rot.tolist(), settings.kd_rot.tolist(), error_b, rate_error_b)
    ]
    return np.array([a + b for a, b in zip(feed_forward, _times(rotation, pd_b))])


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
