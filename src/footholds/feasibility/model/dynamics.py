"""Single rigid body dynamics (paper Sec. III): wrench, contact matrix, Euler ZYX rates, L_dot.

Conventions: world frame z up, gravity g = (0, 0, -9.81) m/s^2. The base orientation is
Theta = (roll phi, pitch theta, yaw psi) with R = Rz(psi) Ry(theta) Rx(phi) (ZYX), and the
angular velocity in the world frame is omega = T(Theta) Theta_dot.

The SRBD wrench balance (paper eq. 1) is

    w = [ m (c'' - g) ; m c x (c'' - g) + L_dot ] = A f,    A = [ I_3 ... I_3 ; [p_1]x ... [p_j]x ].
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .bezier import Bezier, BoundaryCurve, elevation_matrix, product_weights

GRAVITY_W = np.array([0.0, 0.0, -9.81])
"""Gravity in the world frame [m/s^2]."""

GRAVITY_MPS2 = float(np.linalg.norm(GRAVITY_W))
"""|g| [m/s^2]: m |g| is the weight, the unit forces are scaled by."""


def cross(a, b) -> np.ndarray:
    """a x b over the last axis, broadcast (without np.cross's per-call overhead, which
    dominated the planner's many small products)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def skew(v) -> np.ndarray:
    """[v]x, the matrix of the cross product v x (.), vectorized over leading axes."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def rotation_zyx(theta) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) for Theta = (roll, pitch, yaw); vectorized: (..., 3, 3)."""
    theta = np.asarray(theta, dtype=float)
    cr, sr = np.cos(theta[..., 0]), np.sin(theta[..., 0])
    cp, sp = np.cos(theta[..., 1]), np.sin(theta[..., 1])
    cy, sy = np.cos(theta[..., 2]), np.sin(theta[..., 2])
    r = np.empty(theta.shape[:-1] + (3, 3))
    r[..., 0, 0], r[..., 0, 1], r[..., 0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    r[..., 1, 0], r[..., 1, 1], r[..., 1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    r[..., 2, 0], r[..., 2, 1], r[..., 2, 2] = -sp, cp * sr, cp * cr
    return r


def euler_rate_matrix(theta) -> np.ndarray:
    """T(pitch, yaw) with omega_world = T Theta_dot (ZYX Euler angles); (..., 3, 3)."""
    theta = np.asarray(theta, dtype=float)
    cp, sp = np.cos(theta[..., 1]), np.sin(theta[..., 1])
    cy, sy = np.cos(theta[..., 2]), np.sin(theta[..., 2])
    t = np.zeros(theta.shape[:-1] + (3, 3))
    t[..., 0, 0], t[..., 0, 1] = cy * cp, -sy
    t[..., 1, 0], t[..., 1, 1] = sy * cp, cy
    t[..., 2, 0], t[..., 2, 2] = -sp, 1.0
    return t


def euler_rate_matrix_dot(theta, theta_dot) -> np.ndarray:
    """dT/dt = dT/dpitch * pitch_dot + dT/dyaw * yaw_dot; (..., 3, 3)."""
    theta, theta_dot = np.asarray(theta, dtype=float), np.asarray(theta_dot, dtype=float)
    cp, sp = np.cos(theta[..., 1]), np.sin(theta[..., 1])
    cy, sy = np.cos(theta[..., 2]), np.sin(theta[..., 2])
    dp, dy = theta_dot[..., 1], theta_dot[..., 2]
    t = np.zeros(theta.shape[:-1] + (3, 3))
    t[..., 0, 0] = -sy * cp * dy - cy * sp * dp
    t[..., 0, 1] = -cy * dy
    t[..., 1, 0] = cy * cp * dy - sy * sp * dp
    t[..., 1, 1] = -sy * dy
    t[..., 2, 0] = -cp * dp
    return t


def inertia_world(theta, inertia_body) -> np.ndarray:
    """I_W = R I_B R^T, vectorized over orientations."""
    r = rotation_zyx(theta)
    return r @ np.asarray(inertia_body, dtype=float) @ np.swapaxes(r, -1, -2)


def angular_momentum_rate(theta, theta_dot, theta_ddot, inertia_body) -> np.ndarray:
    """L_dot(Theta, Theta_dot, Theta_ddot) about the CoM, world frame (paper eq. 3).

        L_dot = (T Theta_dot) x I_W (T Theta_dot) + I_W (T_dot Theta_dot + T Theta_ddot)

    Vectorized over leading axes; returns (..., 3) [N m].
    """
    theta_dot = np.asarray(theta_dot, dtype=float)[..., None]
    theta_ddot = np.asarray(theta_ddot, dtype=float)[..., None]
    t = euler_rate_matrix(theta)
    i_w = inertia_world(theta, inertia_body)
    omega = t @ theta_dot
    omega_dot = euler_rate_matrix_dot(theta, theta_dot[..., 0]) @ theta_dot + t @ theta_ddot
    return cross(omega[..., 0], (i_w @ omega)[..., 0]) + (i_w @ omega_dot)[..., 0]


def angular_momentum(theta, theta_dot, inertia_body) -> np.ndarray:
    """L = I_W omega about the CoM, world frame [kg m^2/s]."""
    omega = np.einsum("...ij,...j->...i", euler_rate_matrix(theta), np.asarray(theta_dot, float))
    return np.einsum("...ij,...j->...i", inertia_world(theta, inertia_body), omega)


def contact_matrix(positions_w) -> np.ndarray:
    """A = [I_3 ... I_3; [p_1]x ... [p_j]x], shape (6, 3 j), for contact points (j, 3)."""
    p = np.asarray(positions_w, dtype=float).reshape(-1, 3)
    x, y, z = p.T
    a = np.zeros((6, 3 * len(p)))  # column 3 i + k: foot i, force axis k
    a[0, 0::3] = a[1, 1::3] = a[2, 2::3] = 1.0
    a[3, 1::3], a[3, 2::3] = -z, y  # [p]x, row by row
    a[4, 0::3], a[4, 2::3] = z, -x
    a[5, 0::3], a[5, 1::3] = -y, x
    return a


def contact_wrench(positions_w, forces_w) -> np.ndarray:
    """A f: total force and moment about the world origin of contact forces (j, 3) at (j, 3)."""
    p, f = np.asarray(positions_w, float), np.asarray(forces_w, float)
    return np.concatenate([f.sum(axis=-2), cross(p, f).sum(axis=-2)], axis=-1)


def body_wrench(com_w, com_acc_w, l_dot_w, mass_kg: float) -> np.ndarray:
    """w = [m (c'' - g); m c x (c'' - g) + L_dot], vectorized: (..., 6)."""
    lin = mass_kg * (np.asarray(com_acc_w, float) - GRAVITY_W)
    return np.concatenate([lin, cross(com_w, lin) + l_dot_w], axis=-1)


def contact_frame(normal_w) -> np.ndarray:
    """Rows (t1, t2, n): an orthonormal frame whose third axis is the unit contact normal."""
    return _contact_frame(tuple(np.asarray(normal_w, dtype=float).tolist()))


@lru_cache(maxsize=1024)
def _contact_frame(normal: tuple[float, float, float]) -> np.ndarray:
    n = np.array(normal) / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = helper - n * (helper @ n)
    t1 /= np.linalg.norm(t1)
    frame = np.array([t1, cross(n, t1), n])
    frame.setflags(write=False)
    return frame


def inscribed_pyramid_friction(cone_friction):
    """The pyramid coefficient μ_c / √2 of the friction pyramid inscribed in a Coulomb cone of
    coefficient ``cone_friction`` μ_c (its corners on the cone): forces inside it are inside the
    cone, whatever the pyramid's orientation about the normal. A float for a number, an array
    for an array."""
    value = np.asarray(cone_friction, dtype=float) / math.sqrt(2.0)
    return float(value) if value.ndim == 0 else value


def friction_pyramid_rows(normal_w, friction: float) -> np.ndarray:
    """G with G f <= 0 iff |f.t1| <= mu f.n and |f.t2| <= mu f.n (and so f.n >= 0); (4, 3)."""
    t1, t2, n = contact_frame(normal_w)
    return np.array([t1 - friction * n, -t1 - friction * n, t2 - friction * n, -t2 - friction * n])


def friction_pyramid_generators(normal_w, friction: float) -> np.ndarray:
    """Edges v_g = n + mu (+-t1 +-t2) of the pyramid, (4, 3): f = sum_g lambda_g v_g, lambda >= 0.

    Their cone is exactly {|f.t1| <= mu f.n, |f.t2| <= mu f.n}, and f.n = sum_g lambda_g.
    Read-only (one array per normal and coefficient, shared).
    """
    return _pyramid_generators(tuple(np.asarray(normal_w, dtype=float).tolist()), float(friction))


@lru_cache(maxsize=4096)
def _pyramid_generators(normal: tuple[float, float, float], friction: float) -> np.ndarray:
    t1, t2, n = _contact_frame(normal)
    signs = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]])
    edges = n + friction * (signs[:, :1] * t1 + signs[:, 1:] * t2)
    edges.setflags(write=False)
    return edges


