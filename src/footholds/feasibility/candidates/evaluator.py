"""Many candidate footholds of one leg: the convex QPs built once, only their numbers updated.

Every candidate of a foothold patch shares all but one foothold with the others: the timing,
the boundary states, the other contacts, the modes and so the whole sparsity pattern of each
sub-horizon's QP (paper Sec. IV-A, :mod:`footholds.feasibility.convex`). A
:class:`CandidateEvaluator` builds the QPs of the sub-horizons the foothold affects once, for the
nominal foothold, and records where the foothold's numbers sit in the sparse data:

  * its moment arms -[p - o]x in the dynamics rows of every node where the leg stands on it
    (o is the sub-horizon's initial CoM, about which moments are taken), and
  * its friction-pyramid and force-bound rows, which depend on the terrain normal there.

Per candidate it writes only those entries and re-solves with a PIQP solver set up once per
sub-horizon (numeric refactorization only, no symbolic analysis, no Python-level assembly), going
through the sub-horizons in order and stopping at the first infeasible one, as
:func:`~footholds.feasibility.convex.solve.solve_convex` does. The numbers handed to the solver are
exactly those ``build_convex`` makes for the candidate's problem, so the verdicts and costs are
the straightforward path's (tested); where PIQP does not settle a QP (max iterations, numerics)
it is handed to Clarabel, as the "auto" solver does.

A patch first calls :meth:`CandidateEvaluator.screen`: for all its cells at once, it settles
each sub-horizon whose relaxation without the touched nodes (the same for every cell, solved
once) has its optimum carried by the cell's feet (:mod:`.carried`; exact), from the forces of
an anchor: the nominal optimum when it is the relaxation's, else the first cell whose QP is.
Then, for the cells a process is about to evaluate, :meth:`CandidateEvaluator.settle` solves
each open sub-horizon's partial relaxation (:mod:`.partial`: without the phases on more feet,
~3x smaller) and settles the cells whose dropped phases carry its optimum (exact too). For the
cells left (and for a patch that is not screened), with :data:`ELIMINATION_MIN_CANDIDATES`
cells or more, each sub-horizon is put in wrench space (:mod:`.wrench_space`, set up at first
need): every foot's forces leave the QP but the candidate's, through the wrench polytopes of the
feet that do not move, computed once. A cell is then answered by the same relaxation's optimum
when its foot can carry it, else by the wrench-space QP (DAQP); both are exact. Where that form
does not apply (two feet or fewer besides the candidate, continuous constraints with L_dot, too
many facets) or DAQP does not settle a cell, the QP with its forces decides.

Only the verdict, the cost and the solver's diagnostics come back (no trajectory read-back):
the chosen foothold is re-solved in full and re-checked by :func:`footholds.feasibility.verify`
(see :func:`footholds.selection.dynamic.confirm_selection`).
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ...errors import ProblemError
from ..problem import TransitionProblem
from ..status import SettledBy, Status
from .subhorizon import SubhorizonQP, candidate_array, candidate_key, unit_normal


@dataclass(frozen=True)
class CandidateVerdict:
    """The convex verdict on one candidate foothold.

    Attributes:
        feasible: Every affected sub-horizon's QP is feasible.
        cost: Sum of their optimal costs (NaN when infeasible).
        status: :attr:`Status.OPTIMAL`, or the status of the first QP that was not.
        failed_subhorizon: Index (among the affected ones) of that QP, None when feasible.
        iterations: Solver iterations over the QPs solved.
        solve_time_s: Wall time of the updates and solves [s].
        settled_by: Per sub-horizon solved, what answered (:class:`SettledBy`): the
            relaxation without the touched phases, whose optimum the candidate's feet carry
            (checked in wrench space, or by :meth:`CandidateEvaluator.screen`), the partial
            relaxation (:meth:`CandidateEvaluator.settle`), the wrench-space QP (DAQP) or the
            QP with its forces.
    """

    feasible: bool
    cost: float
    status: Status
    failed_subhorizon: int | None
    iterations: int
    solve_time_s: float
    settled_by: tuple[SettledBy, ...] = ()


@dataclass(frozen=True)
class EvaluatorStats:
    """What a :class:`CandidateEvaluator` has done so far, for tests, benchmarks and tuning.

    Attributes:
        subhorizons: The sub-horizons the foothold affects.
        settled_ahead: Candidate sub-horizons settled before :meth:`CandidateEvaluator.evaluate`
            asked for them, by the step that settled them (the screen: ``RELAXATION``; the
            partial relaxations: ``PARTIAL``), over every sub-horizon.
        evaluated: The sub-horizon answers :meth:`CandidateEvaluator.evaluate` returned, by
            what answered them.
        candidates: Calls of :meth:`CandidateEvaluator.evaluate`.
        wrench_space_set_up: Sub-horizons whose wrench-space form has been set up.
        anchored: Sub-horizons whose screen found its anchor.
    """

    subhorizons: int
    settled_ahead: Mapping[SettledBy, int]
    evaluated: Mapping[SettledBy, int]
    candidates: int
    wrench_space_set_up: int
    anchored: int


ELIMINATION_MIN_CANDIDATES = 16
"""Candidates from which the wrench-space form pays: it saves time on every candidate but costs
a set-up (the polytopes by Qhull, the relaxation, DAQP) worth about this many candidates."""


class CandidateEvaluator:
    """Convex verdicts for many footholds of ``leg`` in place of ``nominal_w`` in ``problem``.

    ``problem`` is the horizon (or slice of it) whose sub-horizons the foothold affects, built
    with the nominal foothold; every sub-horizon must stand the leg on it somewhere.
    ``expected_candidates``: how many candidates it will be asked about (None: many). The
    sub-horizons are put in wrench space (:mod:`.wrench_space`) only when that repays its
    set-up: from :data:`ELIMINATION_MIN_CANDIDATES` candidates. ``keep_solutions``: keep each
    candidate's optimum where a step finds one, for :meth:`solutions`.
    """

    def __init__(
        self,
        problem: TransitionProblem,
        leg: str,
        nominal_w,
        *,
        expected_candidates: int | None = None,
        keep_solutions: bool = False,
    ) -> None:
        nominal = np.asarray(nominal_w, dtype=float)
        if nominal.shape != (3,) or not np.all(np.isfinite(nominal)):
            raise ProblemError("nominal", f"must be a finite 3-vector [m], got {nominal_w!r}")
        self.leg, self.nominal_w = leg, nominal
        eliminate = expected_candidates is None or expected_candidates >= ELIMINATION_MIN_CANDIDATES
        self._subhorizons = tuple(
            SubhorizonQP(sub, leg, nominal, eliminate, keep_solutions) for sub in problem.subproblems()
        )
        self._evaluated: Counter = Counter()
        self._candidates = 0
        for index, sub in enumerate(self._subhorizons):
            if sub.n_nodes == 0:
                raise ProblemError(
                    "nominal", f"{leg} does not stand on {nominal.round(4).tolist()} in sub-horizon {index}"
                )

    @property
    def subhorizons(self) -> tuple[SubhorizonQP, ...]:
        """The affected sub-horizons' QPs, in order (each says what it settled and how)."""
        return self._subhorizons

    @property
    def stats(self) -> EvaluatorStats:
        """What has been settled and evaluated so far, by which step (:class:`EvaluatorStats`)."""
        ahead = Counter(answer[3] for sub in self._subhorizons for answer in sub.settled.values())
        return EvaluatorStats(
            len(self._subhorizons),
            MappingProxyType(dict(ahead)),
            MappingProxyType(dict(self._evaluated)),
            self._candidates,
            sum(sub.wrench_space_ready for sub in self._subhorizons),
            sum(sub.anchored for sub in self._subhorizons),
        )

    @property
    def none_feasible(self) -> bool:
        """True when some affected sub-horizon is infeasible even without the nodes where the
        leg stands on the candidate (:attr:`SubhorizonQP.relaxation_infeasible`, one QP each,
        the screen's relaxation): a certificate that no candidate foothold is feasible, so a
        patch need not be searched. False says nothing."""
        return any(sub.relaxation_infeasible for sub in self._subhorizons)

    def screen(self, footholds_w, normals_w=None) -> None:
        """Settle at once, for many candidates (M, 3) with their terrain normals (M, 3; None:
        the nominal's), each sub-horizon whose relaxation's optimum the candidate's feet carry
        (:mod:`.carried`), from the nominal optimum's forces when it is the relaxation's (else
        from the first candidate's whose QP is, when :meth:`evaluate` meets it). Exact, like
        every other step; :meth:`evaluate` of those candidates then skips their QPs (and the
        wrench-space set-up, if no cell needs it)."""
        footholds, normals = candidate_array(footholds_w, normals_w)
        for sub in self._subhorizons:
            sub.screen(footholds, normals)

    def settle(self, footholds_w, normals_w=None) -> None:
        """Solve the partial relaxations (:mod:`.partial`) of many candidates (M, 3) with
        their terrain normals (M, 3; None: the nominal's) in the sub-horizons still open for
        them, and settle those it proves, sub-horizon by sub-horizon (a candidate found
        infeasible in one is not solved in the next). Exact, like :meth:`screen`; call it on
        the candidates about to be evaluated, after :meth:`screen`."""
        footholds, normals = candidate_array(footholds_w, normals_w)
        alive = np.ones(len(footholds), dtype=bool)
        for sub in self._subhorizons:
            if not alive.any():
                return
            chosen = np.flatnonzero(alive)
            alive[chosen[sub.settle(footholds[chosen], [normals[i] for i in chosen])]] = False

    def pending(self, foothold_w, normal_w=None) -> int:
        """How many sub-horizons :meth:`screen` (and :meth:`settle`) left to solve for this candidate."""
        key = candidate_key(np.asarray(foothold_w, dtype=float), unit_normal(normal_w))
        return sum(key not in sub.settled for sub in self._subhorizons)

    def solutions(self, foothold_w, normal_w=None) -> tuple[np.ndarray | None, ...]:
        """Per sub-horizon, the candidate's optimum after :meth:`evaluate` found it feasible
        (:meth:`SubhorizonQP.solution`; None where the step that settled it finds none, or
        without ``keep_solutions``)."""
        foothold = np.asarray(foothold_w, dtype=float)
        normal = unit_normal(normal_w)
        return tuple(sub.solution(foothold, normal) for sub in self._subhorizons)

    def evaluate(self, foothold_w, normal_w=None) -> CandidateVerdict:
        """The verdict with the leg on ``foothold_w`` [m] and terrain normal ``normal_w`` there
        (default: the nominal foothold's normal, as :func:`~footholds.selection.dynamic.with_foothold`)."""
        start = time.perf_counter()
        foothold = np.asarray(foothold_w, dtype=float)
        normal = unit_normal(normal_w)
        cost, iterations, settled_by = 0.0, 0, []
        self._candidates += 1
        for index, sub in enumerate(self._subhorizons):
            status, part, count, step = sub.solve(foothold, normal)
            iterations += count
            settled_by.append(step)
            self._evaluated[step] += 1
            if status != Status.OPTIMAL:
                return CandidateVerdict(
                    False, float("nan"), status, index, iterations, time.perf_counter() - start, tuple(settled_by)
                )
            cost += part
        return CandidateVerdict(
            True, cost, Status.OPTIMAL, None, iterations, time.perf_counter() - start, tuple(settled_by)
        )
