"""Properties of the convex formulation's verdicts (paper Sec. IV-A), on single transitions and on
horizons of several sub-horizons chained at way-points (paper Sec. III-A, Fig. 2)."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import BoundaryState, ProblemError, cache_info, clear_caches
from footholds.feasibility import solve_convex
from footholds.feasibility.convex.options import ConvexOptions
from footholds.feasibility.model.references import l_dot_reference, orientation_reference
from helpers import (
    HYQ_MASS_KG,
    binding_force_limit_problem,
    largest_normal_force,
    problem_family,
    stance_problem,
    step_problem,
    two_step_horizon,
)

MODES = [("zero", None), ("bounded", 5.0), ("bounded", 30.0), ("tracked", None)]


WEIGHT_N = HYQ_MASS_KG * 9.81


@pytest.mark.parametrize("angular,bound", MODES)
@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_static_stance_inside_support_is_feasible(angular, bound, constraints):
    result = solve_convex(
        stance_problem((0.05, -0.03), angular=angular, angular_bound_nm=bound, constraints=constraints)
    )
    assert result.feasible, result.status
    assert result.verify().ok
    # Standing still: the feet carry the weight and nothing accelerates.
    total = sum(f for s in result.samples[:1] for f in s.forces.values())
    np.testing.assert_allclose(total, [0, 0, WEIGHT_N], rtol=1e-5, atol=1e-3)


@pytest.mark.parametrize("angular,bound", [("zero", None), ("bounded", 5.0)])
def test_static_stance_far_outside_support_is_infeasible(angular, bound):
    result = solve_convex(stance_problem((0.8, 0.0), angular=angular, angular_bound_nm=bound))
    assert not result.feasible
    assert result.status == "infeasible"
    assert result.cost is None and result.samples == ()


def test_tracked_mode_alone_only_tests_the_linear_dynamics():
    # With L_dot free the angular balance can always be met: even a CoM 80 cm outside the
    # feet is "feasible" in tracked mode, paid for by a huge L_dot (see the README).
    result = solve_convex(stance_problem((0.8, 0.0), angular="tracked"))
    assert result.feasible
    assert max(abs(s.l_dot[1]) for s in result.samples) > 0.3 * WEIGHT_N


def test_force_limit_below_a_quarter_of_the_weight_cannot_hold_four_feet():
    assert not solve_convex(stance_problem(max_normal_force_n=0.24 * WEIGHT_N)).feasible
    assert solve_convex(stance_problem(max_normal_force_n=0.26 * WEIGHT_N)).feasible


def test_low_friction_on_a_slope_is_infeasible_and_high_friction_is_feasible():
    tilted = {leg: [0.0, np.sin(0.3), np.cos(0.3)] for leg in ("LF", "RF", "LH", "RH")}
    base = stance_problem()
    slope = replace(base, phases=(replace(base.phases[0], normals=tilted),))
    assert not solve_convex(replace(slope, friction=0.2, angular="zero")).feasible  # tan(0.3) = 0.31
    assert solve_convex(replace(slope, friction=0.5, angular="zero")).feasible


@pytest.mark.parametrize("angular,bound", MODES)
def test_verdicts_and_costs_do_not_change_when_the_problem_is_translated(angular, bound):
    offset = np.array([3.0, -2.0, 0.7])
    for problem in problem_family(8, seed=1, angular=angular, angular_bound_nm=bound):
        here, there = solve_convex(problem), solve_convex(problem.translated(offset))
        assert here.feasible == there.feasible
        if here.feasible:
            assert there.cost == pytest.approx(here.cost, rel=1e-5, abs=1e-6)


@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_feasible_sets_nest_zero_bounded_tracked(constraints):
    # L_dot_ref = 0 here (no orientation change), so "zero" is "bounded" with bound 0.
    verdicts = {}
    for angular, bound in MODES:
        family = problem_family(24, angular=angular, angular_bound_nm=bound, constraints=constraints)
        verdicts[(angular, bound)] = np.array([solve_convex(p).feasible for p in family])
    chain = [verdicts[m] for m in MODES]
    for smaller, larger in zip(chain, chain[1:]):
        assert np.all(~smaller | larger)
    assert chain[0].sum() < chain[-1].sum()  # the nesting is strict on this family


@pytest.mark.parametrize("angular,bound", MODES)
def test_continuous_feasibility_implies_sampled_feasibility(angular, bound):
    for problem in problem_family(16, seed=2, angular=angular, angular_bound_nm=bound):
        continuous = solve_convex(replace(problem, constraints="continuous"))
        if continuous.feasible:
            assert solve_convex(problem).feasible


@pytest.mark.parametrize("angular,bound", MODES)
@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_every_feasible_result_passes_the_independent_check(angular, bound, constraints):
    count = 0
    for problem in problem_family(10, seed=3, angular=angular, angular_bound_nm=bound, constraints=constraints):
        result = solve_convex(problem)
        if result.feasible:
            report = result.verify(dense_per_phase=8)
            assert report.ok, report
            count += 1
    assert count > 0


def test_continuous_mode_holds_between_samples_where_sampled_mode_may_not():
    gaps = 0
    for problem in problem_family(24, angular="zero"):
        sampled = solve_convex(problem)
        if sampled.feasible:
            report = sampled.verify(dense_per_phase=20)
            assert report.ok
            gaps += not report.dense_ok  # a residual between the samples: not promised
        continuous = solve_convex(replace(problem, constraints="continuous"))
        if continuous.feasible:
            report = continuous.verify(dense_per_phase=20)
            assert report.ok and report.dense_ok
    assert gaps >= 1


def test_zero_mode_has_no_angular_momentum_rate_and_tracked_mode_follows_the_designed_turn():
    zero = solve_convex(step_problem(angular="zero", com_shift=(0.0, 0.06)))
    assert zero.feasible and all(np.all(s.l_dot == 0.0) for s in zero.samples)
    turning = step_problem(angular="tracked")
    turning = replace(turning, final=replace(turning.final, orientation=np.array([0.0, 0.1, 0.2])))
    result = solve_convex(turning)
    ref = l_dot_reference(turning, orientation_reference(turning), [s.t_s for s in result.samples])
    np.testing.assert_allclose([s.l_dot_ref for s in result.samples], ref, atol=1e-9)
    assert np.max(np.abs(ref)) > 1.0  # a real turn asks for angular momentum


def test_the_initial_state_itself_must_be_balanced():
    # Starting at rest with the CoM far outside the feet: no trajectory can fix t = 0.
    problem = stance_problem((0.0, 0.0), angular="zero")
    shifted = replace(problem, initial=BoundaryState(com=np.array([0.9, 0.0, 0.55])))
    assert not solve_convex(shifted).feasible


def test_a_binding_force_limit_is_met_at_a_higher_cost_and_an_idle_one_changes_nothing():
    limited, largest = binding_force_limit_problem()
    free = solve_convex(step_problem(max_normal_force_n=None))
    result = solve_convex(limited)
    assert result.feasible and result.verify().ok
    assert largest_normal_force(result) <= limited.max_normal_force_n * (1 + 1e-6)
    assert result.cost > free.cost * (1 + 1e-6)
    idle = solve_convex(step_problem(max_normal_force_n=2.0 * largest))
    assert idle.cost == pytest.approx(free.cost, rel=1e-6)


# --------------------------------------------------------------------------- horizons


def test_a_horizon_of_one_subhorizon_is_the_single_curve_problem():
    single = step_problem()
    explicit = replace(single, subhorizon_phases=(3,))
    a, b = solve_convex(single), solve_convex(explicit)
    assert a.feasible and b.feasible
    assert a.cost == b.cost
    np.testing.assert_array_equal(a.com[0].control_points, b.com[0].control_points)


def test_two_subhorizons_give_two_segments_that_meet_at_the_waypoint():
    problem = two_step_horizon()
    result = solve_convex(problem)
    assert result.feasible, result.status
    assert result.verify().ok
    first, second = (segment.curve() for segment in result.com)
    assert result.com[0].t_end_s == pytest.approx(result.com[1].t_start_s)
    for order in range(4):  # position, velocity, acceleration, jerk are continuous
        np.testing.assert_allclose(
            first.evaluate(first.duration_s, order)[0], second.evaluate(0.0, order)[0], atol=1e-9
        )
    np.testing.assert_allclose(first.evaluate(first.duration_s)[0], problem.waypoints[0].com, atol=1e-12)


def test_the_horizon_is_the_chain_of_its_subproblems():
    problem = two_step_horizon()
    whole = solve_convex(problem)
    parts = [solve_convex(p) for p in problem.subproblems()]
    assert whole.cost == pytest.approx(sum(p.cost for p in parts))
    assert len(whole.samples) == sum(len(p.samples) for p in parts)
    assert [s.phase for s in whole.samples] == sorted(s.phase for s in whole.samples)
    assert whole.samples[-1].t_s == pytest.approx(problem.duration_s)


def test_an_infeasible_subhorizon_makes_the_horizon_infeasible_and_is_named():
    problem = two_step_horizon(angular="zero")
    stuck = BoundaryState(com=np.array([0.06, -0.3, 0.55]), com_vel=np.array([0.08, 0.0, 0.0]))
    result = solve_convex(replace(problem, waypoints=(stuck,)))
    assert not result.feasible
    assert result.failed_subhorizon == 0
    assert result.to_dict()["failed_subhorizon"] == 0


def test_where_the_cone_route_gives_up_the_qp_solver_gets_what_it_left_of_the_time_limit(monkeypatch):
    import time

    import footholds.feasibility.convex.solve as convex_solve

    def slow_give_up(build, time_limit_s=None):
        time.sleep(0.05)
        return None

    monkeypatch.setattr(convex_solve, "solve_by_cones", slow_give_up)
    problem = step_problem(angular="zero", max_normal_force_n=None)
    late = solve_convex(problem, time_limit_s=0.04)  # the route alone outlasts the limit
    assert late.status == "time_limit" and not late.feasible
    answered = solve_convex(problem, time_limit_s=10.0)
    assert answered.feasible and answered.solver == "piqp"


# --------------------------------------------------------------------------- reused answers

REUSE = ConvexOptions(reuse=True)


def kept() -> int:
    return cache_info()["convex.solutions"].entries


def test_a_sub_horizon_met_again_is_answered_as_before_without_a_solve():
    clear_caches("convex.solutions")
    problem = two_step_horizon()
    first = solve_convex(problem, REUSE)
    assert first.feasible and kept() == 2  # one answer per sub-horizon
    again = solve_convex(replace(problem, name="again"), REUSE)  # a name is no number
    assert kept() == 2 and again.name == "again" and again.problem.name == "again"
    assert again.cost == first.cost and again.iterations == first.iterations and again.solver == first.solver
    for a, b in zip(first.com, again.com):
        np.testing.assert_array_equal(a.control_points, b.control_points)
    for a, b in zip(first.samples, again.samples, strict=True):
        assert a.t_s == b.t_s and a.forces.keys() == b.forces.keys()
        np.testing.assert_array_equal(np.array(list(a.forces.values())), np.array(list(b.forces.values())))
        np.testing.assert_array_equal(a.l_dot, b.l_dot)
    assert again.solve_time_s == 0.0  # this call solved nothing
    assert again.verify().ok
    # Without reuse the same problem is solved: the same verdict and cost (to rounding: the
    # structure's second build may be the assembled one).
    assert solve_convex(problem).cost == pytest.approx(first.cost, rel=1e-9)


@pytest.mark.parametrize(
    "change",
    [
        lambda p: p.with_foothold("RF", p.phases[-1].contacts["RF"], p.phases[-1].contacts["RF"] + [1e-9, 0, 0]),
        lambda p: replace(p, friction=0.59),
        lambda p: replace(p, max_normal_force_n=1400.0),
        lambda p: replace(p, angular="zero"),
    ],
    ids=["foothold", "friction", "force_limit", "angular"],
)
def test_any_changed_number_is_solved_anew(change):
    clear_caches("convex.solutions")
    problem = step_problem()
    solve_convex(problem, REUSE)
    changed = solve_convex(change(problem), REUSE)
    assert kept() == 2
    assert changed.cost == pytest.approx(solve_convex(change(problem)).cost, rel=1e-9)


def test_other_options_and_inconclusive_answers_are_not_reused():
    clear_caches("convex.solutions")
    problem = step_problem()
    solve_convex(problem, REUSE)
    solve_convex(problem, replace(REUSE, solver="clarabel"))
    assert kept() == 2  # the options are part of the key
    late = solve_convex(problem, replace(REUSE, time_limit_s=1e-9))
    assert late.status == "time_limit" and kept() == 2  # an answer out of time is not kept


def test_reuse_must_be_a_bool():
    with pytest.raises(ProblemError) as error:
        ConvexOptions(reuse="yes")
    assert error.value.field == "reuse"
