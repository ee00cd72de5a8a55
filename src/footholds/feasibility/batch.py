"""Many convex problems at once: those that differ only in one leg's foothold share their work.

A list of problems often holds variations of one problem: a contact planner's candidate
transitions, one per landing of the swing foot. Such problems share their timing, boundary
states, modes and every other contact, so the sub-horizon QPs the foothold affects differ only
in the foothold's entries (:mod:`.candidates`). :func:`solve_many` finds those groups
(:func:`one_foothold_groups`) and answers each through one
:class:`~.candidates.evaluator.CandidateEvaluator`: the screen settles, from one relaxation per
sub-horizon, every candidate whose feet carry its optimum, and the QP with its forces, set up
once, the others. Each feasible candidate's optimum is read back into a full result (CoM curve,
forces, L_dot) from the shared build; where a step finds no optimum to read, the problem is
solved by the straightforward path. Every other problem is solved as
:func:`~.convex.solve.solve_convex` solves it.

The verdicts and costs are those of the straightforward path (tested): the screen and the QP
are exact, the costs agree to the solvers' tolerance, and each optimum satisfies the problem's
constraints (``verify()``), though where the forces are not unique it may be another optimum's.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..processes import map_in_processes
from .candidates.evaluator import CandidateEvaluator
from .convex.options import DEFAULTS, ConvexOptions
from .convex.readback import result_from_convex
from .convex.solve import solve_convex
from .convex.terms import trajectory_key
from .problem import TransitionProblem
from .qp.program import QPSolution
from .result import TransitionResult, chain_results, subhorizon_offsets
from .status import Status

_STATE_FIELDS = ("com", "com_vel", "com_acc", "com_jerk", "orientation", "orientation_rate")
"""The arrays of a :class:`~.problem.BoundaryState` (as :func:`~.convex.terms.trajectory_key` reads them)."""

MIN_GROUP = 8
"""Problems from which a group of one-foothold variations is answered together: below, the
shared set-up (the nominal QPs, the screen's relaxation) costs more than it saves."""


@dataclass(frozen=True)
class FootholdGroup:
    """Problems that differ from ``base`` only where ``leg`` stands on ``nominal_w``.

    Attributes:
        base: The problem the others vary (the group's first).
        leg: The leg whose foothold varies.
        nominal_w: Its foothold in ``base`` [m].
        members: Indices of the problems in the list, ``base``'s first.
        footholds_w: (len(members), 3): each problem's foothold there [m].
        normals_w: (len(members), 3): the terrain normal under it.
    """

    base: TransitionProblem
    leg: str
    nominal_w: np.ndarray
    members: tuple[int, ...]
    footholds_w: np.ndarray
    normals_w: np.ndarray


def solve_many(
    problems: Sequence[TransitionProblem], options: ConvexOptions | None = None, workers: int | None = 1
) -> list[TransitionResult]:
    """Each problem's :func:`~.convex.solve.solve_convex` result, the groups of
    one-foothold variations (:func:`one_foothold_groups`) answered together (module doc).
    Only the default options share work: other options solve every problem on its own.

    The problems solved on their own are shared among ``workers`` processes (None: every
    available core) when there are at least :data:`MIN_SHARE` for each
    (:func:`footholds.processes.map_in_processes`): the same results."""
    options = options or DEFAULTS
    results: list[TransitionResult | None] = [None] * len(problems)
    if options == DEFAULTS:
        for group in one_foothold_groups(problems):
            for index, result in zip(group.members, _solve_group(group, [problems[i] for i in group.members])):
                results[index] = result
    alone = [i for i, result in enumerate(results) if result is None]
    solved = solve_each(
        [problems[i] for i in alone], lambda problem: solve_convex(problem, options), workers, MIN_SHARE
    )
    for i, result in zip(alone, solved):
        results[i] = result
    return results


MIN_SHARE = 24
"""Problems solved on their own from which a process of their own pays (:func:`solve_many`):
forking it and sending its results back cost about as much as solving a few."""


def solve_each(problems: Sequence[TransitionProblem], solve, workers: int | None, min_share: int) -> list:
    """``[solve(problem) for problem in problems]``, shared among processes as
    :func:`footholds.processes.map_in_processes` shares them; each result sent back without
    its problem, which it is given here again (the one it was solved for)."""
    return map_in_processes(solve, problems, workers, min_share, outgoing=_detached, incoming=_attached)


def _detached(result: TransitionResult) -> TransitionResult:
    return result.replace(problem=None)


def _attached(result: TransitionResult, problem: TransitionProblem) -> TransitionResult:
    return result.replace(problem=problem)


def one_foothold_groups(problems: Sequence[TransitionProblem], min_size: int = MIN_GROUP) -> list[FootholdGroup]:
    """The groups of at least ``min_size`` problems that equal their first but for one leg's
    foothold: wherever that leg stands on one foothold of the first (in every sub-horizon), it
    stands on another of its own, with its terrain normal. In the order of their first members."""
    if len(problems) < min_size:
        return []
    by_shape: dict[tuple, list[int]] = {}
    for index, problem in enumerate(problems):
        by_shape.setdefault(_shape_key(problem), []).append(index)
    groups = []
    for members in by_shape.values():
        while len(members) >= min_size:
            base = problems[members[0]]
            copies, by_foothold, base_feet = [members[0]], {}, _feet(base)
            for index in members[1:]:
                variation = _variation(base_feet, problems[index])
                if variation is None:
                    copies.append(index)
                elif variation != "other":
                    leg, nominal, foothold, normal = variation
                    by_foothold.setdefault((leg, nominal), []).append((index, foothold, normal))
            usable = [key for key in by_foothold if _stands_in_every_subhorizon(base, *key)]
            if not usable:
                break
            leg, nominal = max(usable, key=lambda key: len(by_foothold[key]))
            varied = by_foothold[(leg, nominal)]
            if len(copies) + len(varied) < min_size:
                break
            nominal_w = np.frombuffer(nominal).copy()
            normal_w = next(np.array(p.normals[leg]) for p in base.phases if p.contacts.get(leg) is not None
                            and p.contacts[leg].tobytes() == nominal)  # fmt: skip
            indices = copies + [index for index, _, _ in varied]
            footholds = np.array([nominal_w] * len(copies) + [foothold for _, foothold, _ in varied])
            normals = np.array([normal_w] * len(copies) + [normal for _, _, normal in varied])
            order = np.argsort(indices, kind="stable")
            groups.append(
                FootholdGroup(
                    base, leg, nominal_w, tuple(int(indices[k]) for k in order), footholds[order], normals[order]
                )
            )
            taken = set(indices)
            members = [i for i in members if i not in taken]
    return sorted(groups, key=lambda g: g.members[0])


def _shape_key(problem: TransitionProblem) -> tuple:
    """What every member of a group shares: the trajectory (timing, boundary states, mass,
    inertia, samples, modes), the way-points, the remaining fields and each phase's feet."""
    return (
        trajectory_key(problem),
        b"".join(getattr(w, f).tobytes() for w in problem.waypoints for f in _STATE_FIELDS),
        problem.angular,
        problem.angular_bound_nm,
        problem.max_normal_force_n,
        problem.friction,
        problem.subhorizon_phases,
        tuple(p.legs for p in problem.phases),
    )


def _variation(base_feet: list, other: TransitionProblem):
    """(leg, its base foothold as bytes, its foothold in ``other``, the normal there) where
    ``other`` differs from the base (its :func:`_feet`) in that alone, wherever the leg stands
    on that base foothold; None if it equals the base; "other" for any other difference."""
    other_feet = _feet(other)
    found = None
    for a, b in zip(base_feet, other_feet):
        if a[1] != b[1]:  # the frictions under the feet
            return "other"
        for leg, (contact, normal) in a[0].items():
            if (contact, normal) == b[0][leg]:
                continue
            change = (leg, contact, *b[0][leg])
            if found is not None and found != change:
                return "other"
            found = change
    if found is None:
        return None
    leg, nominal, foothold, normal = found
    for a, b in zip(base_feet, other_feet):  # wherever it stood there, it stands on the new one
        if leg in a[0] and a[0][leg][0] == nominal and b[0][leg][0] != foothold:
            return "other"
    return leg, nominal, np.frombuffer(foothold).copy(), np.frombuffer(normal).copy()


def _feet(problem: TransitionProblem) -> list[tuple[dict, tuple]]:
    """Per phase, {leg: (contact bytes, normal bytes)} and the frictions under the feet: what
    :func:`_variation` compares (exact equality)."""
    return [
        ({leg: (p.contacts[leg].tobytes(), p.normals[leg].tobytes()) for leg in p.legs}, tuple(p.frictions.items()))
        for p in problem.phases
    ]


def _stands_in_every_subhorizon(base: TransitionProblem, leg: str, nominal: bytes) -> bool:
    """Whether ``leg`` stands on the foothold ``nominal`` (bytes) somewhere in every sub-horizon
    of ``base`` (the evaluator's rule)."""
    return all(
        any(leg in base.phases[j].contacts and base.phases[j].contacts[leg].tobytes() == nominal for j in phases)
        for phases in base.subhorizon_phase_ranges()
    )


def _solve_group(group: FootholdGroup, members: list[TransitionProblem]) -> list[TransitionResult]:
    """The members' results through one evaluator (module doc)."""
    evaluator = CandidateEvaluator(group.base, group.leg, group.nominal_w, keep_solutions=True)
    normals = list(group.normals_w)
    evaluator.screen(group.footholds_w, normals)
    out = []
    for problem, foothold, normal in zip(members, group.footholds_w, normals):
        verdict = evaluator.evaluate(foothold, normal)
        if not verdict.feasible:
            out.append(_infeasible(problem, evaluator, verdict))
            continue
        solutions = evaluator.solutions(foothold, normal)
        if any(z is None for z in solutions):
            out.append(solve_convex(problem))  # a step that proves feasibility without an optimum
            continue
        out.append(_read_back(problem, evaluator, solutions, verdict.solve_time_s))
    return out


def _read_back(problem, evaluator, solutions, solve_time_s: float) -> TransitionResult:
    """The result of ``problem`` from each sub-horizon's optimum (scaled QP variables), read
    back through the evaluator's builds with the problem's own sub-problems."""
    started = time.perf_counter()
    parts = []
    for sub, subproblem, z, offset in zip(
        evaluator.subhorizons, problem.subproblems(), solutions, subhorizon_offsets(problem)
    ):
        build = replace(sub.build, problem=subproblem, build_time_s=0.0)
        solution = QPSolution(Status.OPTIMAL, z, "piqp", solve_time_s / len(solutions))
        parts.append(result_from_convex(build, solution, *offset))
    result = parts[0] if problem.n_subhorizons == 1 else chain_results(problem, parts)
    return result.replace(build_time_s=time.perf_counter() - started)


def _infeasible(problem, evaluator, verdict) -> TransitionResult:
    """The result of ``problem`` whose ``verdict`` is infeasible, read back as the
    straightforward path reads an unsolved QP (the failed sub-horizon named in a horizon)."""
    build = replace(evaluator.subhorizons[0].build, problem=problem, build_time_s=0.0)
    result = result_from_convex(build, QPSolution(verdict.status, None, "piqp", verdict.solve_time_s))
    return result.replace(failed_subhorizon=verdict.failed_subhorizon if problem.n_subhorizons > 1 else None)


__all__ = ["MIN_GROUP", "MIN_SHARE", "FootholdGroup", "one_foothold_groups", "solve_each", "solve_many"]
