"""Defaults derived from the robot: HyQ gets the paper's numbers, every robot the same rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from footholds import ProblemError
from footholds.robot import ROBOTS, from_parameters, load, robot_defaults
from footholds.robot.defaults import (
    HYQ_MASS_KG,
    HYQ_MAX_NORMAL_FORCE_N,
    TOLERATED_TILT_RAD,
    angular_bound_nm,
    torque_limited_force_n,
)
from footholds.selection.geometric import GeometricSettings

pytest.importorskip("example_robot_data")


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    return load(request.param)


def test_hyq_gets_the_paper_s_numbers():
    hyq = load("hyq")
    d = robot_defaults(hyq)
    assert (d.max_normal_force_n, d.crawl_period_s, d.trot_period_s) == (1500.0, 4.0, 0.6)
    assert (d.step_length_m, d.velocity_m_s) == (0.2, pytest.approx(0.05))
    assert (d.patch_cells, d.patch_resolution_m) == (15, 0.02)
    assert (d.stairs_step_height_m, d.stairs_tread_m, d.stairs_start_x_m) == (0.08, 0.30, 0.35)
    assert GeometricSettings.for_robot(hyq) == GeometricSettings()
    stairs = d.scenario("stairs")
    assert (stairs.step_height_m, stairs.tread_m, stairs.landing_m, stairs.start_x_m) == (0.08, 0.3, 0.6, 0.8)


def test_hyq_from_parameters_gets_the_same_defaults_as_hyq_from_its_urdf():
    a, b = robot_defaults(from_parameters()), robot_defaults(load("hyq"))
    assert (a.max_normal_force_n, a.crawl_period_s, a.patch_cells) == (
        b.max_normal_force_n,
        b.crawl_period_s,
        b.patch_cells,
    )


def test_gait_timing_follows_froude_similarity(robot):
    d = robot_defaults(robot)
    s = robot.leg_length_m / 0.696
    assert d.crawl_period_s == pytest.approx(4.0 * math.sqrt(s), abs=0.005)
    assert d.step_length_m == pytest.approx(0.2 * s, abs=0.0005)
    froude = d.velocity_m_s**2 / (9.81 * robot.leg_length_m)
    assert froude == pytest.approx(0.05**2 / (9.81 * 0.696), rel=0.02)  # the same Froude number as HyQ's
    assert d.gait("crawl").period_s == d.crawl_period_s and d.gait("trot").period_s == d.trot_period_s
    assert d.gait("pace").period_s == d.trot_period_s and d.gait("pace").name == "pace"


def test_f_max_is_within_the_torque_limits_scaled_and_the_weight_multiple(robot):
    d = robot_defaults(robot)
    by_weight = HYQ_MAX_NORMAL_FORCE_N * robot.mass_kg / HYQ_MASS_KG
    assert d.max_normal_force_n <= by_weight + 0.05
    assert d.max_normal_force_n <= 2.32 * torque_limited_force_n(robot)
    assert d.max_normal_force_n > robot.mass_kg * 9.81 / 4.0  # more than a quarter of the weight per foot


def test_the_patch_spans_the_scaled_half_width_with_an_odd_number_of_cells(robot):
    d = robot_defaults(robot)
    s = robot.leg_length_m / 0.696
    assert d.patch_cells % 2 == 1
    assert (d.patch_cells // 2) * d.patch_resolution_m >= 0.14 * s - 1e-9
    assert d.patch_resolution_m == pytest.approx(0.02 * robot.foot_radius_m / 0.02175, abs=0.0005)


def test_the_stairs_scale_with_the_leg(robot):
    d = robot_defaults(robot)
    s = robot.leg_length_m / 0.696
    stairs = d.stairs()
    assert stairs.step_height_m == pytest.approx(0.08 * s, abs=0.0005)
    assert stairs.tread_m == pytest.approx(0.30 * s, abs=0.0005)
    assert d.stairs(step_height_m=0.05, tread_m=0.4).step_height_m == 0.05
    assert d.scenario("stairs", tread_m=0.5).tread_m == 0.5
    assert d.scenario("flat").name == "flat"


def test_an_unknown_gait_and_a_non_robot_are_rejected_by_name():
    with pytest.raises(ProblemError, match="gait"):
        robot_defaults(load("hyq")).gait("gallop")
    with pytest.raises(ProblemError, match="robot"):
        robot_defaults("hyq")


def test_the_angular_bound_is_a_tilt_within_one_swing_and_scales_with_the_inertia(robot):
    trot = robot_defaults(robot).gait("trot")
    bound = angular_bound_nm(robot, trot)
    swing_s = (1.0 - trot.duty_factor) * trot.period_s
    inertia_min = float(np.min(np.linalg.eigvalsh(robot.inertia_body)))
    assert bound == pytest.approx(2 * math.pi**2 * inertia_min * TOLERATED_TILT_RAD / swing_s**2, abs=0.005)
    assert angular_bound_nm(robot, trot, 2 * TOLERATED_TILT_RAD) == pytest.approx(2 * bound, abs=0.016)  # both rounded
