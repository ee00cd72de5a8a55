"""Contact wrench cones in halfspace form and the rows they leave on the CoM's free point."""

import numpy as np
import pytest
from scipy.optimize import linprog

from footholds.examples import crawl_transition
from footholds.feasibility.dynamics import wrench_generators
from footholds.feasibility.wrench_cone import cone_facets, irredundant_rows


def _in_cone_lp(generators, w) -> bool:
    lp = linprog(np.zeros(len(generators)), A_eq=generators.T, b_eq=w, bounds=[(0, None)] * len(generators), method="highs")
    return lp.status == 0


@pytest.mark.parametrize("phase", [0, 1], ids=["four feet", "three feet"])
def test_the_halfspaces_hold_exactly_the_wrenches_the_feet_can_exert(phase):
    problem = crawl_transition()
    generators = wrench_generators(problem.phases[phase], problem.friction, problem.initial.com).T
    facets = cone_facets(generators)
    assert np.allclose(np.linalg.norm(facets, axis=1), 1.0)
    assert np.all(generators @ facets.T <= 1e-9)  # every edge wrench is inside
    rng = np.random.default_rng(phase)
    inside = outside = 0
    for _ in range(200):
        w = rng.normal(size=6) + generators.mean(axis=0) * rng.uniform(0.0, 6.0)
        by_facets = bool(np.all(facets @ w <= 1e-9))
        assert by_facets == _in_cone_lp(generators, w)
        inside += by_facets
        outside += not by_facets
    assert inside > 20 and outside > 20  # both sides were tried


def test_feet_on_one_line_give_no_full_cone():
    feet = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    edges = np.array([[0.5, 0.5, 1.0], [0.5, -0.5, 1.0], [-0.5, 0.5, 1.0], [-0.5, -0.5, 1.0]])
    generators = np.array([np.r_[e, np.cross(p, e)] for p in feet for e in edges])
    with pytest.raises(ValueError, match="full-dimensional"):
        cone_facets(generators)


def test_only_the_facets_of_the_polytope_are_kept():
    cube = np.vstack([np.eye(3), -np.eye(3)])
    looser = np.vstack([cube, 0.5 * np.ones((1, 3)), [[1.0, 1.0, 0.0]]])  # x+y+z <= 4 and x+y <= 3: implied
    rhs = np.r_[np.ones(6), 2.0, 3.0]
    assert irredundant_rows(looser, rhs).tolist() == list(range(6))
    cut = np.vstack([looser, [[1.0, 1.0, 1.0]]])  # x+y+z <= 1 cuts a corner: a facet
    assert irredundant_rows(cut, np.r_[rhs, 1.0]).tolist() == [0, 1, 2, 3, 4, 5, 8]


def test_an_empty_or_flat_polytope_is_not_reduced():
    cube = np.vstack([np.eye(3), -np.eye(3)])
    assert irredundant_rows(cube, np.r_[np.ones(3), -2.0 * np.ones(3)]) is None  # x >= 2 and x <= 1
    assert irredundant_rows(cube, np.r_[np.ones(3), np.ones(2), -1.0]) is None  # z = 1 exactly: no interior
