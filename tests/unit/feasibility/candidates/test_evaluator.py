"""The fast candidate path: QPs built once, only the foothold's numbers rewritten per cell.

Its verdicts and costs must be those of the straightforward path (a new problem per cell,
``solve_convex``) on every problem shape: modes, constraint modes, force bounds, horizons.
"""

from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest
from conftest import two_step_horizon
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from footholds import ProblemError
from footholds.examples import crawl_transition
from footholds.feasibility.candidates.evaluator import CandidateEvaluator
from footholds.feasibility.convex.solve import solve_convex
from footholds.feasibility.problem import Phase
from footholds.selection.dynamic import DynamicMaps, confirm_selection, with_foothold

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


WRENCH_SPACE_MODES = [dict(), dict(angular="bounded", angular_bound_nm=20.0), dict(angular="zero", max_normal_force_n=None),
                      dict(angular="zero", max_normal_force_n=None, constraints="continuous")]
WRENCH_SPACE_IDS = ["tracked", "bounded", "ccroc-sampled", "ccroc-continuous"]


def _wrench_space(evaluator, index=0):
    return evaluator._subhorizons[index].reduced


@pytest.mark.parametrize("fields", WRENCH_SPACE_MODES, ids=WRENCH_SPACE_IDS)
def test_in_wrench_space_only_the_candidates_forces_stay_and_the_answers_do_not_change(fields):
    problem = crawl_transition(**fields)
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    solver = _wrench_space(evaluator)
    assert solver is not None
    full = evaluator._subhorizons[0].qp
    touched_nodes = evaluator._subhorizons[0].n_nodes
    assert len(solver.qp.q) == solver.qp.n_z + 3 * touched_nodes < full.n_variables / 2
    assert solver.relaxed == "optimal"
    verdicts = _agree(problem, "RF", nominal)
    assert any(verdicts)
    if fields.get("angular") == "zero":
        assert not all(verdicts)


def test_a_cell_whose_foot_cannot_carry_the_relaxed_optimum_is_solved_in_wrench_space():
    problem = crawl_transition()
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    solver = _wrench_space(evaluator)
    near, far = nominal + [0.02, 0.0, 0.0], nominal + [0.0, 0.35, 0.0]
    relaxed = solver.relaxed_cost
    carried, moved = evaluator.evaluate(near), evaluator.evaluate(far)
    assert carried.settled_by == ("relaxation",) and carried.cost == relaxed  # the relaxation's optimum, exactly
    assert moved.settled_by == ("wrench_space",)
    assert moved.cost > relaxed * (1 + 1e-6)  # not carried: the wrench-space QP's optimum is worse
    assert moved.cost == pytest.approx(solve_convex(with_foothold(problem, "RF", nominal, far)).cost, rel=1e-6)
    solver.check = None  # every cell to the wrench-space QP: the same answers
    _agree(problem, "RF", nominal, OFFSETS[:4])
    assert evaluator.evaluate(near).settled_by == ("wrench_space",)
    assert "full" not in evaluator._subhorizons[0].__dict__  # the QP with forces was never set up


def test_a_cell_the_wrench_space_qp_does_not_settle_goes_to_the_qp_with_forces(monkeypatch):
    from footholds.feasibility import candidates

    problem = crawl_transition()
    nominal = problem.phases[-1].contacts["RF"]
    calls = []
    full_solve = candidates.piqp_status

    def counted(code):
        calls.append(code)
        return full_solve(code)

    monkeypatch.setattr(candidates, "piqp_status", counted)
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    solver = _wrench_space(evaluator)
    solver.check = None
    solver.model.settings = {"iter_limit": 1}  # DAQP stops at its first iteration: unsettled
    for offset in OFFSETS[:3]:
        cell = nominal + [offset[0], offset[1], 0.0]
        fast, slow = evaluator.evaluate(cell), solve_convex(with_foothold(problem, "RF", nominal, cell))
        assert fast.feasible == slow.feasible and fast.cost == pytest.approx(slow.cost, rel=1e-6)
        assert fast.settled_by == ("qp",)
    assert len(calls) == 3  # each cell: the QP with its forces


def test_a_relaxation_that_is_infeasible_already_makes_every_cell_infeasible():
    problem = crawl_transition(angular="zero", friction=0.05)  # the sway before the touch-down slips
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    assert _wrench_space(evaluator).relaxed == "infeasible"
    assert not any(_agree(problem, "RF", nominal, OFFSETS[:3]))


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
    assert _wrench_space(few) is None and _wrench_space(many) is not None
    cell = nominal + [0.04, -0.06, 0.0]
    assert few.evaluate(cell).cost == pytest.approx(many.evaluate(cell).cost, rel=1e-6)


