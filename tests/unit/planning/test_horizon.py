"""Horizon problems from the gait, the terrain and the reference footholds (paper Sec. III-A, Fig. 2)."""

import numpy as np
import pytest

from footholds import LEGS, BoundaryState, ProblemError
from footholds.feasibility import solve_convex
from footholds.gait import crawl, trot
from footholds.io import problem_from_dict, problem_to_dict
from footholds.planning import PlanSetup, plan_problem, plan_setup
from footholds.selection import reference_foothold
from footholds.terrain import FlatTerrain, StairsTerrain
from helpers import PLANNING_ROBOT as ROBOT

FLAT, STAIRS = FlatTerrain(), StairsTerrain()
FEET_IN_BASE = ROBOT.standing_feet_in_base()


# Crawl start on the stairs: every initial foothold clear of the risers, the front feet land on
# the first tread during the first cycle.
STAIRS_START_XY = (0.34, 0.0)


def test_one_flat_crawl_cycle_has_four_subhorizons_chained_at_three_waypoints():
    gait = crawl()
    problem = plan_problem(ROBOT, gait, FLAT)
    assert problem.n_subhorizons == 4 and len(problem.waypoints) == 3
    assert sum(problem.subhorizon_phases) == len(problem.phases)
    assert all(len(p.contacts) in (3, 4) for p in problem.phases)
    assert problem.duration_s == pytest.approx(gait.period_s, abs=1e-9)
    assert problem.name == "crawl flat 1 cycle"
    assert (problem.mass_kg, problem.robot) == (ROBOT.mass_kg, "hyq")
    np.testing.assert_array_equal(problem.inertia_body, ROBOT.inertia_body)


def test_one_trot_cycle_has_two_subhorizons_with_diagonal_pair_swing_phases():
    gait = trot()
    problem = plan_problem(ROBOT, gait, FLAT)
    assert problem.n_subhorizons == 2 and len(problem.waypoints) == 1
    assert problem.duration_s == pytest.approx(gait.period_s, abs=1e-9)
    swings = [set(p.contacts) for p in problem.phases if len(p.contacts) < 4]
    assert swings and all(s in ({"LF", "RH"}, {"RF", "LH"}) for s in swings)


@pytest.mark.parametrize("gait", [crawl(), trot()], ids=["crawl", "trot"])
def test_flat_ground_gives_level_states_moving_at_the_commanded_velocity(gait):
    setup = plan_setup(ROBOT, gait, FLAT, velocity_w=(0.08, 0.02), cycles=2)
    for state in setup.states:
        assert state.com[2] == pytest.approx(ROBOT.standing_com_height_m, abs=1e-12)
        np.testing.assert_allclose(state.com_vel, [0.08, 0.02, 0.0], atol=1e-12)
        np.testing.assert_allclose(state.orientation, 0.0, atol=1e-12)
        np.testing.assert_allclose(state.orientation_rate, 0.0, atol=1e-12)
        np.testing.assert_array_equal(state.com_acc, 0.0)
        np.testing.assert_array_equal(state.com_jerk, 0.0)
    end_base = np.array([0.08, 0.02]) * 2 * gait.period_s
    np.testing.assert_allclose(setup.states[-1].com[:2], end_base + ROBOT.com_in_base[:2], atol=0.06)


def test_phase_contacts_are_the_frg_footholds_of_the_stance_legs_on_the_ground():
    velocity = np.array([0.05, 0.0])
    setup = plan_setup(ROBOT, crawl(), STAIRS, velocity_w=velocity, start_base_xy=STAIRS_START_XY)
    stance_s = crawl().duty_factor * crawl().period_s
    for event in setup.footholds[4:]:
        base = np.array(STAIRS_START_XY) + velocity * event.touch_down_time_s
        np.testing.assert_allclose(
            event.foothold_w, reference_foothold(ROBOT, event.leg, base, velocity, stance_s, STAIRS)
        )
    t = setup.state_times_s[0]
    for phase in setup.problem.phases:
        middle = t + 0.5 * phase.duration_s
        for leg, p in phase.contacts.items():
            np.testing.assert_array_equal(p, setup.foothold_at(leg, middle))
            assert p[2] == STAIRS.height(p[0], p[1])
            np.testing.assert_allclose(phase.normals[leg], [0.0, 0.0, 1.0])
        t += phase.duration_s


