"""The legs' collision capsules: fitted to the URDF's shapes, moving with the leg."""

from __future__ import annotations

import numpy as np
import pytest

from footholds import RobotModelError
from footholds.robot import ROBOTS, load
from footholds.robot.collision import Capsule, fit_capsule
from footholds.robot.kinematics import capsule_segments, leg_forward_kinematics, leg_knee_position

pytest.importorskip("example_robot_data")


def test_hyq_s_shank_capsule_is_its_urdf_cylinder():
    shank = next(c for c in load("hyq").legs["LF"].capsules if c.link == "shank")
    assert shank.radius_m == pytest.approx(0.02, abs=1e-6)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_every_leg_has_thigh_and_shank_capsules_of_a_plausible_size(name):
    robot = load(name)
    for leg in robot.legs.values():
        links = [c.link for c in leg.capsules]
        assert "thigh" in links and "shank" in links and links == sorted(links, key=["thigh", "shank"].index)
        for capsule in leg.capsules:
            length = np.linalg.norm(np.subtract(capsule.end_in_base_zero, capsule.start_in_base_zero))
            assert 0.0 < capsule.radius_m < 0.25 * leg.leg_length_m
            assert length + 2 * capsule.radius_m < 1.2 * leg.leg_length_m
        for link, segment_m in (("thigh", leg.upper_leg_m), ("shank", leg.lower_leg_m)):
            ends = np.array(
                [p for c in leg.capsules if c.link == link for p in (c.start_in_base_zero, c.end_in_base_zero)]
            )
            spread = np.max(np.linalg.norm(ends[:, None] - ends[None], axis=-1))
            assert spread > 0.3 * segment_m  # the shapes cover the segment, not a point of it
        foot = leg.foot_in_base_zero
        for capsule in leg.capsules:  # the foot sphere, not a capsule, is what touches the ground
            for point in (capsule.start_in_base_zero, capsule.end_in_base_zero):
                assert np.linalg.norm(np.subtract(point, foot)) >= robot.foot_radius_m + capsule.radius_m - 1e-9


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_capsules_move_with_their_links(name):
    leg = load(name).legs["RH"]
    q = np.random.default_rng(5).uniform(
        np.maximum(leg.joint_lower_rad, -3), np.minimum(leg.joint_upper_rad, 3), (6, 3)
    )
    segments = capsule_segments(leg, q)
    shank_a, shank_b, _ = segments[-1]
    knee, foot = leg_knee_position(leg, q), leg_forward_kinematics(leg, q)
    zero = capsule_segments(leg, np.zeros(3))
    for (a, b, _), (a0, b0, _) in zip(segments, zero):
        np.testing.assert_allclose(np.linalg.norm(b - a, axis=-1), np.linalg.norm(b0 - a0), atol=1e-12)  # rigid
    # The shank is fixed to the knee-to-foot link: its distances to knee and foot never change.
    for point, point0 in ((shank_a, zero[-1][0]), (shank_b, zero[-1][1])):
        d_knee0 = np.linalg.norm(point0 - leg_knee_position(leg, np.zeros(3)))
        d_foot0 = np.linalg.norm(point0 - leg_forward_kinematics(leg, np.zeros(3)))
        np.testing.assert_allclose(np.linalg.norm(point - knee, axis=-1), d_knee0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(point - foot, axis=-1), d_foot0, atol=1e-12)


def test_a_housing_at_one_end_does_not_widen_the_whole_capsule():
    t = np.linspace(0.0, 0.3, 31)
    angle = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    tube = np.array([[0.02 * np.cos(a), 0.02 * np.sin(a), -z] for z in t for a in angle])
    housing = np.array([[0.06 * np.cos(a), 0.06 * np.sin(a), -z] for z in t[:4] for a in angle])
    start, end, radius = fit_capsule(np.vstack([tube, housing]))
    assert radius == pytest.approx(0.02, abs=2e-3)
    assert abs(start[2] - end[2]) > 0.2


def test_a_capsule_must_have_a_known_link_and_a_positive_radius():
    with pytest.raises(RobotModelError, match="link"):
        Capsule("tail", (0, 0, 0), (0, 0, -1), 0.1)
    with pytest.raises(RobotModelError, match="radius_m"):
        Capsule("shank", (0, 0, 0), (0, 0, -1), 0.0)
