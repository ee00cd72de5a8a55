"""Reading a convex QP's solution back: the cost is the QP's objective, the samples cover every phase."""

import pytest

from footholds.feasibility import build_convex, solve_convex
from footholds.feasibility.qp.backends import solve_qp
from helpers import step_problem


def test_reported_cost_is_the_qp_objective_at_the_solution():
    build = build_convex(step_problem())
    solution = solve_qp(build.qp)
    z = solution.z
    objective = 0.5 * z @ (build.qp.P @ z) + build.qp.q @ z + build.qp.r
    result = solve_convex(step_problem())
    assert result.cost == pytest.approx(objective, rel=1e-6)


def test_samples_cover_every_phase_with_the_forces_of_its_contacts():
    problem = step_problem(samples_per_phase=7)
    result = solve_convex(problem)
    assert len(result.samples) == 7 * len(problem.phases)
    for s in result.samples:
        assert tuple(s.forces) == problem.phases[s.phase].legs
    times = [s.t_s for s in result.samples]
    assert times[0] == 0.0 and times[-1] == pytest.approx(problem.duration_s)
