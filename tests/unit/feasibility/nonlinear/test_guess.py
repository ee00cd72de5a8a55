"""Where IPOPT starts (:mod:`footholds.feasibility.nonlinear.guess`): from the convex solution or a
hover guess, to the same optima; the convex start pays on trot cycles."""

import pytest

from footholds import ProblemError
from footholds.feasibility.nonlinear import nlp, solve_nonlinear
from footholds.feasibility.nonlinear import solve as nonlinear_solve
from helpers import problem_family, step_problem, two_step_horizon


def test_the_convex_start_and_a_hover_guess_reach_the_same_optimum():
    # Starting IPOPT from the convex solution saves few iterations over a hover guess (its
    # barrier start dominates; see the README); warm starts with multipliers are what pay.
    for problem in problem_family(4, seed=5) + [two_step_horizon()]:
        convex, hover = solve_nonlinear(problem, start="convex"), solve_nonlinear(problem, start="hover")
        assert convex.feasible and hover.feasible
        assert convex.cost == pytest.approx(hover.cost, rel=1e-4, abs=1e-6)


def test_an_unknown_start_is_refused():
    with pytest.raises(ProblemError, match="start"):
        solve_nonlinear(step_problem(), start="random")


def test_the_start_option_decides_where_ipopt_starts(monkeypatch):
    seen = []
    original = nonlinear_solve.initial_guess
    monkeypatch.setattr(nonlinear_solve, "initial_guess", lambda *a: seen.append(a[-1]) or original(*a))
    for start in ("convex", "hover"):
        solve_nonlinear(step_problem(), start=start)
    assert seen == ["convex", "hover"]


def test_warm_starting_from_the_convex_solution_reduces_iterations_on_trot_cycles(monkeypatch):
    # With the same IPOPT settings (the convex start's barrier, from 1e-4) the hover guess
    # takes far more iterations on a trot (it runs out of them on some); with its own barrier
    # (from 1e-2) it converges too, but the convex start's optimum is never worse (a trot is
    # nonconvex enough for several). On a crawl both starts reach the same optima.
    from footholds.gait import crawl, trot
    from footholds.planning import plan_problem
    from footholds.robot import hyq
    from footholds.terrain import scenario

    trots = [plan_problem(hyq(), trot(), scenario("flat"), start_base_xy=(0.01 * i, 0.0)) for i in range(3)]
    convex = [solve_nonlinear(p, start="convex") for p in trots]
    hover = [solve_nonlinear(p, start="hover") for p in trots]
    assert all(r.feasible for r in convex + hover)
    assert all(c.cost <= h.cost * (1 + 1e-6) for c, h in zip(convex, hover))
    with monkeypatch.context() as patch:
        patch.setitem(nlp.COLD_MU_INIT, "hover", nlp.COLD_MU_INIT["convex"])
        nlp.clear_structures()  # the hover solvers are built again with that barrier
        same_settings = [solve_nonlinear(p, start="hover") for p in trots]
    nlp.clear_structures()
    assert sum(r.iterations for r in convex) < sum(r.iterations for r in same_settings)
    for p in [plan_problem(hyq(), crawl(), scenario("stairs"), start_base_xy=(0.31 + 0.01 * i, 0.0)) for i in range(2)]:
        assert solve_nonlinear(p, start="convex").cost == pytest.approx(
            solve_nonlinear(p, start="hover").cost, rel=1e-5
        )
