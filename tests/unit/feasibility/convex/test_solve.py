"""Properties of the convex formulation's verdicts (paper Sec. IV-A) and of their re-check."""

from dataclasses import replace

import numpy as np
import pytest
from conftest import HYQ_MASS_KG, problem_family, stance_problem, step_problem

from footholds.feasibility.convex.build import build_convex
from footholds.feasibility.convex.solve import solve_convex
from footholds.feasibility.model.references import l_dot_reference, orientation_reference
from footholds.feasibility.problem import BoundaryState
from footholds.feasibility.qp.backends import solve_qp

MODES = [("zero", None), ("bounded", 5.0), ("bounded", 30.0), ("tracked", None)]
WEIGHT_N = HYQ_MASS_KG * 9.81


@pytest.mark.parametrize("angular,bound", MODES)
@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_static_stance_inside_support_is_feasible(angular, bound, constraints):
    result = solve_convex(stance_problem((0.05, -0.03), angular=angular, angular_bound_nm=bound, constraints=constraints))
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


def test_verify_rejects_a_tampered_result():
    result = solve_convex(step_problem(com_shift=(0.0, 0.06)))
    assert result.feasible and result.verify().ok
    sample = result.samples[5]
    forces = {leg: f * 1.2 for leg, f in sample.forces.items()}
    broken = replace(result, samples=result.samples[:5] + (sample._replace(forces=forces),) + result.samples[6:])
    assert not broken.verify().ok
    segment = result.com[0]
    moved = segment._replace(control_points=segment.control_points + [0.0, 0.0, 0.01])
    assert not replace(result, com=(moved,)).verify().ok


def test_both_interior_point_solvers_agree_on_verdicts_and_costs():
    for problem in problem_family(12, seed=4, angular="bounded", angular_bound_nm=30.0):
        a, b = solve_convex(problem, solver="piqp"), solve_convex(problem, solver="clarabel")
        assert a.feasible == b.feasible
        if a.feasible:
            assert a.cost == pytest.approx(b.cost, rel=1e-4)


def test_reported_cost_is_the_qp_objective_at_the_solution():
    build = build_convex(step_problem())
    solution = solve_qp(build.qp)
    z = solution.z
    objective = 0.5 * z @ (build.qp.P @ z) + build.qp.q @ z + build.qp.r
    result = solve_convex(step_problem())
    assert result.cost == pytest.approx(objective, rel=1e-6)


def test_samples_cover_every_phase_with_the_forces_of_its_contacts():
    problem = step_problem(samples_per_phase=7)
    result = solve_convex(problem)
    assert len(result.samples) == 7 * len(problem.phases)
    for s in result.samples:
        assert tuple(s.forces) == problem.phases[s.phase].legs
    times = [s.t_s for s in result.samples]
    assert times[0] == 0.0 and times[-1] == pytest.approx(problem.duration_s)


def test_zero_mode_has_no_angular_momentum_rate_and_tracked_mode_follows_the_designed_turn():
    zero = solve_convex(step_problem(angular="zero", com_shift=(0.0, 0.06)))
    assert zero.feasible and all(np.all(s.l_dot == 0.0) for s in zero.samples)
    turning = step_problem(angular="tracked")
    turning = replace(turning, final=replace(turning.final, orientation=np.array([0.0, 0.1, 0.2])))
    result = solve_convex(turning)
    ref = l_dot_reference(turning, orientation_reference(turning), [s.t_s for s in result.samples])
    np.testing.assert_allclose([s.l_dot_ref for s in result.samples], ref, atol=1e-9)
    assert np.max(np.abs(ref)) > 1.0  # a real turn asks for angular momentum


