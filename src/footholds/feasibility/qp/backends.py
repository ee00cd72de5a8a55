"""QP backends behind one small interface, chosen by name and imported lazily.

``piqp`` (proximal interior point, sparse; the fastest on these problems) and ``clarabel``
(interior point) are called directly; both return infeasibility certificates. ``auto`` (the
default) runs piqp and hands the few problems it does not settle to clarabel. Any other name
is passed to qpsolvers (osqp, daqp, proxqp, ...). :data:`BACKENDS` is the registry;
:func:`solve_qp` is a look-up in it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from ...caches import BoundedCache
from ...errors import SolverNotFound
from ..status import Status
from .program import QPSolution, QuadraticProgram

DEFAULT_SOLVER = "auto"
"""piqp, and clarabel for the rare problems piqp does not settle (max iterations, numerics)."""

PIQP_DEFAULT_REGULARIZATION = 1e-10
"""PIQP's own lower limit on its proximal regularization (``reg_lower_limit``)."""

PIQP_REGULARIZATION_FLOOR = 1e-8
"""The lower limit an explicit ``piqp`` solve retries with when PIQP's default stops at
max_iterations. PIQP loads a different SIMD build per CPU (AVX2, AVX-512): on some builds a
QP whose forces are far from unique loses its converged point as the regularization falls to
~1e-13, and runs to max_iter; the floor keeps the factorization accurate (the same optimal
set; costs to ~1e-6 relative of Clarabel's)."""

PIQP_MAX_ITERATIONS = 250
"""PIQP's own iteration limit (``max_iter``): an explicit ``piqp`` solve's."""

AUTO_PIQP_MAX_ITERATIONS = 60
"""The iterations ``"auto"`` gives PIQP before Clarabel takes the QP over. At PIQP's own
regularization floor it converged in 9–31 iterations on the crawls and trots of five robots over
four terrains (the 99th percentile of 686 solves; three took 43, three 234). Where it does not
converge (a trot's two-foot phases, 34 of 720 sub-horizons), its 250 iterations cost about 70 ms
before Clarabel answered; the verdict is Clarabel's either way. The convex formulation solves
those with the regularization floored at :data:`PIQP_REGULARIZATION_FLOOR` instead
(:meth:`~footholds.feasibility.convex.options.ConvexOptions.regularization_for`), where PIQP
settles them in ~7 iterations."""

_CLARABEL_STATUS = {
    "Solved": Status.OPTIMAL,
    "PrimalInfeasible": Status.INFEASIBLE,
    "AlmostPrimalInfeasible": Status.INFEASIBLE,
    "MaxIterations": Status.MAX_ITERATIONS,
    "MaxTime": Status.TIME_LIMIT,
    "AlmostSolved": Status.INACCURATE,
}

_SETTLED = (Status.OPTIMAL, Status.INFEASIBLE, Status.TIME_LIMIT)
"""What "auto" accepts from piqp; anything else goes to clarabel."""


def solve_qp(
    qp: QuadraticProgram,
    solver: str = DEFAULT_SOLVER,
    time_limit_s: float | None = None,
    *,
    piqp_regularization: float = PIQP_DEFAULT_REGULARIZATION,
) -> QPSolution:
    """Solve ``qp`` with the backend named ``solver``; a non-finite solution is reported as
    numerical_error, and an answer later than ``time_limit_s`` as time_limit.

    ``"auto"`` solves with PIQP once, within :data:`AUTO_PIQP_MAX_ITERATIONS`, and hands what PIQP
    does not settle to Clarabel. An explicit
    ``"piqp"`` retries a solve that stops at max_iterations with :data:`PIQP_REGULARIZATION_FLOOR`.
    ``piqp_regularization``: the lower limit of PIQP's proximal regularization (default: PIQP's
    own, 1e-10); see :func:`piqp_solver`.

    Raises:
        SolverNotFound: ``solver`` is not installed (the message says what to pip install).
    """
    if solver == "auto":
        first = _solve_piqp(qp, time_limit_s, piqp_regularization, retry=False, max_iterations=AUTO_PIQP_MAX_ITERATIONS)
        first = _judged(first, time_limit_s)
        if first.status in _SETTLED:
            return first
        second = solve_qp(qp, "clarabel", time_left(time_limit_s, first.solve_time_s))
        return replace(second, solver="piqp>clarabel", solve_time_s=first.solve_time_s + second.solve_time_s)
    backend = BACKENDS.get(solver)
    if backend is None:
        return _judged(_solve_qpsolvers(qp, solver, time_limit_s), time_limit_s)
    return _judged(backend(qp, time_limit_s, piqp_regularization), time_limit_s)


