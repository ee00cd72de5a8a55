"""The fast candidate path: QPs built once, only the foothold's numbers rewritten per cell.

Its verdicts and costs must be those of the straightforward path (a new problem per cell,
``solve_convex``) on every problem shape: modes, constraint modes, force bounds, horizons."""

import numpy as np
import pytest

from footholds import Phase, ProblemError, evaluate_foothold_patch
from footholds.examples import crawl_transition
from footholds.feasibility import solve_convex
from footholds.feasibility.candidates import CandidateEvaluator
from footholds.selection import with_foothold
from helpers import OFFSETS, agree, binding_force_limit_problem, two_step_horizon, wrench_space_form


@pytest.mark.parametrize(
    "fields",
    [
        dict(),
        dict(angular="zero"),
        dict(angular="bounded", angular_bound_nm=20.0),
        dict(constraints="continuous"),
        dict(angular="zero", max_normal_force_n=None),
        dict(angular="zero", max_normal_force_n=700.0),
    ],
    ids=["tracked", "zero", "bounded", "continuous", "unbounded-force", "tight-force"],
)
def test_a_landing_candidate_gets_the_straightforward_verdict_and_cost(fields):
    problem = crawl_transition(**fields)
    verdicts = agree(problem, "RF", problem.phases[-1].contacts["RF"])
    assert any(verdicts)
    if fields.get("angular") == "zero":
        assert not all(verdicts)  # the far landings fail: the check is not vacuous


def test_a_foothold_stood_on_over_several_subhorizons_gets_the_straightforward_verdict():
    for angular in ("zero", "tracked"):
        problem = two_step_horizon(angular=angular)
        agree(problem, "RF", problem.phases[2].contacts["RF"], OFFSETS[:5])


def test_the_answers_do_not_depend_on_the_cells_solved_before():
    problem = crawl_transition(angular="bounded", angular_bound_nm=20.0)
    nominal = problem.phases[-1].contacts["RF"]
    cells = [nominal + [x, y, 0.0] for x, y in OFFSETS[:6]]
    forwards = [CandidateEvaluator(problem, "RF", nominal).evaluate(c) for c in cells]  # each from a fresh evaluator
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    backwards = [evaluator.evaluate(c) for c in cells[::-1]][::-1]
    assert [v.feasible for v in forwards] == [v.feasible for v in backwards]
    # To round-off: DAQP's proximal steps (for the candidate's cost-free forces) start from its last point.
    np.testing.assert_allclose([v.cost for v in forwards], [v.cost for v in backwards], rtol=1e-11, equal_nan=True)


def test_the_forces_are_eliminated_only_for_enough_candidates_to_repay_it():
    from footholds.feasibility.candidates.evaluator import ELIMINATION_MIN_CANDIDATES

    problem = crawl_transition()
    nominal = problem.phases[-1].contacts["RF"]
    few = CandidateEvaluator(problem, "RF", nominal, expected_candidates=ELIMINATION_MIN_CANDIDATES - 1)
    many = CandidateEvaluator(problem, "RF", nominal, expected_candidates=ELIMINATION_MIN_CANDIDATES)
    assert wrench_space_form(few) is None and wrench_space_form(many) is not None
    cell = nominal + [0.04, -0.06, 0.0]
    assert few.evaluate(cell).cost == pytest.approx(many.evaluate(cell).cost, rel=1e-6)


def test_a_new_terrain_normal_is_that_of_the_candidate_problem():
    problem = crawl_transition(angular="zero")
    nominal = problem.phases[-1].contacts["RF"]
    normal = np.array([0.0, np.sin(0.5), np.cos(0.5)])  # a 29 degree slope across the step
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    for offset in OFFSETS[:4]:
        cell = nominal + [offset[0], offset[1], 0.0]
        moved = with_foothold(problem, "RF", nominal, cell)
        phases = [
            Phase(
                p.duration_s,
                p.contacts,
                {**p.normals, "RF": normal}
                if "RF" in p.contacts and np.allclose(p.contacts["RF"], cell)
                else p.normals,
            )
            for p in moved.phases
        ]
        slow = solve_convex(moved.replace(phases=tuple(phases)))
        fast = evaluator.evaluate(cell, normal)
        assert fast.feasible == slow.feasible
        if slow.feasible:
            assert fast.cost == pytest.approx(slow.cost, rel=1e-6)


