"""CasADi versions of the SRBD pieces the nonlinear formulation needs (paper eq. 3).

They mirror :mod:`footholds.feasibility.dynamics` term by term; a test checks that both give
the same numbers.
"""

from __future__ import annotations

import casadi as ca


def rotation_zyx(theta) -> ca.SX:
    """R = Rz(yaw) Ry(pitch) Rx(roll) for Theta = (roll, pitch, yaw)."""
    cr, sr = ca.cos(theta[0]), ca.sin(theta[0])
    cp, sp = ca.cos(theta[1]), ca.sin(theta[1])
    cy, sy = ca.cos(theta[2]), ca.sin(theta[2])
    return ca.vertcat(
        ca.horzcat(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        ca.horzcat(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        ca.horzcat(-sp, cp * sr, cp * cr),
    )


def euler_rate_matrix(theta) -> ca.SX:
    """T(pitch, yaw): omega_world = T Theta_dot."""
    cp, sp = ca.cos(theta[1]), ca.sin(theta[1])
    cy, sy = ca.cos(theta[2]), ca.sin(theta[2])
    return ca.vertcat(
        ca.horzcat(cy * cp, -sy, 0),
        ca.horzcat(sy * cp, cy, 0),
        ca.horzcat(-sp, 0, 1),
    )


def euler_rate_matrix_dot(theta, theta_dot) -> ca.SX:
    """dT/dt along the motion."""
    cp, sp = ca.cos(theta[1]), ca.sin(theta[1])
    cy, sy = ca.cos(theta[2]), ca.sin(theta[2])
    dp, dy = theta_dot[1], theta_dot[2]
    return ca.vertcat(
        ca.horzcat(-sy * cp * dy - cy * sp * dp, -cy * dy, 0),
        ca.horzcat(cy * cp * dy - sy * sp * dp, -sy * dy, 0),
        ca.horzcat(-cp * dp, 0, 0),
    )


def angular_momentum_rate(theta, theta_dot, theta_ddot, inertia_body) -> ca.SX:
    """L_dot = (T Theta_dot) x I_W (T Theta_dot) + I_W (T_dot Theta_dot + T Theta_ddot)."""
    r = rotation_zyx(theta)
    i_w = r @ inertia_body @ r.T
    t = euler_rate_matrix(theta)
    omega = t @ theta_dot
    omega_dot = euler_rate_matrix_dot(theta, theta_dot) @ theta_dot + t @ theta_ddot
    return ca.cross(omega, i_w @ omega) + i_w @ omega_dot
