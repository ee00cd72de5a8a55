"""The nonlinear formulation (paper Sec. IV-B): dynamics, continuity, cost, warm starts."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from conftest import HYQ_INERTIA, step_problem, two_step_horizon

from footholds import ProblemError
from footholds.feasibility import symbolic
from footholds.feasibility.convex.solve import solve_convex
from footholds.feasibility.model.dynamics import angular_momentum_rate
from footholds.feasibility.nonlinear.options import NonlinearOptions
from footholds.feasibility.nonlinear.solve import nonlinear_verdict, solve_nonlinear

RNG = np.random.default_rng(11)
FIXED_WAYPOINTS = NonlinearOptions(max_waypoint_offset_m=0.0, max_acceleration_offset=0.0)


def test_symbolic_l_dot_equals_the_numeric_one():
    f = ca.Function("l_dot", [a := ca.SX.sym("a", 3), b := ca.SX.sym("b", 3), c := ca.SX.sym("c", 3)],
                    [symbolic.angular_momentum_rate(a, b, c, ca.DM(HYQ_INERTIA))])
    for _ in range(5):
        theta, rate, acc = RNG.normal(scale=0.5, size=(3, 3))
        np.testing.assert_allclose(np.array(f(theta, rate, acc)).ravel(),
                                   angular_momentum_rate(theta, rate, acc, HYQ_INERTIA), rtol=1e-12, atol=1e-12)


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
            np.testing.assert_allclose(first.evaluate(first.duration_s, order)[0], second.evaluate(0.0, order)[0],
                                       atol=1e-8)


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


def test_verify_catches_an_orientation_that_does_not_produce_the_reported_l_dot():
    result = solve_nonlinear(step_problem())
    s = result.samples[7]
    theta, rate, acc = s.orientation
    broken = s._replace(orientation=(theta, rate + 0.5, acc))
    tampered = replace(result, samples=result.samples[:7] + (broken,) + result.samples[8:])
    assert result.verify().ok and not tampered.verify().ok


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


def test_nonlinear_results_round_trip_through_json_with_orientation_and_offsets():
    from footholds.feasibility.result import TransitionResult

    problem = two_step_horizon()
    result = solve_nonlinear(problem)
    data = result.to_dict()
    assert set(data["samples"][0]["orientation"]) == {"theta", "theta_dot", "theta_ddot"}
    assert len(data["waypoint_offsets"]) == 2 and "orientation" in data
    again = TransitionResult.from_dict(data, problem)
    assert again.to_dict() == data
    assert again.verify(dense_per_phase=4).ok


def test_the_convex_start_and_a_hover_guess_reach_the_same_optimum():
    # Starting IPOPT from the convex solution saves few iterations over a hover guess (its
    # barrier start dominates; see the README); warm starts with multipliers are what pay.
    from conftest import problem_family

    for problem in problem_family(4, seed=5) + [two_step_horizon()]:
        convex, hover = solve_nonlinear(problem, start="convex"), solve_nonlinear(problem, start="hover")
        assert convex.feasible and hover.feasible
        assert convex.cost == pytest.approx(hover.cost, rel=1e-4, abs=1e-6)


def test_an_unknown_start_is_refused():
    with pytest.raises(ProblemError, match="start"):
        solve_nonlinear(step_problem(), start="random")


def test_the_start_option_decides_where_ipopt_starts(monkeypatch):
    import footholds.feasibility.nonlinear as nonlinear

    seen = []
    original = nonlinear._initial_guess
    monkeypatch.setattr(nonlinear, "_initial_guess", lambda *a: seen.append(a[-1]) or original(*a))
    for start in ("convex", "hover"):
        solve_nonlinear(step_problem(), start=start)
    assert seen == ["convex", "hover"]


def test_warm_starting_from_the_convex_solution_reduces_iterations_on_trot_cycles(monkeypatch):
    # With the same IPOPT settings (the convex start's barrier, from 1e-4) the hover guess
    # takes far more iterations on a trot (it runs out of them on some); with its own barrier
    # (from 1e-2) it converges too, but the convex start's optimum is never worse (a trot is
    # nonconvex enough for several). On a crawl both starts reach the same optima.
    from footholds.feasibility import nonlinear_nlp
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
        patch.setitem(nonlinear_nlp.COLD_MU_INIT, "hover", nonlinear_nlp.COLD_MU_INIT["convex"])
        nonlinear_nlp.clear_structures()  # the hover solvers are built again with that barrier
        same_settings = [solve_nonlinear(p, start="hover") for p in trots]
    nonlinear_nlp.clear_structures()
    assert sum(r.iterations for r in convex) < sum(r.iterations for r in same_settings)
    for p in [plan_problem(hyq(), crawl(), scenario("stairs"), start_base_xy=(0.31 + 0.01 * i, 0.0)) for i in range(2)]:
        assert solve_nonlinear(p, start="convex").cost == pytest.approx(solve_nonlinear(p, start="hover").cost, rel=1e-5)


@pytest.mark.parametrize("angular,f_max", [("tracked", 1500.0), ("bounded", 1500.0), ("zero", 1500.0), ("tracked", None)])
def test_ipopts_functions_are_casadis_derivatives_of_the_whole_nlp(angular, f_max):
    # The gradient, the constraint Jacobian and the Lagrangian's Hessian come from the lifted
    # angular terms by the chain rule (footholds.feasibility.lifted): they must be CasADi's own
    # derivatives of the NLP's objective and constraints, at any point and multipliers.
    from footholds.feasibility import nonlinear_nlp

    problem = two_step_horizon(angular=angular, angular_bound_nm=5.0 if angular == "bounded" else None,
                               max_normal_force_n=f_max)
    structure = nonlinear_nlp._structure(problem, NonlinearOptions())
    whole = structure.whole_nlp()
    x, p, f, g = (whole[k] for k in ("x", "p", "f", "g"))
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.shape[0])
    casadi = {
        "oracle": ca.Function("f_g", [x, p], [f, g]),
        "grad_f": ca.Function("gradient", [x, p], [f, ca.gradient(f, x)]),
        "jac_g": ca.Function("jacobian", [x, p], [g, ca.jacobian(g, x)]),
        "hess_lag": ca.Function("full", [x, p, lam_f, lam_g], [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])]),
    }
    ours = dict(structure.ipopt, oracle=structure.oracle)
    rng = np.random.default_rng(0)
    for _ in range(3):
        args = [rng.normal(size=x.shape[0]), rng.normal(size=p.shape[0]), rng.normal(), rng.normal(size=g.shape[0])]
        for name, expected_fn in casadi.items():
            n_in = expected_fn.n_in()
            for expected, got in zip(expected_fn.call(args[:n_in]), ours[name].call(args[:n_in])):
                expected, got = expected.full(), got.full()
                assert np.abs(expected).max() > 1.0, name  # curved, not trivially zero
                np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max(), err_msg=name)


def test_one_samples_hessian_in_two_stages_is_casadis_hessian():
    terms, vjp, jacobian, hessian = symbolic.orientation_functions()
    v, inertia = ca.SX.sym("v", 9), ca.SX.sym("inertia", 3, 3)
    lam_f, u_w, u_b = ca.SX.sym("lam_f"), ca.SX.sym("u_w", 3), ca.SX.sym("u_b", 3)
    y = terms(v, inertia)
    psi = lam_f * ca.sumsqr(y[0:3]) + ca.dot(u_w, y[3:6]) + ca.dot(u_b, y[0:3])
    direct = ca.Function("direct", [v, inertia, lam_f, u_w, u_b], [ca.hessian(psi, v)[0]])
    for _ in range(5):
        args = [RNG.normal(size=9), HYQ_INERTIA, RNG.normal(), RNG.normal(size=3), RNG.normal(size=3)]
        np.testing.assert_allclose(hessian(*args).full(), direct(*args).full(), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(vjp(args[0], HYQ_INERTIA, weights := RNG.normal(size=6)).full().ravel(),
                                   jacobian(args[0], HYQ_INERTIA).full().T @ weights, rtol=1e-12, atol=1e-12)


def test_a_relaxation_that_runs_out_of_iterations_hands_over_to_the_nlp_with_the_force_limit(monkeypatch):
    # The NLP without the normal-force limit is a shortcut: when it has not converged within
    # RELAXED_MAX_ITERATIONS, the NLP with the limit decides, to the same optimum.
    import footholds.feasibility.nonlinear as nonlinear
    from footholds.feasibility import nonlinear_nlp

    problem = step_problem()
    reference = solve_nonlinear(problem)
    runs = []
    original = nonlinear._run_structure
    monkeypatch.setattr(nonlinear, "_run_structure",
                        lambda p, *a: runs.append((p.max_normal_force_n, original(p, *a))) or runs[-1][1])
    monkeypatch.setattr(nonlinear, "RELAXED_MAX_ITERATIONS", 2)
    nonlinear_nlp.clear_structures()
    capped = solve_nonlinear(problem)
    nonlinear_nlp.clear_structures()
    (relaxed_limit, relaxed), (full_limit, full) = runs
    assert relaxed_limit is None and relaxed.status == "max_iterations" and relaxed.iterations == 2
    assert full_limit == problem.max_normal_force_n and full.status == "optimal"
    assert capped.feasible and capped.iterations == 2 + full.iterations
    assert capped.cost == pytest.approx(reference.cost, rel=1e-6)
    assert capped.verify().ok
