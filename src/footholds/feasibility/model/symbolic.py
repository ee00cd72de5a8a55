"""CasADi versions of the SRBD pieces the nonlinear formulation needs (paper eq. 3).

They give the numbers of :mod:`footholds.feasibility.model.dynamics` (a test checks it); L_dot is
evaluated in the body frame, where its expression and derivatives are about half the size.
"""

from __future__ import annotations

from functools import lru_cache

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


def orientation_local(v, inertia_body):
    """(R^T L_dot, L_dot) of one sample from v = (Theta, Theta_dot, Theta_ddot), a 9-vector."""
    l_dot_b = angular_momentum_rate_body(v[0:3], v[3:6], v[6:9], inertia_body)
    return l_dot_b, rotation_zyx(v[0:3]) @ l_dot_b


@lru_cache(maxsize=1)
def orientation_functions() -> tuple[ca.Function, ca.Function, ca.Function, ca.Function]:
    """One sample's angular terms and their exact derivatives, as CasADi functions of
    v = (Theta, Theta_dot, Theta_ddot) and the body inertia:

      * ``terms(v, I) -> y``, y = (R^T L_dot, L_dot), a 6-vector;
      * ``vjp(v, I, w) -> (dy/dv)^T w`` (9);
      * ``jacobian(v, I) -> dy/dv`` (6 x 9);
      * ``hessian(v, I, lam_f, u_w, u_b) -> d2 psi/dv2`` (9 x 9) of
        psi = lam_f |R^T L_dot|^2 + u_w . L_dot + u_b . R^T L_dot: the part of an NLP's
        Lagrangian a sample's orientation enters (cost weight lam_f, and the weights its
        constraints give L_dot and R^T L_dot).

    The Hessian is taken in two stages, through m = (w, w_dot, R^T u_w + u_b) (the body rate,
    its derivative and the weights in the body frame), in which psi is a polynomial:
    d2 psi/dv2 = J_m^T (d2 psi/dm2) J_m + sum_i (d psi/dm_i) d2 m_i/dv2. That is the same
    matrix (a test checks it) in about a fifth fewer operations than CasADi's Hessian of psi.
    """
    v, inertia, w = ca.SX.sym("v", 9), ca.SX.sym("inertia", 3, 3), ca.SX.sym("w", 6)
    lam_f, u_w, u_b = ca.SX.sym("lam_f"), ca.SX.sym("u_w", 3), ca.SX.sym("u_b", 3)
    theta, theta_dot, theta_ddot = v[0:3], v[3:6], v[6:9]
    y = ca.vertcat(*orientation_local(v, inertia))
    terms = ca.Function("orientation_terms", [v, inertia], [y], ["v", "inertia"], ["y"])
    vjp = ca.Function(
        "orientation_vjp", [v, inertia, w], [ca.gradient(ca.dot(w, y), v)], ["v", "inertia", "w"], ["vjp"]
    )
    jacobian = ca.Function("orientation_jacobian", [v, inertia], [ca.jacobian(y, v)], ["v", "inertia"], ["dy_dv"])

    e = body_rate_matrix(theta)
    m = ca.vertcat(
        e @ theta_dot,
        e @ theta_ddot + body_rate_matrix_dot(theta, theta_dot) @ theta_dot,
        rotation_zyx(theta).T @ u_w + u_b,
    )
    m_sym = ca.SX.sym("m", 9)
    omega, omega_dot, u = m_sym[0:3], m_sym[3:6], m_sym[6:9]
    l_dot_b = inertia @ omega_dot + ca.cross(omega, inertia @ omega)
    hessian_m, gradient_m = ca.hessian(lam_f * ca.dot(l_dot_b, l_dot_b) + ca.dot(u, l_dot_b), m_sym)
    weights = ca.SX.sym("weights", 9)
    curvature = ca.hessian(ca.dot(weights, m), v)[0]  # sum_i weights_i d2 m_i/dv2
    gradient_m = ca.substitute(gradient_m, m_sym, m)
    j_m = ca.jacobian(m, v)
    hessian = j_m.T @ ca.substitute(hessian_m, m_sym, m) @ j_m + ca.substitute(curvature, weights, gradient_m)
    hessian_fn = ca.Function(
        "orientation_hessian",
        [v, inertia, lam_f, u_w, u_b],
        [hessian],
        ["v", "inertia", "lam_f", "u_w", "u_b"],
        ["d2psi_dv2"],
        {"cse": True},
    )
    return terms, vjp, jacobian, hessian_fn
