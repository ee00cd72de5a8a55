"""The Python entry points: ``check`` one problem or many; the patch entry point is
:func:`footholds.selection.evaluate_foothold_patch` (exported beside it)."""

from __future__ import annotations

import os
from dataclasses import replace

from .errors import ProblemError
from .feasibility.batch import solve_each, solve_many
from .feasibility.convex.options import ConvexOptions
from .feasibility.nonlinear.options import NonlinearOptions
from .feasibility.result import TransitionResult
from .io.problems import problems_from_data, read_json
from .validation import choice, field_prefix, number

FORMULATIONS = ("convex", "nonlinear")
NONLINEAR_MIN_SHARE = 2
"""Nonlinear problems from which a process of their own pays (:func:`check`): each takes
tens of milliseconds of IPOPT, forking a process a few."""
OVERRIDABLE = {
    "angular": "angular",
    "angular_bound": "angular_bound_nm",
    "constraints": "constraints",
    "samples_per_phase": "samples_per_phase",
}


def check(
    problems,
    formulation: str = "convex",
    *,
    solver: str | None = None,
    time_limit_s: float | None = None,
    options: ConvexOptions | NonlinearOptions | None = None,
    workers: int | None = None,
    **overrides,
) -> TransitionResult | list[TransitionResult]:
    """Decide the transition feasibility of one problem or a list of problems.

    Args:
        problems: A TransitionProblem, a JSON-like dict, a path to a problem file, or a list
            of problems/dicts. A list (or a file holding a list) gives a list of results.
        formulation: "convex" (paper Sec. IV-A, a QP) or "nonlinear" (Sec. IV-B: way-points
            and base orientation optimized too; CasADi + IPOPT; sampled constraints only).
        solver: QP backend by name, for the convex formulation only ("auto", the default,
            "piqp", "clarabel", or any qpsolvers backend); the nonlinear formulation is solved
            by IPOPT and rejects it.
        time_limit_s: Per-solve time limit [s]; hitting it gives status "time_limit".
        options: The formulation's options, :class:`ConvexOptions` or :class:`NonlinearOptions`
            (``solver`` and ``time_limit_s``, when given, replace their fields).
        workers: Processes for a list's problems solved one by one (None, the default: every
            available core; 1: this process alone). Linux forks them, and only for lists long
            enough to pay for it (:data:`footholds.feasibility.batch.MIN_SHARE` convex problems,
            :data:`NONLINEAR_MIN_SHARE` nonlinear ones, per process); the results are the same.
        **overrides: Replace problem fields for this call: angular, angular_bound,
            constraints, samples_per_phase (JSON names).

    In the convex formulation with the default options, problems of a list that vary one leg's
    foothold (a contact planner's candidate landings) are answered together
    (:func:`footholds.feasibility.batch.solve_many`): the same verdicts and costs as one by one.
    The other problems of a long list are shared among ``workers`` processes, in contiguous runs
    (:func:`footholds.processes.map_in_processes`).

    Returns:
        One :class:`TransitionResult` per problem (a single result for a single problem).

    Raises:
        ProblemError: A malformed problem, an unknown override, ``solver`` with the nonlinear
            formulation, or options of the other formulation.
    """
    choice(formulation, "formulation", FORMULATIONS)
    if workers is not None:
        workers = number(workers, "workers", low=1, integer=True)
    if time_limit_s is not None:
        time_limit_s = number(time_limit_s, "time_limit_s", low=0.0, low_open=True)
    if formulation == "nonlinear":
        if solver is not None:
            raise ProblemError(
                "solver",
                f"applies to the convex formulation only (the nonlinear one is solved by "
                f"IPOPT), got {solver!r}; leave it out, or choose the convex formulation",
            )
        if options is not None and not isinstance(options, NonlinearOptions):
            raise ProblemError(
                "options", f"must be NonlinearOptions for the nonlinear formulation, got {type(options).__name__}"
            )
        nonlinear = options or NonlinearOptions()
        if time_limit_s is not None:
            nonlinear = replace(nonlinear, time_limit_s=time_limit_s)

        def solve_all(items):
            # CasADi is a heavy import: loaded at the first nonlinear check only.
            from .feasibility.nonlinear.solve import solve_nonlinear

            return solve_each(items, lambda problem: solve_nonlinear(problem, nonlinear), workers, NONLINEAR_MIN_SHARE)
    else:
        if options is not None and not isinstance(options, ConvexOptions):
            raise ProblemError(
                "options", f"must be ConvexOptions for the convex formulation, got {type(options).__name__}"
            )
        convex = ConvexOptions.of(options, solver=solver, time_limit_s=time_limit_s)

        def solve_all(items):
            return solve_many(items, convex, workers)  # problems that vary one leg's foothold share their work

    given_a_list, items = _problems(problems, overrides)
    results = solve_all(items)
    return results if given_a_list else results[0]


def _problems(problems, overrides: dict) -> tuple[bool, list]:
    """(whether a list was given, the problems with ``overrides`` applied)."""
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
    return not single, items
