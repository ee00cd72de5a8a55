"""CasADi versions of the SRBD pieces the nonlinear formulation needs (paper eq. 3).

They give the numbers of :mod:`footholds.feasibility.dynamics` (a test checks it); L_dot is
evaluated in the body frame, where its expression and derivatives are about half the size.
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


def body_rate_matrix(theta) -> ca.SX:
    """E(roll, pitch): omega_body = E Theta_dot, with omega_world = R E Theta_dot = T Theta_dot."""
    cr, sr = ca.cos(theta[0]), ca.sin(theta[0])
    cp, sp = ca.cos(theta[1]), ca.sin(theta[1])
    return ca.vertcat(
        ca.horzcat(1, 0, -sp),
        ca.horzcat(0, cr, sr * cp),
        ca.horzcat(0, -sr, cr * cp),
    )


def body_rate_matrix_dot(theta, theta_dot) -> ca.SX:
    """dE/dt along the motion."""
    cr, sr = ca.cos(theta[0]), ca.sin(theta[0])
    cp, sp = ca.cos(theta[1]), ca.sin(theta[1])
    dr, dp = theta_dot[0], theta_dot[1]
    return ca.vertcat(
        ca.horzcat(0, 0, -cp * dp),
        ca.horzcat(0, -sr * dr, cr * cp * dr - sr * sp * dp),
        ca.horzcat(0, -cr * dr, -sr * cp * dr - cr * sp * dp),
    )


def angular_momentum_rate_body(theta, theta_dot, theta_ddot, inertia_body) -> ca.SX:
    """R^T L_dot = I w_dot + w x I w with w = E Theta_dot the body-frame angular velocity.

    The same quantity as :func:`angular_momentum_rate`, in the body frame: the inertia stays
    constant there, so the expression (and its derivatives, which IPOPT evaluates every
    iteration) is about half the size of the world-frame one.
    """
    e = body_rate_matrix(theta)
    omega = e @ theta_dot
    omega_dot = e @ theta_ddot + body_rate_matrix_dot(theta, theta_dot) @ theta_dot
    return inertia_body @ omega_dot + ca.cross(omega, inertia_body @ omega)


def angular_momentum_rate(theta, theta_dot, theta_ddot, inertia_body) -> ca.SX:
    """L_dot = (T Theta_dot) x I_W (T Theta_dot) + I_W (T_dot Theta_dot + T Theta_ddot),
    evaluated as R (R^T L_dot) (see :func:`angular_momentum_rate_body`)."""
    return rotation_zyx(theta) @ angular_momentum_rate_body(theta, theta_dot, theta_ddot, inertia_body)
