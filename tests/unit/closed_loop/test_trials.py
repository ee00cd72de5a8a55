"""Randomized closed-loop trials: reproducible setups within their ranges, scaled to the robot."""

import math

import pytest

from footholds import ProblemError
from footholds.closed_loop import PlannerSettings
from footholds.closed_loop.metrics import stairs_clear_m, stairs_goal_x_m
from footholds.closed_loop.trials import crossing_time_s, draw, run_trials
from footholds.robot import load, robot_defaults
from footholds.terrain import StairsTerrain


def test_randomized_trials_draw_reproducible_setups_within_their_ranges():
    setups = [draw(seed, 44.0) for seed in range(50)]
    assert draw(7, 44.0) == setups[7]  # seeded
    assert all(
        0.5 <= s.friction <= 1.0
        and 0.06 <= s.step_height_m <= 0.10
        and 0.24 <= s.tread_m <= 0.36
        and abs(s.push_force_n) <= 50.0
        and 1.0 <= s.push_time_s <= 42.0
        for s in setups
    )
    assert len({round(s.friction, 6) for s in setups}) == 50


def test_hyqs_trials_are_the_papers_and_another_robots_are_scaled(robot):
    assert all(draw(seed, 48.0, robot) == draw(seed, 48.0) for seed in range(5))
    assert crossing_time_s(StairsTerrain(), robot) == crossing_time_s(StairsTerrain()) == 48.0
    pytest.importorskip("example_robot_data")
    go2 = load("go2")
    s, mass = robot_defaults(go2).length_scale, go2.mass_kg / robot.mass_kg
    for seed in range(20):
        hyq_setup, go2_setup = draw(seed, 48.0), draw(seed, 48.0, go2)
        assert go2_setup.friction == hyq_setup.friction
        assert go2_setup.step_height_m == pytest.approx(hyq_setup.step_height_m * s)
        assert go2_setup.tread_m == pytest.approx(hyq_setup.tread_m * s)
        assert go2_setup.push_force_n == pytest.approx(hyq_setup.push_force_n * mass * math.sqrt(s), rel=1e-3)
    # The same number of gait periods crosses the scaled stairs: Froude similarity.
    stairs = robot_defaults(go2).stairs()
    assert crossing_time_s(stairs, go2) / robot_defaults(go2).crawl_period_s == pytest.approx(12.0)


def test_the_stairs_goal_is_a_robot_length_past_the_last_riser(robot):
    stairs = StairsTerrain()
    assert stairs_goal_x_m(stairs) == stairs_goal_x_m(stairs, robot=robot) == stairs.risers_x_m[-1] + 0.5
    pytest.importorskip("example_robot_data")
    solo = load("solo12")
    assert stairs_clear_m(solo) == pytest.approx(0.5 * robot_defaults(solo).length_scale, abs=1e-3)


def test_a_faster_gait_gets_the_time_its_speed_needs_in_whole_periods(robot):
    stairs = StairsTerrain()
    trot = robot_defaults(robot).gait("trot")
    time_s = crossing_time_s(stairs, robot, trot, 0.3)
    distance_m = stairs_goal_x_m(stairs, robot=robot) - robot_defaults(robot).stairs_start_x_m
    assert time_s / trot.period_s == pytest.approx(round(time_s / trot.period_s))
    assert distance_m / 0.3 * 1.05 <= time_s < distance_m / 0.3 * 1.05 + trot.period_s
    assert crossing_time_s(stairs, robot, robot_defaults(robot).gait("crawl"), 0.05) == 48.0


def test_an_unknown_trial_scenario_is_named(robot):
    with pytest.raises(ProblemError) as error:
        run_trials(robot, None, PlannerSettings(), 1, scenario="gap")
    assert error.value.field == "scenario"


def test_a_stones_trial_draws_its_friction_low_and_the_rest_as_on_the_stairs(robot):
    from footholds.closed_loop.trials import FRICTION_RANGES, stones_course

    stairs, stones = draw(7, 40.0, robot, "stairs"), draw(7, 40.0, robot, "tilted_stones")
    low, high = FRICTION_RANGES["tilted_stones"]
    assert low <= stones.friction <= high and stones.friction != stairs.friction
    assert (stones.push_force_n, stones.push_time_s, stones.step_height_m) == (
        stairs.push_force_n,
        stairs.push_time_s,
        stairs.step_height_m,
    )
    gait = robot_defaults(robot).gait("crawl")
    course = stones_course(robot, gait, 0.05, seed=7, friction=stones.friction)
    front = max(p[0] for p in robot.standing_feet_in_base().values())
    layer = course.terrain
    assert layer.friction(course.start_x_m + front, 0.3) == stones.friction  # the platforms' coefficient
    on_stones = layer.friction_layer[layer.heights_m > -0.1 * robot_defaults(robot).length_scale]
    assert low <= on_stones.min() < on_stones.max() <= high  # each stone its own, in the range
    assert course.terrain.height(course.start_x_m + front, 0.3) == 0.0  # the front feet start on the platform
    assert course.terrain.height(course.goal_x_m, 0.3) == 0.0  # arriving: the base over the end platform
    assert course.duration_s % gait.period_s == pytest.approx(0.0, abs=1e-9)
    assert course.duration_s >= (course.goal_x_m - course.start_x_m) / 0.05


def test_a_stones_trials_every_stone_is_tilted_at_least_its_least_tilt(robot):
    from footholds.closed_loop.trials import STONES_MIN_TILT_DEG, stones_course

    s = robot_defaults(robot).length_scale
    gait = robot_defaults(robot).gait("crawl")
    tilts = {}
    for least in (STONES_MIN_TILT_DEG, 0.0):
        course = stones_course(robot, gait, 0.05, seed=7, min_tilt_deg=least)
        first = 0.6 * s + 0.04 * s + 0.08 * s  # the first column's centre: start, gap, half a stone
        centres = [(first + k * 0.2 * s, (m + 0.5) * 0.2 * s) for k in range(4) for m in (-2, -1, 0, 1)]
        normals = course.terrain.normal([x for x, _ in centres], [y for _, y in centres])
        tilts[least] = [math.degrees(math.acos(n[2])) for n in normals]
    assert min(tilts[STONES_MIN_TILT_DEG]) >= STONES_MIN_TILT_DEG - 0.5 and max(tilts[STONES_MIN_TILT_DEG]) <= 28.5
    assert min(tilts[0.0]) < STONES_MIN_TILT_DEG  # from 0 degrees some are flatter
