"""Horizons of several sub-horizons chained at way-points (paper Sec. III-A, Fig. 2)."""

from dataclasses import replace

import numpy as np
import pytest
from conftest import step_problem, two_step_horizon

from footholds import ProblemError, problem_from_dict, problem_to_dict
from footholds.feasibility.convex.solve import solve_convex
from footholds.feasibility.problem import BoundaryState


def test_a_horizon_of_one_subhorizon_is_the_single_curve_problem():
    single = step_problem()
    explicit = replace(single, subhorizon_phases=(3,))
    a, b = solve_convex(single), solve_convex(explicit)
    assert a.feasible and b.feasible
    assert a.cost == b.cost
    np.testing.assert_array_equal(a.com[0].control_points, b.com[0].control_points)


def test_two_subhorizons_give_two_segments_that_meet_at_the_waypoint():
    problem = two_step_horizon()
    result = solve_convex(problem)
    assert result.feasible, result.status
    assert result.verify().ok
    first, second = (segment.curve() for segment in result.com)
    assert result.com[0].t_end_s == pytest.approx(result.com[1].t_start_s)
    for order in range(4):  # position, velocity, acceleration, jerk are continuous
        np.testing.assert_allclose(first.evaluate(first.duration_s, order)[0], second.evaluate(0.0, order)[0], atol=1e-9)
    np.testing.assert_allclose(first.evaluate(first.duration_s)[0], problem.waypoints[0].com, atol=1e-12)


def test_the_horizon_is_the_chain_of_its_subproblems():
    problem = two_step_horizon()
    whole = solve_convex(problem)
    parts = [solve_convex(p) for p in problem.subproblems()]
    assert whole.cost == pytest.approx(sum(p.cost for p in parts))
    assert len(whole.samples) == sum(len(p.samples) for p in parts)
    assert [s.phase for s in whole.samples] == sorted(s.phase for s in whole.samples)
    assert whole.samples[-1].t_s == pytest.approx(problem.duration_s)


def test_an_infeasible_subhorizon_makes_the_horizon_infeasible_and_is_named():
    problem = two_step_horizon(angular="zero")
    stuck = BoundaryState(com=np.array([0.06, -0.3, 0.55]), com_vel=np.array([0.08, 0.0, 0.0]))
    result = solve_convex(replace(problem, waypoints=(stuck,)))
    assert not result.feasible
    assert result.failed_subhorizon == 0
    assert result.to_dict()["failed_subhorizon"] == 0


def test_waypoints_and_subhorizon_phases_round_trip_through_json():
    problem = two_step_horizon()
    data = problem_to_dict(problem)
    assert data["subhorizon_phases"] == [3, 3] and len(data["waypoints"]) == 1
    assert problem_from_dict(data) == problem
    single = problem_to_dict(step_problem())
    assert "waypoints" not in single and "subhorizon_phases" not in single


@pytest.mark.parametrize(
    "change,field",
    [
        (dict(subhorizon_phases=(2, 3)), "subhorizon_phases"),
        (dict(subhorizon_phases=(6,)), "waypoints"),
        (dict(subhorizon_phases=(3, 0, 3)), "subhorizon_phases[1]"),
        (dict(subhorizon_phases=None), "subhorizon_phases"),
    ],
)
def test_inconsistent_subhorizons_are_rejected_naming_the_field(change, field):
    with pytest.raises(ProblemError) as info:
        replace(two_step_horizon(), **change)
    assert info.value.field == field


def test_translating_a_horizon_moves_its_waypoints_and_keeps_the_verdict():
    problem = two_step_horizon()
    moved = problem.translated([1.0, 2.0, 0.3])
    np.testing.assert_allclose(moved.waypoints[0].com, problem.waypoints[0].com + [1.0, 2.0, 0.3])
    a, b = solve_convex(problem), solve_convex(moved)
    assert a.feasible == b.feasible and a.cost == pytest.approx(b.cost, rel=1e-6)
