"""The independent re-check: a tampered result (forces, curve, orientation) fails it."""

from dataclasses import replace

import numpy as np

from footholds.feasibility import solve_convex
from footholds.feasibility.nonlinear import solve_nonlinear
from helpers import step_problem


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