def test_the_forces_stay_where_the_wrench_space_form_does_not_apply(monkeypatch):
    from footholds.feasibility import wrench_space

    # Continuous constraints with L_dot: the cost is not diagonal in L_dot's control points.
    problem = crawl_transition(constraints="continuous")
    assert _wrench_space(CandidateEvaluator(problem, "RF", problem.phases[-1].contacts["RF"])) is None
    # Two feet besides the candidate (the second sub-horizon's swing phase): no full-dimensional polytope.
    horizon = two_step_horizon()
    evaluator = CandidateEvaluator(horizon, "RF", horizon.phases[2].contacts["RF"])
    assert _wrench_space(evaluator, 0) is not None and _wrench_space(evaluator, 1) is None
    # Too many facets for a dense matrix.
    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    problem = crawl_transition()
    assert _wrench_space(CandidateEvaluator(problem, "RF", problem.phases[-1].contacts["RF"])) is None
    _agree(problem, "RF", problem.phases[-1].contacts["RF"], OFFSETS[:3])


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


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([0, 1, 2]), st.floats(-0.45, 0.45), st.floats(-0.45, 0.6), st.floats(0.0, 0.35), st.floats(-np.pi, np.pi))
def test_any_cell_and_slope_gets_the_straightforward_answer_in_wrench_space(mode, dx, dy, tilt, heading):
    # Random landings and terrain normals (tilted up to 20 degrees), in the three angular modes.
    problem, evaluator = _wrench_case(mode)
    nominal = problem.phases[-1].contacts["RF"]
    cell = nominal + [dx, dy, 0.0]
    normal = np.array([np.sin(tilt) * np.cos(heading), np.sin(tilt) * np.sin(heading), np.cos(tilt)])
    moved = with_foothold(problem, "RF", nominal, cell)
    phases = [Phase(p.duration_s, p.contacts, {**p.normals, "RF": normal} if "RF" in p.contacts and np.allclose(p.contacts["RF"], cell) else p.normals)
              for p in moved.phases]
    slow = solve_convex(moved.replace(phases=tuple(phases)))
    fast = evaluator.evaluate(cell, normal)
    assert fast.settled_by[0] in ("relaxation", "wrench_space")
    assert fast.feasible == slow.feasible
    if slow.feasible:
        assert fast.cost == pytest.approx(slow.cost, rel=1e-6, abs=1e-6)


@lru_cache(maxsize=None)
def _wrench_case(mode: int):
    """(problem, evaluator) of the landing patch in one of three angular modes, built once."""
    problem = [crawl_transition(), crawl_transition(angular="zero"), crawl_transition(angular="bounded", angular_bound_nm=20.0)][mode]
    return problem, CandidateEvaluator(problem, "RF", problem.phases[-1].contacts["RF"])


# The screen (feasibility/carried.py): a sub-horizon without a wrench-space form is settled for
# many cells at once when the nominal optimum is its relaxation's and the cell's feet carry it.

SCREEN_CELLS = [(dx, dy) for dx in np.linspace(-0.3, 0.3, 5) for dy in np.linspace(-0.3, 0.45, 6)] + [(0.0, 0.8), (-0.7, 0.0)]


def _screened(problem, nominal, offsets=SCREEN_CELLS, normals=None):
    """Screen the cells, then check every cell against its own problem; returns the evaluator
    and how many sub-horizon answers the screen settled."""
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    cells = np.array([nominal + [dx, dy, 0.0] for dx, dy in offsets])
    evaluator.screen(cells, normals)
    settled = 0
    for index, cell in enumerate(cells):
        normal = None if normals is None else normals[index]
        settled += len(evaluator._subhorizons) - evaluator.pending(cell, normal)
        fast = evaluator.evaluate(cell, normal)
        slow = solve_convex(with_foothold(problem, "RF", nominal, cell, normal))
        assert fast.feasible == slow.feasible, (index, cell)
        if slow.feasible:
            assert fast.cost == pytest.approx(slow.cost, rel=1e-6, abs=1e-6)
    return evaluator, settled


@pytest.mark.parametrize(
    "fields", [dict(), dict(angular="zero"), dict(angular="bounded", angular_bound_nm=20.0), dict(constraints="continuous")],
    ids=["tracked", "zero", "bounded", "continuous"],
)
def test_the_screen_settles_cells_with_the_answers_of_their_own_problems(fields, monkeypatch):
    from footholds.feasibility import wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)  # no wrench-space form: the screen applies
    problem = crawl_transition(**fields)
    evaluator, settled = _screened(problem, problem.phases[-1].contacts["RF"])
    assert _wrench_space(evaluator) is None
    assert 0 < settled < len(SCREEN_CELLS)  # most near cells settled, the far ones left to the QP


