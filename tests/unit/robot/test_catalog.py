"""Every quadruped of example-robot-data through load(): the same properties for each robot."""

from __future__ import annotations

import os

import numpy as np
import pytest

from footholds import RobotModelError
from footholds.robot import (
    ROBOTS,
    from_urdf,
    leg_forward_kinematics,
    leg_inverse_kinematics,
    leg_jacobian,
    leg_knee_position,
    load,
)

pin = pytest.importorskip("pinocchio")
erd = pytest.importorskip("example_robot_data")


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    return load(request.param)


@pytest.fixture(scope="module")
def pinocchio_model(robot):
    """The robot's pinocchio model as example-robot-data builds it (meshes included: built once)."""
    return erd.load(robot.name).model


def _sampled_joints(leg, n: int, seed: int) -> np.ndarray:
    lower, upper = np.maximum(leg.joint_lower_rad, -np.pi), np.minimum(leg.joint_upper_rad, np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, (n, 3))


def test_mass_inertia_and_com_are_pinocchio_s(robot, pinocchio_model):
    model = pinocchio_model
    assert robot.mass_kg == pytest.approx(pin.computeTotalMass(model), rel=1e-12)
    assert np.all(np.linalg.eigvalsh(robot.inertia_body) > 0.0)
    assert np.linalg.norm(robot.com_in_base[:2]) < 0.1  # the CoM sits inside the trunk


def test_legs_are_named_by_where_their_hips_are(robot):
    for name, leg in robot.legs.items():
        assert np.sign(leg.hip_in_base[0]) == (1.0 if name[1] == "F" else -1.0)
        assert np.sign(leg.hip_in_base[1]) == (1.0 if name[0] == "L" else -1.0)


def test_the_kinematics_matches_pinocchio_on_random_configurations(robot, pinocchio_model):
    model = pinocchio_model
    data = model.createData()
    fk_feet = {}
    for name, leg in robot.legs.items():
        fk_feet[name] = _sampled_joints(leg, 5, seed=len(name))
    for k in range(5):
        q = pin.neutral(model)
        for name in robot.legs:
            frame = model.getFrameId(robot.foot_frames[name])
            jid = model.frames[frame].parentJoint
            chain = []
            while jid > 1:
                chain.append(jid)
                jid = model.parents[jid]
            for j, value in zip(reversed(chain), fk_feet[name][k]):
                q[model.joints[j].idx_q] = value
        pin.forwardKinematics(model, data, q)
        for name, leg in robot.legs.items():
            frame = model.frames[model.getFrameId(robot.foot_frames[name])]
            kfe = frame.parentJoint
            knee = data.oMi[kfe].translation
            np.testing.assert_allclose(leg_knee_position(leg, fk_feet[name][k]), knee, atol=1e-9)
            # The foot centre is a fixed point of the shank: its distance to the knee never changes.
            foot = leg_forward_kinematics(leg, fk_feet[name][k])
            assert np.linalg.norm(foot - knee) == pytest.approx(leg.lower_leg_m, abs=1e-9)


def test_inverse_of_forward_recovers_the_foot_within_the_limits(robot):
    for leg in robot.legs.values():
        q = _sampled_joints(leg, 500, seed=7)
        points = leg_forward_kinematics(leg, q)
        joints, reachable = leg_inverse_kinematics(leg, points)
        inside = np.all((q >= leg.joint_lower_rad) & (q <= leg.joint_upper_rad), axis=1)
        assert np.all(reachable[inside])
        np.testing.assert_allclose(leg_forward_kinematics(leg, joints[reachable]), points[reachable], atol=1e-8)
        assert np.all((joints[reachable] >= leg.joint_lower_rad) & (joints[reachable] <= leg.joint_upper_rad))


def test_points_beyond_the_leg_s_reach_are_unreachable(robot):
    for leg in robot.legs.values():
        hfe = leg.joint_positions_in_base[1]
        reach = leg.haa_to_hfe_m + leg.leg_length_m
        _, reachable = leg_inverse_kinematics(leg, hfe + [0.0, 0.0, -1.05 * reach - 0.01])
        assert not bool(reachable)


def test_the_jacobian_is_the_derivative_of_the_forward_kinematics(robot):
    for leg in robot.legs.values():
        q = _sampled_joints(leg, 4, seed=11)
        step = 1e-6
        numeric = np.stack(
            [
                (leg_forward_kinematics(leg, q + step * e) - leg_forward_kinematics(leg, q - step * e)) / (2 * step)
                for e in np.eye(3)
            ],
            axis=-1,
        )
        np.testing.assert_allclose(leg_jacobian(leg, q), numeric, atol=1e-7)


def test_the_standing_feet_are_on_the_ground_below_their_hips(robot):
    lowest = min(leg.foot_in_base_standing[2] for leg in robot.legs.values())
    assert robot.standing_base_height_m == pytest.approx(robot.foot_radius_m - lowest, abs=1e-9)
    for leg in robot.legs.values():
        assert leg.foot_in_base_standing[2] - lowest < 0.02  # all four feet down, not one
        assert np.all(leg.standing_joints_rad >= leg.joint_lower_rad)
        assert np.all(leg.standing_joints_rad <= leg.joint_upper_rad)
        assert abs(leg.foot_in_base_standing[0] - leg.hip_in_base[0]) < 0.5 * leg.leg_length_m


def test_every_foot_has_a_radius(robot):
    assert 0.01 < robot.foot_radius_m < 0.05


def test_an_unknown_name_lists_the_known_robots():
    with pytest.raises(RobotModelError, match=r"one of \['a1', 'anymal'.*'spot'"):
        load("spot")


def test_a_robot_arm_is_not_a_quadruped_and_the_error_says_what_is_missing():
    from example_robot_data.robots_loader import ROBOTS as LOADERS

    with pytest.raises(RobotModelError, match=r"expected four foot links .*found \[\]; pass foot_frames"):
        from_urdf(LOADERS["ur5"]().df_path)


def test_a_two_joint_leg_is_named_with_the_joints_it_has():
    from example_robot_data.robots_loader import ROBOTS as LOADERS

    with pytest.raises(RobotModelError, match=r"leg LF: expected exactly 3 revolute joints .*FL_HFE.*FL_KFE"):
        from_urdf(LOADERS["solo8"]().df_path)


def test_near_the_standing_pose_the_inverse_kinematics_returns_the_standing_branch(robot):
    # Joints with ranges wider than a turn (Solo-12, ANYmal B) admit several equivalent angles and
    # both knee branches inside the limits: the solution is the one nearest the standing joints.
    rng = np.random.default_rng(2)
    for leg in robot.legs.values():
        q = leg.standing_joints_rad + rng.uniform(-0.1, 0.1, (20, 3))
        joints, reachable = leg_inverse_kinematics(leg, leg_forward_kinematics(leg, q))
        assert np.all(reachable)
        np.testing.assert_allclose(joints, q, atol=1e-7)


@pytest.mark.parametrize("name", ["hyq", "go2", "laikago", "solo12"])
def test_the_robots_files_are_the_ones_its_example_robot_data_loader_reads(name):
    from example_robot_data.robots_loader import ROBOTS as LOADERS

    from footholds.robot.catalog import robot_files

    loader = LOADERS[name]()  # builds the robot: the files it read are the reference
    srdf = getattr(loader, "srdf_path", None)
    assert robot_files(name) == (loader.df_path, srdf if srdf and os.path.isfile(srdf) else None)
