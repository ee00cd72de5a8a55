"""The independent re-check: a tampered result (forces, curve, orientation) fails it."""

from dataclasses import replace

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
