"""Contact wrench cones and polytopes in halfspace form: exactly the wrenches the feet can exert."""

import numpy as np
import pytest
from scipy.optimize import linprog

from footholds.examples import crawl_transition
from footholds.feasibility.candidates.wrench_cone import (
    cone_facets,
    cone_facets_through_origin,
    cone_triangulation,
    wrench_polytope,
)
from footholds.feasibility.model.dynamics import wrench_generators


def _exertable_lp(generators, w, n_legs=None, f_max=None) -> bool:
    """Is w = sum lambda_g v_g with lambda >= 0 (and each foot's sum <= f_max)? By HiGHS."""
    bound = {} if f_max is None else dict(A_ub=np.repeat(np.eye(n_legs), 4, axis=1), b_ub=np.full(n_legs, f_max))
    lp = linprog(
        np.zeros(len(generators)),
        A_eq=generators.T,
        b_eq=w,
        bounds=[(0, None)] * len(generators),
        method="highs",
        **bound,
    )
    return lp.status == 0


def _phase_generators(phase: int) -> np.ndarray:
    problem = crawl_transition()
    return wrench_generators(problem.phases[phase], problem.friction, problem.initial.com).T


@pytest.mark.parametrize("phase", [0, 1], ids=["four feet", "three feet"])
def test_the_halfspaces_hold_exactly_the_wrenches_the_feet_can_exert(phase):
    generators = _phase_generators(phase)
    facets = cone_facets(generators)
    assert np.allclose(np.linalg.norm(facets, axis=1), 1.0)
    assert np.all(generators @ facets.T <= 1e-9)  # every edge wrench is inside
    rng = np.random.default_rng(phase)
    inside = outside = 0
    for _ in range(200):
        w = rng.normal(size=6) + generators.mean(axis=0) * rng.uniform(0.0, 6.0)
        by_facets = bool(np.all(facets @ w <= 1e-9))
        assert by_facets == _exertable_lp(generators, w)
        inside += by_facets
        outside += not by_facets
    assert inside > 20 and outside > 20  # both sides were tried


@pytest.mark.parametrize("phase", [0, 1], ids=["four feet", "three feet"])
def test_the_triangulation_covers_the_cone_with_simplicial_cones_of_its_edges(phase):
    generators = _phase_generators(phase)
    facets, simplices = cone_triangulation(generators)
    np.testing.assert_array_equal(facets, cone_facets(generators))
    assert simplices.shape[1] == 6 and len(np.unique(simplices, axis=0)) == len(simplices)
    matrices = generators[simplices].transpose(0, 2, 1)  # each simplex's edges as columns
    assert np.all(np.abs(np.linalg.det(matrices)) > 1e-12)
    rng = np.random.default_rng(20 + phase)
    for _ in range(100):  # a point of the cone lies in one of them
        w = rng.exponential(size=len(generators)) @ generators
        weights = np.linalg.solve(matrices, np.broadcast_to(w, (len(matrices), 6))[..., None])[..., 0]
        assert np.any(np.all(weights >= -1e-9, axis=1))


@pytest.mark.parametrize("phase", [0, 1], ids=["four feet", "three feet"])
def test_with_a_force_bound_the_polytope_holds_exactly_the_wrenches_within_it(phase):
    generators = _phase_generators(phase)
    n_legs, f_max = len(generators) // 4, 0.9  # per foot, in the units of the generators' normal force
    h_w, h = wrench_polytope(generators, n_legs, f_max)
    assert np.allclose(np.linalg.norm(h_w, axis=1), 1.0)
    assert np.all(h_w @ (f_max * generators).T <= h[:, None] + 1e-9)  # a foot at its bound on an edge
    rng = np.random.default_rng(10 + phase)
    inside = outside = unbounded_only = 0
    for _ in range(200):
        w = rng.normal(size=6) * 0.2 + generators.mean(axis=0) * rng.uniform(0.0, 1.2 * n_legs * f_max)
        by_facets = bool(np.all(h_w @ w <= h + 1e-9))
        assert by_facets == _exertable_lp(generators, w, n_legs, f_max)
        inside += by_facets
        outside += not by_facets
        unbounded_only += (not by_facets) and _exertable_lp(generators, w)
    assert inside > 20 and unbounded_only > 20  # the bound itself was tested, not only the pyramids
    cone_rows, zeros = wrench_polytope(generators, n_legs, None)
    assert np.array_equal(cone_rows, cone_facets(generators)) and not zeros.any()


def test_the_cut_through_the_cone_and_the_hull_through_its_apex_give_the_same_facets():
    for phase in (0, 1):
        rays = _phase_generators(phase)
        rays = rays / np.linalg.norm(rays, axis=1, keepdims=True)
        assert np.allclose(cone_facets(rays), cone_facets_through_origin(rays), atol=1e-9)


def test_a_cone_its_mean_direction_does_not_cut_is_found_through_its_apex():
    rays = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, -1.0, 0.01]])  # pointed: (1, 1, 300) sees all
    facets = cone_facets(rays)  # the rays' mean is (0, 0, 1), at 90 degrees to the first two
    assert len(facets) == 3
    assert np.all(rays @ facets.T <= 1e-12)
    assert np.all(facets @ rays.sum(axis=0) < 0.0)  # the inside is below every facet


def test_feet_on_one_line_give_no_full_cone():
    feet = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    edges = np.array([[0.5, 0.5, 1.0], [0.5, -0.5, 1.0], [-0.5, 0.5, 1.0], [-0.5, -0.5, 1.0]])
    generators = np.array([np.r_[e, np.cross(p, e)] for p in feet for e in edges])
    with pytest.raises(ValueError, match="full-dimensional"):
        cone_facets(generators)
    with pytest.raises(ValueError, match="full-dimensional"):
        wrench_polytope(generators, 2, 1.0)
