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

Only the verdict, the cost and the solver's diagnostics come back (no trajectory read-back):
the chosen foothold is re-solved in full and re-checked by :func:`footholds.feasibility.verify`
(see :func:`footholds.selection.patch.confirm_selection`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ProblemError
from .convex import build_convex, contact_rows, scaled_force_bound
from .dynamics import skew
from .problem import TransitionProblem
from .solvers import piqp_solver, piqp_status, solve_qp
from .sparse import data_positions

_SKEW_ENTRIES = (np.array([0, 0, 1, 1, 2, 2]), np.array([1, 2, 0, 2, 0, 1]))
"""The off-diagonal (row, column) entries of a 3x3 cross-product matrix."""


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


class _SubhorizonQP:
    """One sub-horizon's QP with the positions of the candidate's entries in its data."""

    def __init__(self, problem: TransitionProblem, leg: str, nominal_w: np.ndarray) -> None:
        build = build_convex(problem)
        self.qp, self.origin_w = build.qp, build.origin_w
        self.friction = problem.friction
        self.f_max_scaled = scaled_force_bound(problem, build.scale_n)
        eq_rows, eq_cols, g_rows, g_cols, normals = [], [], [], [], []
        for phase, block in zip(problem.phases, build.blocks):
            if leg not in phase.contacts or not np.allclose(phase.contacts[leg], nominal_w, atol=1e-9):
                continue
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
        self.eq_positions = data_positions(self.qp.A_eq, np.concatenate(eq_rows), np.concatenate(eq_cols))
        self.g_positions = data_positions(self.qp.G, np.concatenate(g_rows), np.concatenate(g_cols))
        self.solver = piqp_solver(self.qp)
        self._a_eq, self._g = self.qp.A_eq.copy(), self.qp.G.copy()  # their data is rewritten per candidate

    def solve(self, foothold_w: np.ndarray, normal_w: np.ndarray) -> tuple[str, float, int]:
        """(status, cost, iterations) with the leg's foothold at ``foothold_w``."""
        a_eq, g = self._a_eq, self._g
        arm = -skew(foothold_w - self.origin_w)[_SKEW_ENTRIES]  # -[p - o]x, as in -A f
        a_eq.data[self.eq_positions] = np.tile(arm, self.n_nodes)
        g.data[self.g_positions] = np.tile(contact_rows(normal_w, self.friction, self.f_max_scaled).ravel(), self.n_nodes)
        self.solver.update(A=a_eq, G=g)
        status = piqp_status(self.solver.solve())
        iterations = int(self.solver.result.info.iter)
        if status not in ("optimal", "infeasible"):  # as solver "auto": clarabel settles the rest
            fallback = solve_qp(replace(self.qp, A_eq=a_eq.copy(), G=g.copy()), "clarabel")
            status, iterations = fallback.status, iterations + (fallback.iterations or 0)
            if fallback.found:
                z = fallback.z
                return status, float(0.5 * z @ (self.qp.P @ z) + self.qp.q @ z + self.qp.r), iterations
        cost = float(self.solver.result.info.primal_obj + self.qp.r) if status == "optimal" else float("nan")
        return status, cost, iterations


class CandidateEvaluator:
    """Convex verdicts for many footholds of ``leg`` in place of ``nominal_w`` in ``problem``.

    ``problem`` is the horizon (or slice of it) whose sub-horizons the foothold affects, built
    with the nominal foothold; every sub-horizon must stand the leg on it somewhere.
    """

    def __init__(self, problem: TransitionProblem, leg: str, nominal_w) -> None:
        nominal = np.asarray(nominal_w, dtype=float)
        if nominal.shape != (3,) or not np.all(np.isfinite(nominal)):
            raise ProblemError("nominal", f"must be a finite 3-vector [m], got {nominal_w!r}")
        self.leg, self.nominal_w = leg, nominal
        self._subhorizons = [_SubhorizonQP(sub, leg, nominal) for sub in problem.subproblems()]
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
            status, part, count = sub.solve(foothold, sub.nominal_normal_w if normal is None else normal)
            iterations += count
            if status != "optimal":
                return CandidateVerdict(False, float("nan"), status, index, iterations, time.perf_counter() - start)
            cost += part
        return CandidateVerdict(True, cost, "optimal", None, iterations, time.perf_counter() - start)
