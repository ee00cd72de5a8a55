"""Bezier identities: boundary conditions, derivatives, subdivision, elevation, products."""

import numpy as np
import pytest

from footholds.feasibility.model.bezier import Bezier, BoundaryCurve, interpolating_curve, product_weights

RNG = np.random.default_rng(7)


@pytest.mark.parametrize("k_start,k_end", [(1, 1), (2, 2), (3, 3), (4, 4), (2, 3), (4, 1)])
def test_boundary_derivatives_match_the_fixed_conditions(k_start, k_end):
    start, end = RNG.normal(size=(k_start, 3)), RNG.normal(size=(k_end, 3))
    duration = 0.7
    curve = BoundaryCurve.from_boundary(start, end, duration)
    assert curve.degree == k_start + k_end
    c = curve.curve(RNG.normal(size=3))  # any free point keeps the boundary conditions
    for r in range(k_start):
        np.testing.assert_allclose(c.evaluate(0.0, r)[0], start[r], atol=1e-9)
    for r in range(k_end):
        np.testing.assert_allclose(c.evaluate(duration, r)[0], end[r], atol=1e-9)


def test_all_four_derivatives_give_the_papers_degree_eight_and_two_give_degree_four():
    four = BoundaryCurve.from_boundary(np.zeros((4, 3)), np.ones((4, 3)), 1.0)
    two = BoundaryCurve.from_boundary(np.zeros((2, 3)), np.ones((2, 3)), 1.0)
    assert (four.degree, four.free_index) == (8, 4)
    assert (two.degree, two.free_index) == (4, 2)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_derivatives_agree_with_finite_differences(order):
    curve = Bezier(RNG.normal(size=(9, 3)), 1.3)
    t = np.linspace(0.1, 1.2, 7)
    h = 1e-5
    fd = (curve.evaluate(t + h, order - 1) - curve.evaluate(t - h, order - 1)) / (2 * h)
    np.testing.assert_allclose(curve.evaluate(t, order), fd, rtol=1e-5, atol=1e-4)
    np.testing.assert_allclose(curve.derivative(order).evaluate(t), curve.evaluate(t, order), atol=1e-9)


def test_subdivision_reproduces_the_curve():
    curve = Bezier(RNG.normal(size=(9, 3)), 2.0)
    left, right = curve.split(0.8)
    t = np.linspace(0.0, 0.8, 9)
    np.testing.assert_allclose(left.evaluate(t), curve.evaluate(t), atol=1e-12)
    np.testing.assert_allclose(right.evaluate(t * 1.5), curve.evaluate(0.8 + t * 1.5), atol=1e-12)
    piece = curve.restrict(0.3, 1.1)
    np.testing.assert_allclose(piece.evaluate([0.0, 0.4, 0.8]), curve.evaluate([0.3, 0.7, 1.1]), atol=1e-12)


def test_degree_elevation_keeps_the_curve():
    curve = Bezier(RNG.normal(size=(5, 2)), 0.5)
    t = np.linspace(0, 0.5, 11)
    np.testing.assert_allclose(curve.elevate(11).evaluate(t), curve.evaluate(t), atol=1e-12)


def test_affine_forms_equal_the_curve_for_any_free_point():
    curve = BoundaryCurve.from_boundary(RNG.normal(size=(4, 3)), RNG.normal(size=(4, 3)), 0.9)
    x = RNG.normal(size=3)
    t = np.linspace(0, 0.9, 13)
    for order in (0, 2):
        a, b = curve.affine(t, order)
        np.testing.assert_allclose(a + b[:, None] * x, curve.curve(x).evaluate(t, order), atol=1e-9)


def test_product_weights_give_the_pointwise_product():
    f, g = Bezier(RNG.normal(size=5), 1.0), Bezier(RNG.normal(size=4), 1.0)
    product = Bezier(np.einsum("kij,i,j->k", product_weights(4, 3), f.control_points, g.control_points), 1.0)
    t = np.linspace(0, 1, 9)
    np.testing.assert_allclose(product.evaluate(t), f.evaluate(t) * g.evaluate(t), atol=1e-12)


def test_interpolating_curve_has_no_free_point_and_meets_both_ends():
    start, end = RNG.normal(size=(3, 3)), RNG.normal(size=(3, 3))
    curve = interpolating_curve(start, end, 1.5)
    assert curve.degree == 5
    for r in range(3):
        np.testing.assert_allclose(curve.evaluate(0.0, r)[0], start[r], atol=1e-9)
        np.testing.assert_allclose(curve.evaluate(1.5, r)[0], end[r], atol=1e-9)


def test_curves_are_read_only_and_reject_bad_durations():
    curve = Bezier(np.zeros((3, 3)), 1.0)
    with pytest.raises(ValueError):
        curve.control_points[0, 0] = 1.0
    with pytest.raises(ValueError):
        Bezier(np.zeros((3, 3)), 0.0)
