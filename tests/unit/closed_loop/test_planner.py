"""The planner's settings completed for the robot: HyQ keeps the paper's numbers, the others get theirs."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import BoundaryState, cache_info, clear_caches
from footholds.closed_loop import PlannerSettings, StepPlanner
from footholds.closed_loop.planner import SHIN_CLEARANCE_M, next_swing_legs
from footholds.robot import ROBOTS, load, robot_defaults
from footholds.selection import GeometricSettings
from footholds.terrain import FlatTerrain


def test_hyqs_planner_settings_are_the_papers(robot):
    settings = PlannerSettings().for_robot(robot)
    assert settings.velocity_w == (0.05, 0.0)
    assert (settings.patch_cells, settings.patch_resolution_m, settings.max_normal_force_n) == (15, 0.02, 1500.0)
    assert settings.geometric == GeometricSettings(shin_clearance_m=SHIN_CLEARANCE_M)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_every_robot_plans_with_its_own_speed_patch_and_force_limit(name):
    pytest.importorskip("example_robot_data")
    robot = load(name)
    defaults = robot_defaults(robot)
    settings = PlannerSettings(formulation="nonlinear").for_robot(robot)
    assert settings.formulation == "nonlinear"  # what was given stays
    assert settings.velocity_w == (defaults.velocity_m_s, 0.0)
    assert settings.patch_cells == defaults.patch_cells and settings.max_normal_force_n == defaults.max_normal_force_n
    assert settings.geometric.edge_margin_m == GeometricSettings.for_robot(robot).edge_margin_m
    given = PlannerSettings(velocity_w=(0.01, 0.0), patch_cells=5).for_robot(robot)
    assert given.velocity_w == (0.01, 0.0) and given.patch_cells == 5


def _first_step(robot, terrain, settings):
    gait = robot_defaults(robot).gait("crawl")
    planner = StepPlanner(robot, gait, terrain, settings)
    start_xy = np.array([robot_defaults(robot).stairs_start_x_m, 0.0])
    feet = _standing_feet(robot, terrain, start_xy)
    com = np.array([*start_xy, terrain.height(*start_xy) + robot.standing_com_height_m]) + [*robot.com_in_base[:2], 0.0]
    t0_s = gait.subhorizons(0.0, gait.period_s)[0].t_start_s
    return planner.plan(t0_s, start_xy, feet, BoundaryState(com=com))


def _standing_feet(robot, terrain, base_xy):
    feet = robot.standing_feet_in_base()
    return {leg: np.array([*(base_xy + p[:2]), terrain.height(*(base_xy + p[:2]))]) for leg, p in feet.items()}


def test_the_geometric_checks_pose_the_base_on_the_planned_cycle_when_it_is_feasible(robot):
    stairs = robot_defaults(robot).stairs()
    step = _first_step(robot, stairs, None)
    assert step.leg is not None and step.planned_base and step.verified
    starved = _first_step(robot, stairs, PlannerSettings(max_normal_force_n=50.0))  # cannot carry 87 kg
    assert not starved.planned_base and not starved.verified


def test_a_trot_step_plans_both_legs_of_the_diagonal_and_verifies_them_together(robot):
    gait = robot_defaults(robot).gait("trot")
    planner = StepPlanner(robot, gait, FlatTerrain(), PlannerSettings(velocity_w=(0.3, 0.0)))
    feet = _standing_feet(robot, FlatTerrain(), np.zeros(2))
    com = np.array([*robot.com_in_base[:2], robot.standing_com_height_m])
    t0_s = gait.subhorizons(0.0, gait.period_s)[0].t_start_s
    step = planner.plan(t0_s, np.zeros(2), feet, BoundaryState(com=com))
    assert [s.leg for s in step.swings] == list(next_swing_legs(gait, t0_s)) == ["LF", "RH"]
    assert step.verified and step.leg == "LF" and set(step.footholds_w) == {"LF", "RH"}
    for swing in step.swings:
        assert swing.foothold_w[0] > feet[swing.leg][0]  # forward, at 0.3 m/s
        assert swing.touch_down_s > t0_s


def test_a_crawl_plans_with_lddot_tracked_and_a_trot_or_a_pace_within_the_robots_bound(robot):
    defaults = robot_defaults(robot)
    crawl = PlannerSettings().for_gait(robot, defaults.gait("crawl"))
    assert (crawl.angular, crawl.angular_bound_nm) == ("tracked", None)
    for name in ("trot", "pace"):
        paired = PlannerSettings().for_gait(robot, defaults.gait(name))
        assert paired.angular == "bounded" and paired.angular_bound_nm == pytest.approx(73.0, abs=0.05)  # 3° in a swing
    given = PlannerSettings(angular="zero").for_gait(robot, defaults.gait("trot"))
    assert (given.angular, given.angular_bound_nm) == ("zero", None)
    assert (
        PlannerSettings(angular="bounded", angular_bound_nm=5.0).for_gait(robot, defaults.gait("trot")).angular_bound_nm
        == 5.0
    )


def test_gaits_that_swing_pairs_lead_in_and_a_paces_starts_the_sway_from_rest(robot):
    defaults = robot_defaults(robot)
    assert PlannerSettings().for_gait(robot, defaults.gait("trot")).lead_in_s == defaults.trot_period_s
    assert PlannerSettings().for_gait(robot, defaults.gait("crawl")).lead_in_s == 0.0
    gait = defaults.gait("pace")
    planner = StepPlanner(robot, gait, FlatTerrain(), PlannerSettings(velocity_w=(0.2, 0.0)))
    assert planner.settings.lead_in_s == gait.period_s
    feet = _standing_feet(robot, FlatTerrain(), np.zeros(2))
    com = np.array([*robot.com_in_base[:2], robot.standing_com_height_m])
    step = planner.lead_in(-0.4, np.zeros(2), feet, BoundaryState(com=com))
    assert step.feasible and not step.fallback and not step.swings and step.t0_s == -0.4
    start, end = step.reference.at(-0.4), step.reference.at(0.0)
    np.testing.assert_allclose(start.com_w, com, atol=1e-9)
    np.testing.assert_allclose(start.com_vel_w, 0.0, atol=1e-9)
    assert abs(end.com_vel_w[0]) < 1e-9  # still along the path: the first cycle starts walking
    assert end.com_vel_w[1] < -0.1  # swaying towards the right feet, which carry the first swing
    assert next_swing_legs(gait, 0.0) == ("LF", "LH")
    with pytest.raises(ValueError, match="before gait time 0"):
        planner.lead_in(0.0, np.zeros(2), feet, BoundaryState(com=com))


def test_each_selector_chooses_by_its_own_checks(robot):
    from footholds import ProblemError
    from footholds.closed_loop.planner import SELECTORS

    assert SELECTORS == ("nominal", "vfa", "vfa+convex", "vfa+nonlinear")
    stairs = robot_defaults(robot).stairs()
    pytest.importorskip("casadi")
    steps = {name: _first_step(robot, stairs, PlannerSettings(selector=name)) for name in SELECTORS}
    for name, step in steps.items():
        assert step.swings and step.reference is not None, name
    nominal = steps["nominal"].swings[0]
    assert np.array_equal(nominal.foothold_w, nominal.nominal_w) and not steps["nominal"].verified
    assert not steps["vfa"].verified and steps["vfa"].planned_base  # geometry posed on the planned base
    assert steps["vfa+convex"].verified and steps["vfa+nonlinear"].verified  # each verified by its formulation
    with pytest.raises(ProblemError, match="selector"):
        StepPlanner(robot, robot_defaults(robot).gait("crawl"), stairs, PlannerSettings(selector="dynamic"))


def test_a_step_reusing_its_sub_horizons_answers_is_the_step_solved_throughout(robot, monkeypatch):
    import footholds.closed_loop.planner as planner_module

    stairs = robot_defaults(robot).stairs()
    clear_caches("convex.solutions")
    reused = _first_step(robot, stairs, None)
    assert cache_info()["convex.solutions"].entries > 0
    monkeypatch.setattr(planner_module, "PLANNER_CONVEX", replace(planner_module.PLANNER_CONVEX, reuse=False))
    solved = _first_step(robot, stairs, None)
    assert reused.verified and solved.verified and reused.leg == solved.leg
    np.testing.assert_array_equal(reused.foothold_w, solved.foothold_w)  # the same cell
    # The same optima, to PIQP's tolerance: its answer to a QP may depend (~1e-8) on what its
    # solver, set up once per pattern, solved before, and a step that reuses solves fewer QPs.
    for t in np.linspace(reused.t0_s, reused.t0_s + 1.0, 11):
        a, b = reused.reference.at(t), solved.reference.at(t)
        np.testing.assert_allclose(a.com_w, b.com_w, rtol=0.0, atol=1e-6)
        np.testing.assert_allclose(a.rpy, b.rpy, rtol=0.0, atol=1e-6)
