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
:func:`~footholds.feasibility.convex.solve_convex` does. The numbers handed to the solver are
exactly those ``build_convex`` makes for the candidate's problem, so the verdicts and costs are
the straightforward path's (tested); where PIQP does not settle a QP (max iterations, numerics)
it is handed to Clarabel, as the "auto" solver does.

In the "zero" angular mode without a force bound (C-CROC's problem) the phases the foothold does
not touch lose their forces altogether: their contact wrench cones become a handful of rows on
the CoM's free point (:class:`_FixedPhasesEliminated`, :mod:`.wrench_cone`), and each
candidate's QP is the touched phases' part alone, about a third of the variables.

Only the verdict, the cost and the solver's diagnostics come back (no trajectory read-back):
the chosen foothold is re-solved in full and re-checked by :func:`footholds.feasibility.verify`
(see :func:`footholds.selection.patch.confirm_selection`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ..errors import ProblemError
from .convex import build_convex, contact_rows, scaled_force_bound
from .dynamics import wrench_generators
from .problem import TransitionProblem
from .solvers import QuadraticProgram, piqp_solver, piqp_status, solve_qp
from .sparse import data_positions
from .wrench_cone import cone_facets, irredundant_rows

_SKEW_ENTRIES = (np.array([0, 0, 1, 1, 2, 2]), np.array([1, 2, 0, 2, 0, 1]))
"""The off-diagonal (row, column) entries of a 3x3 cross-product matrix."""

_ARM_COMPONENT, _ARM_SIGN = np.array([2, 1, 2, 0, 1, 0]), np.array([1.0, -1.0, -1.0, 1.0, 1.0, -1.0])
"""-[d]x at _SKEW_ENTRIES is d[_ARM_COMPONENT] * _ARM_SIGN."""


@dataclass(frozen=True)
class CandidateVerdict:
    """The convex verdict on one candidate foothold.

    Attributes:
        feasible: Every affected sub-horizon's QP is feasible.
        cost: Sum of their optimal costs (NaN when infeasible).
        status: "optimal", or the status of the first QP that was not.
        failed_subhorizon: Index (among the affected ones) of that QP, None when feasible.
        iterations: Solver iterations over the QPs solved.
        solve_time_s: Wall time of the updates and solves [s].
    """

    feasible: bool
    cost: float
    status: str
    failed_subhorizon: int | None
    iterations: int
    solve_time_s: float


class _UpdatableQP:
    """A QP whose candidate entries are rewritten in place and re-solved by a PIQP solver set
    up once for it (numeric refactorization only)."""

    def __init__(self, qp: QuadraticProgram, eq_positions: np.ndarray, g_positions: np.ndarray) -> None:
        self.qp, self.eq_positions, self.g_positions = qp, eq_positions, g_positions
        self.solver = piqp_solver(qp)
        self.a_eq, self.g = qp.A_eq.copy(), qp.G.copy()  # their data is rewritten per candidate

    def solve(self, arm: np.ndarray, rows: np.ndarray) -> tuple[str, int]:
        """(status, iterations) with the candidate's moment arms and contact rows written in."""
        self.a_eq.data[self.eq_positions], self.g.data[self.g_positions] = arm, rows
        self.solver.update(A=self.a_eq, G=self.g)
        return piqp_status(self.solver.solve()), int(self.solver.result.info.iter)

    @property
    def cost(self) -> float:
        """The objective of the last optimal solve (the constant r included)."""
        return float(self.solver.result.info.primal_obj + self.qp.r)


class _SubhorizonQP:
    """One sub-horizon's QP with the positions of the candidate's entries in its data."""

    def __init__(self, problem: TransitionProblem, leg: str, nominal_w: np.ndarray, eliminate: bool = True) -> None:
        build = build_convex(problem)
        self.qp, self.origin_w = build.qp, build.origin_w
        self.friction = problem.friction
        self.f_max_scaled = scaled_force_bound(problem, build.scale_n)
        eq_rows, eq_cols, g_rows, g_cols, normals, touched = [], [], [], [], [], []
        for j, (phase, block) in enumerate(zip(problem.phases, build.blocks)):
            if leg not in phase.contacts or not np.allclose(phase.contacts[leg], nominal_w, atol=1e-9):
                continue
            touched.append(j)
            normals.append(phase.normals[leg])
            i, n_legs = block.legs.index(leg), len(block.legs)
            per_leg = (block.contact_rows.stop - block.contact_rows.start) // (block.n_nodes * n_legs)
            for k in range(block.n_nodes):
                col0 = block.forces.start + 3 * (k * n_legs + i)
                eq_rows.append(block.dynamics_rows.start + 6 * k + 3 + _SKEW_ENTRIES[0])
                eq_cols.append(col0 + _SKEW_ENTRIES[1])
                rows, cols = np.indices((per_leg, 3)).reshape(2, -1)
                g_rows.append(block.contact_rows.start + per_leg * (k * n_legs + i) + rows)
                g_cols.append(col0 + cols)
        self.n_nodes = len(eq_rows)
        if not normals:
            return
        self.nominal_normal_w = normals[0]
        self._nominal_rows = self._contact_rows(self.nominal_normal_w)
        entries = [np.concatenate(e) for e in (eq_rows, eq_cols, g_rows, g_cols)]
        self.full = _UpdatableQP(self.qp, data_positions(self.qp.A_eq, entries[0], entries[1]),
                                 data_positions(self.qp.G, entries[2], entries[3]))
        self.reduced = _FixedPhasesEliminated.of(problem, build, touched, entries) if eliminate else None

    def _contact_rows(self, normal_w: np.ndarray) -> np.ndarray:
        return np.tile(contact_rows(normal_w, self.friction, self.f_max_scaled).ravel(), self.n_nodes)

    def solve(self, foothold_w: np.ndarray, normal_w: np.ndarray | None) -> tuple[str, float, int]:
        """(status, cost, iterations) with the leg's foothold at ``foothold_w`` and the terrain
        normal ``normal_w`` there (None: the nominal foothold's)."""
        arm = np.tile((foothold_w - self.origin_w)[_ARM_COMPONENT] * _ARM_SIGN, self.n_nodes)  # -[p - o]x, as in -A f
        rows = self._nominal_rows if normal_w is None else self._contact_rows(normal_w)
        iterations = 0
        if self.reduced is not None:
            status, cost, iterations = self.reduced.solve(arm, rows)
            if status in ("optimal", "infeasible"):
                return status, cost, iterations
        status, count = self.full.solve(arm, rows)
        iterations += count
        if status not in ("optimal", "infeasible"):  # as solver "auto": clarabel settles the rest
            fallback = solve_qp(replace(self.qp, A_eq=self.full.a_eq.copy(), G=self.full.g.copy()), "clarabel")
            status, iterations = fallback.status, iterations + (fallback.iterations or 0)
            if fallback.found:
                z = fallback.z
                return status, float(0.5 * z @ (self.qp.P @ z) + self.qp.q @ z + self.qp.r), iterations
        return status, self.full.cost if status == "optimal" else float("nan"), iterations


class _FixedPhasesEliminated:
    """A sub-horizon's QP without the forces of the phases the candidate does not touch.

    For the "zero" angular mode without a force bound (C-CROC's problem), whose cost depends on
    x alone: the feet of those phases can produce a node's wrench w_k(x) exactly when it lies in
    their contact wrench cone, ``H w_k(x) <= 0`` (:mod:`.wrench_cone`), rows on x alone. Their
    forces and dynamics rows go; the few rows that bound x (the facets of the polytope all the
    nodes' rows make) replace them. What is left is the touched phases' part of the QP: about a
    third of the variables, three to four times faster to solve.

    The reduced QP is a relaxation (it keeps only some of the rows on x), so its
    infeasibility is the full QP's; its optimum is the full QP's when x satisfies every node's
    rows, which is checked, else the full QP is solved.
    """

    TOLERANCE = 1e-7
    """Largest violation of a dropped row that still counts as satisfied. A row's violation is
    H w_k(x) for one facet H of the cone, which has a unit normal: a distance in the QP's scaled
    wrench units (forces in m |g|)."""

    def __init__(self, qp: QuadraticProgram, x_rows: np.ndarray, x_rhs: np.ndarray, eq_positions, g_positions) -> None:
        self.qp, self.x_rows, self.x_rhs = qp, x_rows, x_rhs
        self.updatable = _UpdatableQP(qp, eq_positions, g_positions)

    @classmethod
    def of(cls, problem: TransitionProblem, build, touched: list[int], entries) -> _FixedPhasesEliminated | None:
        """The reduction of ``build``'s QP, or None where it does not apply or does not pay."""
        fixed = [j for j in range(len(problem.phases)) if j not in touched]
        if problem.angular != "zero" or problem.max_normal_force_n is not None or not fixed:
            return None
        qp, blocks = build.qp, build.blocks
        a_eq = qp.A_eq.tocsr()
        x_rows, x_rhs = [], []
        for j in fixed:
            try:
                facets = cone_facets(wrench_generators(problem.phases[j], problem.friction, build.origin_w).T)
            except ValueError:
                return None  # a degenerate cone (feet on a line): keep the forces
            rows = blocks[j].dynamics_rows
            e = a_eq[rows, :3].toarray().reshape(-1, 6, 3)  # A f = E x - b at each node
            b = qp.b_eq[rows].reshape(-1, 6)
            x_rows.append(np.einsum("fd,kdc->kfc", facets, e).reshape(-1, 3))
            x_rhs.append((b @ facets.T).ravel())
        x_rows, x_rhs = np.vstack(x_rows), np.concatenate(x_rhs)
        kept = irredundant_rows(x_rows, x_rhs)
        if kept is None:
            return None  # no interior: let the full QP report it
        cols = np.concatenate([np.arange(3)] + [np.arange(blocks[j].forces.start, blocks[j].forces.stop) for j in touched])
        eq = np.concatenate([np.arange(blocks[j].dynamics_rows.start, blocks[j].dynamics_rows.stop) for j in touched])
        g = np.concatenate([np.arange(blocks[j].contact_rows.start, blocks[j].contact_rows.stop) for j in touched])
        bound = sp.csc_matrix(np.c_[x_rows[kept], np.zeros((len(kept), len(cols) - 3))])
        reduced = QuadraticProgram(
            qp.P[cols][:, cols].tocsc(), qp.q[cols], _canonical(qp.A_eq[eq][:, cols]), qp.b_eq[eq],
            _canonical(sp.vstack([qp.G[g][:, cols], bound])), np.concatenate([qp.h[g], x_rhs[kept]]),
            qp.lb[cols], qp.ub[cols], qp.r,
        )
        col_of, eq_of, g_of = (_inverse(index, size) for index, size in
                               ((cols, qp.n_variables), (eq, qp.A_eq.shape[0]), (g, qp.G.shape[0])))
        eq_rows, eq_cols, g_rows, g_cols = entries
        return cls(reduced, x_rows, x_rhs,
                   data_positions(reduced.A_eq, eq_of[eq_rows], col_of[eq_cols]),
                   data_positions(reduced.G, g_of[g_rows], col_of[g_cols]))

    def solve(self, arm: np.ndarray, rows: np.ndarray) -> tuple[str, float, int]:
        """(status, cost, iterations); status "unsettled" hands the candidate to the full QP."""
        status, iterations = self.updatable.solve(arm, rows)
        if status == "infeasible":
            return status, float("nan"), iterations
        x = np.asarray(self.updatable.solver.result.x[:3])
        if status != "optimal" or np.max(self.x_rows @ x - self.x_rhs) > self.TOLERANCE:
            return "unsettled", float("nan"), iterations
        return status, self.updatable.cost, iterations


def _canonical(matrix) -> sp.csc_matrix:
    out = sp.csc_matrix(matrix)
    out.sort_indices()
    return out


def _inverse(index: np.ndarray, size: int) -> np.ndarray:
    """position[i] = where i sits in ``index`` (-1 where it does not)."""
    position = np.full(size, -1)
    position[index] = np.arange(len(index))
    return position


ELIMINATION_MIN_CANDIDATES = 16
"""Candidates from which eliminating the untouched phases' forces pays: it saves ~0.7 ms a
candidate and costs ~6 ms to set up (the cones, the rows on x and their facets, a second PIQP
set-up)."""


class CandidateEvaluator:
    """Convex verdicts for many footholds of ``leg`` in place of ``nominal_w`` in ``problem``.

    ``problem`` is the horizon (or slice of it) whose sub-horizons the foothold affects, built
    with the nominal foothold; every sub-horizon must stand the leg on it somewhere.
    ``expected_candidates``: how many candidates it will be asked about (None: many). With L_dot
    = 0 and no force bound the untouched phases' forces are eliminated
    (:class:`_FixedPhasesEliminated`) only when that repays its set-up: from
    :data:`ELIMINATION_MIN_CANDIDATES` candidates.
    """

    def __init__(self, problem: TransitionProblem, leg: str, nominal_w, *, expected_candidates: int | None = None) -> None:
        nominal = np.asarray(nominal_w, dtype=float)
        if nominal.shape != (3,) or not np.all(np.isfinite(nominal)):
            raise ProblemError("nominal", f"must be a finite 3-vector [m], got {nominal_w!r}")
        self.leg, self.nominal_w = leg, nominal
        eliminate = expected_candidates is None or expected_candidates >= ELIMINATION_MIN_CANDIDATES
        self._subhorizons = [_SubhorizonQP(sub, leg, nominal, eliminate) for sub in problem.subproblems()]
        for index, sub in enumerate(self._subhorizons):
            if sub.n_nodes == 0:
                raise ProblemError("nominal", f"{leg} does not stand on {nominal.round(4).tolist()} in sub-horizon {index}")

    def evaluate(self, foothold_w, normal_w=None) -> CandidateVerdict:
        """The verdict with the leg on ``foothold_w`` [m] and terrain normal ``normal_w`` there
        (default: the nominal foothold's normal, as :func:`~footholds.selection.patch.with_foothold`)."""
        start = time.perf_counter()
        foothold = np.asarray(foothold_w, dtype=float)
        normal = None if normal_w is None else np.asarray(normal_w, dtype=float) / np.linalg.norm(normal_w)
        cost, iterations = 0.0, 0
        for index, sub in enumerate(self._subhorizons):
            status, part, count = sub.solve(foothold, normal)
            iterations += count
            if status != "optimal":
                return CandidateVerdict(False, float("nan"), status, index, iterations, time.perf_counter() - start)
            cost += part
        return CandidateVerdict(True, cost, "optimal", None, iterations, time.perf_counter() - start)
