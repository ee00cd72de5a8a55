"""The fast candidate path: QPs built once, only the foothold's numbers rewritten per cell.

Its verdicts and costs must be those of the straightforward path (a new problem per cell,
``solve_convex``) on every problem shape: modes, constraint modes, force bounds, horizons.
"""

import numpy as np
import pytest
from conftest import two_step_horizon

from footholds import ProblemError
from footholds.examples import crawl_transition
from footholds.feasibility.candidates import CandidateEvaluator
from footholds.feasibility.convex import solve_convex
from footholds.feasibility.problem import Phase
from footholds.selection.patch import DynamicMaps, confirm_selection, with_foothold

# Landing offsets [m]: near ones (feasible) and far ones (infeasible in some modes).
OFFSETS = [(0.0, 0.0), (0.04, -0.06), (-0.1, 0.1), (0.0, 0.35), (-0.4, 0.3), (0.0, 0.6), (-0.6, 0.0), (0.8, 0.6)]


def _agree(problem, leg, nominal, offsets=OFFSETS):
    evaluator = CandidateEvaluator(problem, leg, nominal)
    verdicts = []
    for offset in offsets:
        cell = nominal + [offset[0], offset[1], 0.0]
        fast = evaluator.evaluate(cell)
        slow = solve_convex(with_foothold(problem, leg, nominal, cell))
        assert fast.feasible == slow.feasible, (problem.angular, problem.constraints, offset)
        if slow.feasible:
            assert fast.cost == pytest.approx(slow.cost, rel=1e-6, abs=1e-6)
            assert fast.failed_subhorizon is None
        else:
            assert np.isnan(fast.cost)
            assert fast.failed_subhorizon == (slow.failed_subhorizon or 0)
        verdicts.append(fast.feasible)
    return verdicts


@pytest.mark.parametrize(
    "fields",
    [dict(), dict(angular="zero"), dict(angular="bounded", angular_bound_nm=20.0), dict(constraints="continuous"),
     dict(angular="zero", max_normal_force_n=None), dict(angular="zero", max_normal_force_n=700.0)],
    ids=["tracked", "zero", "bounded", "continuous", "unbounded-force", "tight-force"],
)
def test_a_landing_candidate_gets_the_straightforward_verdict_and_cost(fields):
    problem = crawl_transition(**fields)
    verdicts = _agree(problem, "RF", problem.phases[-1].contacts["RF"])
    assert any(verdicts)
    if fields.get("angular") == "zero":
        assert not all(verdicts)  # the far landings fail: the check is not vacuous


def test_a_foothold_stood_on_over_several_subhorizons_gets_the_straightforward_verdict():
    for angular in ("zero", "tracked"):
        problem = two_step_horizon(angular=angular)
        _agree(problem, "RF", problem.phases[2].contacts["RF"], OFFSETS[:5])


@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_without_the_forces_of_the_untouched_phases_the_verdicts_and_costs_stay(constraints):
    # C-CROC's problem (L_dot = 0, no force bound): the phases before the touch-down become rows
    # on x (their contact wrench cones), and the touched phase keeps its forces.
    problem = crawl_transition(angular="zero", max_normal_force_n=None, constraints=constraints)
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    reduced = evaluator._subhorizons[0].reduced
    assert reduced is not None
    assert reduced.qp.n_variables < evaluator._subhorizons[0].qp.n_variables / 2
    verdicts = _agree(problem, "RF", nominal)
    assert any(verdicts) and not all(verdicts)
    horizon = two_step_horizon(angular="zero", max_normal_force_n=None)
    _agree(horizon, "RF", horizon.phases[2].contacts["RF"], OFFSETS[:5])


