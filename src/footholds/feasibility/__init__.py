"""Dynamic transition feasibility (paper Sec. III-IV), in layers:

- :mod:`.problem`, :mod:`.result`, :mod:`.status`: the typed problem, the result, the vocabularies;
- :mod:`.model`: Bezier curves, SRBD dynamics, the designed references;
- :mod:`.convex` and :mod:`.nonlinear`: the two formulations, build then solve;
- :mod:`.candidates`: many footholds of one leg, with exact fast paths;
- :mod:`.qp`: QP data and backends;
- :mod:`.verify`: the independent re-check (it imports no solver).
"""

from ..legs import LEGS
from .convex.build import build_convex
from .convex.options import ConvexOptions
from .convex.solve import solve_convex
from .problem import (
    ANGULAR_MODES,
    CONSTRAINT_MODES,
    BoundaryState,
    Phase,
    TransitionProblem,
)
from .result import TransitionResult
from .status import AngularMode, ConstraintMode, SettledBy, Status
from .verify import VerificationReport, verify

__all__ = [
    "ANGULAR_MODES",
    "CONSTRAINT_MODES",
    "LEGS",
    "AngularMode",
    "BoundaryState",
    "ConstraintMode",
    "ConvexOptions",
    "Phase",
    "SettledBy",
    "Status",
    "TransitionProblem",
    "TransitionResult",
    "VerificationReport",
    "build_convex",
    "solve_convex",
    "verify",
]
