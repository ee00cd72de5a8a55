"""Analytic leg kinematics of the HyQ-type leg: forward kinematics against pinocchio, and the
inverse kinematics as the inverse of leg_forward_kinematics."""

import numpy as np
import pytest

from footholds.robot import LEG_NAMES, from_parameters, leg_forward_kinematics, load
from footholds.robot.kinematics import leg_inverse_kinematics, leg_jacobian, leg_knee_position, link_points
from helpers import SIGN_Y

# --- forward kinematics against pinocchio ----------------------------------------------------


def joint_q_index(model, leg: str) -> list[int]:
    return [model.joints[model.getJointId(f"{leg.lower()}_{j}_joint")].idx_q for j in ("haa", "hfe", "kfe")]


def test_analytic_foot_kinematics_equals_pinocchio_on_random_configurations(robot, pinocchio_model):
    pin = pytest.importorskip("pinocchio")
    model, data = pinocchio_model
    rng = np.random.default_rng(20220523)
    foot_ids = {leg: model.getFrameId(f"{leg.lower()}_foot") for leg in LEG_NAMES}
    for _ in range(20):
        q = pin.neutral(model)
        q_legs = {}
        for name, leg in robot.legs.items():
            q_legs[name] = rng.uniform(leg.joint_lower_rad, leg.joint_upper_rad)
            q[joint_q_index(model, name)] = q_legs[name]
        pin.framesForwardKinematics(model, data, q)
        for name, leg in robot.legs.items():
            p_pin = data.oMf[foot_ids[name]].translation
            np.testing.assert_allclose(leg_forward_kinematics(leg, q_legs[name]), p_pin, rtol=0, atol=1e-9)


def test_analytic_kinematics_reproduces_the_stored_standing_feet(robot):
    for leg in robot.legs.values():
        np.testing.assert_allclose(
            leg_forward_kinematics(leg, leg.standing_joints_rad), leg.foot_in_base_standing, atol=1e-9
        )


def test_batched_kinematics_equals_one_configuration_at_a_time(robot):
    leg = robot.legs["RH"]
    q = np.random.default_rng(1).uniform(leg.joint_lower_rad, leg.joint_upper_rad, size=(7, 3))
    expected = np.array([leg_forward_kinematics(leg, qi) for qi in q])
    np.testing.assert_allclose(leg_forward_kinematics(leg, q), expected, atol=1e-15)


def test_batched_jacobians_and_link_points_equal_one_configuration_at_a_time(robot):
    leg = robot.legs["LF"]
    q = np.random.default_rng(2).uniform(leg.joint_lower_rad, leg.joint_upper_rad, size=(5, 3))
    points = [[0.1, -0.05, 0.2], [0.0, 0.0, -0.3]]
    for joint in range(3):
        batched = link_points(leg, joint, points, q)
        assert batched.shape == (5, 2, 3)
        np.testing.assert_allclose(batched, [link_points(leg, joint, points, qi) for qi in q], atol=1e-15)
    np.testing.assert_allclose(leg_jacobian(leg, q), [leg_jacobian(leg, qi) for qi in q], atol=1e-15)


def test_negative_haa_abducts_left_and_right_legs_alike(robot):
    for name, leg in robot.legs.items():
        q = leg.standing_joints_rad.copy()
        q_out = q + [-0.1, 0.0, 0.0]
        outward = (leg_forward_kinematics(leg, q_out)[1] - leg_forward_kinematics(leg, q)[1]) * SIGN_Y[name]
        assert outward > 0.0


# --- inverse kinematics -------------------------------------------------------------------------


ROBOT = from_parameters()  # HyQ's numbers, no URDF needed


LEGS = [ROBOT.legs[name] for name in LEG_NAMES]


def _reach_m(leg) -> float:
    return leg.haa_to_hfe_m + leg.upper_leg_m + leg.lower_leg_m


@pytest.mark.parametrize("name", LEG_NAMES)
def test_forward_of_inverse_recovers_random_reachable_points(name):
    leg = ROBOT.legs[name]
    rng = np.random.default_rng(1)
    points = leg.hip_in_base + rng.uniform([-0.7, -0.7, -0.8], [0.7, 0.7, 0.3], (20_000, 3))
    joints, reachable = leg_inverse_kinematics(leg, points)
    assert reachable.sum() > 1000  # the box covers much of the workspace
    np.testing.assert_allclose(leg_forward_kinematics(leg, joints[reachable]), points[reachable], atol=1e-9)
    q = joints[reachable]
    assert np.all((q >= leg.joint_lower_rad) & (q <= leg.joint_upper_rad))


