"""The candidate path in wrench space (:mod:`footholds.feasibility.candidates.wrench_space`): every
foot's forces leave the QP but the candidate's, and the answers do not change."""

from functools import cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from footholds import Phase
from footholds.examples import crawl_transition
from footholds.feasibility import solve_convex
from footholds.feasibility.candidates import CandidateEvaluator
from footholds.selection import with_foothold
from helpers import OFFSETS, agree, two_step_horizon, wrench_space_form

WRENCH_SPACE_MODES = [
    dict(),
    dict(angular="bounded", angular_bound_nm=20.0),
    dict(angular="zero", max_normal_force_n=None),
    dict(angular="zero", max_normal_force_n=None, constraints="continuous"),
]


WRENCH_SPACE_IDS = ["tracked", "bounded", "ccroc-sampled", "ccroc-continuous"]


@pytest.mark.parametrize("fields", WRENCH_SPACE_MODES, ids=WRENCH_SPACE_IDS)
def test_in_wrench_space_only_the_candidates_forces_stay_and_the_answers_do_not_change(fields):
    problem = crawl_transition(**fields)
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    solver = wrench_space_form(evaluator)
    assert solver is not None
    full = evaluator.subhorizons[0].qp
    touched_nodes = evaluator.subhorizons[0].n_nodes
    assert len(solver.qp.q) == solver.qp.n_z + 3 * touched_nodes < full.n_variables / 2
    assert solver.relaxed == "optimal"
    verdicts = agree(problem, "RF", nominal)
    assert any(verdicts)
    if fields.get("angular") == "zero":
        assert not all(verdicts)


def test_a_cell_whose_foot_cannot_carry_the_relaxed_optimum_is_solved_in_wrench_space():
    problem = crawl_transition()
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    solver = wrench_space_form(evaluator)
    near, far = nominal + [0.02, 0.0, 0.0], nominal + [0.0, 0.35, 0.0]
    relaxed = solver.relaxed_cost
    carried, moved = evaluator.evaluate(near), evaluator.evaluate(far)
    assert carried.settled_by == ("relaxation",) and carried.cost == relaxed  # the relaxation's optimum, exactly
    assert moved.settled_by == ("wrench_space",)
    assert moved.cost > relaxed * (1 + 1e-6)  # not carried: the wrench-space QP's optimum is worse
    assert moved.cost == pytest.approx(solve_convex(with_foothold(problem, "RF", nominal, far)).cost, rel=1e-6)
    solver.check = None  # every cell to the wrench-space QP: the same answers
    agree(problem, "RF", nominal, OFFSETS[:4])
    assert evaluator.evaluate(near).settled_by == ("wrench_space",)
    assert not evaluator.subhorizons[0].forces_qp_ready  # the QP with its forces was never set up


def test_a_cell_the_wrench_space_qp_does_not_settle_goes_to_the_qp_with_forces(monkeypatch):
    from footholds.feasibility.candidates import subhorizon

    problem = crawl_transition()
    nominal = problem.phases[-1].contacts["RF"]
    calls = []
    full_solve = subhorizon.piqp_status

    def counted(code):
        calls.append(code)
        return full_solve(code)

    monkeypatch.setattr(subhorizon, "piqp_status", counted)
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    solver = wrench_space_form(evaluator)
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
    assert wrench_space_form(evaluator).relaxed == "infeasible"
    assert not any(agree(problem, "RF", nominal, OFFSETS[:3]))


def test_the_forces_stay_where_the_wrench_space_form_does_not_apply(monkeypatch):
    from footholds.feasibility.candidates import wrench_space

    # Continuous constraints with L_dot: the cost is not diagonal in L_dot's control points.
    problem = crawl_transition(constraints="continuous")
    assert wrench_space_form(CandidateEvaluator(problem, "RF", problem.phases[-1].contacts["RF"])) is None
    # Two feet besides the candidate (the second sub-horizon's swing phase): no full-dimensional polytope.
    horizon = two_step_horizon()
    evaluator = CandidateEvaluator(horizon, "RF", horizon.phases[2].contacts["RF"])
    assert wrench_space_form(evaluator, 0) is not None and wrench_space_form(evaluator, 1) is None
    # Too many facets for a dense matrix.
    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    problem = crawl_transition()
    assert wrench_space_form(CandidateEvaluator(problem, "RF", problem.phases[-1].contacts["RF"])) is None
    agree(problem, "RF", problem.phases[-1].contacts["RF"], OFFSETS[:3])


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from([0, 1, 2]),
    st.floats(-0.45, 0.45),
    st.floats(-0.45, 0.6),
    st.floats(0.0, 0.35),
    st.floats(-np.pi, np.pi),
)
def test_any_cell_and_slope_gets_the_straightforward_answer_in_wrench_space(mode, dx, dy, tilt, heading):
    # Random landings and terrain normals (tilted up to 20 degrees), in the three angular modes.
    problem, evaluator = _wrench_case(mode)
    nominal = problem.phases[-1].contacts["RF"]
    cell = nominal + [dx, dy, 0.0]
    normal = np.array([np.sin(tilt) * np.cos(heading), np.sin(tilt) * np.sin(heading), np.cos(tilt)])
    moved = with_foothold(problem, "RF", nominal, cell)
    phases = [
        Phase(
            p.duration_s,
            p.contacts,
            {**p.normals, "RF": normal} if "RF" in p.contacts and np.allclose(p.contacts["RF"], cell) else p.normals,
        )
        for p in moved.phases
    ]
    slow = solve_convex(moved.replace(phases=tuple(phases)))
    fast = evaluator.evaluate(cell, normal)
    assert fast.settled_by[0] in ("relaxation", "wrench_space")
    assert fast.feasible == slow.feasible
    if slow.feasible:
        assert fast.cost == pytest.approx(slow.cost, rel=1e-6, abs=1e-6)


@cache
def _wrench_case(mode: int):
    """(problem, evaluator) of the landing patch in one of three angular modes, built once."""
    problem = [
        crawl_transition(),
        crawl_transition(angular="zero"),
        crawl_transition(angular="bounded", angular_bound_nm=20.0),
    ][mode]
    return problem, CandidateEvaluator(problem, "RF", problem.phases[-1].contacts["RF"])
