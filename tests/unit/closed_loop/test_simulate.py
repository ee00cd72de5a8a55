"""The closed loop's state estimate (noise that keeps a unit quaternion and has the asked spread),
its robot-scaled thresholds, the split of its wall time, and the orientation noise as scipy's
rotations compose."""

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footholds.closed_loop import LoopSettings, metrics, run_closed_loop
from footholds.closed_loop.simulate import (
    MIN_BASE_HEIGHT_M,
    SWING_CLEARANCE_M,
    LoopTiming,
    fall_height_m,
    noisy_state,
    swing_clearance_m,
)
from footholds.robot import ROBOTS, load, robot_defaults
from footholds.terrain import scenario


def test_state_noise_keeps_a_unit_quaternion_and_has_the_asked_spread():
    rng = np.random.default_rng(0)
    q, v = np.r_[0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 1.0, np.zeros(12)], np.zeros(18)
    draws = [noisy_state(q, v, (0.002, 0.005, 0.01, 0.02), rng) for _ in range(2000)]
    np.testing.assert_allclose([np.linalg.norm(a[3:7]) for a, _ in draws], 1.0, atol=1e-12)
    assert np.std([a[0] for a, _ in draws]) == pytest.approx(0.002, rel=0.1)
    assert np.std([b[4] for _, b in draws]) == pytest.approx(0.02, rel=0.1)
    assert np.std([2 * a[3] for a, _ in draws]) == pytest.approx(0.005, rel=0.1)  # roll ~ 2 q_x


def test_the_orientation_noise_turns_the_quaternion_as_scipy_composes_rotations():
    for sigma_rad in (1e-5, 0.005, 0.5):
        q = np.r_[0.0, 0.0, 0.6, Rotation.random(random_state=3).as_quat(), np.zeros(12)]
        noisy, _ = noisy_state(q, np.zeros(18), (0.0, sigma_rad, 0.0, 0.0), np.random.default_rng(1))
        turn = Rotation.from_rotvec(np.random.default_rng(1).normal(0.0, sigma_rad, (2, 3))[1])  # the same draws
        expected = (turn * Rotation.from_quat(q[3:7])).as_quat()
        assert min(np.abs(noisy[3:7] - expected).max(), np.abs(noisy[3:7] + expected).max()) < 1e-14


def test_the_fall_height_and_the_swing_clearance_scale_with_the_leg(robot):
    assert fall_height_m(robot) == MIN_BASE_HEIGHT_M == 0.3
    assert swing_clearance_m(robot) == SWING_CLEARANCE_M == 0.08
    pytest.importorskip("example_robot_data")
    for name in ROBOTS:
        other = load(name)
        s = robot_defaults(other).length_scale
        assert fall_height_m(other) == pytest.approx(0.3 * s, abs=1e-3)
        assert 0.4 < fall_height_m(other) / other.standing_base_height_m < 0.7  # about half its standing height
        assert swing_clearance_m(other) == pytest.approx(robot_defaults(other).stairs_step_height_m, abs=1e-3)


def test_the_wall_time_split_has_every_part_non_negative_and_within_the_wall_time(robot):
    result = run_closed_loop(robot, None, scenario("flat"), loop=LoopSettings(duration_s=0.2, settle_s=0.1))
    split = result.timing.as_dict()
    assert set(split) == {f.name for f in dataclasses.fields(LoopTiming)}
    assert all(seconds >= 0.0 for seconds in split.values())
    assert result.timing.total_s == pytest.approx(sum(split.values()))
    assert result.timing.total_s <= result.wall_time_s
    assert metrics(result)["loop_time_split_s"] == split


def test_stance_feet_push_on_the_terrain_normal_under_them():
    from footholds.closed_loop.simulate import stance_normals

    feet = {leg: np.array([1.0 + 0.2 * i, 0.3, 0.0]) for i, leg in enumerate(("LF", "RF", "LH", "RH"))}
    stance = {"LF": True, "RF": False, "LH": True, "RH": True}
    assert stance_normals(scenario("flat"), stance, feet) is None  # every normal +z: the controller's default
    stones = scenario("tilted_stones", seed=2)
    normals = stance_normals(stones, stance, feet)
    assert set(normals) == {"LF", "LH", "RH"}
    for leg, n in normals.items():
        np.testing.assert_allclose(n, stones.normal(*feet[leg][:2]))


def test_the_planner_reads_the_terrains_friction_layer_unless_told():
    from footholds.closed_loop import PlannerSettings
    from footholds.closed_loop.planner import PLANNER_FRICTION

    stones = scenario("tilted_stones", friction=0.35, friction_range=None)
    assert PlannerSettings().for_terrain(stones).friction == pytest.approx(0.35 / np.sqrt(2))  # inside its cone
    assert PlannerSettings().for_terrain(scenario("flat")).friction == PLANNER_FRICTION
    assert PlannerSettings(friction=0.9).for_terrain(stones).friction == 0.9


def test_stance_feet_push_within_the_friction_layer_under_them():
    from footholds.closed_loop.simulate import stance_frictions

    stones = scenario("tilted_stones", seed=2, friction=0.8, friction_range=(0.3, 0.5))
    feet = {leg: np.array([0.7 + 0.2 * i, 0.1, 0.0]) for i, leg in enumerate(("LF", "RF", "LH", "RH"))}
    stance = {"LF": True, "RF": False, "LH": True, "RH": True}
    assert stance_frictions(scenario("flat"), stance, feet) is None  # no layer: the controller's own
    mus = stance_frictions(stones, stance, feet)
    assert set(mus) == {"LF", "LH", "RH"}
    for leg, mu in mus.items():
        assert mu == pytest.approx(float(stones.friction(*feet[leg][:2])) / np.sqrt(2))  # the inscribed pyramid
