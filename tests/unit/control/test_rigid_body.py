"""The controller's rigid-body model: the joint order, the feet at every robot's foot centres, the
mass matrix, the feet's drift acceleration.

Independent checks use pinocchio directly rather than the model's own RobotState, so a wrong
joint map or sign shows up."""

import numpy as np
import pinocchio as pin
import pytest

from footholds.control import JOINT_NAMES, RigidBodyModel, joint_names
from footholds.robot import LEG_NAMES, ROBOTS, leg_forward_kinematics, load
from helpers import standing, tilted_state


def test_joint_names_map_to_pinocchio_joints_by_name(wbc):
    rb = wbc.rigid_body
    legs, joints = ("LF", "RF", "LH", "RH"), ("haa", "hfe", "kfe")
    assert tuple(f"{leg.lower()}_{j}_joint" for leg in legs for j in joints) == JOINT_NAMES
    q = rb.configuration((0.1, 0.2, 0.3), (0.0, 0.0, 0.0, 1.0), np.arange(12.0))
    v = rb.velocity((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 10.0 + np.arange(12.0))
    for i, name in enumerate(JOINT_NAMES):
        joint = rb.model.joints[rb.model.getJointId(name)]
        assert q[joint.idx_q] == i and v[joint.idx_v] == 10.0 + i
    state = rb.evaluate(q, v)
    np.testing.assert_array_equal(state.joint_pos_rad, np.arange(12.0))
    np.testing.assert_array_equal(state.joint_vel_rad_s, 10.0 + np.arange(12.0))
    # Each foot moves with its own leg's joints only (the leg columns are the right ones).
    for leg in LEG_NAMES:
        jacobian = state.foot_jacobians_w[leg]
        others = [c for c in range(6, rb.model.nv) if c not in rb.leg_idx_v[leg]]
        assert np.all(jacobian[:, others] == 0.0) and np.linalg.matrix_rank(jacobian[:, rb.leg_idx_v[leg]]) == 3


def test_joint_names_equal_the_simulators_if_present():
    sim_model = pytest.importorskip("footholds.sim.model")
    assert tuple(sim_model.JOINT_NAMES) == JOINT_NAMES


def test_mass_matrix_from_the_state_is_symmetric(wbc):
    rng = np.random.default_rng(1)
    q, _, _ = standing(wbc)
    state = wbc.rigid_body.evaluate(q, rng.normal(size=wbc.rigid_body.model.nv))
    np.testing.assert_allclose(state.mass_matrix, state.mass_matrix.T, atol=1e-12)
    upper = pin.crba(wbc.rigid_body.model, wbc.rigid_body.model.createData(), q)  # crba fills the upper triangle
    np.testing.assert_allclose(np.triu(state.mass_matrix), np.triu(upper), atol=1e-12)


def test_foot_drift_acceleration_matches_finite_differences(wbc):
    q, v, state = tilted_state(wbc)
    rb = wbc.rigid_body
    drift = rb.feet_drift_acceleration_w(state)
    dt = 1e-6
    for leg in LEG_NAMES:
        # With v constant, d/dt (J(q) v) at q(t) = q ⊕ t v.
        after = rb.evaluate(pin.integrate(rb.model, q, v * dt), v).foot_jacobians_w[leg] @ v
        before = rb.evaluate(pin.integrate(rb.model, q, -v * dt), v).foot_jacobians_w[leg] @ v
        np.testing.assert_allclose(drift[leg], (after - before) / (2 * dt), atol=1e-5)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_every_robots_feet_are_its_foot_centres_and_its_joints_the_simulators(name):
    pytest.importorskip("example_robot_data")
    robot = load(name)
    rb = RigidBodyModel(robot)
    assert rb.joint_names == joint_names(robot) == tuple(n for leg in LEG_NAMES for n in robot.joint_names[leg])
    sim_model = pytest.importorskip("footholds.sim.model")
    assert sim_model.joint_names(robot) == rb.joint_names
    rng = np.random.default_rng(2)
    for _ in range(3):  # any base pose and joints: the foot centre moves with the KFE joint's link
        joints = np.concatenate(
            [rng.uniform(robot.legs[leg].joint_lower_rad, robot.legs[leg].joint_upper_rad) for leg in LEG_NAMES]
        )
        rotation = pin.Quaternion(pin.exp3(rng.normal(size=3))).normalized()
        q = rb.configuration(rng.normal(size=3), rotation.coeffs(), joints)
        state = rb.evaluate(q, np.zeros(rb.model.nv))
        for k, leg in enumerate(LEG_NAMES):
            expected = state.base_pos_w + state.R_base_to_world @ leg_forward_kinematics(
                robot.legs[leg], joints[3 * k : 3 * k + 3]
            )
            np.testing.assert_allclose(state.feet_w[leg], expected, atol=1e-9, err_msg=f"{name} {leg}")
