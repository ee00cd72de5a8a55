"""The convex formulation's options: a floored PIQP regularization gives the same answers, and
the default floors it where a phase stands on two feet."""

import pytest

from footholds import ProblemError
from footholds.feasibility.convex.options import ConvexOptions
from footholds.feasibility.convex.solve import solve_convex
from footholds.feasibility.qp.backends import PIQP_DEFAULT_REGULARIZATION, PIQP_REGULARIZATION_FLOOR
from footholds.gait import crawl, trot
from footholds.planning import plan_problem
from footholds.robot import hyq
from footholds.terrain import scenario


def test_a_floored_piqp_regularization_gives_a_trots_verdict_and_cost():
    problem = plan_problem(hyq(), trot(), scenario("flat"), velocity_w=(0.3, 0.0))
    default = solve_convex(problem)
    floored = solve_convex(problem, ConvexOptions(piqp_regularization=1e-8))
    assert default.feasible and floored.feasible
    assert floored.cost == pytest.approx(default.cost, rel=1e-6)
    assert floored.verify().ok


def test_the_default_floors_the_regularization_where_a_phase_stands_on_two_feet():
    trotting = plan_problem(hyq(), trot(), scenario("flat"), velocity_w=(0.3, 0.0))
    crawling = plan_problem(hyq(), crawl(), scenario("flat"), velocity_w=(0.05, 0.0))
    options = ConvexOptions()
    assert {options.regularization_for(sub) for sub in trotting.subproblems()} == {PIQP_REGULARIZATION_FLOOR}
    assert {options.regularization_for(sub) for sub in crawling.subproblems()} == {PIQP_DEFAULT_REGULARIZATION}
    chosen = ConvexOptions(piqp_regularization=1e-9)  # a given value holds everywhere
    assert {chosen.regularization_for(sub) for sub in trotting.subproblems() + crawling.subproblems()} == {1e-9}


def test_a_trot_solved_by_default_has_the_cost_of_piqp_s_own_regularization_and_of_clarabel():
    problem = plan_problem(hyq(), trot(), scenario("flat"), velocity_w=(0.3, 0.0), start_base_xy=(0.01, 0.0))
    default = solve_convex(problem)
    own = solve_convex(problem, ConvexOptions(piqp_regularization=PIQP_DEFAULT_REGULARIZATION))
    clarabel = solve_convex(problem, solver="clarabel")
    assert default.feasible and own.feasible and clarabel.feasible
    assert default.cost == pytest.approx(own.cost, rel=1e-6)
    assert default.cost == pytest.approx(clarabel.cost, rel=1e-6)
    assert default.verify().ok


@pytest.mark.parametrize("value", [0.0, -1e-8, 2.0, float("nan")])
def test_a_bad_regularization_is_named(value):
    with pytest.raises(ProblemError) as error:
        ConvexOptions(piqp_regularization=value)
    assert error.value.field == "piqp_regularization"
