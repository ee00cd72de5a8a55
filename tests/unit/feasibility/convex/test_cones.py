"""The contact-wrench-cone route (L_dot = 0, no force bound): the same verdicts and costs as the QP
with its forces, forces that verify, and the QP with its forces wherever the route does not apply."""

import numpy as np
import pytest

from footholds import clear_caches
from footholds.bench.ccroc import landing_patch_problems
from footholds.examples import crawl_transition
from footholds.feasibility import solve_convex
from footholds.feasibility.convex.build import build_convex
from footholds.feasibility.convex.cones import SOLVER, phase_cone, solve_by_cones
from footholds.feasibility.model.dynamics import phase_edges
from helpers import FEET_W, stance_problem, step_problem


def _zero_mode(problem, constraints):
    return problem.replace(angular="zero", max_normal_force_n=None, constraints=constraints)


def _landings():
    """Crawl landings around the nominal one, near and far (some infeasible), both constraint modes."""
    nominal = crawl_transition().phases[-1].contacts["RF"]
    for constraints in ("continuous", "sampled"):
        for dx in (-0.4, -0.1, 0.0, 0.2, 0.5):
            for dy in (-0.3, 0.0, 0.2):
                yield _zero_mode(crawl_transition(landing_w=nominal + [dx, dy, 0.0]), constraints)


CASES = list(_landings()) + landing_patch_problems()[::25]


def test_route_answers_as_the_qp_with_its_forces():
    """Every verdict and cost equals PIQP's on the QP with the forces; the feasible answers are
    (nearly all) the route's and verify, at dense times too in the continuous mode; every
    infeasible one is PIQP's."""
    feasible = routed_count = 0
    for problem in CASES:
        routed, reference = solve_convex(problem), solve_convex(problem, "piqp")
        assert routed.feasible == reference.feasible
        if not reference.feasible:
            assert routed.solver != SOLVER
            continue
        feasible += 1
        routed_count += routed.solver == SOLVER
        assert routed.cost == pytest.approx(reference.cost, rel=1e-7, abs=1e-9)
        np.testing.assert_allclose(routed.com[0].control_points, reference.com[0].control_points, atol=1e-6)
        dense = 20 if problem.constraints == "continuous" else 0
        assert routed.verify(dense_per_phase=dense).ok
    assert 0 < feasible < len(CASES)  # both verdicts are exercised
    assert routed_count >= 0.9 * feasible  # the route gives up only where a tolerance is at stake


def test_route_answer_does_not_depend_on_what_it_kept():
    """The same z, bit for bit, from a fresh cone as from the kept one."""
    problem = _zero_mode(crawl_transition(), "continuous")
    build = build_convex(problem, "numpy")
    kept = solve_by_cones(build)
    clear_caches("convex.wrench_cones", "convex.wrench_cone_layouts")
    fresh = solve_by_cones(build)
    assert kept.found and fresh.found
    assert np.array_equal(kept.z, fresh.z)


@pytest.mark.parametrize(
    "problem",
    [
        step_problem(angular="tracked", max_normal_force_n=None),  # L_dot variables
        step_problem(angular="zero"),  # a force bound
        stance_problem(angular="zero", feet={leg: FEET_W[leg] for leg in ("LF", "RH")}),  # two feet
    ],
    ids=["tracked", "force bound", "two feet"],
)
def test_route_leaves_what_it_cannot_state_to_the_qp(problem):
    assert solve_by_cones(build_convex(problem)) is None
    assert solve_convex(problem).solver != SOLVER


def test_an_explicit_solver_is_that_solver():
    problem = step_problem(angular="zero", max_normal_force_n=None)
    assert solve_convex(problem).solver == SOLVER
    assert solve_convex(problem, "piqp").solver == "piqp"


def test_cone_weights_exert_wrenches_inside_and_refuse_outside():
    phase = step_problem().phases[1]  # three feet
    cone = phase_cone(phase, 0.6)
    assert cone is not None
    np.testing.assert_array_equal(cone.edges, phase_edges(phase, 0.6))
    rng = np.random.default_rng(3)
    lambdas = rng.exponential(size=(200, cone.generators.shape[1]))
    lambdas[::4, rng.integers(0, cone.generators.shape[1], 50)] = 0.0  # some on the cone's faces
    inside = lambdas @ cone.generators.T
    weights = cone.weights(inside)
    assert not np.isnan(weights).any() and np.all(weights >= 0.0)
    np.testing.assert_allclose(weights @ cone.generators.T, inside, atol=1e-9)
    assert np.all(cone.facets @ inside.T <= 1e-9)
    outside = -inside[:20]  # the cone is pointed: no wrench and its opposite are both in it
    assert np.isnan(cone.weights(outside)).all()
