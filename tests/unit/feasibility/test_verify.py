"""The independent re-check: a tampered result (forces, curve, orientation) fails it; many
results are re-checked in processes as in one."""

from dataclasses import replace

import numpy as np
import pytest

from footholds.feasibility import solve_convex
from footholds.feasibility.nonlinear import solve_nonlinear
from footholds.feasibility.verify import (
    VERIFY_MIN_SHARE,
    WITNESS_TOLERANCE,
    min_wrench_residual,
    verify,
    verify_all,
    worst_wrench_residual,
)
from helpers import problem_family, step_problem


def test_verify_rejects_a_tampered_result():
    result = solve_convex(step_problem(com_shift=(0.0, 0.06)))
    assert result.feasible and result.verify().ok
    sample = result.samples[5]
    forces = {leg: f * 1.2 for leg, f in sample.forces.items()}
    broken = replace(result, samples=result.samples[:5] + (sample._replace(forces=forces),) + result.samples[6:])
    assert not broken.verify().ok
    segment = result.com[0]
    moved = segment._replace(control_points=segment.control_points + [0.0, 0.0, 0.01])
    assert not replace(result, com=(moved,)).verify().ok


def test_verify_catches_an_orientation_that_does_not_produce_the_reported_l_dot():
    result = solve_nonlinear(step_problem())
    s = result.samples[7]
    theta, rate, acc = s.orientation
    broken = s._replace(orientation=(theta, rate + 0.5, acc))
    tampered = replace(result, samples=result.samples[:7] + (broken,) + result.samples[8:])
    assert result.verify().ok and not tampered.verify().ok


def with_contact_frictions(problem, friction):
    """``problem`` with every contact given its own pyramid coefficient ``friction``."""
    phases = [replace(p, frictions=dict.fromkeys(p.legs, friction)) for p in problem.phases]
    return problem.with_phases(phases)


def test_a_contact_s_own_friction_is_the_one_the_solvers_and_the_re_check_use():
    problem = step_problem(com_shift=(0.0, 0.06))
    own, shared = with_contact_frictions(problem, 0.05), replace(problem, friction=0.05)
    for solve in (solve_convex, solve_nonlinear):
        a, b = solve(own), solve(shared)
        assert a.feasible == b.feasible
        if a.feasible:
            assert np.isclose(a.cost, b.cost, rtol=1e-6)
    result = solve_convex(problem)  # its forces lean on the problem's 0.6 somewhere
    assert result.feasible and result.verify().ok
    report = result.verify(with_contact_frictions(problem, 1e-3))
    assert not report.ok and report.max_friction_violation_n > 0.0


def test_the_dense_check_s_one_lp_finds_the_worst_of_the_points_own_least_residuals():
    problem = step_problem(com_shift=(0.0, 0.06)).replace(max_normal_force_n=900.0)
    result = solve_convex(problem)
    assert result.feasible
    rng = np.random.default_rng(3)
    points = []
    for phase, start, end in zip(problem.phases, problem.phase_start_times_s, problem.phase_start_times_s[1:]):
        for t in np.linspace(start, end, 4):
            com, acc = result.com_position(t)[0], result.com_position(t, 2)[0]
            acc = acc + rng.normal(scale=3.0, size=3)  # most points now ask for a wrench no forces give
            # L_dot free, bounded or fixed (the witness serves the first and the last)
            bounds = [None, (np.full(3, -5.0), np.full(3, 5.0)), (np.zeros(3), np.zeros(3))][rng.integers(3)]
            points.append((phase, com, acc, bounds))
    each = [min_wrench_residual(problem, *point) for point in points]
    assert max(each) > 1.0 and min(each) < max(each)  # unreachable wrenches, of different sizes
    assert worst_wrench_residual(problem, points) == pytest.approx(max(each), rel=1e-6, abs=1e-9)
    # Point by point too: a witness settles a point only where it reaches the wrench.
    slack_n = WITNESS_TOLERANCE * problem.mass_kg * 9.81
    for point, least in zip(points, each):
        assert worst_wrench_residual(problem, [point]) == pytest.approx(least, rel=1e-6, abs=slack_n)
    assert worst_wrench_residual(problem, []) == 0.0


@pytest.mark.parametrize("angular", ["zero", "tracked"])  # L_dot fixed, L_dot free
def test_a_feasible_curve_s_dense_times_are_settled_by_witnesses_that_the_lp_confirms(angular):
    problem = step_problem(com_shift=(0.0, 0.06)).replace(angular=angular, constraints="continuous")
    result = solve_convex(problem)
    assert result.feasible
    zero = (np.zeros(3), np.zeros(3)) if angular == "zero" else None
    points = [
        (phase, result.com_position(t)[0], result.com_position(t, 2)[0], zero)
        for phase, start, end in zip(problem.phases, problem.phase_start_times_s, problem.phase_start_times_s[1:])
        for t in np.linspace(start, end, 12)  # neighbours: most share the edges of an earlier witness
    ]
    weight_n = problem.mass_kg * 9.81
    assert 0.0 <= worst_wrench_residual(problem, points) <= WITNESS_TOLERANCE * weight_n
    assert max(min_wrench_residual(problem, *point) for point in points) <= 1e-7 * weight_n  # the LP agrees


def test_verify_all_gives_each_feasible_result_its_report_in_two_processes_as_in_one():
    problems = problem_family(2 * VERIFY_MIN_SHARE, seed=5) + [step_problem(max_normal_force_n=10.0)] * 2  # too weak
    results = [solve_convex(p) for p in problems]
    assert sum(r.feasible for r in results) >= 2 * VERIFY_MIN_SHARE and not all(r.feasible for r in results)
    alone, shared = verify_all(results, workers=1), verify_all(results, workers=2)
    for result, a, b in zip(results, alone, shared):
        assert (a is None, b is None) == (not result.feasible,) * 2
        if result.feasible:
            assert a.to_dict() == b.to_dict() == verify(result, result.problem).to_dict()
