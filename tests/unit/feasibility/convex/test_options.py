"""The convex formulation's options: a floored PIQP regularization gives the same answers."""

import pytest

from footholds import ProblemError
from footholds.feasibility.convex.options import ConvexOptions
from footholds.feasibility.convex.solve import solve_convex
from footholds.gait import trot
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


@pytest.mark.parametrize("value", [0.0, -1e-8, 2.0, float("nan")])
def test_a_bad_regularization_is_named(value):
    with pytest.raises(ProblemError) as error:
        ConvexOptions(piqp_regularization=value)
    assert error.value.field == "piqp_regularization"
