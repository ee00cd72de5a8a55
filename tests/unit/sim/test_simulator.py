"""HyQ in MuJoCo, stepped: world-frame state, a settled stance, contacts, torque limits and pushes;
a read-only state whose foot forces are MuJoCo's contact forces."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from footholds.feasibility.model.dynamics import rotation_zyx
from footholds.robot import LEG_NAMES
from footholds.sim import HyqSim
from footholds.sim.model import foot_geom_name
from footholds.terrain import scenario
from helpers import random_configuration

GRAVITY_M_S2 = 9.81


def pd_to_standing(sim, q0, seconds, kp=300.0, kd=10.0):
    for _ in range(round(seconds / sim.model.opt.timestep)):
        state = sim.state()
        sim.step(kp * (q0 - state.joint_pos) - kd * state.joint_vel)
    return sim.state()


def test_standing_feet_are_where_the_planner_puts_them(robot, flat_sim):
    flat_sim.reset((0.0, 0.0, robot.standing_base_height_m))
    state = flat_sim.state()
    for leg, foot_in_base in robot.standing_feet_in_base().items():
        np.testing.assert_allclose(state.foot_pos_w[leg], foot_in_base + state.base_pos_w, atol=1e-9)
    assert min(p[2] for p in state.foot_pos_w.values()) == pytest.approx(robot.foot_radius_m, abs=1e-9)


def test_base_angular_velocity_is_reported_in_the_world_frame(robot, flat_sim, pinocchio_model):
    model, data = pinocchio_model
    rng = np.random.default_rng(7)
    base_pos, rpy, joints = random_configuration(robot, rng)
    flat_sim.reset(base_pos, rpy, joints)
    R = rotation_zyx(rpy)
    omega_w, velocity_w, joint_vel = rng.normal(size=3), rng.normal(size=3), rng.normal(size=12)
    d = flat_sim.data
    d.qvel[:3], d.qvel[3:6] = velocity_w, R.T @ omega_w  # MuJoCo: world linear, body angular
    d.qvel[6:] = joint_vel  # the free joint comes first, then JOINT_NAMES (URDF order)
    flat_sim.forward()  # the test wrote MjData directly
    state = flat_sim.state()
    np.testing.assert_allclose(state.base_ang_vel_w, omega_w, atol=1e-12)
    np.testing.assert_allclose(state.base_lin_vel_w, velocity_w, atol=1e-12)
    # Independently of any frame bookkeeping: integrating the configuration for a short time
    # rotates the base by exp([omega_w]x dt) in the world frame.
    dt = 1e-6
    qpos = d.qpos.copy()
    mujoco.mj_integratePos(flat_sim.model, qpos, d.qvel, dt)
    R_next = np.zeros(9)
    mujoco.mju_quat2Mat(R_next, qpos[3:7])
    spin = (R_next.reshape(3, 3) @ R.T - np.eye(3)) / dt
    np.testing.assert_allclose([spin[2, 1], spin[0, 2], spin[1, 0]], omega_w, atol=1e-5)
    # pinocchio sees the same motion: the base twist in world axes and the CoM velocity.
    q, v = flat_sim.pinocchio_state(state)
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    twist = pin.getFrameVelocity(model, data, model.getFrameId("base_link"), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(twist.linear, velocity_w, atol=1e-9)
    np.testing.assert_allclose(twist.angular, omega_w, atol=1e-9)
    pin.centerOfMass(model, data, q, v)
    np.testing.assert_allclose(data.vcom[0], state.com_vel_w, atol=1e-9)


@pytest.mark.parametrize("name", ["flat", "stairs", "rough"])  # a plane, boxes, a height field under the feet
def test_dropped_robot_settles_on_four_feet_carrying_its_weight(robot, name):
    sim = HyqSim(robot, scenario(name))  # standing at x = 0, where every scenario is flat at z = 0
    sim.reset((0.0, 0.0, robot.standing_base_height_m + 0.02))
    q0 = sim.state().joint_pos.copy()  # the standing pose, the reset default
    state = pd_to_standing(sim, q0, seconds=1.0)
    assert all(state.foot_contact.values())
    assert not state.trunk_contact
    # Joint PD alone sags under the load (knees ~0.17 rad off at Kp = 300): ~3.7 cm low.
    assert abs(state.base_pos_w[2] - robot.standing_base_height_m) < 0.04
    total_force_n = np.sum(list(state.foot_force_w.values()), axis=0)
    weight_n = robot.mass_kg * GRAVITY_M_S2
    assert total_force_n[2] == pytest.approx(weight_n, rel=0.02)
    assert np.linalg.norm(total_force_n[:2]) < 0.02 * weight_n  # at rest: no net horizontal force
    for leg in LEG_NAMES:  # contact stiffness (solref 5 ms): the feet sink well under 2 mm
        assert robot.foot_radius_m - 0.002 < state.foot_pos_w[leg][2] < robot.foot_radius_m + 1e-4
        assert state.foot_force_w[leg][2] > 0.1 * weight_n
    assert np.all(sim.data.contact.friction[: sim.data.ncon, 0] == pytest.approx(0.8))


def test_a_lifted_foot_reports_no_contact_and_no_force(robot, flat_sim):
    flat_sim.reset((0.0, 0.0, robot.standing_base_height_m + 0.05))
    state = flat_sim.state()
    assert not any(state.foot_contact.values()) and not state.trunk_contact
    assert all(np.all(force == 0.0) for force in state.foot_force_w.values())


def test_trunk_on_the_ground_is_a_trunk_contact(robot, flat_sim):
    flat_sim.reset((0.0, 0.0, 0.08), base_rpy=(np.pi, 0.0, 0.0))  # upside down, trunk box 0.09 deep
    assert flat_sim.state().trunk_contact


def test_step_clips_torques_to_the_robot_limits(flat_sim):
    flat_sim.reset((0.0, 0.0, 1.0))
    wanted = np.array([1000.0, -1000.0, 149.0, -149.0, 150.0, -150.0, 151.0, -151.0, 0.0, 10.0, -1e9, 1e9])
    flat_sim.step(wanted)
    expected = np.clip(wanted, -150.0, 150.0)
    np.testing.assert_array_equal(flat_sim.data.ctrl, expected)
    np.testing.assert_allclose(flat_sim.data.actuator_force, expected)
    np.testing.assert_array_equal(flat_sim.torque_limit_nm, 150.0)


def test_a_push_adds_its_impulse_to_the_momentum(robot):
    sim = HyqSim(robot, scenario("flat"))
    sim.model.opt.gravity[:] = 0.0  # floating: the push is the only external force
    sim.reset((0.0, 0.0, 2.0))
    force_w, duration_s = np.array([120.0, -60.0, 30.0]), 0.05
    sim.apply_push(force_w, duration_s)
    sim.step(np.zeros(12), n=100)
    mass_kg = float(np.sum(sim.model.body_mass))
    # The push turns the robot too; the discrete integration then conserves momentum to O(dt).
    # One physics step more or less of push would be 2 % off.
    np.testing.assert_allclose(sim.state().com_vel_w, force_w * duration_s / mass_kg, rtol=1e-3)
    assert np.all(sim.data.xfrc_applied == 0.0)


def test_a_stepped_state_is_read_only_and_its_foot_forces_are_mujocos_contact_forces(robot, flat_sim):
    flat_sim.reset((0.0, 0.0, robot.standing_base_height_m + 0.005))
    q0 = np.concatenate([robot.legs[leg].standing_joints_rad for leg in LEG_NAMES])
    state = pd_to_standing(flat_sim, q0, 0.3)
    vectors = [value for value in vars(state).values() if isinstance(value, np.ndarray)]
    vectors += [*state.foot_pos_w.values(), *state.foot_force_w.values()]
    assert len(vectors) == 9 + 8 and not any(vector.flags.writeable for vector in vectors)
    m, d = flat_sim.model, flat_sim.data
    feet = {m.geom(foot_geom_name(leg)).id: leg for leg in LEG_NAMES}
    expected, wrench = {leg: np.zeros(3) for leg in LEG_NAMES}, np.zeros(6)
    for i in range(d.ncon):
        geom1, geom2 = d.contact[i].geom
        if geom1 in feet or geom2 in feet:
            mujoco.mj_contactForce(m, d, i, wrench)
            on_geom2 = d.contact[i].frame.reshape(3, 3).T @ wrench[:3]  # the force geom1 exerts on geom2
            if geom2 in feet:
                expected[feet[geom2]] += on_geom2
            else:
                expected[feet[geom1]] -= on_geom2
    assert all(state.foot_contact.values())
    for leg in LEG_NAMES:
        np.testing.assert_allclose(state.foot_force_w[leg], expected[leg], rtol=1e-12, atol=1e-9)
