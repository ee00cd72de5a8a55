"""QP backends behind one small interface, chosen by name and imported lazily.

The problem form is

    min_z  1/2 z^T P z + q^T z + r    s.t.   A_eq z = b_eq,   G z <= h,   lb <= z <= ub.

``piqp`` (proximal interior point, sparse; the fastest on these problems) and ``clarabel``
(interior point) are called directly; both return infeasibility certificates. ``auto`` (the
default) runs piqp and hands the few problems it does not settle to clarabel. Any other name
is passed to qpsolvers (osqp, daqp, proxqp, ...).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ..errors import SolverNotFound
from .cache import BoundedCache

DEFAULT_SOLVER = "auto"
"""piqp, and clarabel for the rare problems piqp does not settle (max iterations, numerics)."""

PIQP_DEFAULT_REGULARIZATION = 1e-10
"""PIQP's own lower limit on its proximal regularization (``reg_lower_limit``)."""


@dataclass(frozen=True)
class QuadraticProgram:
    """Sparse QP data; ``r`` is the constant term so that objective values are physical."""

    P: sp.csc_matrix
    q: np.ndarray
    A_eq: sp.csc_matrix
    b_eq: np.ndarray
    G: sp.csc_matrix
    h: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    r: float = 0.0

    @property
    def n_variables(self) -> int:
        return self.q.shape[0]

    def objective(self, z: np.ndarray) -> float:
        """1/2 z'Pz + q'z + r at ``z``."""
        return float(0.5 * z @ (self.P @ z) + self.q @ z + self.r)


@dataclass(frozen=True)
class QPSolution:
    """What a backend returned.

    Attributes:
        status: "optimal", "infeasible", "max_iterations", "time_limit", "inaccurate",
            "numerical_error" or "not_solved" (a qpsolvers backend that found no solution).
        z: Primal solution when status is "optimal", else None.
    """

    status: str
    z: np.ndarray | None
    solver: str
    solve_time_s: float
    iterations: int | None = None

    @property
    def found(self) -> bool:
        return self.status == "optimal"


def available_solvers() -> list[str]:
    names = []
    try:
        import clarabel  # noqa: F401

        names.append("clarabel")
    except ImportError:
        pass
    try:
        import qpsolvers

        names += [s for s in qpsolvers.available_solvers if s not in names]
    except ImportError:
        pass
    return names


def solve_qp(qp: QuadraticProgram, solver: str = DEFAULT_SOLVER, time_limit_s: float | None = None, *,
             piqp_regularization: float = PIQP_DEFAULT_REGULARIZATION) -> QPSolution:
    """Solve ``qp`` with the named backend; a non-finite solution is reported as numerical_error.

    ``piqp_regularization``: the lower limit of PIQP's proximal regularization (default: PIQP's
    own, 1e-10); see :func:`piqp_solver`.
    """
    if solver == "auto":
        first = solve_qp(qp, "piqp", time_limit_s, piqp_regularization=piqp_regularization)
        if first.status in ("optimal", "infeasible", "time_limit"):
            return first
        remaining = None if time_limit_s is None else max(time_limit_s - first.solve_time_s, 1e-6)
        second = solve_qp(qp, "clarabel", remaining)
        return replace(second, solver="piqp>clarabel", solve_time_s=first.solve_time_s + second.solve_time_s)
    if solver == "clarabel":
        solution = _solve_clarabel(qp, time_limit_s)
    elif solver == "piqp":
        solution = _solve_piqp(qp, time_limit_s, piqp_regularization)
    else:
        solution = _solve_qpsolvers(qp, solver, time_limit_s)
    if solution.z is not None and not np.all(np.isfinite(solution.z)):
        return QPSolution("numerical_error", None, solution.solver, solution.solve_time_s, solution.iterations)
    if time_limit_s is not None and solution.solve_time_s > time_limit_s:
        # Backends without a clock of their own (piqp) are judged afterwards: a late answer
        # is no answer for an online planner.
        return QPSolution("time_limit", None, solution.solver, solution.solve_time_s, solution.iterations)
    return solution


_CLARABEL_STATUS = {
    "Solved": "optimal",
    "PrimalInfeasible": "infeasible",
    "AlmostPrimalInfeasible": "infeasible",
    "MaxIterations": "max_iterations",
    "MaxTime": "time_limit",
    "AlmostSolved": "inaccurate",
}


def _bounds_as_rows(qp: QuadraticProgram) -> tuple[sp.csc_matrix, np.ndarray]:
    """G and h with the finite variable bounds appended as rows."""
    eye = sp.eye(qp.n_variables, format="csr")
    low, high = np.isfinite(qp.lb), np.isfinite(qp.ub)
    g = sp.vstack([qp.G, -eye[low], eye[high]], format="csc")
    return g, np.concatenate([qp.h, -qp.lb[low], qp.ub[high]])


