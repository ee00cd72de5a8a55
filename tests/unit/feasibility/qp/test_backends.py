"""The QP backends behind solve_qp, seen through the convex formulation: the solvers' verdicts,
time limits, non-finite answers and the "auto" hand-over from PIQP to Clarabel."""

import numpy as np
import pytest

from footholds import Status
from footholds.feasibility import build_convex, solve_convex
from footholds.feasibility.qp import backends
from footholds.feasibility.qp.backends import BACKENDS, solve_qp
from footholds.feasibility.qp.program import QPSolution
from helpers import problem_family, step_problem


def test_auto_has_clarabels_verdicts_and_costs_and_piqp_never_calls_feasible_what_clarabel_does_not():
    # What holds whatever PIQP's SIMD build (AVX2, AVX-512) does on a hard QP: "auto" (PIQP, and
    # Clarabel for what PIQP does not settle) gives Clarabel's verdicts and costs, and an
    # explicit "piqp" never reports feasible where Clarabel does not, at Clarabel's cost.
    for problem in problem_family(12, seed=4, angular="bounded", angular_bound_nm=30.0) + problem_family():
        clarabel = solve_convex(problem, solver="clarabel")
        auto, piqp = solve_convex(problem), solve_convex(problem, solver="piqp")
        assert auto.feasible == clarabel.feasible, (problem.angular, auto.status, clarabel.status)
        if clarabel.feasible:
            assert auto.cost == pytest.approx(clarabel.cost, rel=1e-4)
        assert clarabel.feasible or not piqp.feasible, piqp.status
        if piqp.feasible:
            assert piqp.cost == pytest.approx(clarabel.cost, rel=1e-4)


@pytest.mark.parametrize("solver", ["piqp", "clarabel"])
def test_a_time_limit_that_is_exceeded_is_reported_and_never_feasible(solver):
    result = solve_convex(step_problem(), solver=solver, time_limit_s=1e-7)
    assert result.status == "time_limit"
    assert not result.feasible


def test_a_non_finite_solution_is_a_numerical_error_and_never_feasible(monkeypatch):
    def nan_solution(qp, time_limit_s, piqp_regularization):
        return QPSolution("optimal", np.full(qp.n_variables, np.nan), "clarabel", 0.0, 3)

    monkeypatch.setitem(BACKENDS, "clarabel", nan_solution)
    result = solve_convex(step_problem(), solver="clarabel")
    assert result.status == "numerical_error" and not result.feasible


def test_a_solver_out_of_iterations_is_reported_and_auto_hands_the_problem_on(monkeypatch):
    # PIQP runs (and retries with its regularization floor) but never reports convergence.
    monkeypatch.setattr(backends, "piqp_status", lambda code: Status.MAX_ITERATIONS)
    stuck = solve_convex(step_problem(), solver="piqp")
    assert stuck.status == "max_iterations" and not stuck.feasible
    rescued = solve_convex(step_problem(), solver="auto")  # clarabel settles it
    assert rescued.feasible and rescued.solver == "piqp>clarabel" and rescued.verify().ok


def test_auto_gives_piqp_a_budget_of_iterations_and_an_explicit_piqp_its_own(monkeypatch):
    qp = build_convex(step_problem()).qp
    monkeypatch.setattr(backends, "AUTO_PIQP_MAX_ITERATIONS", 1)  # no interior-point solve converges in one
    budgeted = solve_qp(qp, "auto")
    assert budgeted.solver == "piqp>clarabel" and budgeted.status == "optimal"
    explicit = solve_qp(qp, "piqp")  # the same cached PIQP solver, with PIQP's own limit again
    assert explicit.solver == "piqp" and explicit.status == "optimal"
    assert explicit.iterations > 1
    assert qp.objective(budgeted.z) == pytest.approx(qp.objective(explicit.z), rel=1e-6)


def test_only_an_explicit_piqp_retries_with_the_regularization_floor(monkeypatch):
    # "auto" keeps its path: PIQP once, then Clarabel (whose optimum starts the NLP); an explicit
    # "piqp" retries with the floor instead. Counted through PIQP's status read after each solve.
    calls = []
    monkeypatch.setattr(backends, "piqp_status", lambda code: calls.append(code) or Status.MAX_ITERATIONS)
    qp = build_convex(step_problem()).qp
    solve_qp(qp, "auto")
    assert len(calls) == 1
    calls.clear()
    solve_qp(qp, "piqp")
    assert len(calls) == 2
    calls.clear()
    solve_qp(qp, "piqp", piqp_regularization=backends.PIQP_REGULARIZATION_FLOOR)  # at the floor already
    assert len(calls) == 1