def test_a_nominal_foothold_the_leg_never_stands_on_is_refused():
    with pytest.raises(ProblemError, match="nominal"):
        CandidateEvaluator(crawl_transition(), "RF", [5.0, 5.0, 0.0])


def test_a_trots_candidates_are_solved_by_piqp_in_few_iterations_with_the_straightforward_costs():
    # A trot's two-foot phases leave the forces far from unique; with PIQP's default lower limit
    # on its regularization most of these QPs ran out of iterations (candidates.REGULARIZATION).
    from footholds.gait import trot
    from footholds.robot import hyq
    from footholds.terrain import scenario

    patch = evaluate_foothold_patch(hyq(), trot(), scenario("flat"), "RF", cells=3)
    span = patch.dynamics.subhorizons
    local = patch.setup.problem.subhorizon_slice(span.start, span.stop)
    evaluator = CandidateEvaluator(local, "RF", patch.nominal_w, expected_candidates=1)  # every QP in full
    for cell in patch.cells_w.reshape(-1, 3)[::2]:
        fast = evaluator.evaluate(cell)
        assert fast.status == "optimal" and set(fast.settled_by) <= {"qp"}
        assert fast.iterations < 40 * len(span)  # (PIQP's max_iter is 250 a QP)
        slow = solve_convex(with_foothold(local, "RF", patch.nominal_w, cell))
        assert fast.cost == pytest.approx(slow.cost, rel=1e-6)
    assert patch.dynamics.feasible[patch.geometry.safe].all()


def test_the_fast_candidate_path_hands_unsettled_qps_to_clarabel_with_the_same_verdicts():
    problem = crawl_transition(angular="zero")
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    for sub in evaluator.subhorizons:
        sub.full.solver.settings.max_iter = 2  # PIQP cannot settle anything in two iterations
    for offset in ([0.0, 0.0, 0.0], [-0.6, 0.0, 0.0]):
        cell = nominal + np.array(offset)
        fast, slow = evaluator.evaluate(cell), solve_convex(with_foothold(problem, "RF", nominal, cell))
        assert fast.feasible == slow.feasible
        assert fast.status in ("optimal", "infeasible")


def test_the_fast_candidate_path_meets_a_binding_force_limit_as_the_straightforward_path():
    limited, _ = binding_force_limit_problem()
    nominal = limited.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(limited, "RF", nominal)
    for offset in ([0.0, 0.0, 0.0], [0.03, -0.02, 0.0], [-0.05, 0.04, 0.0]):
        cell = nominal + np.array(offset)
        fast, slow = evaluator.evaluate(cell), solve_convex(limited.with_foothold("RF", nominal, cell))
        assert fast.feasible == slow.feasible
        assert fast.cost == pytest.approx(slow.cost, rel=1e-6, nan_ok=True)


@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_the_no_candidate_certificate_holds_only_where_every_candidate_is_infeasible(constraints):
    from footholds.gait import trot
    from footholds.planning import plan_setup
    from footholds.robot import hyq
    from footholds.selection.dynamic import affected_subhorizons
    from footholds.terrain import scenario

    setup = plan_setup(hyq(), trot(), scenario("flat"), velocity_w=(0.2, 0.0), constraints=constraints)
    nominal = next(e.foothold_w for e in setup.footholds_of("LF") if e.touch_down_time_s > 0.0)
    cells = [nominal + [dx, dy, 0.0] for dx in (-0.1, 0.0, 0.1) for dy in (-0.1, 0.0, 0.1)]
    for angular, bound, certified in (("zero", None, True), ("bounded", 73.0, False)):
        problem = setup.problem.replace(angular=angular, angular_bound_nm=bound)
        first, last = affected_subhorizons(problem, "LF", nominal)
        local = problem.subhorizon_slice(first, last + 1)
        evaluator = CandidateEvaluator(local, "LF", nominal)
        assert evaluator.none_feasible == certified
        verdicts = [solve_convex(with_foothold(problem, "LF", nominal, cell)).feasible for cell in cells]
        if certified:  # a trot cannot balance without L_dot, wherever the foot lands
            assert not any(verdicts)
        else:
            assert verdicts[4]  # the nominal
