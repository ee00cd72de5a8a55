"""Single rigid body dynamics: the affine wrench, Euler-rate maps, L_dot and friction pyramids."""

import numpy as np
import pytest

from footholds.feasibility.model.bezier import Bezier, BoundaryCurve
from footholds.feasibility.model.dynamics import (
    angular_momentum,
    angular_momentum_rate,
    body_wrench,
    contact_frame,
    contact_matrix,
    contact_wrench,
    euler_rate_matrix,
    euler_rate_matrix_dot,
    friction_pyramid_rows,
    rotation_zyx,
    wrench_at,
    wrench_curve,
)

RNG = np.random.default_rng(3)


INERTIA = np.array([[4.08, 0.006, -0.37], [0.006, 11.39, -0.068], [-0.37, -0.068, 12.61]])


@pytest.mark.parametrize("k", [2, 3, 4])
def test_affine_cross_product_form_equals_the_direct_cross_product(k):
    curve = BoundaryCurve.from_boundary(RNG.normal(size=(k, 3)), RNG.normal(size=(k, 3)), 0.8)
    x = RNG.normal(size=3)
    w0, wx = wrench_curve(curve, mass_kg=87.0)
    t = np.linspace(0, 0.8, 17)
    affine = w0.evaluate(t) + np.einsum("kab,b->ka", wx.evaluate(t), x)
    c = curve.curve(x)
    direct = body_wrench(c.evaluate(t), c.evaluate(t, 2), np.zeros(3), 87.0)
    np.testing.assert_allclose(affine, direct, rtol=1e-10, atol=1e-8)
    at_w0, at_wx = wrench_at(curve, 87.0, t)  # the sampled mode's values, from the affine forms directly
    np.testing.assert_allclose(at_w0, w0.evaluate(t), rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(at_wx, wx.evaluate(t), rtol=1e-10, atol=1e-8)


def _orientation_curve():
    return Bezier(RNG.normal(scale=0.4, size=(6, 3)), 1.0)


def test_euler_rate_matrix_maps_euler_rates_to_world_angular_velocity():
    theta_curve = _orientation_curve()
    t, h = 0.37, 1e-6
    r_dot = (rotation_zyx(theta_curve.evaluate(t + h)[0]) - rotation_zyx(theta_curve.evaluate(t - h)[0])) / (2 * h)
    omega_skew = r_dot @ rotation_zyx(theta_curve.evaluate(t)[0]).T
    omega_fd = np.array([omega_skew[2, 1], omega_skew[0, 2], omega_skew[1, 0]])
    omega = euler_rate_matrix(theta_curve.evaluate(t)[0]) @ theta_curve.evaluate(t, 1)[0]
    np.testing.assert_allclose(omega, omega_fd, atol=1e-7)


def test_euler_rate_matrix_derivative_agrees_with_finite_differences():
    theta_curve = _orientation_curve()
    t, h = 0.61, 1e-6
    fd = (euler_rate_matrix(theta_curve.evaluate(t + h)[0]) - euler_rate_matrix(theta_curve.evaluate(t - h)[0])) / (
        2 * h
    )
    analytic = euler_rate_matrix_dot(theta_curve.evaluate(t)[0], theta_curve.evaluate(t, 1)[0])
    np.testing.assert_allclose(analytic, fd, atol=1e-7)


def test_l_dot_formula_agrees_with_finite_differences_of_angular_momentum():
    theta_curve = _orientation_curve()
    t = np.linspace(0.05, 0.95, 10)
    h = 1e-6
    momentum = lambda s: angular_momentum(theta_curve.evaluate(s), theta_curve.evaluate(s, 1), INERTIA)
    fd = (momentum(t + h) - momentum(t - h)) / (2 * h)
    l_dot = angular_momentum_rate(
        theta_curve.evaluate(t), theta_curve.evaluate(t, 1), theta_curve.evaluate(t, 2), INERTIA
    )
    np.testing.assert_allclose(l_dot, fd, rtol=1e-6, atol=1e-6)


def test_contact_matrix_gives_total_force_and_moment_about_the_origin():
    points, forces = RNG.normal(size=(4, 3)), RNG.normal(size=(4, 3))
    np.testing.assert_allclose(contact_matrix(points) @ forces.ravel(), contact_wrench(points, forces), atol=1e-12)
    moment = sum(np.cross(p, f) for p, f in zip(points, forces))
    np.testing.assert_allclose(contact_wrench(points, forces)[3:], moment, atol=1e-12)


@pytest.mark.parametrize("normal", [[0, 0, 1], [0.3, -0.2, 1.0], [1.0, 0.0, 0.2]])
def test_friction_pyramid_holds_in_the_contact_frame(normal):
    frame = contact_frame(normal)
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(frame[2], np.asarray(normal) / np.linalg.norm(normal), atol=1e-12)
    rows = friction_pyramid_rows(normal, 0.5)
    t1, t2, n = frame
    inside = 100.0 * n + 40.0 * t1 - 45.0 * t2  # |f_t| <= 0.5 f_n on both axes
    outside = 100.0 * n + 55.0 * t1  # |f_t1| > 0.5 f_n
    pulling = -10.0 * n
    assert np.all(rows @ inside <= 1e-9)
    assert np.any(rows @ outside > 0)
    assert np.any(rows @ pulling > 0)


def test_the_fast_cross_product_is_numpys_with_broadcasting():
    from footholds.feasibility.model.dynamics import cross

    rng = np.random.default_rng(1)
    for a_shape, b_shape in [((3,), (3,)), ((5, 3), (3,)), ((4, 1, 3), (2, 3)), ((7, 3), (7, 3))]:
        a, b = rng.normal(size=a_shape), rng.normal(size=b_shape)
        np.testing.assert_allclose(cross(a, b), np.cross(a, b), rtol=1e-14, atol=1e-14)


def test_the_inscribed_pyramid_stays_inside_the_cone_with_its_corners_on_it():
    from footholds.feasibility.model.dynamics import friction_pyramid_generators, inscribed_pyramid_friction

    normal = np.array([0.2, -0.1, 1.0]) / np.linalg.norm([0.2, -0.1, 1.0])
    mu = 0.4
    corners = friction_pyramid_generators(normal, inscribed_pyramid_friction(mu))
    along = corners @ normal
    across = np.linalg.norm(corners - along[:, None] * normal, axis=1)
    np.testing.assert_allclose(across / along, mu)  # the corners are on the cone
    outer = friction_pyramid_generators(normal, mu)  # the pyramid of the same coefficient is not inside
    assert np.all(np.linalg.norm(outer - (outer @ normal)[:, None] * normal, axis=1) / (outer @ normal) > mu)
