"""Swing trajectories: lift-off to foothold at rest at both ends, with clearance over the terrain."""

import numpy as np
import pytest

from footholds.control import swing_trajectory
from footholds.terrain import scenario


def test_swing_curve_starts_and_ends_at_the_points_at_rest():
    start, end = np.array([0.3, 0.2, 0.02]), np.array([0.55, 0.25, 0.1])
    curve = swing_trajectory(start, end, 0.4, 0.08)
    for t, point in ((0.0, start), (0.4, end)):
        pos, vel, acc = curve.at(t)
        np.testing.assert_allclose(pos, point, atol=1e-12)
        np.testing.assert_allclose(vel, 0.0, atol=1e-12)
        np.testing.assert_allclose(acc, 0.0, atol=1e-9)
    for t, point in ((-0.1, start), (0.5, end)):  # outside the swing: the end points at rest
        pos, vel, acc = curve.at(t)
        np.testing.assert_array_equal(pos, point)
        assert not np.any(vel) and not np.any(acc)
    assert curve.apex_z_m == pytest.approx(0.1 + 0.08)
    assert np.max(curve.at(np.linspace(0, 0.4, 401))[0][:, 2]) == pytest.approx(0.18, abs=1e-12)


def test_swing_curve_derivatives_match_finite_differences():
    curve = swing_trajectory([0.0, 0.0, 0.0], [0.3, -0.1, 0.08], 0.35, 0.06)
    t = np.linspace(0.01, 0.34, 56)  # not at T/2, where the jerk jumps (the acceleration does not)
    dt = 1e-6
    pos_p, vel_p, _ = curve.at(t + dt)
    pos_m, vel_m, _ = curve.at(t - dt)
    _, vel, acc = curve.at(t)
    np.testing.assert_allclose(vel, (pos_p - pos_m) / (2 * dt), atol=1e-6)
    np.testing.assert_allclose(acc, (vel_p - vel_m) / (2 * dt), atol=1e-4)


def test_swing_apex_clears_a_box_on_the_way_by_the_clearance():
    box = scenario("stairs", step_height_m=0.12, steps_up=1, landing_m=0.10, steps_down=1, start_x_m=0.8)
    start, end, clearance_m, radius_m = [0.62, 0.3, 0.02], [1.02, 0.3, 0.02], 0.05, 0.02
    curve = swing_trajectory(start, end, 0.4, clearance_m, box, foot_radius_m=radius_m)
    blind = swing_trajectory(start, end, 0.4, clearance_m)
    assert blind.apex_z_m == pytest.approx(0.07)  # without the terrain it would hit the box
    assert curve.apex_z_m == pytest.approx(0.12 + radius_m + clearance_m)
    pos, _, _ = curve.at(np.linspace(0.0, 0.4, 2001))
    ground = box.height(pos[:, 0], pos[:, 1])
    assert np.max(pos[:, 2]) == pytest.approx(0.12 + radius_m + clearance_m, abs=1e-9)
    assert np.all(pos[:, 2] - radius_m >= ground - 1e-12)  # the sphere never enters the terrain
    over_box = ground > 0.1
    assert np.all(pos[over_box, 2] - radius_m - 0.12 >= 0.5 * clearance_m)


def test_swing_up_a_stair_never_enters_the_step():
    stairs = scenario("stairs")  # riser at x = 0.8, tread 0.08 m
    radius_m = 0.02175
    start, end = [0.58, -0.3, radius_m], [0.95, -0.3, 0.08 + radius_m]
    curve = swing_trajectory(start, end, 0.35, 0.06, stairs, foot_radius_m=radius_m)
    pos, _, _ = curve.at(np.linspace(0.0, 0.35, 1401))
    assert np.all(pos[:, 2] - radius_m >= stairs.height(pos[:, 0], pos[:, 1]) - 1e-12)
    at_riser = np.argmin(np.abs(pos[:, 0] - 0.8))
    assert pos[at_riser, 2] - radius_m > 0.08 + 0.5 * 0.06


def test_swing_curve_target_feeds_the_controller(wbc):
    curve = swing_trajectory([0.4, 0.3, 0.0], [0.55, 0.3, 0.0], 0.3, 0.08)
    target = curve.target(0.15)
    pos, vel, acc = curve.at(0.15)
    np.testing.assert_array_equal(target.foot_pos_w, pos)
    np.testing.assert_array_equal(target.foot_vel_w, vel)
    np.testing.assert_array_equal(target.foot_acc_w, acc)


def test_one_time_gives_what_the_vectorized_curve_gives_and_the_target_without_acceleration():
    curve = swing_trajectory([0.1, 0.2, 0.03], [0.4, 0.15, 0.11], 0.4, 0.08)
    times = np.array([-0.05, 0.0, 0.03, 0.1, 0.2, 0.31, 0.4, 0.45])
    along = curve.at(times)
    for k, t in enumerate(times):
        for one, many in zip(curve.at(float(t)), along):
            np.testing.assert_array_equal(one, many[k])
    target = curve.target(0.1, acceleration=False)
    assert target.foot_acc_w is None
    np.testing.assert_array_equal(target.foot_pos_w, along[0][3])
    np.testing.assert_array_equal(curve.target(0.1).foot_acc_w, along[2][3])