def test_the_screen_covers_every_sub_horizon_of_a_horizon_and_sloped_cells():
    horizon = two_step_horizon()  # sub-horizon 1 has two feet besides RF: no wrench-space form
    tilt = np.radians(25.0)
    normals = np.array([[0.0, np.sin(tilt), np.cos(tilt)] if i % 3 == 0 else [0.0, 0.0, 1.0] for i in range(len(SCREEN_CELLS))])
    evaluator, settled = _screened(horizon, horizon.phases[2].contacts["RF"], normals=normals)
    assert _wrench_space(evaluator, 1) is None and len(evaluator._subhorizons[1]._settled) > 0


def _moved_horizon(offset):
    """two_step_horizon with RF's foothold moved by ``offset`` [m]: (horizon, nominal)."""
    horizon = two_step_horizon()
    original = horizon.phases[2].contacts["RF"]
    nominal = original + np.asarray(offset, dtype=float)
    return with_foothold(horizon, "RF", original, nominal), nominal


def test_a_nominal_optimum_that_is_not_the_relaxations_screens_nothing_until_a_candidate_anchors_it(monkeypatch):
    from footholds.feasibility import wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    # RF 45 cm out: the three-foot phase binds at the nominal foothold (cost ~1080 against ~3.9).
    horizon, nominal = _moved_horizon([0.0, 0.45, 0.0])
    offsets = [(dx, dy - 0.45) for dx, dy in SCREEN_CELLS[:18]]  # around the original foothold
    screened = CandidateEvaluator(horizon, "RF", nominal)
    screened.screen(np.array([nominal + [dx, dy, 0.0] for dx, dy in offsets]))
    assert screened._subhorizons[1]._relaxation[1] is None and not screened._subhorizons[1]._settled
    # Solving the cells in turn, the first whose QP has the relaxation's cost settles others.
    evaluator, settled = _screened(horizon, nominal, offsets)
    assert evaluator._subhorizons[1]._anchored and settled > 0


def test_the_partial_relaxation_settles_cells_with_the_answers_of_their_own_problems(monkeypatch):
    from footholds.feasibility import wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    for offset in ([0.0, 0.0, 0.0], [0.0, 0.45, 0.0]):  # a tight nominal, and one that binds
        horizon, nominal = _moved_horizon(offset)
        evaluator = CandidateEvaluator(horizon, "RF", nominal)
        cells = np.array([nominal + [dx, dy, 0.0] for dx, dy in SCREEN_CELLS])
        evaluator.screen(cells)
        evaluator.settle(cells)
        steps = []
        for index, cell in enumerate(cells):
            fast = evaluator.evaluate(cell)
            steps += fast.settled_by
            slow = solve_convex(with_foothold(horizon, "RF", nominal, cell))
            assert fast.feasible == slow.feasible, (offset, index)
            if slow.feasible:
                assert fast.cost == pytest.approx(slow.cost, rel=1e-6, abs=1e-6)
        assert evaluator._subhorizons[1].partial is not None
        if offset[1]:  # where the nominal binds, the screen leaves most cells to the partial relaxation
            assert steps.count("partial") >= 8


def test_cells_the_certificate_does_not_prove_go_to_the_qp(monkeypatch):
    from footholds.feasibility import candidates, wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    monkeypatch.setattr(candidates, "carried_in_all", lambda phases, offsets, *rest: np.zeros(len(offsets), dtype=bool))
    horizon, nominal = _moved_horizon([0.0, 0.45, 0.0])
    evaluator = CandidateEvaluator(horizon, "RF", nominal)
    cells = np.array([nominal + [dx, dy, 0.0] for dx, dy in SCREEN_CELLS[:12]])
    evaluator.settle(cells)
    assert all(answer[0] == "infeasible" for answer in evaluator._subhorizons[1]._settled.values())
    for cell in cells:
        fast, slow = evaluator.evaluate(cell), solve_convex(with_foothold(horizon, "RF", nominal, cell))
        assert fast.feasible == slow.feasible
        assert "partial" not in fast.settled_by or not fast.feasible


def test_the_partial_relaxation_is_a_relaxation_that_keeps_the_three_foot_phase():
    from footholds.feasibility.convex.build import build_convex
    from footholds.feasibility.candidates.partial import partial_relaxation
    from footholds.feasibility.qp.backends import solve_qp

    horizon, nominal = _moved_horizon([0.0, 0.45, 0.0])
    for dy in (0.0, -0.2, -0.45):
        problem = with_foothold(horizon, "RF", nominal, nominal + [0.0, dy, 0.0]).subproblems()[1]
        build = build_convex(problem)
        assert [len(block.legs) for block in build.blocks] == [4, 3, 4]
        partial = partial_relaxation(build.qp, build.blocks, [0, 2])
        assert partial.qp.n_variables == build.qp.n_variables - 3 * 4 * (build.blocks[0].n_nodes + build.blocks[2].n_nodes)
        full, relaxed = solve_qp(build.qp), solve_qp(partial.qp)
        assert relaxed.found
        if full.found:  # a relaxation's optimum is no higher
            assert partial.qp.objective(relaxed.z) <= build.qp.objective(full.z) + 1e-7 * build.qp.objective(full.z)
    assert partial_relaxation(build.qp, build.blocks, []) is None
    costly = replace(build.qp, q=build.qp.q + np.isin(np.arange(build.qp.n_variables), np.arange(build.blocks[0].forces.start, build.blocks[0].forces.stop)))
    assert partial_relaxation(costly, build.blocks, [0]) is None  # forces with a cost cannot leave