def phase_edges(phase, friction: float) -> np.ndarray:
    """The pyramid edges of every foot of ``phase``, (n_legs, 4, 3), legs in ``phase.legs`` order;
    ``friction`` is the coefficient of the feet without their own (``phase.frictions``)."""
    return np.array(
        [friction_pyramid_generators(phase.normals[leg], phase.friction_of(leg, friction)) for leg in phase.legs]
    )


def wrench_generators(phase, friction: float, origin_w) -> np.ndarray:
    """The contact wrench [f; (p - o) x f] of a unit weight on each pyramid edge, (6, 4 n_legs).

    Columns leg by leg (``phase.legs`` order), edge by edge: the wrench of the phase's feet is
    this matrix times the edge weights lambda >= 0.
    """
    edges = phase_edges(phase, friction)
    arms = phase.contact_points_w - np.asarray(origin_w, dtype=float)
    moments = cross(arms[:, None, :], edges)
    return np.concatenate([edges, moments], axis=2).reshape(-1, 6).T


def wrench_at(curve: BoundaryCurve, mass_kg: float, times_s) -> tuple[np.ndarray, np.ndarray]:
    """The values of :func:`wrench_curve`'s ``w0`` (K, 6) and ``wx`` (K, 6, 3) at ``times_s``,
    from the curve's affine forms c = a + b x and c'' = A + B x there (no curve products)."""
    a, b = curve.affine(times_s, 0)
    acc, acc_b = curve.affine(times_s, 2)
    acc_g = acc - GRAVITY_W
    w0 = np.concatenate([acc_g, cross(a, acc_g)], axis=1) * mass_kg
    wx = np.zeros((len(b), 6, 3))
    wx[:, :3, :] = acc_b[:, None, None] * np.eye(3)
    wx[:, 3:, :] = skew(acc_b[:, None] * a - b[:, None] * acc_g)
    return w0, wx * mass_kg


