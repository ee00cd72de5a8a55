"""The nonlinear formulation (paper Sec. IV-B): dynamics, continuity, cost, warm starts, the relaxed shortcut."""

from dataclasses import replace

import numpy as np
import pytest

import footholds
from footholds import NonlinearOptions, ProblemError
from footholds.feasibility import solve_convex
from footholds.feasibility.model.dynamics import angular_momentum_rate
from footholds.feasibility.nonlinear import nlp, nonlinear_verdict, solve_nonlinear
from footholds.feasibility.nonlinear import solve as nonlinear_solve
from helpers import step_problem, two_step_horizon

FIXED_WAYPOINTS = NonlinearOptions(max_waypoint_offset_m=0.0, max_acceleration_offset=0.0)


@pytest.mark.parametrize("angular,bound", [("tracked", None), ("zero", None), ("bounded", 5.0)])
@pytest.mark.parametrize("make", [step_problem, two_step_horizon], ids=["single", "horizon"])
def test_the_nonlinear_optimum_satisfies_the_dynamics(make, angular, bound):
    problem = make(angular=angular, angular_bound_nm=bound)
    result = solve_nonlinear(problem)
    assert result.feasible, result.status
    report = result.verify(dense_per_phase=6)
    assert report.ok, report
    # L_dot in every sample is L_dot(Theta, Theta_dot, Theta_ddot) of the returned orientation.
    for s in result.samples:
        np.testing.assert_allclose(s.l_dot, angular_momentum_rate(*s.orientation, problem.inertia_body), atol=1e-9)


def test_with_no_angular_motion_demanded_the_nonlinear_cost_is_at_most_the_convex_zero_l_dot_cost():
    for problem in (step_problem(angular="zero"), two_step_horizon(angular="zero")):
        convex = solve_convex(problem)
        assert convex.feasible
        for options in (NonlinearOptions(), FIXED_WAYPOINTS):
            nonlinear = solve_nonlinear(replace(problem, angular="tracked"), options)
            assert nonlinear.feasible
            assert nonlinear.cost <= convex.cost * (1 + 1e-6) + 1e-6


def test_continuity_holds_at_every_waypoint():
    problem = two_step_horizon()
    result = solve_nonlinear(problem)
    assert result.feasible
    for pieces in (result.com, result.orientation_segments):
        first, second = (seg.curve() for seg in pieces)
        for order in range(3 if pieces is result.orientation_segments else 4):
            np.testing.assert_allclose(
                first.evaluate(first.duration_s, order)[0], second.evaluate(0.0, order)[0], atol=1e-8
            )


def test_enhanced_states_move_positions_and_accelerations_but_keep_velocities():
    problem = two_step_horizon()
    result = solve_nonlinear(problem)
    assert len(result.waypoint_offsets) == 2  # the way-point and the final state
    for segment, state, (d_com, d_acc) in zip(result.com, problem.boundary_states()[1:], result.waypoint_offsets):
        curve = segment.curve()
        np.testing.assert_allclose(curve.evaluate(curve.duration_s)[0], state.com + d_com, atol=1e-9)
        np.testing.assert_allclose(curve.evaluate(curve.duration_s, 1)[0], state.com_vel, atol=1e-9)
        np.testing.assert_allclose(curve.evaluate(curve.duration_s, 2)[0], state.com_acc + d_acc, atol=1e-9)
        assert np.all(np.abs(d_com) <= NonlinearOptions().max_waypoint_offset_m + 1e-9)
    start = result.com[0].curve()
    np.testing.assert_allclose(start.evaluate(0.0)[0], problem.initial.com, atol=1e-12)  # the robot's state


def test_warm_starting_from_the_neighbouring_solution_reduces_iterations():
    problem = step_problem()
    previous = solve_nonlinear(problem)
    moved = step_problem(landing_dx=0.02)
    cold, warm = solve_nonlinear(moved), solve_nonlinear(moved, warm_start=previous)
    assert cold.feasible and warm.feasible
    assert warm.iterations < cold.iterations
    assert warm.cost == pytest.approx(cold.cost, rel=1e-5, abs=1e-8)


def test_the_verdict_alone_is_the_full_solve_verdict_and_warm_starts_the_same_way():
    problem, moved = step_problem(), step_problem(landing_dx=0.02)
    full, verdict = solve_nonlinear(problem), nonlinear_verdict(problem)
    assert verdict.feasible and verdict.status == full.status == "optimal"
    assert verdict.cost == pytest.approx(full.cost, rel=1e-9)
    assert verdict.iterations == full.iterations
    warm = nonlinear_verdict(moved, warm_start=verdict)
    assert warm.iterations < full.iterations
    assert warm.cost == pytest.approx(solve_nonlinear(moved).cost, rel=1e-5, abs=1e-8)
    infeasible = nonlinear_verdict(step_problem(max_normal_force_n=100.0))  # the weight is 850 N
    assert not infeasible.feasible and np.isnan(infeasible.cost) and infeasible.solver_state is None


def test_continuous_constraints_are_refused_with_a_reason():
    with pytest.raises(ProblemError, match="sampled"):
        solve_nonlinear(step_problem(constraints="continuous"))


def test_a_relaxation_that_runs_out_of_iterations_hands_over_to_the_nlp_with_the_force_limit(monkeypatch):
    # The NLP without the normal-force limit is a shortcut: when it has not converged within
    # RELAXED_MAX_ITERATIONS, the NLP with the limit decides, to the same optimum.
    problem = step_problem()
    reference = solve_nonlinear(problem)
    runs = []
    # private: _run_structure is the one IPOPT run of one NLP, called for the relaxed NLP and then
    # for the NLP with the limit; no public surface says which runs a solve made, and with what.
    original = nonlinear_solve._run_structure
    monkeypatch.setattr(
        nonlinear_solve,
        "_run_structure",
        lambda p, *a: runs.append((p.max_normal_force_n, original(p, *a))) or runs[-1][1],
    )
    monkeypatch.setattr(nonlinear_solve, "RELAXED_MAX_ITERATIONS", 2)
    nlp.clear_structures()
    capped = solve_nonlinear(problem)
    nlp.clear_structures()
    (relaxed_limit, relaxed), (full_limit, full) = runs
    assert relaxed_limit is None and relaxed.status == "max_iterations" and relaxed.iterations == 2
    assert full_limit == problem.max_normal_force_n and full.status == "optimal"
    assert capped.feasible and capped.iterations == 2 + full.iterations
    assert capped.cost == pytest.approx(reference.cost, rel=1e-6)
    assert capped.verify().ok


def test_a_list_checked_in_two_processes_gives_the_results_of_one():
    problems = [step_problem(landing_dx=dx, constraints="sampled") for dx in (-0.06, -0.02, 0.02, 0.06)]
    alone = footholds.check(problems, "nonlinear", workers=1)
    shared = footholds.check(problems, "nonlinear", workers=2)
    assert all(r.feasible for r in alone)
    for problem, a, b in zip(problems, alone, shared):
        assert b.problem is problem and b.feasible and b.verify().ok
        assert b.cost == pytest.approx(a.cost, rel=1e-9)
        assert b.iterations == a.iterations