def test_carried_with_wrenches_to_carry():
    from footholds.feasibility.candidates.carried import carried

    horizon = two_step_horizon()
    sub = CandidateEvaluator(horizon, "RF", horizon.phases[2].contacts["RF"])._subhorizons[1]
    _, phases = sub._relaxation
    phase = [phase for phase in phases if phase.forces.shape[1] == 3][0]
    offsets = np.array([[0.0, 0.0, 0.0], [0.05, 0.05, 0.0]])
    rows = np.repeat(sub._rows_on(None)[0][None], 2, axis=0)
    own = phase.forces.reshape(len(phase.forces), -1) @ phase.contact_matrix.T
    np.testing.assert_array_equal(carried(phase, offsets, rows, np.repeat(own[None], 2, axis=0)), carried(phase, offsets, rows))
    pulled = np.repeat(own[None], 2, axis=0)
    pulled[:, :, 2] = -own[:, 2]  # the feet pulling the body down: no forces in the cones do it
    assert not carried(phase, offsets, rows, pulled).any()


def test_the_projection_settles_the_cells_the_minimum_norm_correction_misses(monkeypatch):
    from footholds.feasibility import carried, wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    problem = two_step_horizon()
    nominal = problem.phases[2].contacts["RF"]
    cells = np.array([nominal + [dx, dy, 0.0] for dx, dy in SCREEN_CELLS])

    def settled_with(feasible):
        monkeypatch.setattr(carried._Projection, "feasible", feasible)
        evaluator = CandidateEvaluator(problem, "RF", nominal)
        evaluator.screen(cells)
        return sum(len(sub._settled) for sub in evaluator._subhorizons)

    calls = []
    real = carried._Projection.feasible
    with_projection = settled_with(lambda *args: calls.append(1) or real(*args))
    assert calls and with_projection > settled_with(lambda *args: False)
    _screened(problem, nominal)  # and what it settles is what the QPs answer


def test_carried_holds_at_the_nominal_foothold_and_not_where_the_foot_cannot_bear_its_share():
    from footholds.feasibility.candidates.carried import carried

    horizon = two_step_horizon()  # sub-horizon 1: RF with two other feet, so it bears weight
    sub = CandidateEvaluator(horizon, "RF", horizon.phases[2].contacts["RF"])._subhorizons[1]
    _, phases = sub._relaxation
    rows = np.repeat(sub._rows_on(None)[0][None], 3, axis=0)
    offsets = np.array([[0.0, 0.0, 0.0], [0.0, 1.5, 0.0], [-2.0, -2.0, 0.0]])
    three_feet = [phase for phase in phases if phase.forces.shape[1] == 3]
    assert three_feet
    for phase in three_feet:
        np.testing.assert_array_equal(carried(phase, offsets, rows), [True, False, False])


def test_a_screened_landing_patch_never_sets_up_its_wrench_space_form():
    problem = crawl_transition()
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    cells = np.array([nominal + [dx, dy, 0.0] for dx in np.linspace(-0.14, 0.14, 5) for dy in np.linspace(-0.14, 0.14, 5)])
    evaluator.screen(cells)
    assert all(evaluator.pending(cell) == 0 for cell in cells)
    for cell in cells[::6]:
        verdict = evaluator.evaluate(cell)
        assert verdict.settled_by == ("relaxation",)
        assert verdict.cost == pytest.approx(solve_convex(with_foothold(problem, "RF", nominal, cell)).cost, rel=1e-6)
    assert "reduced" not in vars(evaluator._subhorizons[0])  # set up at first need: never needed
    assert _wrench_space(evaluator) is not None  # (and it applies here)


def test_a_trots_candidates_are_solved_by_piqp_in_few_iterations_with_the_straightforward_costs():
    # A trot's two-foot phases leave the forces far from unique; with PIQP's default lower limit
    # on its regularization most of these QPs ran out of iterations (candidates.REGULARIZATION).
    from footholds.gait import trot
    from footholds.robot import hyq
    from footholds.selection.pipeline import evaluate_foothold_patch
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