def wrench_curve(curve: BoundaryCurve, mass_kg: float) -> tuple[Bezier, Bezier]:
    """The gravito-inertial wrench of a one-free-point CoM curve, affine in the free point x.

    Returns Bezier curves ``w0`` (values (6,)) and ``wx`` (values (6, 3)) of degree 2n - 2 with
    w(t) = w0(t) + wx(t) x, where w omits L_dot. The cross product is affine because b and B
    are scalar curves (C-CROC):

        c x (c'' - g) = a x A' + (B [a]x - b [A']x) x,    A' = A - g.
    """
    n = curve.degree
    a, b = curve.affine_curves(0)
    acc, acc_b = curve.affine_curves(2)
    acc_g = acc.control_points - GRAVITY_W  # A' = A - g (partition of unity)
    w = product_weights(n, n - 2)  # (2n - 1, n + 1, n - 1)
    k = w.shape[0]
    cross_aa = w.reshape(k, -1) @ cross(a.control_points[:, None], acc_g[None, :]).reshape(-1, 3)
    b_skew_a = ((w @ acc_b.control_points) @ skew(a.control_points).reshape(n + 1, 9)).reshape(k, 3, 3)
    b_skew_acc = ((b.control_points @ w) @ skew(acc_g).reshape(n - 1, 9)).reshape(k, 3, 3)
    lin_elevate = elevation_matrix(n - 2, 2 * n - 2)
    w0 = np.concatenate([lin_elevate @ acc_g, cross_aa], axis=1) * mass_kg
    wx = np.zeros((2 * n - 1, 6, 3))
    wx[:, :3, :] = (lin_elevate @ acc_b.control_points)[:, None, None] * np.eye(3)
    wx[:, 3:, :] = b_skew_a - b_skew_acc
    return Bezier(w0, curve.duration_s), Bezier(wx * mass_kg, curve.duration_s)