@pytest.mark.parametrize("name", LEG_NAMES)
def test_outside_the_limits_the_returned_angles_still_reach_the_point(name):
    leg = ROBOT.legs[name]
    rng = np.random.default_rng(2)
    points = leg.hip_in_base + rng.uniform(-0.6, 0.6, (5000, 3))
    joints, reachable = leg_inverse_kinematics(leg, points)
    solved = ~np.isnan(joints).any(axis=1)
    assert np.any(solved & ~reachable)  # some points are in the workspace but not the limits
    np.testing.assert_allclose(leg_forward_kinematics(leg, joints[solved]), points[solved], atol=1e-9)


@pytest.mark.parametrize("name", LEG_NAMES)
def test_inverse_of_forward_recovers_random_joint_angles_within_limits(name):
    leg = ROBOT.legs[name]
    rng = np.random.default_rng(3)
    q = rng.uniform(leg.joint_lower_rad, leg.joint_upper_rad, (5000, 3))
    joints, reachable = leg_inverse_kinematics(leg, leg_forward_kinematics(leg, q))
    assert reachable.all()
    np.testing.assert_allclose(joints, q, atol=1e-9)


@pytest.mark.parametrize("name", LEG_NAMES)
def test_points_beyond_the_sum_of_the_segment_lengths_are_unreachable(name):
    leg = ROBOT.legs[name]
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(2000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    distances = _reach_m(leg) * rng.uniform(1.0 + 1e-6, 2.0, (2000, 1))
    joints, reachable = leg_inverse_kinematics(leg, leg.hip_in_base + distances * directions)
    assert not reachable.any()
    assert np.isnan(joints).all()


@pytest.mark.parametrize("name", LEG_NAMES)
def test_a_point_at_the_knee_is_too_close_to_reach(name):
    leg = ROBOT.legs[name]
    knee = leg_knee_position(leg, leg.standing_joints_rad)  # |l1 - l2| = 4 mm from the HFE joint only
    _, reachable = leg_inverse_kinematics(leg, knee)
    assert not reachable


@pytest.mark.parametrize("name", LEG_NAMES)
def test_the_standing_pose_is_reachable_and_recovered(name):
    leg = ROBOT.legs[name]
    joints, reachable = leg_inverse_kinematics(leg, leg.foot_in_base_standing)
    assert reachable.shape == () and bool(reachable)
    assert joints.shape == (3,)
    np.testing.assert_allclose(joints, leg.standing_joints_rad, atol=1e-12)


def _hfe_and_leg_plane_z(leg, joints):
    """HFE joint position [m] and the leg plane's "up" axis, both in the base frame, per posture."""
    a = joints[:, 0] * leg.joint_axis_signs[0]
    up = np.stack([np.zeros_like(a), -np.sin(a), np.cos(a)], axis=1)
    return leg.hip_in_base - leg.haa_to_hfe_m * up, up


def test_front_knees_point_backwards_and_hind_knees_forwards():
    rng = np.random.default_rng(5)
    for name, sign in zip(LEG_NAMES, (-1.0, -1.0, 1.0, 1.0)):  # LF, RF, LH, RH
        leg = ROBOT.legs[name]
        q = rng.uniform(leg.joint_lower_rad, leg.joint_upper_rad, (500, 3))
        joints, _ = leg_inverse_kinematics(leg, leg_forward_kinematics(leg, q))
        knee, foot = leg_knee_position(leg, joints), leg_forward_kinematics(leg, joints)
        hfe, up = _hfe_and_leg_plane_z(leg, joints)
        # In the leg plane (x forward, z up), the side of the HFE→foot line the knee lies on.
        f, k = foot - hfe, knee - hfe
        side = f[:, 0] * np.sum(k * up, axis=1) - np.sum(f * up, axis=1) * k[:, 0]
        assert np.all(np.sign(side) == sign), name


def test_a_joint_margin_rejects_postures_near_the_limits():
    leg = ROBOT.legs["LF"]
    q = leg.standing_joints_rad.copy()
    q[2] = leg.joint_upper_rad[2] - 0.02  # knee 0.02 rad from its stretched limit
    point = leg_forward_kinematics(leg, q)
    assert bool(leg_inverse_kinematics(leg, point)[1])
    assert bool(leg_inverse_kinematics(leg, point, joint_margin_rad=0.01)[1])
    assert not bool(leg_inverse_kinematics(leg, point, joint_margin_rad=0.05)[1])


def test_left_and_right_legs_mirror_each_other():
    rng = np.random.default_rng(6)
    for left, right in (("LF", "RF"), ("LH", "RH")):
        q = rng.uniform(ROBOT.legs[left].joint_lower_rad, ROBOT.legs[left].joint_upper_rad, (300, 3))
        points = leg_forward_kinematics(ROBOT.legs[left], q)
        mirrored = points * [1.0, -1.0, 1.0]
        q_left, ok_left = leg_inverse_kinematics(ROBOT.legs[left], points)
        q_right, ok_right = leg_inverse_kinematics(ROBOT.legs[right], mirrored)
        np.testing.assert_array_equal(ok_left, ok_right)
        np.testing.assert_allclose(q_right, q_left, atol=1e-9)  # HAA axes are mirrored too


def test_knee_is_one_upper_leg_from_the_hfe_joint_and_one_lower_leg_from_the_foot():
    rng = np.random.default_rng(7)
    for leg in LEGS:
        q = rng.uniform(leg.joint_lower_rad, leg.joint_upper_rad, (200, 3))
        knee, foot = leg_knee_position(leg, q), leg_forward_kinematics(leg, q)
        hfe, _ = _hfe_and_leg_plane_z(leg, q)
        np.testing.assert_allclose(np.linalg.norm(knee - hfe, axis=1), leg.upper_leg_m, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(foot - knee, axis=1), leg.lower_leg_m, atol=1e-12)


def test_inverse_kinematics_takes_one_point_or_a_batch():
    leg = ROBOT.legs["RH"]
    batch = np.repeat(leg.foot_in_base_standing[None], 4, axis=0)
    joints, reachable = leg_inverse_kinematics(leg, batch)
    assert joints.shape == (4, 3) and reachable.shape == (4,)
    with pytest.raises(ValueError, match="foot_in_base"):
        leg_inverse_kinematics(leg, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="joint_margin_rad"):
        leg_inverse_kinematics(leg, batch, joint_margin_rad=-0.1)


def test_non_finite_points_are_unreachable():
    leg = ROBOT.legs["LF"]
    joints, reachable = leg_inverse_kinematics(leg, [[np.nan, 0.0, -0.5], [0.4, 0.3, -0.6]])
    assert not reachable[0] and np.isnan(joints[0]).all()


def test_knee_matches_pinocchio():
    pin = pytest.importorskip("pinocchio")
    pytest.importorskip("example_robot_data")
    from footholds.robot import hyq

    robot = hyq()
    import example_robot_data

    loaded = example_robot_data.load("hyq")
    model, data = loaded.model, loaded.model.createData()
    rng = np.random.default_rng(8)
    q = pin.neutral(model)
    for name in LEG_NAMES:
        joint = model.getJointId(f"{name.lower()}_kfe_joint")
        leg = robot.legs[name]
        angles = rng.uniform(leg.joint_lower_rad, leg.joint_upper_rad)
        for k, j in enumerate(("haa", "hfe", "kfe")):
            q[model.joints[model.getJointId(f"{name.lower()}_{j}_joint")].idx_q] = angles[k]
        pin.forwardKinematics(model, data, q)
        np.testing.assert_allclose(leg_knee_position(leg, angles), data.oMi[joint].translation, atol=1e-9)


@pytest.mark.parametrize("name", ["hyq", "go2", "anymal_c", "solo12"])
def test_one_point_gets_the_joints_the_batched_inverse_kinematics_gives(name):
    pytest.importorskip("example_robot_data")
    robot = load(name)
    rng = np.random.default_rng(7)
    for leg in robot.legs.values():
        points = leg.foot_in_base_standing + rng.uniform(-0.6, 0.6, (150, 3)) * robot.leg_length_m
        joints, reachable = leg_inverse_kinematics(leg, points, joint_margin_rad=0.05)
        for point, expected, ok in zip(points, joints, reachable):
            one, one_ok = leg_inverse_kinematics(leg, point, joint_margin_rad=0.05)
            assert bool(one_ok) == bool(ok) and one.shape == (3,)
            np.testing.assert_allclose(one, expected, atol=1e-12)  # NaN where out of reach, in both
        assert reachable.any() and not reachable.all()  # the sample covers both