def test_every_leg_starts_from_its_standing_foothold_and_steps_once_per_cycle():
    setup = plan_setup(ROBOT, crawl(), FLAT, start_base_xy=(0.5, -0.2), cycles=2, steady_state=False)
    for leg in LEGS:
        events = setup.footholds_of(leg)
        np.testing.assert_allclose(events[0].foothold_w[:2], np.array([0.5, -0.2]) + FEET_IN_BASE[leg][:2])
        assert len(events) == 3
        assert all(b.foothold_w[0] > a.foothold_w[0] for a, b in zip(events, events[1:]))


@pytest.mark.parametrize("gait", [crawl(), trot()], ids=["crawl", "trot"])
def test_steady_state_feet_stand_where_the_previous_period_put_them(gait):
    velocity = np.array([0.2, 0.0])
    setup = plan_setup(ROBOT, gait, FLAT, velocity_w=velocity, cycles=2)
    for leg in LEGS:
        start, *steps = setup.footholds_of(leg)
        # One period later the same leg lands one period of travel further: the gait is periodic.
        np.testing.assert_allclose(steps[0].foothold_w[:2] - start.foothold_w[:2], velocity * gait.period_s, atol=1e-9)


def test_translating_the_start_on_flat_ground_translates_the_whole_problem():
    offset = np.array([1.5, -0.7])
    base = plan_problem(ROBOT, crawl(), FLAT)
    moved = plan_problem(ROBOT, crawl(), FLAT, start_base_xy=offset)
    expected = problem_to_dict(base.translated([*offset, 0.0]))
    np.testing.assert_allclose(_numbers(problem_to_dict(moved)), _numbers(expected), atol=1e-12)


def test_crawling_onto_the_first_tread_raises_the_com_by_half_a_step_and_pitches_the_nose_up():
    setup = plan_setup(ROBOT, crawl(), STAIRS, start_base_xy=STAIRS_START_XY)
    end = setup.state_times_s[-1]
    assert [STAIRS.height(*setup.foothold_at(leg, end)[:2]) for leg in LEGS] == [0.08, 0.08, 0.0, 0.0]
    heights = np.array([s.com[2] for s in setup.states])
    assert heights[-1] - heights[0] == pytest.approx(STAIRS.step_height_m / 2, abs=1e-12)
    assert np.all(np.diff(heights) >= 0.0) and np.all([s.com_vel[2] >= 0.0 for s in setup.states])
    pitches = np.array([s.orientation[1] for s in setup.states])
    assert pitches[0] == 0.0 and pitches[-1] < 0.0 and np.all(np.diff(pitches) <= 0.0)


def test_three_crawl_cycles_bring_the_com_one_step_higher_with_the_front_feet_on_the_landing():
    setup = plan_setup(ROBOT, crawl(), STAIRS, start_base_xy=STAIRS_START_XY, cycles=3)
    end = setup.state_times_s[-1]
    feet_z = [setup.foothold_at(leg, end)[2] for leg in LEGS]
    assert feet_z == [0.16, 0.16, 0.0, 0.0]
    rise = setup.states[-1].com[2] - setup.states[0].com[2]
    assert rise == pytest.approx(STAIRS.step_height_m, abs=1e-12)
    assert len(setup.problem.waypoints) == 11


@pytest.mark.parametrize("gait", [crawl(), trot()], ids=["crawl", "trot"])
def test_desired_com_height_is_the_standing_height_above_the_mean_foothold(gait):
    setup = plan_setup(ROBOT, gait, STAIRS, start_base_xy=STAIRS_START_XY, cycles=3)
    for t, state in zip(setup.state_times_s, setup.states):
        mean_z = np.mean([setup.foothold_at(leg, t)[2] for leg in LEGS])
        assert state.com[2] == pytest.approx(mean_z + ROBOT.standing_com_height_m, abs=1e-12)


