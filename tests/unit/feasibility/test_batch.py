"""Many problems at once (footholds.feasibility.batch): the groups that vary one leg's foothold
are found, and answered as one by one: the same verdicts and statuses, the same costs to the
solvers' tolerance, and every feasible result re-checked."""

import sys

import numpy as np
import pytest

import footholds
from footholds import BoundaryState, Phase
from footholds.feasibility import solve_convex, verify
from footholds.feasibility.batch import MIN_GROUP, MIN_SHARE, one_foothold_groups, solve_many
from footholds.processes import process_count
from footholds.selection import with_foothold
from helpers import OFFSETS, SCREEN_CELLS, mode_fields, problem_family, stance_problem, step_problem, two_step_horizon


def landings(**fields):
    """The step problem landing RF on the screen's cells and the far offsets (some infeasible)."""
    return [step_problem(landing_dx=dx, landing_dy=dy, **fields) for dx, dy in SCREEN_CELLS + OFFSETS]


def assert_as_one_by_one(problems, results):
    assert len(results) == len(problems)
    for problem, result in zip(problems, results):
        alone = solve_convex(problem)
        assert (result.feasible, result.status, result.failed_subhorizon) == (
            alone.feasible,
            alone.status,
            alone.failed_subhorizon,
        )
        assert result.problem is problem and result.name == problem.name
        if alone.feasible:
            assert result.cost == pytest.approx(alone.cost, rel=1e-6, abs=1e-9)
            assert verify(result, problem).ok
            assert len(result.samples) == len(alone.samples)


@pytest.mark.parametrize(
    "angular,constraints", [("zero", "continuous"), ("tracked", "sampled"), ("bounded", "sampled"), ("zero", "sampled")]
)
def test_landing_variations_are_one_group_answered_as_one_by_one(angular, constraints):
    problems = landings(**mode_fields(angular, constraints))
    groups = one_foothold_groups(problems)
    assert len(groups) == 1 and groups[0].leg == "RF" and groups[0].members == tuple(range(len(problems)))
    np.testing.assert_allclose(groups[0].footholds_w[3], problems[3].phases[2].contacts["RF"])
    results = solve_many(problems)
    assert any(r.feasible for r in results)
    assert_as_one_by_one(problems, results)


def test_a_foothold_standing_in_two_subhorizons_is_moved_in_both():
    horizon = two_step_horizon(angular="zero")
    nominal = horizon.phases[2].contacts["RF"]
    problems = [with_foothold(horizon, "RF", nominal, nominal + [dx, dy, 0.0]) for dx, dy in SCREEN_CELLS]
    groups = one_foothold_groups(problems)
    assert [len(g.members) for g in groups] == [len(problems)]
    results = solve_many(problems)
    assert not all(r.feasible for r in results) and any(r.feasible for r in results)
    assert_as_one_by_one(problems, results)
    # Another way-point is another problem, whatever its footholds.
    middle = horizon.waypoints[0]
    moved = [
        p.replace(waypoints=(BoundaryState(com=middle.com + [0.01, 0.0, 0.0], com_vel=middle.com_vel),))
        for p in problems
    ]
    assert [len(g.members) for g in one_foothold_groups(problems[:MIN_GROUP] + moved[:MIN_GROUP])] == [MIN_GROUP] * 2


def test_a_mixed_list_keeps_its_order_and_groups_only_what_varies_one_foothold():
    group = landings(angular="zero")[:MIN_GROUP]
    others = [stance_problem(com_xy=(0.01 * k, 0.0)) for k in range(3)]
    moved_two = step_problem(landing_dx=0.05).with_phases(
        [Phase(p.duration_s, {**p.contacts, "LF": p.contacts["LF"] + [0.01, 0.0, 0.0]}) for p in step_problem().phases]
    )
    problems = [others[0], *group[:4], others[1], moved_two, *group[4:], others[2]]
    groups = one_foothold_groups(problems)
    assert [g.members for g in groups] == [(1, 2, 3, 4, 7, 8, 9, 10)]
    assert_as_one_by_one(problems, solve_many(problems))


def test_too_few_variations_make_no_group_and_another_ground_is_not_a_variation():
    assert one_foothold_groups(landings()[: MIN_GROUP - 1]) == []
    problems = landings()[: MIN_GROUP + 1]
    landing = problems[-1].phases[2]  # the last one lands on ground of its own friction
    slippery = Phase(landing.duration_s, dict(landing.contacts), frictions={"RF": 0.2})
    problems[-1] = problems[-1].with_phases([*problems[-1].phases[:2], slippery])
    assert [g.members for g in one_foothold_groups(problems)] == [tuple(range(MIN_GROUP))]
    assert_as_one_by_one(problems, solve_many(problems))


def test_check_answers_a_list_through_the_groups_and_keeps_the_options_path():
    problems = landings(angular="zero", constraints="continuous")
    assert_as_one_by_one(problems, footholds.check(problems))
    clarabel = footholds.check(problems[:MIN_GROUP], solver="clarabel")  # other options: one by one
    assert all(r.solver == "clarabel" for r in clarabel)


def without_times(entry: dict) -> dict:
    return {key: value for key, value in entry.items() if not key.endswith("time_s")}


def test_problems_solved_on_their_own_are_shared_among_processes_with_the_results_of_one_process():
    others = problem_family(2 * MIN_SHARE, seed=3)  # landings, sways and timings: no group
    group = landings(angular="zero")[:MIN_GROUP]
    problems = [*others[:MIN_SHARE], *group, *others[MIN_SHARE:]]
    assert [g.members for g in one_foothold_groups(problems)] == [tuple(range(MIN_SHARE, MIN_SHARE + MIN_GROUP))]
    assert process_count(2, len(others), MIN_SHARE) == (2 if sys.platform == "linux" else 1)
    alone, shared = solve_many(problems, workers=1), solve_many(problems, workers=2)
    assert not all(r.feasible for r in shared) and sum(r.feasible for r in shared) > MIN_SHARE
    for problem, a, b in zip(problems, alone, shared):
        assert b.problem is problem  # the list's own problem, not a copy sent back
        assert (a.feasible, a.status, a.failed_subhorizon) == (b.feasible, b.status, b.failed_subhorizon)
        if a.feasible:
            assert b.cost == pytest.approx(a.cost, rel=1e-9, abs=1e-12)
            assert b.verify().ok
    # Same machine, same code: the same numbers, the trajectories included.
    assert [without_times(r.to_dict()) for r in shared] == [without_times(r.to_dict()) for r in alone]
    assert [without_times(r.to_dict()) for r in footholds.check(problems)] == [
        without_times(r.to_dict()) for r in alone
    ]  # check() shares them among every core by default


def test_check_rejects_a_worker_count_below_one():
    with pytest.raises(footholds.ProblemError, match="workers"):
        footholds.check(landings()[:2], workers=0)
