"""Dynamic evaluation of a foothold patch and the selection rule (paper Sec. V-B, Fig. 6)."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import ProblemError
from footholds.examples import crawl_transition
from footholds.feasibility import solve_convex, verify
from footholds.feasibility.nonlinear import solve_nonlinear
from footholds.selection import DynamicMaps, dynamic, evaluate_patch, select_foothold, with_foothold
from footholds.selection.dynamic import affected_subhorizons, confirm_selection, search_nearest_first
from helpers import two_step_horizon


def _rf_landing(problem):
    return problem.phases[2].contacts["RF"]  # RF lands at the end of the first sub-horizon


def test_the_foothold_affects_every_subhorizon_it_is_stood_on_and_only_those():
    problem = two_step_horizon()
    assert affected_subhorizons(problem, "RF", _rf_landing(problem)) == range(2)
    assert affected_subhorizons(problem, "LH", problem.phases[5].contacts["LH"]) == range(1, 2)
    with pytest.raises(ProblemError, match="never stands"):
        affected_subhorizons(problem, "RF", [9.0, 9.0, 0.0])


def test_replacing_the_foothold_moves_it_in_every_phase_and_nothing_else():
    problem = two_step_horizon()
    nominal = _rf_landing(problem)
    moved = with_foothold(problem, "RF", nominal, nominal + [0.05, 0.01, 0.0])
    for before, after in zip(problem.phases, moved.phases):
        for leg, p in before.contacts.items():
            expected = p + [0.05, 0.01, 0.0] if leg == "RF" and np.allclose(p, nominal) else p
            np.testing.assert_allclose(after.contacts[leg], expected)


def test_the_patch_verdict_of_a_cell_is_the_verdict_of_its_problem():
    problem = two_step_horizon(angular="zero")
    nominal = _rf_landing(problem)
    # RF moved back and under the body shrinks the next support triangle (LF, RF, RH)
    cells = np.array([[nominal + [dx, dy, 0.0] for dy in (0.0, 0.3, 0.45)] for dx in (-0.4, 0.0, 0.1)])
    maps = evaluate_patch(problem, "RF", nominal, cells)
    for index in np.ndindex(maps.feasible.shape):
        direct = solve_convex(with_foothold(problem, "RF", nominal, cells[index]))
        assert maps.feasible[index] == direct.feasible
        if direct.feasible:
            assert maps.cost[index] == pytest.approx(direct.cost)
        else:
            assert np.isnan(maps.cost[index])
    assert maps.feasible.any() and not maps.feasible.all()


def test_unsafe_cells_are_not_evaluated():
    problem = two_step_horizon()
    nominal = _rf_landing(problem)
    cells = np.array([[nominal + [dx, dy, 0.0] for dy in (0.0, 0.02)] for dx in (0.0, 0.02)])
    mask = np.array([[True, False], [False, True]])
    maps = evaluate_patch(problem, "RF", nominal, cells, mask=mask)
    assert np.array_equal(maps.evaluated, mask)
    assert not maps.feasible[0, 1] and np.isnan(maps.cost[1, 0])


def _maps(feasible, cost):
    feasible = np.asarray(feasible)
    return DynamicMaps(np.ones_like(feasible), feasible, np.asarray(cost, float), range(1), "convex", 0.0)


def test_selection_returns_a_safe_feasible_cell_by_its_rule_or_none():
    cells = np.array([[[x, y, 0.0] for y in (-0.02, 0.0, 0.02)] for x in (-0.02, 0.0, 0.02)])
    nominal = np.zeros(3)
    safe = np.ones((3, 3), dtype=bool)
    feasible = np.ones((3, 3), dtype=bool)
    cost = np.arange(9.0).reshape(3, 3)
    assert select_foothold(cells, safe, _maps(feasible, cost), nominal, "closest") == (1, 1)
    assert select_foothold(cells, safe, _maps(feasible, cost), nominal, "cost") == (0, 0)
    unsafe_centre = safe.copy()
    unsafe_centre[1, 1] = False
    chosen = select_foothold(cells, unsafe_centre, _maps(feasible, cost), nominal, "closest")
    assert chosen == (0, 1)  # among the four nearest, the cheapest
    assert select_foothold(cells, safe, _maps(np.zeros((3, 3), bool), np.full((3, 3), np.nan)), nominal) is None
    rng = np.random.default_rng(0)
    for _ in range(20):  # whatever the maps, the choice is safe and feasible
        s, f = rng.random((3, 3)) < 0.5, rng.random((3, 3)) < 0.5
        chosen = select_foothold(cells, s, _maps(f, np.where(f, rng.random((3, 3)), np.nan)), nominal)
        assert (chosen is None) == (not (s & f).any())
        if chosen is not None:
            assert s[chosen] and f[chosen]


def test_the_verdicts_do_not_depend_on_the_number_of_worker_processes(monkeypatch):
    problem = two_step_horizon(angular="zero")
    nominal = _rf_landing(problem)
    offsets = np.linspace(-0.35, 0.1, 6)
    cells = np.array([[nominal + [dx, dy, 0.0] for dy in np.linspace(0.0, 0.45, 6)] for dx in offsets])
    one = evaluate_patch(problem, "RF", nominal, cells, workers=1)
    monkeypatch.setattr(dynamic, "PARALLEL_MIN_WORK_S", 0.0)  # however little the work, share it
    two = evaluate_patch(problem, "RF", nominal, cells, workers=2)
    assert one.processes == 1 and two.processes == 2
    assert one.feasible.any() and not one.feasible.all()
    np.testing.assert_array_equal(one.feasible, two.feasible)
    np.testing.assert_allclose(one.cost, two.cost, equal_nan=True)


def test_a_patch_too_small_to_pay_for_a_worker_stays_in_one_process(monkeypatch):
    problem = two_step_horizon(angular="zero")
    nominal = _rf_landing(problem)
    cells = np.array([[nominal + [dx, dy, 0.0] for dy in np.linspace(0.0, 0.3, 4)] for dx in np.linspace(-0.2, 0.1, 4)])
    monkeypatch.setattr(dynamic, "PARALLEL_MIN_WORK_S", 1e3)  # no patch is worth it
    two = evaluate_patch(problem, "RF", nominal, cells, workers=2)
    assert two.processes == 1
    one = evaluate_patch(problem, "RF", nominal, cells, workers=1)
    np.testing.assert_array_equal(one.feasible, two.feasible)


def test_nearest_first_selects_what_the_full_maps_select_with_fewer_checks():
    problem = two_step_horizon(angular="zero")
    nominal = _rf_landing(problem)
    cells = np.array(
        [[nominal + [dx, dy, 0.0] for dy in np.linspace(-0.1, 0.45, 6)] for dx in np.linspace(-0.45, 0.1, 6)]
    )
    full = evaluate_patch(problem, "RF", nominal, cells)
    assert full.feasible.any() and not full.feasible.all()
    rng = np.random.default_rng(3)
    for safe in [np.ones((6, 6), bool), ~full.feasible | (rng.random((6, 6)) < 0.2), rng.random((6, 6)) < 0.5]:
        expected, _, _ = confirm_selection(problem, "RF", nominal, cells, safe, full, "closest")
        chosen, maps, report = search_nearest_first(problem, "RF", nominal, cells, safe)
        assert chosen == expected
        assert not (maps.evaluated & ~safe).any()
        checked = maps.evaluated
        np.testing.assert_array_equal(maps.feasible[checked], full.feasible[checked])
        if chosen is not None:
            assert report.ok and checked.sum() < safe.sum()


def test_the_nonlinear_patch_gives_each_cell_the_verdict_and_cost_of_its_own_solve():
    # Cells are visited in a serpentine and warm-started from the previous one, with and
    # without a second worker; each answer is that of a cold, full solve of the cell's problem.
    turning = two_step_horizon()  # the base yaws 0.2 rad: L_dot and the cost are not zero
    problem = turning.replace(final=replace(turning.final, orientation=np.array([0.0, 0.0, 0.2])))
    nominal = _rf_landing(problem)
    cells = np.array([[nominal + [dx, dy, 0.0] for dy in (0.0, 0.3, 0.45)] for dx in (-0.4, 0.0, 0.1)])
    one = evaluate_patch(problem, "RF", nominal, cells, formulation="nonlinear", workers=1)
    two = evaluate_patch(problem, "RF", nominal, cells, formulation="nonlinear", workers=2)
    assert one.feasible.all() and np.all(one.cost > 1.0)
    assert one.cost[0, 2] > one.cost[1, 1] * (1 + 1e-5)  # RF far back and out: more effort
    np.testing.assert_array_equal(one.feasible, two.feasible)
    np.testing.assert_allclose(one.cost, two.cost, rtol=1e-6)
    for index in [(0, 2), (1, 1), (2, 0)]:
        cell_problem = with_foothold(problem, "RF", nominal, cells[index])
        direct = solve_nonlinear(cell_problem)
        assert direct.feasible and verify(direct, cell_problem).ok
        assert one.cost[index] == pytest.approx(direct.cost, rel=1e-6)


def test_the_serpentine_visits_every_cell_once_through_neighbours():
    for shape in [(3,), (2, 3), (3, 4), (2, 2, 3)]:
        order = list(dynamic.serpentine(shape))
        assert sorted(order) == list(np.ndindex(shape))
        if len(shape) == 2:  # consecutive cells of a patch are grid neighbours
            assert all(sum(abs(a - b) for a, b in zip(p, q)) == 1 for p, q in zip(order, order[1:]))


def test_each_cell_stands_on_its_own_terrain_normal_in_every_path():
    # 60 degree slopes (steeper than the friction cone, atan 0.6 = 31 degrees) under the cells of
    # the last two columns: some cells that are feasible on level ground are not there.
    problem = two_step_horizon(angular="zero")
    nominal = _rf_landing(problem)
    cells = np.array([[nominal + [dx, dy, 0.0] for dy in (0.0, 0.2, 0.4)] for dx in (-0.3, 0.0, 0.1)])
    tilt = np.radians(60.0)
    normals = np.zeros(cells.shape)
    normals[..., 2] = 1.0
    normals[:, 1] = [0.0, np.sin(tilt), np.cos(tilt)]
    normals[:, 2] = [np.sin(tilt), 0.0, np.cos(tilt)]
    sloped = evaluate_patch(problem, "RF", nominal, cells, normals_w=normals)
    level = evaluate_patch(problem, "RF", nominal, cells)
    for index in np.ndindex(sloped.feasible.shape):
        direct = solve_convex(with_foothold(problem, "RF", nominal, cells[index], normals[index]))
        assert sloped.feasible[index] == direct.feasible
        if direct.feasible:
            assert sloped.cost[index] == pytest.approx(direct.cost, rel=1e-6)
    np.testing.assert_array_equal(sloped.feasible[:, 0], level.feasible[:, 0])  # level cells: as before
    assert (level.feasible & ~sloped.feasible).any() and not (sloped.feasible & ~level.feasible).any()
    chosen, _, report = search_nearest_first(problem, "RF", nominal, cells, np.ones((3, 3), bool), normals_w=normals)
    assert chosen is not None and sloped.feasible[chosen] and report.ok
    with pytest.raises(ProblemError, match="normals"):
        evaluate_patch(problem, "RF", nominal, cells, normals_w=normals[:, :1])


def test_each_cell_stands_on_its_own_friction_in_every_path():
    # 45 degree slopes under the last two columns: rough ground (1.2 > tan 45) in the middle one,
    # ice (0.05) in the last; the first column is level ground of the problem's friction.
    problem = two_step_horizon(angular="zero")
    nominal = _rf_landing(problem)
    cells = np.array([[nominal + [dx, dy, 0.0] for dy in (0.0, 0.2, 0.4)] for dx in (-0.3, 0.0, 0.1)])
    normals = np.zeros(cells.shape)
    normals[..., 2] = 1.0
    normals[:, 1:] = [np.sqrt(0.5), 0.0, np.sqrt(0.5)]
    frictions = np.full(cells.shape[:-1], np.nan)  # NaN: the problem's
    frictions[:, 1], frictions[:, 2] = 1.2, 0.05
    maps = evaluate_patch(problem, "RF", nominal, cells, normals_w=normals, frictions=frictions)
    level = evaluate_patch(problem, "RF", nominal, cells)
    for index in np.ndindex(maps.feasible.shape):
        mu = None if np.isnan(frictions[index]) else frictions[index]
        direct = solve_convex(with_foothold(problem, "RF", nominal, cells[index], normals[index], mu))
        assert maps.feasible[index] == direct.feasible
        if direct.feasible:
            assert maps.cost[index] == pytest.approx(direct.cost, rel=1e-6)
            assert direct.verify(with_foothold(problem, "RF", nominal, cells[index], normals[index], mu)).ok
    np.testing.assert_array_equal(maps.feasible[:, 0], level.feasible[:, 0])
    assert not maps.feasible[:, 2].any() and level.feasible[:, 2].any()  # nothing stands on the icy slope
    chosen, _, report = search_nearest_first(
        problem, "RF", nominal, cells, np.ones((3, 3), bool), normals_w=normals, frictions=frictions
    )
    assert chosen is not None and maps.feasible[chosen] and report.ok
    with pytest.raises(ProblemError, match="frictions"):
        evaluate_patch(problem, "RF", nominal, cells, frictions=frictions[:, :1])
    with pytest.raises(ProblemError, match="frictions"):
        evaluate_patch(problem, "RF", nominal, cells, frictions=np.zeros(frictions.shape))


def test_the_selection_is_re_solved_and_a_cell_that_fails_the_recheck_is_dropped():
    problem = crawl_transition(angular="zero")
    nominal = problem.phases[-1].contacts["RF"]
    cells = np.array([[nominal, nominal + [-0.6, 0.0, 0.0]]])  # the second is infeasible
    # Maps that (wrongly) call the infeasible cell feasible and cheapest, with the "cost" rule.
    maps = DynamicMaps(np.ones((1, 2), bool), np.ones((1, 2), bool), np.array([[5.0, 1.0]]), range(1), "convex", 0.0)
    index, checked, report = confirm_selection(problem, "RF", nominal, cells, np.ones((1, 2), bool), maps, "cost")
    assert index == (0, 0) and report.ok
    assert not checked.feasible[0, 1] and np.isnan(checked.cost[0, 1])


def test_the_chosen_cell_is_re_solved_with_the_candidates_regularization_floor_to_the_same_answer():
    from footholds.feasibility.candidates.subhorizon import REGULARIZATION
    from footholds.planning import plan_setup
    from footholds.robot import hyq, robot_defaults
    from footholds.terrain import scenario

    assert dynamic.SELECTION_CONVEX.piqp_regularization == REGULARIZATION
    robot = hyq()
    trot = plan_setup(robot, robot_defaults(robot).gait("trot"), scenario("flat"), cycles=1).problem  # two-foot phases
    default, floored = solve_convex(trot), solve_convex(trot, dynamic.SELECTION_CONVEX)
    assert default.feasible and floored.feasible
    assert floored.cost == pytest.approx(default.cost, rel=1e-6)
    assert verify(floored, trot).ok


def test_nearest_first_stops_at_a_certificate_that_no_cell_is_feasible():
    from footholds.gait import trot
    from footholds.planning import plan_setup
    from footholds.robot import hyq
    from footholds.terrain import scenario

    setup = plan_setup(hyq(), trot(), scenario("flat"), velocity_w=(0.2, 0.0), angular="zero")  # no trot balances
    nominal = next(e.foothold_w for e in setup.footholds_of("LF") if e.touch_down_time_s > 0.0)
    cells = np.array(
        [[nominal + [dx, dy, 0.0] for dy in np.linspace(-0.1, 0.1, 5)] for dx in np.linspace(-0.1, 0.1, 5)]
    )
    safe = np.ones((5, 5), bool)
    chosen, maps, report = search_nearest_first(setup.problem, "LF", nominal, cells, safe)
    assert chosen is None and report is None
    assert maps.evaluated.all() and not maps.feasible.any()
    for index in [(0, 0), (2, 3), (4, 1)]:  # what the certificate says, each cell's own solve says
        assert not solve_convex(with_foothold(setup.problem, "LF", nominal, cells[index])).feasible


def test_geometry_alone_selects_the_safe_cell_nearest_the_nominal_and_checks_nothing():
    from footholds.gait import crawl
    from footholds.robot import hyq
    from footholds.selection import evaluate_foothold_patch
    from footholds.terrain import StairsTerrain

    patch = evaluate_foothold_patch(hyq(), crawl(), StairsTerrain(), "RF", start_base_xy=(0.35, 0.0), formulation=None)
    assert patch.selected is not None and patch.geometry.safe[patch.selected]
    assert not patch.dynamics.evaluated.any() and patch.dynamics.formulation == "none" and patch.verification is None
    distance = np.linalg.norm(patch.cells_w[..., :2] - patch.nominal_w[:2], axis=-1)
    assert distance[patch.selected] == distance[patch.geometry.safe].min()