def _solve_clarabel(qp: QuadraticProgram, time_limit_s: float | None) -> QPSolution:
    try:
        import clarabel
    except ImportError:
        raise SolverNotFound('solver "clarabel" is not installed: pip install clarabel') from None
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    if time_limit_s is not None:
        settings.time_limit = float(time_limit_s)
    g, h = _bounds_as_rows(qp)
    a = sp.vstack([qp.A_eq, g], format="csc")
    b = np.concatenate([qp.b_eq, h])
    cones = [clarabel.ZeroConeT(qp.A_eq.shape[0]), clarabel.NonnegativeConeT(g.shape[0])]
    start = time.perf_counter()
    result = clarabel.DefaultSolver(sp.triu(qp.P, format="csc"), qp.q, a, b, cones, settings).solve()
    elapsed = time.perf_counter() - start
    status = _CLARABEL_STATUS.get(str(result.status), "numerical_error")
    z = np.array(result.x) if status == "optimal" else None
    return QPSolution(status, z, "clarabel", elapsed, int(result.iterations))


_PIQP_SOLVERS = BoundedCache(16)


def _pattern_key(qp: QuadraticProgram) -> bytes:
    parts = [qp.P, qp.A_eq, qp.G]
    return b"|".join(m.indptr.tobytes() + m.indices.tobytes() for m in parts) + np.isfinite(
        np.concatenate([qp.lb, qp.ub])
    ).tobytes()


def _import_piqp():
    try:
        import piqp
    except ImportError:
        raise SolverNotFound('solver "piqp" is not installed: pip install piqp') from None
    return piqp


def piqp_solver(qp: QuadraticProgram, regularization: float = PIQP_DEFAULT_REGULARIZATION):
    """A PIQP sparse solver set up for ``qp``; new values of the same pattern go to ``update``.

    ``regularization``: the lower limit of PIQP's proximal regularization (default: PIQP's).
    A larger one (1e-8) keeps the factorization accurate on QPs whose forces are far from unique
    (a trot's two-foot phases), where with PIQP's default most of them run to max_iter; the
    optimum is then a different point of the same optimal set (the same cost to ~3e-9)."""
    piqp = _import_piqp()
    solver = piqp.SparseSolver()
    solver.settings.verbose = False
    # The QP is scaled already (forces in m|g|, moments about the initial CoM): three Ruiz
    # passes instead of ten save ~15% with the same verdicts (benchmarks/bench_convex.py).
    solver.settings.preconditioner_iter = 3
    # (preconditioner_scale_cost would save an iteration, but then an updated solver's answer
    # depends on what it solved before: results would not be reproducible.)
    # Steps go 99.9% of the way to the boundary instead of 99%: ~10% fewer iterations on the
    # crawl cycle's and the stairs patch's QPs, with costs within 4e-9 of the 99% steps'.
    solver.settings.tau = 0.999
    solver.settings.num_threads = 1  # parallelism is across candidates (processes), not inside a QP
    solver.settings.reg_lower_limit = regularization
    solver.setup(qp.P, qp.q, qp.A_eq, qp.b_eq, qp.G, None, qp.h, qp.lb, qp.ub)
    return solver


def piqp_status(code) -> str:
    """PIQP's status as one of QPSolution's names."""
    piqp = _import_piqp()
    return {
        piqp.PIQP_SOLVED: "optimal",
        piqp.PIQP_PRIMAL_INFEASIBLE: "infeasible",
        piqp.PIQP_MAX_ITER_REACHED: "max_iterations",
    }.get(code, "numerical_error")


def _solve_piqp(qp: QuadraticProgram, time_limit_s: float | None, regularization: float = PIQP_DEFAULT_REGULARIZATION) -> QPSolution:
    """PIQP; a solver set up for a sparsity pattern is kept and re-used with new values.

    Every candidate of a foothold patch has the same pattern, so only the numeric
    factorization is redone (``update``), not the symbolic analysis.
    """
    _import_piqp()
    key = _pattern_key(qp)
    solver = _PIQP_SOLVERS.get(key)
    start = time.perf_counter()
    if solver is None:
        solver = _PIQP_SOLVERS.put(key, piqp_solver(qp, regularization))
    else:
        solver.update(P=qp.P, c=qp.q, A=qp.A_eq, b=qp.b_eq, G=qp.G, h_u=qp.h, x_l=qp.lb, x_u=qp.ub)
        solver.settings.reg_lower_limit = regularization
    name = piqp_status(solver.solve())
    elapsed = time.perf_counter() - start
    z = np.array(solver.result.x) if name == "optimal" else None
    return QPSolution(name, z, "piqp", elapsed, int(solver.result.info.iter))


def _solve_qpsolvers(qp: QuadraticProgram, solver: str, time_limit_s: float | None) -> QPSolution:
    try:
        import qpsolvers
    except ImportError:
        raise SolverNotFound("qpsolvers is not installed: pip install qpsolvers") from None
    if solver not in qpsolvers.available_solvers:
        raise SolverNotFound(
            f"QP solver {solver!r} is not available; installed: {available_solvers()} "
            f"(e.g. pip install {solver} or pip install 'footholds[all]')"
        )
    problem = qpsolvers.Problem(
        qp.P, qp.q, qp.G, qp.h, qp.A_eq, qp.b_eq, np.maximum(qp.lb, -1e20), np.minimum(qp.ub, 1e20)
    )
    kwargs = {"time_limit": time_limit_s} if time_limit_s is not None else {}
    start = time.perf_counter()
    result = qpsolvers.solve_problem(problem, solver=solver, **kwargs)
    elapsed = time.perf_counter() - start
    found = bool(result.found) and result.x is not None
    return QPSolution("optimal" if found else "not_solved", result.x if found else None, solver, elapsed)
