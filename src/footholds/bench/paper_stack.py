"""The paper's solver stack, for comparison: CVXPY rebuilt per solve + ECOS, CasADi rebuilt per solve.

Clemente et al. (ICRA 2022) modelled the convex formulation in CVXPY, rebuilt the problem for
every candidate and solved it with ECOS (2.90 s per optimization on an i7-8700), and the
nonlinear one with CasADi + IPOPT (12.78 s). :func:`solve_cvxpy` writes the SAME QP as
:func:`footholds.feasibility.convex.build.build_convex` (sampled constraints, L_dot tracked or zero)
from the physical quantities, in N and N m, with moments about the initial CoM:

    min  sum_k ||L_dot_k - L_dot_ref,k||^2 + ||c''_k||^2
    s.t. w0_k + wx_k x + [0; L_dot_k] = A f_k,   G_i f_ik <= 0,   n_i.f_ik <= f_max

and solves it with ECOS when installed, else Clarabel (through CVXPY). The foothold-independent
Bezier algebra comes from footholds' cache (``trajectory_terms``), so only the modelling and the
solve are timed. :func:`solve_nonlinear_rebuilt` times the nonlinear formulation with its NLP
built anew for the call (the graph, its derivatives and IPOPT's set-up), as a script that does
not keep the NLP would.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from ..errors import SolverNotFound
from ..feasibility.convex.terms import trajectory_terms
from ..feasibility.model.dynamics import contact_matrix, friction_pyramid_rows
from ..feasibility.problem import TransitionProblem

INSTALL = 'pip install "footholds[bench]"'
PAPER_S = {"convex": 2.90, "nonlinear": 12.78}
"""The paper's times per optimization on stairs [s] (i7-8700)."""


def _cvxpy():
    try:
        import cvxpy  # optional (footholds[bench])
    except ImportError:
        raise SolverNotFound(f"cvxpy is not installed: {INSTALL}") from None
    return cvxpy


def available() -> bool:
    try:
        _cvxpy()
    except SolverNotFound:
        return False
    return True


def cvxpy_solver() -> str:
    """ECOS (the paper's solver) when installed, else Clarabel."""
    return "ECOS" if "ECOS" in _cvxpy().installed_solvers() else "CLARABEL"


class CvxpyAnswer(NamedTuple):
    feasible: bool
    cost: float | None
    status: str
    solver_time_s: float  # the solver's own time, as CVXPY reports it (0 when it does not)


def solve_cvxpy(problem: TransitionProblem, solver: str | None = None) -> CvxpyAnswer:
    """Model ``problem`` in CVXPY from scratch and solve it."""
    cp = _cvxpy()
    if problem.constraints != "sampled" or problem.angular not in ("zero", "tracked") or problem.n_subhorizons != 1:
        raise ValueError("the CVXPY model covers one sub-horizon, sampled constraints, angular zero or tracked")
    terms = trajectory_terms(problem)
    tracked = problem.angular != "zero"
    x = cp.Variable(3)  # free CoM control point, relative to the initial CoM
    constraints, cost, constant = [], 0, 0.0
    f_max = problem.max_normal_force_n
    for phase, (w0, wx, _), ref, (acc_a, acc_b) in zip(
        problem.phases, terms.nodes, terms.l_dot_ref, terms.acceleration
    ):
        n = w0.shape[0]  # samples of this phase (sampled mode: nodes = samples)
        forces = cp.Variable((n, 3 * len(phase.legs)))
        wrench = w0 + sum(wx[:, :, i] * x[i] for i in range(3))  # (n, 6), affine in x
        if tracked:
            l_dot = cp.Variable((n, 3))
            wrench = wrench + cp.hstack([np.zeros((n, 3)), l_dot])
            cost = cost + cp.sum_squares(l_dot - ref)
        else:
            constant += float(np.sum(ref**2))  # L_dot = 0
        constraints.append(wrench == forces @ contact_matrix(phase.contact_points_w - terms.origin_w).T)
        for i, leg in enumerate(phase.legs):
            f = forces[:, 3 * i : 3 * i + 3]
            constraints.append(f @ friction_pyramid_rows(phase.normals[leg], problem.friction).T <= 0)
            if f_max is not None:
                constraints.append(f @ phase.normals[leg] <= f_max)
        cost = cost + cp.sum_squares(acc_a + cp.outer(acc_b, x))  # ||c''||^2 at the samples
    prob = cp.Problem(cp.Minimize(cost), constraints)
    prob.solve(solver=solver or cvxpy_solver())
    feasible = prob.status == cp.OPTIMAL
    solver_s = (prob.solver_stats.solve_time or 0.0) if prob.solver_stats else 0.0
    return CvxpyAnswer(feasible, (prob.value + constant) if feasible else None, prob.status, solver_s)


def solve_nonlinear_rebuilt(problem: TransitionProblem):
    """The nonlinear formulation with its NLP built for this call (nothing reused)."""
    from ..feasibility.nonlinear import stored  # CasADi, a heavy import: loaded at the first nonlinear solve
    from ..feasibility.nonlinear.nlp import clear_structures
    from ..feasibility.nonlinear.solve import solve_nonlinear

    start = time.perf_counter()
    clear_structures()
    with stored.suspended():  # built, not loaded
        result = solve_nonlinear(problem)
    return result, time.perf_counter() - start
