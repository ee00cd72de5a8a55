"""Footholds for legs that swing together: a trot's diagonal pair, a pace's lateral pair.

Each leg's patch is evaluated on its own, the other legs at their nominal footholds
(:func:`~footholds.selection.pipeline.evaluate_foothold_patch`). Two footholds feasible one at a
time need not be feasible together, so :func:`select_jointly` then moves every leg to its
chosen cell at once, solves the sub-horizons any of them affects and re-checks the result. A
combination that fails gives way to the next: each leg's candidates are its chosen cell, then
its other safe cells not found infeasible, nearest to its nominal first; combinations go in
order of the sum of their ranks, up to ``max_combinations``.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import ProblemError
from ..feasibility.convex.options import ConvexOptions
from ..feasibility.problem import TransitionProblem
from ..feasibility.verify import VerificationReport
from ..validation import number
from .dynamic import affected_subhorizons, solve_and_verify, with_foothold
from .pipeline import FootholdPatch

MAX_COMBINATIONS = 8
"""Combinations of candidates :func:`select_jointly` solves before it gives up (the chosen pair
and its seven nearest alternatives)."""


@dataclass(frozen=True, eq=False)
class JointSelection:
    """What :func:`select_jointly` found.

    Attributes:
        footholds_w: The foothold of each leg [m] (contact point): the verified combination, or,
            when none was, each leg's own choice (its nominal where its patch had none).
        verified: That combination passed the re-check with all legs moved at once.
        verification: The re-check of the sub-horizons solved together, or None (none was:
            the legs' own verifications cover it, module doc; or it failed).
        tried: Combinations checked (0 for a single leg: its patch verified it already).
        rejected: Of them, those that failed (the loop's fallbacks).
        subhorizons: The sub-horizons the legs' footholds affect (indices into the problem).
        solved_subhorizons: The sub-horizons the passing combination was solved over (empty
            when no solve was needed, module doc).
    """

    footholds_w: Mapping[str, np.ndarray]
    verified: bool
    verification: VerificationReport | None
    tried: int
    rejected: int
    subhorizons: range
    solved_subhorizons: range = range(0)


def select_jointly(
    problem: TransitionProblem,
    patches: Mapping[str, FootholdPatch],
    *,
    formulation: str = "convex",
    max_combinations: int = MAX_COMBINATIONS,
    convex_options: ConvexOptions | None = None,
) -> JointSelection:
    """The footholds of the legs of ``patches`` (each leg's patch, evaluated on ``problem``'s
    nominal footholds), solved and verified together (module doc; convex with ``convex_options``).

    Raises:
        ProblemError: no patches, a patch of another leg than its key, or a bad ``max_combinations``.
    """
    if not patches:
        raise ProblemError("patches", "must hold at least one leg's patch")
    for leg, patch in patches.items():
        if not isinstance(patch, FootholdPatch) or patch.leg != leg:
            raise ProblemError(f"patches.{leg}", f"must be the FootholdPatch of {leg}")
    limit = number(max_combinations, "max_combinations", low=1, high=10_000, integer=True)
    spans = [affected_subhorizons(problem, leg, patch.nominal_w) for leg, patch in patches.items()]
    span = range(min(s.start for s in spans), max(s.stop for s in spans))
    own = {leg: p.geometric_w if p.selected_w is None else p.selected_w for leg, p in patches.items()}
    single = len(patches) == 1
    if single or any(p.selected is None for p in patches.values()):
        patch = next(iter(patches.values()))
        verified = single and patch.verification is not None and patch.verification.ok
        return JointSelection(_frozen(own), verified, patch.verification if single else None, 0, 0, span)
    ranked = {leg: _candidates(patch)[:limit] for leg, patch in patches.items()}  # a rank >= limit never makes it
    combinations = sorted(itertools.product(*(range(len(c)) for c in ranked.values())), key=sum)[:limit]
    for tried, ranks in enumerate(combinations, start=1):
        moved, footholds, off_nominal = problem, {}, []
        for (leg, patch), leg_span, rank in zip(patches.items(), spans, ranks):
            index = ranked[leg][rank]
            footholds[leg] = patch.cells_w[index]
            normal = None if patch.normals_w is None else patch.normals_w[index]
            moved = with_foothold(moved, leg, patch.nominal_w, footholds[leg], normal, patch.friction_at(index))
            if not np.array_equal(footholds[leg], patch.nominal_w):
                off_nominal.append(leg_span)
        solve = span if any(ranks) else _shared(off_nominal)
        if not solve:  # every sub-horizon is one a leg's own patch verified
            return JointSelection(_frozen(footholds), True, None, tried, tried - 1, span, solve)
        _, report = solve_and_verify(moved.subhorizon_slice(solve.start, solve.stop), formulation, convex_options)
        if report is not None and report.ok:
            return JointSelection(_frozen(footholds), True, report, tried, tried - 1, span, solve)
    return JointSelection(_frozen(own), False, None, len(combinations), len(combinations), span)


def _shared(spans: list[range]) -> range:
    """The sub-horizons (a range covering them) in which two or more of ``spans`` overlap."""
    shared = [set(a) & set(b) for a, b in itertools.combinations(spans, 2)]
    hits = set().union(*shared) if shared else set()
    return range(min(hits), max(hits) + 1) if hits else range(0)


def _candidates(patch: FootholdPatch) -> list[tuple[int, ...]]:
    """``patch``'s cells to try, best first: its choice, then its other safe cells not found
    infeasible, nearest to its nominal first (ties in row-major order)."""
    geometry, dynamics = patch.geometry, patch.dynamics
    open_ = geometry.safe & ~(dynamics.evaluated & ~dynamics.feasible)
    distance = np.linalg.norm(patch.cells_w[..., :2] - patch.nominal_w[:2], axis=-1)
    others = sorted((index for index in zip(*np.nonzero(open_)) if index != patch.selected), key=lambda i: distance[i])
    return [tuple(patch.selected), *(tuple(int(k) for k in index) for index in others)]


def _frozen(footholds: Mapping[str, np.ndarray]) -> Mapping[str, np.ndarray]:
    out = {}
    for leg, point in footholds.items():
        point = np.array(point, dtype=float)
        point.setflags(write=False)
        out[leg] = point
    return MappingProxyType(out)