def test_a_reduced_optimum_that_breaks_a_dropped_row_goes_to_the_full_qp(monkeypatch):
    from footholds.feasibility import candidates

    problem = crawl_transition(angular="zero", max_normal_force_n=None)
    nominal = problem.phases[-1].contacts["RF"]
    calls = []
    full_solve = candidates.piqp_status

    def counted(code):
        calls.append(code)
        return full_solve(code)

    monkeypatch.setattr(candidates._FixedPhasesEliminated, "TOLERANCE", -1.0)  # every check fails
    monkeypatch.setattr(candidates, "piqp_status", counted)
    verdicts = _agree(problem, "RF", nominal, OFFSETS[:3])
    assert all(verdicts)
    assert len(calls) == 2 * 3  # each feasible candidate: the reduced QP, then the full one


def test_the_forces_are_eliminated_only_for_enough_candidates_to_repay_it():
    from footholds.feasibility.candidates import ELIMINATION_MIN_CANDIDATES

    problem = crawl_transition(angular="zero", max_normal_force_n=None)
    nominal = problem.phases[-1].contacts["RF"]
    few = CandidateEvaluator(problem, "RF", nominal, expected_candidates=ELIMINATION_MIN_CANDIDATES - 1)
    many = CandidateEvaluator(problem, "RF", nominal, expected_candidates=ELIMINATION_MIN_CANDIDATES)
    assert few._subhorizons[0].reduced is None and many._subhorizons[0].reduced is not None
    cell = nominal + [0.04, -0.06, 0.0]
    assert few.evaluate(cell).cost == pytest.approx(many.evaluate(cell).cost, rel=1e-6)


def test_the_forces_stay_where_eliminating_them_does_not_pay():
    # L_dot tracked or bounded: every node keeps its L_dot, its rows on x and L_dot do not
    # collapse; a force bound: polytopes of up to hundreds of facets (0.3 s of Qhull on stairs).
    for fields in (dict(), dict(max_normal_force_n=None), dict(angular="bounded", angular_bound_nm=20.0), dict(angular="zero")):
        problem = crawl_transition(**fields)
        assert CandidateEvaluator(problem, "RF", problem.phases[-1].contacts["RF"])._subhorizons[0].reduced is None


def test_a_new_terrain_normal_is_that_of_the_candidate_problem():
    problem = crawl_transition(angular="zero")
    nominal = problem.phases[-1].contacts["RF"]
    normal = np.array([0.0, np.sin(0.5), np.cos(0.5)])  # a 29 degree slope across the step
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    for offset in OFFSETS[:4]:
        cell = nominal + [offset[0], offset[1], 0.0]
        moved = with_foothold(problem, "RF", nominal, cell)
        phases = [Phase(p.duration_s, p.contacts, {**p.normals, "RF": normal} if "RF" in p.contacts and np.allclose(p.contacts["RF"], cell) else p.normals)
                  for p in moved.phases]
        slow = solve_convex(moved.replace(phases=tuple(phases)))
        fast = evaluator.evaluate(cell, normal)
        assert fast.feasible == slow.feasible
        if slow.feasible:
            assert fast.cost == pytest.approx(slow.cost, rel=1e-6)


def test_a_nominal_foothold_the_leg_never_stands_on_is_refused():
    with pytest.raises(ProblemError, match="nominal"):
        CandidateEvaluator(crawl_transition(), "RF", [5.0, 5.0, 0.0])


def test_the_selection_is_re_solved_and_a_cell_that_fails_the_recheck_is_dropped():
    problem = crawl_transition(angular="zero")
    nominal = problem.phases[-1].contacts["RF"]
    cells = np.array([[nominal, nominal + [-0.6, 0.0, 0.0]]])  # the second is infeasible
    # Maps that (wrongly) call the infeasible cell feasible and cheapest, with the "cost" rule.
    maps = DynamicMaps(np.ones((1, 2), bool), np.ones((1, 2), bool), np.array([[5.0, 1.0]]), range(1), "convex", 0.0)
    index, checked, report = confirm_selection(problem, "RF", nominal, cells, np.ones((1, 2), bool), maps, "cost")
    assert index == (0, 0) and report.ok
    assert not checked.feasible[0, 1] and np.isnan(checked.cost[0, 1])
