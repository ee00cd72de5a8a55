"""footholds: dynamic foothold evaluation for quadruped robots.

A reference implementation of Clemente et al., "Foothold Evaluation Criterion for Dynamic
Transition Feasibility for Quadruped Robots" (ICRA 2022): transition feasibility of a CoM
Bezier trajectory under single-rigid-body dynamics with angular momentum rate, friction cones
and force limits.

Entry points: :func:`check` (one problem or many), :func:`evaluate_foothold_patch` (one leg's
foothold patch, end to end), :class:`FootholdAdvisor` (footholds from a controller's own
state and map, at each planning instant), :func:`load_problems`; results have ``to_dict()`` and
``verify()``. :func:`cache_info` and :func:`clear_caches` show and empty the in-process caches.
"""

from . import pickling  # noqa: F401  (read-only mappings pickle: values cross processes)
from .api import check
from .caches import cache_info, clear_caches
from .closed_loop.advisor import Advice, FootholdAdvisor, LegAdvice, RobotState
from .errors import FootholdsError, ProblemError, RobotModelError, SolverNotFound
from .feasibility.convex.options import ConvexOptions
from .feasibility.nonlinear.options import NonlinearOptions
from .feasibility.problem import BoundaryState, Phase, TransitionProblem
from .feasibility.result import TransitionResult
from .feasibility.status import AngularMode, ConstraintMode, SettledBy, Status
from .io.problems import load_problems, problem_from_dict, problem_to_dict
from .legs import LEGS
from .selection.pipeline import FootholdPatch, evaluate_foothold_patch

__version__ = "0.1.0"

__all__ = [
    "LEGS",
    "Advice",
    "AngularMode",
    "BoundaryState",
    "ConstraintMode",
    "ConvexOptions",
    "FootholdAdvisor",
    "FootholdPatch",
    "FootholdsError",
    "LegAdvice",
    "NonlinearOptions",
    "Phase",
    "ProblemError",
    "RobotModelError",
    "RobotState",
    "SettledBy",
    "SolverNotFound",
    "Status",
    "TransitionProblem",
    "TransitionResult",
    "cache_info",
    "check",
    "clear_caches",
    "evaluate_foothold_patch",
    "load_problems",
    "problem_from_dict",
    "problem_to_dict",
]