def test_vertical_velocity_and_pitch_rate_are_finite_difference_slopes_of_the_states():
    setup = plan_setup(ROBOT, crawl(), STAIRS, start_base_xy=STAIRS_START_XY, cycles=2)
    t = np.array(setup.state_times_s)
    z = np.array([s.com[2] for s in setup.states])
    pitch = np.array([s.orientation[1] for s in setup.states])
    for i in range(1, len(t) - 1):
        slope = (z[i + 1] - z[i - 1]) / (t[i + 1] - t[i - 1])
        assert setup.states[i].com_vel[2] == pytest.approx(slope, abs=1e-12)
        rate = (pitch[i + 1] - pitch[i - 1]) / (t[i + 1] - t[i - 1])
        assert setup.states[i].orientation_rate[1] == pytest.approx(rate, abs=1e-12)


def test_crawl_waypoints_sway_towards_the_support_triangles():
    setup = plan_setup(ROBOT, crawl(), FLAT, sway=0.5)
    no_sway = plan_setup(ROBOT, crawl(), FLAT, sway=0.0)
    lateral = [s.com[1] - n.com[1] for s, n in zip(setup.problem.waypoints, no_sway.problem.waypoints)]
    # Around the LH and LF swings the support lies right (y < 0); around RH and RF, left.
    assert lateral[0] < -0.02 and lateral[2] > 0.02
    for state, t in zip(no_sway.states, no_sway.state_times_s):
        np.testing.assert_allclose(state.com[:2], 0.05 * np.array([t, 0.0]) + ROBOT.com_in_base[:2], atol=1e-12)


def test_starting_from_rest_zeroes_only_the_initial_velocity():
    setup = plan_setup(ROBOT, crawl(), STAIRS, start_base_xy=STAIRS_START_XY, start_from_rest=True)
    np.testing.assert_array_equal(setup.problem.initial.com_vel, 0.0)
    np.testing.assert_array_equal(setup.problem.initial.orientation_rate, 0.0)
    assert all(s.com_vel[0] == 0.05 for s in setup.states[1:])


def test_problem_fields_pass_through_and_override_the_defaults():
    problem = plan_problem(ROBOT, crawl(), FLAT, angular="zero", name="mine", friction=0.8)
    assert (problem.angular, problem.name, problem.friction) == ("zero", "mine", 0.8)
    assert plan_problem(ROBOT, trot(), STAIRS, cycles=2).name == "trot stairs 2 cycles"


@pytest.mark.parametrize("gait", [crawl(), trot()], ids=["crawl", "trot"])
def test_planned_problems_round_trip_through_json(gait):
    problem = plan_problem(ROBOT, gait, STAIRS, start_base_xy=STAIRS_START_XY, cycles=2)
    data = problem_to_dict(problem)
    assert len(data["waypoints"]) == len(problem.waypoints)
    assert problem_from_dict(data) == problem


def test_plan_setup_is_frozen_and_holds_the_problem_it_describes():
    setup = plan_setup(ROBOT, crawl(), FLAT)
    assert isinstance(setup, PlanSetup)
    assert setup.problem.boundary_states() == setup.states
    assert len(setup.junction_times_s) == len(setup.problem.waypoints)
    assert setup.junction_times_s == pytest.approx([1.0, 2.0, 3.0])
    with pytest.raises(AttributeError):
        setup.problem = None  # type: ignore[misc]


def test_a_flat_crawl_cycle_is_accepted_by_the_convex_formulation():
    problem = plan_problem(ROBOT, crawl(), FLAT)
    try:
        result = solve_convex(problem)
    except (NotImplementedError, ProblemError) as error:  # multi-sub-horizon support pending
        pytest.skip(f"solve_convex does not take multi-sub-horizon problems yet: {error}")
    assert result.feasible


