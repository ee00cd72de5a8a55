"""A sub-horizon's steps that settle candidates without their own QP
(:mod:`footholds.feasibility.candidates.subhorizon`): the screen (the relaxation's optimum
carried by the cell's feet, from an anchor) and the partial relaxation; exact, like the QP."""

import numpy as np
import pytest

from footholds.examples import crawl_transition
from footholds.feasibility import solve_convex
from footholds.feasibility.candidates import CandidateEvaluator
from footholds.selection import with_foothold
from helpers import SCREEN_CELLS, moved_horizon, screen_and_check, two_step_horizon, wrench_space_form

# The screen (candidates/carried.py): a sub-horizon without a wrench-space form is settled for
# many cells at once when the nominal optimum is its relaxation's and the cell's feet carry it.


@pytest.mark.parametrize(
    "fields",
    [dict(), dict(angular="zero"), dict(angular="bounded", angular_bound_nm=20.0), dict(constraints="continuous")],
    ids=["tracked", "zero", "bounded", "continuous"],
)
def test_the_screen_settles_cells_with_the_answers_of_their_own_problems(fields, monkeypatch):
    from footholds.feasibility.candidates import wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)  # no wrench-space form: the screen applies
    problem = crawl_transition(**fields)
    evaluator, settled = screen_and_check(problem, problem.phases[-1].contacts["RF"])
    assert wrench_space_form(evaluator) is None
    assert 0 < settled < len(SCREEN_CELLS)  # most near cells settled, the far ones left to the QP


def test_the_screen_covers_every_sub_horizon_of_a_horizon_and_sloped_cells():
    horizon = two_step_horizon()  # sub-horizon 1 has two feet besides RF: no wrench-space form
    tilt = np.radians(25.0)
    normals = np.array(
        [[0.0, np.sin(tilt), np.cos(tilt)] if i % 3 == 0 else [0.0, 0.0, 1.0] for i in range(len(SCREEN_CELLS))]
    )
    evaluator, _settled = screen_and_check(horizon, horizon.phases[2].contacts["RF"], normals=normals)
    assert wrench_space_form(evaluator, 1) is None and len(evaluator.subhorizons[1].settled) > 0


def test_a_nominal_optimum_that_is_not_the_relaxations_screens_nothing_until_a_candidate_anchors_it(monkeypatch):
    from footholds.feasibility.candidates import wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    # RF 45 cm out: the three-foot phase binds at the nominal foothold (cost ~1080 against ~3.9).
    horizon, nominal = moved_horizon([0.0, 0.45, 0.0])
    offsets = [(dx, dy - 0.45) for dx, dy in SCREEN_CELLS[:18]]  # around the original foothold
    screened = CandidateEvaluator(horizon, "RF", nominal)
    screened.screen(np.array([nominal + [dx, dy, 0.0] for dx, dy in offsets]))
    assert screened.subhorizons[1].relaxation[1] is None and not screened.subhorizons[1].settled
    # Solving the cells in turn, the first whose QP has the relaxation's cost settles others.
    evaluator, settled = screen_and_check(horizon, nominal, offsets)
    assert evaluator.subhorizons[1].anchored and settled > 0


def test_the_partial_relaxation_settles_cells_with_the_answers_of_their_own_problems(monkeypatch):
    from footholds.feasibility.candidates import wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    for offset in ([0.0, 0.0, 0.0], [0.0, 0.45, 0.0]):  # a tight nominal, and one that binds
        horizon, nominal = moved_horizon(offset)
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
        assert evaluator.subhorizons[1].partial is not None
        if offset[1]:  # where the nominal binds, the screen leaves most cells to the partial relaxation
            assert steps.count("partial") >= 8


def test_cells_the_certificate_does_not_prove_go_to_the_qp(monkeypatch):
    from footholds.feasibility.candidates import subhorizon, wrench_space

    monkeypatch.setattr(wrench_space, "MAX_ENTRIES", 1000)
    monkeypatch.setattr(subhorizon, "carried_in_all", lambda phases, offsets, *rest: np.zeros(len(offsets), dtype=bool))
    horizon, nominal = moved_horizon([0.0, 0.45, 0.0])
    evaluator = CandidateEvaluator(horizon, "RF", nominal)
    cells = np.array([nominal + [dx, dy, 0.0] for dx, dy in SCREEN_CELLS[:12]])
    evaluator.settle(cells)
    assert all(answer[0] == "infeasible" for answer in evaluator.subhorizons[1].settled.values())
    for cell in cells:
        fast, slow = evaluator.evaluate(cell), solve_convex(with_foothold(horizon, "RF", nominal, cell))
        assert fast.feasible == slow.feasible
        assert "partial" not in fast.settled_by or not fast.feasible


def test_a_screened_landing_patch_never_sets_up_its_wrench_space_form():
    problem = crawl_transition()
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    cells = np.array(
        [nominal + [dx, dy, 0.0] for dx in np.linspace(-0.14, 0.14, 5) for dy in np.linspace(-0.14, 0.14, 5)]
    )
    evaluator.screen(cells)
    assert all(evaluator.pending(cell) == 0 for cell in cells)
    for cell in cells[::6]:
        verdict = evaluator.evaluate(cell)
        assert verdict.settled_by == ("relaxation",)
        assert verdict.cost == pytest.approx(solve_convex(with_foothold(problem, "RF", nominal, cell)).cost, rel=1e-6)
    assert not evaluator.subhorizons[0].wrench_space_ready  # set up at first need: never needed
    assert wrench_space_form(evaluator) is not None  # (and it applies here)