def test_the_orientation_reference_meets_both_boundary_orientations():
    problem = step_problem()
    problem = replace(problem, initial=replace(problem.initial, orientation=np.array([0.1, 0.0, 0.0])),
                      final=replace(problem.final, orientation=np.array([0.0, -0.1, 0.3])))
    theta = orientation_reference(problem)
    np.testing.assert_allclose(theta.evaluate(0.0)[0], [0.1, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(theta.evaluate(problem.duration_s)[0], [0.0, -0.1, 0.3], atol=1e-12)


def test_position_velocity_boundary_gives_a_degree_four_curve_with_more_freedom():
    problem = step_problem(angular="zero", com_shift=(0.0, 0.0))
    low = replace(problem, boundary=("position", "velocity"))
    assert build_convex(low).curve.degree == 4
    result = solve_convex(low)
    assert result.com[0].control_points.shape == (5, 3)
    assert result.feasible and result.verify().ok


@pytest.mark.parametrize("solver", ["piqp", "clarabel"])
def test_a_time_limit_that_is_exceeded_is_reported_and_never_feasible(solver):
    result = solve_convex(step_problem(), solver=solver, time_limit_s=1e-7)
    assert result.status == "time_limit"
    assert not result.feasible


def test_the_initial_state_itself_must_be_balanced():
    # Starting at rest with the CoM far outside the feet: no trajectory can fix t = 0.
    problem = stance_problem((0.0, 0.0), angular="zero")
    shifted = replace(problem, initial=BoundaryState(com=np.array([0.9, 0.0, 0.55])))
    assert not solve_convex(shifted).feasible


def test_a_non_finite_solution_is_a_numerical_error_and_never_feasible(monkeypatch):
    from footholds.feasibility import solvers

    def nan_solution(qp, time_limit_s, regularization):
        return solvers.QPSolution("optimal", np.full(qp.n_variables, np.nan), "piqp", 0.0, 3)

    monkeypatch.setattr(solvers, "_solve_piqp", nan_solution)
    result = solve_convex(step_problem(), solver="piqp")
    assert result.status == "numerical_error" and not result.feasible


def test_a_solver_out_of_iterations_is_reported_and_auto_hands_the_problem_on(monkeypatch):
    from footholds.feasibility import solvers

    monkeypatch.setattr(solvers, "_solve_piqp", lambda qp, t, regularization: solvers.QPSolution("max_iterations", None, "piqp", 0.0, 250))
    stuck = solve_convex(step_problem(), solver="piqp")
    assert stuck.status == "max_iterations" and not stuck.feasible
    rescued = solve_convex(step_problem(), solver="auto")  # clarabel settles it
    assert rescued.feasible and rescued.solver == "piqp>clarabel" and rescued.verify().ok


def test_the_fast_candidate_path_hands_unsettled_qps_to_clarabel_with_the_same_verdicts():
    from footholds.examples import crawl_transition
    from footholds.feasibility.candidates.evaluator import CandidateEvaluator
    from footholds.selection.dynamic import with_foothold

    problem = crawl_transition(angular="zero")
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    for sub in evaluator._subhorizons:
        sub.full.solver.settings.max_iter = 2  # PIQP cannot settle anything in two iterations
    for offset in ([0.0, 0.0, 0.0], [-0.6, 0.0, 0.0]):
        cell = nominal + np.array(offset)
        fast, slow = evaluator.evaluate(cell), solve_convex(with_foothold(problem, "RF", nominal, cell))
        assert fast.feasible == slow.feasible
        assert fast.status in ("optimal", "infeasible")


def _largest_normal_force(result) -> float:
    return max(float(f[2]) for s in result.samples for f in s.forces.values())  # flat ground: n = +z


def _binding_force_limit_problem():
    """step_problem with the normal-force limit at 97% of the largest force it needs without it."""
    largest = _largest_normal_force(solve_convex(step_problem(max_normal_force_n=None)))
    return step_problem(max_normal_force_n=0.97 * largest), largest


def test_a_binding_force_limit_is_met_at_a_higher_cost_and_an_idle_one_changes_nothing():
    limited, largest = _binding_force_limit_problem()
    free = solve_convex(step_problem(max_normal_force_n=None))
    result = solve_convex(limited)
    assert result.feasible and result.verify().ok
    assert _largest_normal_force(result) <= limited.max_normal_force_n * (1 + 1e-6)
    assert result.cost > free.cost * (1 + 1e-6)
    idle = solve_convex(step_problem(max_normal_force_n=2.0 * largest))
    assert idle.cost == pytest.approx(free.cost, rel=1e-6)


def test_the_fast_candidate_path_meets_a_binding_force_limit_as_the_straightforward_path():
    from footholds.feasibility.candidates.evaluator import CandidateEvaluator

    limited, _ = _binding_force_limit_problem()
    nominal = limited.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(limited, "RF", nominal)
    for offset in ([0.0, 0.0, 0.0], [0.03, -0.02, 0.0], [-0.05, 0.04, 0.0]):
        cell = nominal + np.array(offset)
        fast, slow = evaluator.evaluate(cell), solve_convex(limited.with_foothold("RF", nominal, cell))
        assert fast.feasible == slow.feasible
        assert fast.cost == pytest.approx(slow.cost, rel=1e-6, nan_ok=True)


def _qp_arrays(problem):
    qp = build_convex(problem).qp
    return [m.toarray() for m in (qp.P, qp.A_eq, qp.G)] + [qp.q, qp.b_eq, qp.h, qp.lb, qp.ub, np.array([qp.r])]


def test_a_build_from_a_shared_sparsity_pattern_equals_a_build_from_its_own():
    # Every mode and force-bound setting, and problems that share a structure but not their
    # numbers (a foothold on y = 0 puts zeros where others have values): a pattern computed
    # for one problem must assemble every other problem of its structure exactly.
    import footholds.feasibility.convex as convex

    problems = []
    for angular, bound in (("zero", None), ("tracked", None), ("bounded", 30.0)):
        for constraints in ("sampled", "continuous"):
            for f_max in (None, 600.0):
                fields = dict(angular=angular, angular_bound_nm=bound, constraints=constraints, max_normal_force_n=f_max)
                problems += [step_problem(landing_dx=dx, landing_dy=dy, **fields) for dx, dy in ((0.0, 0.32), (0.1, -0.05))]
    problems.append(step_problem(samples_per_phase=2, constraints="continuous", angular="tracked"))
    fresh = []
    for problem in problems:
        convex._PATTERNS.clear()
        fresh.append(_qp_arrays(problem))
    shared = [_qp_arrays(problem) for problem in problems]  # patterns now computed once per structure
    assert len(convex._PATTERNS) < len(problems)
    for own, other in zip(fresh, shared):
        for a, b in zip(own, other):
            np.testing.assert_array_equal(a, b)


def test_sample_times_are_those_of_linspace_number_for_number():
    rng = np.random.default_rng(3)
    for _ in range(200):
        durations = tuple(rng.uniform(0.01, 1.5, size=3))
        problem = step_problem(durations=durations, samples_per_phase=int(rng.integers(2, 25)))
        starts = problem.phase_start_times_s
        expected = np.linspace(starts[:-1], starts[1:], problem.samples_per_phase, axis=1)
        np.testing.assert_array_equal(np.array(problem.sample_times_s()), expected)
