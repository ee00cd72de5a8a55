"""The typed transition problem: its sample times, and horizons of several sub-horizons
(their phases and way-points, consistency, translation)."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import ProblemError
from footholds.feasibility import solve_convex
from helpers import step_problem, two_step_horizon


def test_sample_times_are_those_of_linspace_number_for_number():
    rng = np.random.default_rng(3)
    for _ in range(200):
        durations = tuple(rng.uniform(0.01, 1.5, size=3))
        problem = step_problem(durations=durations, samples_per_phase=int(rng.integers(2, 25)))
        starts = problem.phase_start_times_s
        expected = np.linspace(starts[:-1], starts[1:], problem.samples_per_phase, axis=1)
        np.testing.assert_array_equal(np.array(problem.sample_times_s()), expected)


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
