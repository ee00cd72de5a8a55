"""The Python entry points: ``check`` one problem or many."""

from __future__ import annotations

import os

from .errors import ProblemError
from .feasibility.convex import solve_convex
from .feasibility.result import TransitionResult
from .feasibility.solvers import DEFAULT_SOLVER
from .io import problems_from_data, read_json
from .validation import choice, field_prefix, number

FORMULATIONS = ("convex", "nonlinear")
OVERRIDABLE = {"angular": "angular", "angular_bound": "angular_bound_nm", "constraints": "constraints",
               "samples_per_phase": "samples_per_phase"}


def check(
    problems,
    formulation: str = "convex",
    *,
    solver: str = DEFAULT_SOLVER,
    time_limit_s: float | None = None,
    **overrides,
) -> TransitionResult | list[TransitionResult]:
    """Decide the transition feasibility of one problem or a list of problems.

    Args:
        problems: A TransitionProblem, a JSON-like dict, a path to a problem file, or a list
            of problems/dicts. A list (or a file holding a list) gives a list of results.
        formulation: "convex" (paper Sec. IV-A, a QP) or "nonlinear" (Sec. IV-B: way-points
            and base orientation optimized too; CasADi + IPOPT; sampled constraints only).
        solver: QP backend by name for the convex formulation ("auto", "piqp", "clarabel",
            or any qpsolvers backend).
        time_limit_s: Per-solve time limit [s]; hitting it gives status "time_limit".
        **overrides: Replace problem fields for this call: angular, angular_bound,
            constraints, samples_per_phase (JSON names).

    Returns:
        One :class:`TransitionResult` per problem (a single result for a single problem).
    """
    choice(formulation, "formulation", FORMULATIONS)
    if time_limit_s is not None:
        time_limit_s = number(time_limit_s, "time_limit_s", low=0.0, low_open=True)
    if isinstance(problems, (str, os.PathLike)):
        problems = read_json(problems)
    single = not isinstance(problems, list)
    items = problems_from_data(problems)
    changes = {}
    for key, value in overrides.items():
        if key not in OVERRIDABLE:
            raise ProblemError(key, f"cannot be overridden; allowed: {sorted(OVERRIDABLE)}")
        if value is not None:
            changes[OVERRIDABLE[key]] = value
    if changes:
        replaced = []
        for i, problem in enumerate(items):
            with field_prefix("" if single else f"[{i}]"):
                replaced.append(problem.replace(**changes))
        items = replaced
    if formulation == "nonlinear":
        from .feasibility.nonlinear import NonlinearOptions, solve_nonlinear

        options = NonlinearOptions(time_limit_s=time_limit_s)
        results = [solve_nonlinear(p, options) for p in items]
    else:
        results = [solve_convex(p, solver=solver, time_limit_s=time_limit_s) for p in items]
    return results[0] if single else results
