"""The commanded base motion: straight without a yaw rate, an arc with one."""

import math

import numpy as np
import pytest

from footholds import ProblemError
from footholds.gait import trot
from footholds.planning import plan_setup
from footholds.planning.nominal import reference_foothold
from footholds.planning.path import BasePath, CommandSchedule
from footholds.terrain import FlatTerrain


def test_without_a_yaw_rate_the_path_is_the_straight_line_bit_for_bit():
    path = BasePath((0.3, -0.1), (0.05, 0.02), 0.0, start_time_s=1.7)
    times = np.linspace(1.7, 9.3, 17)
    expected = np.array([0.3, -0.1]) + np.array([0.05, 0.02]) * (times - 1.7)[:, None]
    np.testing.assert_array_equal(path.xy_at(times), expected)
    assert path.yaw_at(5.0) == 0.0 and np.array_equal(path.velocity_at(5.0), [0.05, 0.02])


@pytest.mark.parametrize("rate", [0.3, -1.2, 1e-7])
def test_with_a_yaw_rate_the_base_runs_an_arc_at_the_commanded_speed(rate):
    path = BasePath((0.5, 0.2), (0.2, 0.0), rate, start_time_s=0.4, start_yaw_rad=0.1)
    times = np.linspace(0.4, 6.4, 6001)
    xy = path.xy_at(times)
    speed = np.linalg.norm(np.diff(xy, axis=0), axis=1) / np.diff(times)
    np.testing.assert_allclose(speed, 0.2, rtol=1e-6)  # the velocity turns, its size stays
    midpoints = 0.5 * (times[1:] + times[:-1])
    np.testing.assert_allclose(
        np.diff(xy, axis=0) / np.diff(times)[:, None], [path.velocity_at(t) for t in midpoints], atol=1e-6
    )
    assert path.yaw_at(6.4) == pytest.approx(0.1 + 6.0 * rate)
    later = path.advanced(3.0)
    np.testing.assert_allclose(later.xy_at(5.0), path.xy_at(5.0), atol=1e-12)
    assert later.yaw_at(5.0) == pytest.approx(path.yaw_at(5.0))


def test_a_full_turn_comes_back_to_the_start():
    rate = 0.5
    path = BasePath((1.0, 2.0), (0.3, 0.0), rate)
    np.testing.assert_allclose(path.xy_at(2 * math.pi / rate), [1.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(path.xy_at(math.pi / rate), [1.0, 2.0 + 2 * 0.3 / rate], atol=1e-12)  # the diameter


def test_a_bad_yaw_rate_is_named():
    with pytest.raises(ProblemError) as error:
        BasePath((0.0, 0.0), (0.1, 0.0), math.nan)
    assert error.value.field == "yaw_rate_rad_s"


def test_the_reference_generator_turns_the_foot_offsets_with_the_heading(robot):
    flat = FlatTerrain()
    straight = reference_foothold(robot, "LF", (0.0, 0.0), (0.0, 0.0), 0.36, flat)
    turned = reference_foothold(robot, "LF", (0.0, 0.0), (0.0, 0.0), 0.36, flat, base_yaw_rad=math.pi / 2)
    np.testing.assert_allclose(turned[:2], [-straight[1], straight[0]], atol=1e-12)  # a quarter turn
    turning = reference_foothold(robot, "LF", (0.0, 0.0), (0.0, 0.0), 0.36, flat, yaw_rate_rad_s=1.0)
    assert math.atan2(turning[1], turning[0]) == pytest.approx(math.atan2(straight[1], straight[0]) + 0.18)


def test_a_turning_trot_plans_its_way_points_on_the_heading(robot):
    setup = plan_setup(robot, trot(), FlatTerrain(), velocity_w=(0.2, 0.0), yaw_rate_rad_s=0.5, cycles=2)
    for t, state in zip(setup.state_times_s, setup.states):
        assert state.orientation[2] == pytest.approx(0.5 * t)
        assert state.orientation_rate[2] == pytest.approx(0.5)
        np.testing.assert_allclose(state.com_vel[:2], 0.2 * np.array([math.cos(0.5 * t), math.sin(0.5 * t)]))
    last = [e for e in setup.footholds_of("LF")][-1]
    base_w = setup.base_xy_at(last.touch_down_time_s)
    heading = math.atan2(*(last.foothold_w[:2] - base_w)[::-1])
    assert heading > math.atan2(robot.standing_feet_in_base()["LF"][1], robot.standing_feet_in_base()["LF"][0])


def test_velocity_steps_keep_the_path_continuous_and_step_the_velocity():
    steps = CommandSchedule.of([(0.0, 0.0, 0.0, 0.0), (2.0, 0.4, 0.0, 0.0), (6.0, 0.0, 0.0, 0.0)], (0.5, 0.0))
    np.testing.assert_allclose(
        steps.xy_at([1.0, 2.0, 4.0, 6.0, 8.0]), [[0.5, 0], [0.5, 0], [1.3, 0], [2.1, 0], [2.1, 0]]
    )
    assert [steps.velocity_at(t)[0] for t in (1.0, 3.0, 7.0)] == [0.0, 0.4, 0.0]


def test_a_turn_that_starts_later_keeps_the_heading_continuous():
    turn = CommandSchedule.of([(0.0, 0.2, 0.0, 0.0), (1.0, 0.2, 0.0, 0.5), (3.0, 0.2, 0.0, 0.0)])
    assert turn.yaw_at(1.0) == 0.0 and turn.yaw_at(2.0) == pytest.approx(0.5) and turn.yaw_at(5.0) == pytest.approx(1.0)
    np.testing.assert_allclose(turn.velocity_at(4.0), 0.2 * np.array([math.cos(1.0), math.sin(1.0)]))  # forward, turned
    before, after = turn.xy_at(3.0 - 1e-9), turn.xy_at(3.0 + 1e-9)
    np.testing.assert_allclose(before, after, atol=1e-9)
    moved = turn.advanced(2.0, (5.0, 5.0))
    np.testing.assert_allclose(moved.xy_at(4.0) - moved.xy_at(2.0), turn.xy_at(4.0) - turn.xy_at(2.0), atol=1e-12)


@pytest.mark.parametrize("commands", [[], [(0.0, 0.1, 0.0)], [(1.0, 0.1, 0.0, 0.0), (1.0, 0.2, 0.0, 0.0)], "fast"])
def test_bad_commands_are_named(commands):
    with pytest.raises(ProblemError) as error:
        CommandSchedule.of(commands)
    assert error.value.field == "commands"


def test_a_velocity_step_reaches_the_way_points_of_a_plan(robot):
    steps = CommandSchedule.of([(0.0, 0.0, 0.0, 0.0), (0.6, 0.3, 0.0, 0.0)])
    setup = plan_setup(robot, trot(), FlatTerrain(), base_path=steps, cycles=3)
    speeds = [state.com_vel[0] for state in setup.states]
    times = setup.state_times_s
    assert all(v == 0.0 for v, t in zip(speeds, times) if t < 0.6) and all(
        v == 0.3 for v, t in zip(speeds, times) if t >= 0.6
    )
    with pytest.raises(ProblemError) as error:
        plan_setup(robot, trot(), FlatTerrain(), base_path=(0.3, 0.0))
    assert error.value.field == "base_path"
