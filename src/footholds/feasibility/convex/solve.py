"""Solving the convex formulation: build each sub-horizon's QP, solve it, read it back."""

from __future__ import annotations

import time
from dataclasses import replace

from ...caches import BoundedCache
from ..problem import TransitionProblem, numbers_key
from ..qp.backends import DEFAULT_SOLVER, solve_qp, time_left
from ..qp.program import QPSolution
from ..result import TransitionResult, chain_results, subhorizon_offsets
from ..status import Status
from .build import ConvexBuild, build_convex
from .cones import solve_by_cones
from .options import ConvexOptions
from .readback import result_from_convex


def solve_subhorizons(
    problem: TransitionProblem,
    solver: str = DEFAULT_SOLVER,
    time_limit_s: float | None = None,
    options: ConvexOptions | None = None,
) -> list[tuple[ConvexBuild, QPSolution]]:
    """Each sub-horizon's QP built and solved, in order, up to the first infeasible one.

    A horizon of several sub-horizons is, with its way-points fixed, a chain of independent
    problems (continuity X0 = Xf holds by construction), so each is solved on its own.
    ``options`` (when given) replaces ``solver`` and ``time_limit_s``. With the "auto" solver a
    sub-horizon with L_dot = 0 and no force bound is solved by the contact-wrench-cone route
    (:func:`.cones.solve_by_cones`) where it applies: the same optimum, in about half the time.
    Where the route gives up, the QP's solver gets what it left of the time limit (a QP's time,
    route included, is within ``time_limit_s``).
    """
    options = options or ConvexOptions(solver, time_limit_s)
    parts = []
    for sub in problem.subproblems():
        parts.append(_reused(sub, options) if options.reuse else _solved(sub, options))
        if not parts[-1][1].found:
            break
    return parts


SOLUTIONS = BoundedCache(32, "convex.solutions")
"""The sub-horizons answered with ``ConvexOptions.reuse``: (build, solution) by the sub-horizon's
numbers and the options; only conclusive answers (optimal, infeasible) are kept."""

_CONCLUSIVE = (Status.OPTIMAL, Status.INFEASIBLE)


def _solved(sub: TransitionProblem, options: ConvexOptions) -> tuple[ConvexBuild, QPSolution]:
    """One sub-horizon's QP built and solved."""
    build = build_convex(sub, options.build)
    start = time.perf_counter()
    solution = solve_by_cones(build, options.time_limit_s) if options.solver == DEFAULT_SOLVER else None
    if solution is None:  # the QP's solver, within what the route left of the time limit
        tried_s = time.perf_counter() - start
        regularization = options.regularization_for(sub)
        solution = solve_qp(
            build.qp, options.solver, time_left(options.time_limit_s, tried_s), piqp_regularization=regularization
        )
        solution = replace(solution, solve_time_s=solution.solve_time_s + tried_s)
    return build, solution


def _reused(sub: TransitionProblem, options: ConvexOptions) -> tuple[ConvexBuild, QPSolution]:
    """:func:`_solved`, or the answer kept for the same numbers and options: then its build and
    solution with ``sub`` as the build's problem and this call's times (the look-up as the
    build's, no solve)."""
    start = time.perf_counter()
    key = (numbers_key(sub), options)
    kept = SOLUTIONS.get(key)
    if kept is None:
        build, solution = _solved(sub, options)
        if solution.status in _CONCLUSIVE:
            SOLUTIONS.put(key, (build, solution))
        return build, solution
    build, solution = kept
    return build.replace(problem=sub, build_time_s=time.perf_counter() - start), replace(solution, solve_time_s=0.0)


def solve_convex(
    problem: TransitionProblem,
    options: ConvexOptions | str | None = None,
    *,
    solver: str | None = None,
    time_limit_s: float | None = None,
) -> TransitionResult:
    """Build and solve the convex formulation; returns a :class:`TransitionResult`.

    ``options``: a :class:`ConvexOptions` (default: ``ConvexOptions()``); ``solver`` and
    ``time_limit_s``, when given, replace its fields (a string as ``options`` names the solver).
    The sub-horizons are solved in order (:func:`solve_subhorizons`) and the first infeasible
    one ends the evaluation (its index is in ``failed_subhorizon``).
    """
    options = ConvexOptions.of(options, solver=solver, time_limit_s=time_limit_s)
    solved = solve_subhorizons(problem, options=options)
    offsets = subhorizon_offsets(problem)
    parts = [result_from_convex(build, solution, *offset) for (build, solution), offset in zip(solved, offsets)]
    return parts[0] if problem.n_subhorizons == 1 else chain_results(problem, parts)
