"""Dynamic transition feasibility (paper Sec. III-IV): Bezier CoM curves, SRBD, the convex QP."""

from .convex import build_convex, solve_convex
from .problem import ANGULAR_MODES, CONSTRAINT_MODES, LEGS, BoundaryState, Phase, TransitionProblem
from .result import TransitionResult
from .verify import VerificationReport, verify

__all__ = [
    "ANGULAR_MODES",
    "CONSTRAINT_MODES",
    "LEGS",
    "BoundaryState",
    "Phase",
    "TransitionProblem",
    "TransitionResult",
    "VerificationReport",
    "build_convex",
    "solve_convex",
    "verify",
]