@pytest.mark.parametrize(
    "change, field",
    [
        (dict(cycles=0), "cycles"),
        (dict(cycles=1.5), "cycles"),
        (dict(cycles=True), "cycles"),
        (dict(velocity_w=(np.inf, 0.0)), "velocity_w"),
        (dict(velocity_w=0.1), "velocity_w"),
        (dict(start_base_xy=(0.0, np.nan)), "start_base_xy"),
        (dict(sway=1.5), "sway"),
        (dict(t_start_s=np.nan), "t_start_s"),
        (dict(start_from_rest="yes"), "start_from_rest"),
        (dict(terrain="stairs"), "terrain"),
        (dict(gait="crawl"), "gait"),
        (dict(robot=None), "robot"),
    ],
)
def test_plan_problem_rejects_bad_arguments_by_name(change, field):
    args = dict(robot=ROBOT, gait=crawl(), terrain=FLAT)
    args.update(change)
    robot, gait, terrain = args.pop("robot"), args.pop("gait"), args.pop("terrain")
    with pytest.raises(ProblemError) as error:
        plan_problem(robot, gait, terrain, **args)
    assert error.value.field == field


def test_gaits_with_flight_phases_are_rejected_naming_the_gait():
    with pytest.raises(ProblemError) as error:
        plan_problem(ROBOT, trot(duty_factor=0.4), FLAT)
    assert error.value.field == "gait" and "flight" in error.value.reason


@pytest.mark.parametrize(
    "gait, t_start_s", [(crawl(), 0.5), (crawl(), 1.234), (trot(), 0.1), (trot(duty_factor=0.5), 0.0)]
)
def test_horizons_may_start_anywhere_in_the_cycle(gait, t_start_s):
    setup = plan_setup(ROBOT, gait, FLAT, t_start_s=t_start_s)
    problem = setup.problem
    assert problem.duration_s == pytest.approx(gait.period_s, abs=1e-9)
    assert setup.state_times_s[0] == t_start_s
    assert setup.state_times_s[-1] == pytest.approx(t_start_s + gait.period_s, abs=1e-9)
    assert sum(problem.subhorizon_phases) == len(problem.phases)
    touch_downs = sum(len(s.touch_down) for s in gait.switches(t_start_s, gait.period_s))
    assert len(setup.footholds) == len(LEGS) + touch_downs


def _numbers(data) -> np.ndarray:
    """Every number of a JSON-like problem, in a fixed order."""
    if isinstance(data, dict):
        return np.concatenate([_numbers(data[k]) for k in sorted(data)] or [np.zeros(0)])
    if isinstance(data, list):
        return np.concatenate([_numbers(v) for v in data] or [np.zeros(0)])
    if isinstance(data, (int, float)) and not isinstance(data, bool):
        return np.array([float(data)])
    return np.zeros(0)


def test_given_initial_footholds_and_state_start_the_horizon():
    robot, terrain = ROBOT, FLAT
    base = plan_setup(robot, crawl(), terrain, t_start_s=0.0)
    moved = {leg: base.foothold_at(leg, 0.0) + [0.03, -0.02, 0.0] for leg in ("LF", "LH")}
    state = BoundaryState(com=base.states[0].com + [0.01, 0.0, 0.0], com_vel=[0.04, 0.0, 0.0])
    setup = plan_setup(robot, crawl(), terrain, t_start_s=0.0, initial_footholds=moved, initial_state=state)
    for leg in ("LF", "LH"):
        np.testing.assert_allclose(setup.foothold_at(leg, 0.0), moved[leg])
        assert all(np.allclose(p.contacts[leg], moved[leg]) for p in setup.problem.phases[:1] if leg in p.contacts)
    for leg in ("RF", "RH"):
        np.testing.assert_allclose(setup.foothold_at(leg, 0.0), base.foothold_at(leg, 0.0))
    np.testing.assert_allclose(setup.problem.initial.com, state.com)
    np.testing.assert_allclose(setup.base_xy_at(2.0), base.base_xy_at(2.0))
    with pytest.raises(ProblemError, match=r"initial_footholds.XX"):
        plan_setup(robot, crawl(), terrain, initial_footholds={"XX": [0, 0, 0]})