def _judged(solution: QPSolution, time_limit_s: float | None) -> QPSolution:
    """``solution`` as a verdict: a non-finite one is a numerical error, a late one a time-out."""
    if solution.z is not None and not np.all(np.isfinite(solution.z)):
        return replace(solution, status=Status.NUMERICAL_ERROR, z=None)
    if time_limit_s is not None and solution.solve_time_s > time_limit_s:
        # Backends without a clock of their own (piqp) are judged afterwards: a late answer
        # is no answer for an online planner.
        return replace(solution, status=Status.TIME_LIMIT, z=None)
    return solution


def time_left(time_limit_s: float | None, spent_s: float) -> float | None:
    """What is left [s] of ``time_limit_s`` after ``spent_s`` (at least 1 µs, so that a solver
    given it answers time_limit rather than running unbounded); None without a limit."""
    return None if time_limit_s is None else max(time_limit_s - spent_s, 1e-6)


def available_solvers() -> list[str]:
    """The backends that are installed: this module's own, then qpsolvers' others."""
    names = [name for name in BACKENDS if _importable(name)]
    try:
        import qpsolvers  # optional: the other backends
    except ImportError:
        return names
    return names + [s for s in qpsolvers.available_solvers if s not in names]


def _importable(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def _require(module: str):
    """The backend's module, or SolverNotFound saying what to install."""
    try:
        return __import__(module)
    except ImportError:
        raise SolverNotFound(f'solver "{module}" is not installed: pip install {module}') from None


def _bounds_as_rows(qp: QuadraticProgram) -> tuple[sp.csc_matrix, np.ndarray]:
    """G and h with the finite variable bounds appended as rows."""
    eye = sp.eye(qp.n_variables, format="csr")
    low, high = np.isfinite(qp.lb), np.isfinite(qp.ub)
    g = sp.vstack([qp.G, -eye[low], eye[high]], format="csc")
    return g, np.concatenate([qp.h, -qp.lb[low], qp.ub[high]])


def _solve_clarabel(qp: QuadraticProgram, time_limit_s: float | None, piqp_regularization: float = 0.0) -> QPSolution:
    clarabel = _require("clarabel")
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
    status = _CLARABEL_STATUS.get(str(result.status), Status.NUMERICAL_ERROR)
    z = np.array(result.x) if status == Status.OPTIMAL else None
    return QPSolution(status, z, "clarabel", elapsed, int(result.iterations))


_PIQP_SOLVERS = BoundedCache(16, "qp.piqp_solvers")
"""A PIQP solver set up per sparsity pattern (:func:`_pattern_key`), re-used with new values."""


def _pattern_key(qp: QuadraticProgram) -> bytes:
    parts = [qp.P, qp.A_eq, qp.G]
    return (
        b"|".join(m.indptr.tobytes() + m.indices.tobytes() for m in parts)
        + np.isfinite(np.concatenate([qp.lb, qp.ub])).tobytes()
    )


def piqp_solver(qp: QuadraticProgram, regularization: float = PIQP_DEFAULT_REGULARIZATION):
    """A PIQP sparse solver set up for ``qp``; new values of the same pattern go to ``update``.

    ``regularization``: the lower limit of PIQP's proximal regularization (default: PIQP's).
    A larger one (1e-8) keeps the factorization accurate on QPs whose forces are far from unique
    (a trot's two-foot phases), where with PIQP's default most of them run to max_iter; the
    optimum is then a different point of the same optimal set (the same cost to ~3e-9)."""
    piqp = _require("piqp")
    solver = piqp.SparseSolver()
    solver.settings.verbose = False
    # The QP is scaled already (forces in m|g|, moments about the initial CoM): three Ruiz
    # passes instead of ten give the same verdicts faster (benchmarks/bench_convex.py).
    solver.settings.preconditioner_iter = 3
    # (preconditioner_scale_cost would save an iteration, but then an updated solver's answer
    # depends on what it solved before: results would not be reproducible.)
    # Steps go 99.9% of the way to the boundary instead of 99%: fewer iterations, with costs
    # within 4e-9 of the 99% steps' (docs/design/convex-assembly.md).
    solver.settings.tau = 0.999
    solver.settings.num_threads = 1  # parallelism is across candidates (processes), not inside a QP
    solver.settings.reg_lower_limit = regularization
    solver.setup(qp.P, qp.q, qp.A_eq, qp.b_eq, qp.G, None, qp.h, qp.lb, qp.ub)
    return solver


def piqp_status(code) -> Status:
    """PIQP's status code as a :class:`Status`."""
    piqp = _require("piqp")
    return {
        piqp.PIQP_SOLVED: Status.OPTIMAL,
        piqp.PIQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
        piqp.PIQP_MAX_ITER_REACHED: Status.MAX_ITERATIONS,
    }.get(code, Status.NUMERICAL_ERROR)


def _solve_piqp(
    qp: QuadraticProgram,
    time_limit_s: float | None = None,
    regularization: float = PIQP_DEFAULT_REGULARIZATION,
    *,
    retry: bool = True,
    max_iterations: int = PIQP_MAX_ITERATIONS,
) -> QPSolution:
    """PIQP; a solver set up for a sparsity pattern is kept and re-used with new values.

    Every candidate of a foothold patch has the same pattern, so only the numeric
    factorization is redone (``update``), not the symbolic analysis. With ``retry``, a solve
    that stops at max_iterations with a regularization below :data:`PIQP_REGULARIZATION_FLOOR`
    is retried once with the floor (its iterations and time are added). PIQP has no clock of
    its own: ``time_limit_s`` is judged afterwards by :func:`solve_qp`. ``max_iterations``: PIQP's
    limit for each attempt.
    """
    start = time.perf_counter()
    status, z, iterations = _piqp_attempt(qp, regularization, max_iterations)
    if retry and status == Status.MAX_ITERATIONS and regularization < PIQP_REGULARIZATION_FLOOR:
        status, z, more = _piqp_attempt(qp, PIQP_REGULARIZATION_FLOOR, max_iterations)
        iterations += more
    return QPSolution(status, z, "piqp", time.perf_counter() - start, iterations)


def _piqp_attempt(
    qp: QuadraticProgram, regularization: float, max_iterations: int = PIQP_MAX_ITERATIONS
) -> tuple[Status, np.ndarray | None, int]:
    key = _pattern_key(qp)
    solver = _PIQP_SOLVERS.get(key)
    if solver is None:
        solver = _PIQP_SOLVERS.put(key, piqp_solver(qp, regularization))
    else:
        solver.update(P=qp.P, c=qp.q, A=qp.A_eq, b=qp.b_eq, G=qp.G, h_u=qp.h, x_l=qp.lb, x_u=qp.ub)
        solver.settings.reg_lower_limit = regularization
    solver.settings.max_iter = max_iterations  # the solver is shared by "auto" and "piqp" solves
    status = piqp_status(solver.solve())
    z = np.array(solver.result.x) if status == Status.OPTIMAL else None
    return status, z, int(solver.result.info.iter)


def _solve_qpsolvers(qp: QuadraticProgram, solver: str, time_limit_s: float | None) -> QPSolution:
    try:
        import qpsolvers  # optional: the other backends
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
    return QPSolution(Status.OPTIMAL if found else Status.NOT_SOLVED, result.x if found else None, solver, elapsed)


BACKENDS: dict[str, Callable[[QuadraticProgram, float | None, float], QPSolution]] = {
    "clarabel": _solve_clarabel,
    "piqp": _solve_piqp,
}
"""This module's own backends by name (the name of the Python package each needs), each called as
``backend(qp, time_limit_s, piqp_regularization)`` (Clarabel ignores the last); ``auto`` and
qpsolvers' names are handled by :func:`solve_qp`."""
