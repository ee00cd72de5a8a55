"""footholds: dynamic foothold evaluation for quadruped robots.

A reference implementation of Clemente et al., "Foothold Evaluation Criterion for Dynamic
Transition Feasibility for Quadruped Robots" (ICRA 2022): transition feasibility of a CoM
Bezier trajectory under single-rigid-body dynamics with angular momentum rate, friction cones
and force limits.

Entry points: :func:`load_problems`, :func:`check`; results have ``to_dict()`` and ``verify()``.
"""

from .api import check
from .errors import FootholdsError, ProblemError, RobotModelError, SolverNotFound
from .feasibility.problem import BoundaryState, Phase, TransitionProblem
from .feasibility.result import TransitionResult
from .io import load_problems, problem_from_dict, problem_to_dict

__version__ = "0.1.0"

__all__ = [
    "BoundaryState",
    "FootholdsError",
    "Phase",
    "ProblemError",
    "RobotModelError",
    "SolverNotFound",
    "TransitionProblem",
    "TransitionResult",
    "check",
    "load_problems",
    "problem_from_dict",
    "problem_to_dict",
]