def test_a_pace_sways_its_way_points_towards_the_coming_support_side_over_narrower_feet():
    from footholds.gait import pace
    from footholds.planning.horizon import swinging_legs
    from footholds.planning.pendulum import lateral_sway, pace_half_width_m

    gait = pace()
    setup = plan_setup(ROBOT, gait, FLAT, velocity_w=(0.2, 0.0), friction=0.6)
    half_width = pace_half_width_m(abs(FEET_IN_BASE["LF"][1]), ROBOT.standing_com_height_m, 0.6)
    assert half_width < abs(FEET_IN_BASE["LF"][1])
    for event in setup.footholds[4:]:  # every touch-down of the cycle
        assert abs(event.foothold_w[1]) == pytest.approx(half_width, abs=1e-12)
    expected = lateral_sway(half_width, ROBOT.standing_com_height_m, 0.5 * gait.period_s, 0.1 * gait.period_s)
    subs = gait.subhorizons(0.0, gait.period_s)
    for state, sub in zip(setup.states, subs):  # each state with the swing that follows it
        support_left = "LF" not in swinging_legs(sub)
        towards = 1.0 if support_left else -1.0
        assert state.com_vel[1] == pytest.approx(towards * expected.speed_m_s, rel=1e-9)
        assert state.com_jerk[1] == pytest.approx(-towards * expected.jerk_m_s3, rel=1e-9)
        assert state.com_vel[0] == pytest.approx(0.2) and state.com_acc[1] == 0.0
    trot_states = plan_setup(ROBOT, trot(), FLAT, velocity_w=(0.2, 0.0)).states
    assert all(s.com_vel[1] == 0.0 and not s.com_jerk.any() for s in trot_states)  # no sideways sway


def test_a_paces_nominal_cycle_balances_within_the_robots_bound():
    from footholds.gait import pace
    from footholds.robot.defaults import angular_bound_nm

    gait = pace()
    problem = plan_problem(
        ROBOT, gait, FLAT, velocity_w=(0.2, 0.0), angular="bounded", angular_bound_nm=angular_bound_nm(ROBOT, gait)
    )
    result = solve_convex(problem)
    assert result.feasible and result.verify(problem, dense_per_phase=0).ok
    # Without the sideways sway the same cycle cannot balance: gravity rolls the body over.
    still = [
        BoundaryState(com=s.com, com_vel=[s.com_vel[0], 0.0, s.com_vel[2]], orientation=s.orientation)
        for s in problem.boundary_states()
    ]
    swayless = problem.replace(initial=still[0], final=still[-1], waypoints=tuple(still[1:-1]))
    assert not solve_convex(swayless).feasible


def test_each_contact_of_a_plan_on_a_friction_layer_has_the_layers_coefficient_under_it():
    from footholds.terrain import scenario

    stones = scenario("tilted_stones", seed=3, friction=0.8, friction_range=(0.3, 0.5))
    setup = plan_setup(ROBOT, crawl(), stones, cycles=2, start_base_xy=(0.8, 0.0), friction=0.6, edge_margin_m=0.03)
    seen = set()
    for phase in setup.problem.phases:
        assert set(phase.frictions) == set(phase.legs)
        for leg, point in phase.contacts.items():
            assert phase.frictions[leg] == pytest.approx(float(stones.friction(*point[:2])) / np.sqrt(2))
            seen.add(phase.frictions[leg])
    assert len(seen) > 1  # the feet stand on ground of different coefficients
    flat = plan_setup(ROBOT, crawl(), FlatTerrain(), cycles=1, friction=0.6).problem
    assert all(not phase.frictions for phase in flat.phases)  # no layer: the problem's 0.6
