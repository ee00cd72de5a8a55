"""The designed references: the orientation reference meets the boundary orientations."""

from dataclasses import replace

import numpy as np

from footholds.feasibility.model.references import orientation_reference
from helpers import step_problem


def test_the_orientation_reference_meets_both_boundary_orientations():
    problem = step_problem()
    problem = replace(
        problem,
        initial=replace(problem.initial, orientation=np.array([0.1, 0.0, 0.0])),
        final=replace(problem.final, orientation=np.array([0.0, -0.1, 0.3])),
    )
    theta = orientation_reference(problem)
    np.testing.assert_allclose(theta.evaluate(0.0)[0], [0.1, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(theta.evaluate(problem.duration_s)[0], [0.0, -0.1, 0.3], atol=1e-12)
