"""The fixed vocabularies of a verdict: solver statuses, the formulation's modes, and which
step of the candidate evaluation settled an answer.

Each is an :class:`enum.StrEnum`: a member *is* its string (``Status.OPTIMAL == "optimal"``), so
JSON files, CLI flags and comparisons with plain strings are unchanged.
"""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """How a solve ended. Only :attr:`OPTIMAL` is a feasible verdict; every other status is an
    infeasible one (solver trouble is never "feasible")."""

    OPTIMAL = "optimal"
    """The solver converged: a trajectory satisfying every constraint exists (and is returned)."""
    INFEASIBLE = "infeasible"
    """The solver proved the problem infeasible (a certificate), or a relaxation of it."""
    ACCEPTABLE = "acceptable"
    """IPOPT stopped at its 'acceptable' tolerances: not counted as feasible."""
    MAX_ITERATIONS = "max_iterations"
    TIME_LIMIT = "time_limit"
    INACCURATE = "inaccurate"
    NUMERICAL_ERROR = "numerical_error"
    RESTORATION_FAILED = "restoration_failed"
    SOLVER_ERROR = "solver_error"
    """IPOPT ended with a status it does not otherwise report."""
    UNSETTLED = "unsettled"
    """A fast path of the candidate evaluation did not decide; the QP with its forces then does
    (never the status of a verdict)."""
    NOT_SOLVED = "not_solved"
    """A qpsolvers backend returned no solution (it gives no reason)."""
    NOT_EVALUATED = "not_evaluated"
    """A sub-horizon after the first infeasible one of a horizon: never solved."""


def status_of(text: str) -> Status | str:
    """``text`` as a :class:`Status` member, or unchanged when it names none (a newer file)."""
    return Status._value2member_map_.get(text, text)


class AngularMode(StrEnum):
    """How the angular momentum rate L_dot enters the dynamics (paper Sec. IV)."""

    ZERO = "zero"
    """L_dot = 0 (C-CROC's assumption)."""
    TRACKED = "tracked"
    """L_dot free, its distance to the designed orientation's L_dot_ref in the cost (the paper's)."""
    BOUNDED = "bounded"
    """Tracked, and |L_dot - L_dot_ref| <= angular_bound per axis."""


class ConstraintMode(StrEnum):
    """Where the constraints are imposed."""

    SAMPLED = "sampled"
    """At the sample times (the paper)."""
    CONTINUOUS = "continuous"
    """At the Bezier control points of each phase's wrench and force curves: by the convex hull
    property they hold at every instant (C-CROC)."""


class SettledBy(StrEnum):
    """What answered a candidate's sub-horizon (every step is exact)."""

    RELAXATION = "relaxation"
    """The optimum of the relaxation without the touched nodes, carried by the candidate's feet
    (checked by the screen, or in wrench space)."""
    PARTIAL = "partial"
    """The partial relaxation without the phases on more feet (:mod:`.candidates.partial`)."""
    WRENCH_SPACE = "wrench_space"
    """The wrench-space QP (:mod:`.candidates.wrench_space`, DAQP)."""
    QP = "qp"
    """The QP with its forces (PIQP, Clarabel where PIQP does not settle it)."""
