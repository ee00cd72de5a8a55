"""HyQ in MuJoCo: the same robot as pinocchio's, world-frame state, a settled stance, exact terrain."""

import itertools

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from footholds.feasibility.model.dynamics import rotation_zyx
from footholds.robot import LEG_NAMES, from_parameters, hyq
from footholds.sim import (
    FOOT_FRAMES,
    JOINT_NAMES,
    HyqSim,
    SimulatorError,
    build_model,
    terrain_geometry,
)
from footholds.sim.model import ROBOT_GEOM_GROUP, TERRAIN_GEOM_GROUP
from footholds.terrain import GapTerrain, SteppingStones, scenario

GRAVITY_M_S2 = 9.81
TERRAIN_ONLY = np.array([g == TERRAIN_GEOM_GROUP for g in range(6)], dtype=np.uint8)


@pytest.fixture(scope="module")
def robot():
    return hyq()


@pytest.fixture(scope="module")
def pinocchio_model(robot):
    model = pin.buildModelFromUrdf(robot.urdf_path, pin.JointModelFreeFlyer())
    return model, model.createData()


@pytest.fixture(scope="module")
def flat_sim(robot):
    return HyqSim(robot, scenario("flat"))


def random_configuration(robot, rng):
    """Base pose anywhere, any orientation short of gimbal lock, joints anywhere within limits."""
    joints = np.concatenate([rng.uniform(robot.legs[leg].joint_lower_rad, robot.legs[leg].joint_upper_rad)
                             for leg in LEG_NAMES])
    rpy = rng.uniform([-np.pi, -1.4, -np.pi], [np.pi, 1.4, np.pi])
    return rng.uniform(-2.0, 2.0, 3), rpy, joints


def pd_to_standing(sim, q0, seconds, kp=300.0, kd=10.0):
    for _ in range(round(seconds / sim.model.opt.timestep)):
        state = sim.state()
        sim.step(kp * (q0 - state.joint_pos) - kd * state.joint_vel)
    return sim.state()


def ray_heights(model, x, y, start_z_m=5.0):
    """Height [m] of the first terrain surface straight below (x, y)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    hit = np.zeros(1, dtype=np.int32)
    down = np.array([0.0, 0.0, -1.0])
    return np.array([start_z_m - mujoco.mj_ray(model, data, np.array([xi, yi, start_z_m]), down, TERRAIN_ONLY,
                                               1, -1, hit) for xi, yi in zip(np.ravel(x), np.ravel(y))])


def test_joint_names_follow_the_leg_order_and_drive_one_motor_each(flat_sim):
    assert JOINT_NAMES[:3] == ("lf_haa_joint", "lf_hfe_joint", "lf_kfe_joint")
    assert [name[:2].upper() for name in JOINT_NAMES[::3]] == list(LEG_NAMES)
    m = flat_sim.model
    assert m.nu == 12 and m.nq == 19 and m.nv == 18
    driven = [m.joint(int(m.actuator_trnid[a, 0])).name for a in range(m.nu)]
    assert driven == list(JOINT_NAMES)


def test_mujoco_and_pinocchio_agree_on_mass_com_and_feet(robot, flat_sim, pinocchio_model):
    model, data = pinocchio_model
    assert np.sum(flat_sim.model.body_mass) == pytest.approx(pin.computeTotalMass(model), rel=1e-6)
    assert np.sum(flat_sim.model.body_mass) == pytest.approx(robot.mass_kg, rel=1e-6)
    rng = np.random.default_rng(6)
    configurations = [((0.0, 0.0, robot.standing_base_height_m), (0.0, 0.0, 0.0), None)]
    configurations += [random_configuration(robot, rng) for _ in range(4)]
    for base_pos, rpy, joints in configurations:
        flat_sim.reset(base_pos, rpy, joints)
        state = flat_sim.state()
        np.testing.assert_allclose(state.base_rpy, rpy, atol=1e-9)  # the ZYX round trip
        np.testing.assert_allclose(rotation_zyx(state.base_rpy), flat_sim.data.xmat[1].reshape(3, 3), atol=1e-9)
        q, _ = flat_sim.pinocchio_state(state)
        np.testing.assert_allclose(pin.centerOfMass(model, data, q), state.com_w, atol=1e-6)
        pin.framesForwardKinematics(model, data, q)
        for leg, frame in FOOT_FRAMES.items():
            np.testing.assert_allclose(data.oMf[model.getFrameId(frame)].translation, state.foot_pos_w[leg],
                                       atol=1e-6, err_msg=f"{leg} at {base_pos}, {rpy}")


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


def test_stair_tread_tops_are_the_terrain_heights(robot):
    stairs = scenario("stairs")
    model = build_model(robot, stairs)
    bounds = [-1.0, *stairs.risers_x_m, 4.0]
    x = np.concatenate([np.linspace(lo + 0.01, hi - 0.01, 5) for lo, hi in itertools.pairwise(bounds)])
    for y in (-1.2, 0.0, 0.37):
        np.testing.assert_allclose(ray_heights(model, x, np.full_like(x, y)), stairs.height(x, y), atol=1e-6)
    assert set(np.round(stairs.height(x, 0.0), 9)) == {0.0, 0.08, 0.16}  # every level was sampled


@pytest.mark.parametrize("terrain", [GapTerrain(), SteppingStones()], ids=lambda t: t.name)
def test_box_terrain_tops_are_the_terrain_heights(robot, terrain):
    model = build_model(robot, terrain)
    rng = np.random.default_rng(8)
    x, y = rng.uniform(-1.0, 4.0, 300), rng.uniform(-1.5, 1.5, 300)
    heights = terrain.height(x, y)
    edge = np.abs(terrain.height(x + 1e-4, y) - terrain.height(x - 1e-4, y)) + np.abs(
        terrain.height(x, y + 1e-4) - terrain.height(x, y - 1e-4))
    away = edge == 0.0  # exactly on a wall the ray may graze either face
    np.testing.assert_allclose(ray_heights(model, x[away], y[away]), heights[away], atol=1e-6)
    assert len(set(np.round(heights, 9))) == 2


@pytest.mark.parametrize("name", ["rough", "stepping_stones"])
def test_height_field_nodes_are_the_heightmap_heights(robot, name):
    terrain = scenario(name)  # a HeightMap on 2 cm cells over x in [-1, 3], y in [-1, 1]
    model = build_model(robot, terrain)
    rng = np.random.default_rng(9)
    x = -1.0 + 0.02 * rng.integers(0, 200, 300)
    y = -1.0 + 0.02 * rng.integers(0, 100, 300)
    np.testing.assert_allclose(ray_heights(model, x, y), terrain.height(x, y), atol=1e-6)
    # Beyond the map (the model spans x up to 4 m, y to +-1.5 m) the border height continues.
    np.testing.assert_allclose(ray_heights(model, [3.5], [1.3]), terrain.height(3.0, 1.0), atol=1e-6)


def test_robot_geoms_collide_with_the_terrain_only(flat_sim):
    m = flat_sim.model
    robot_geoms = np.flatnonzero(m.geom_bodyid != 0)
    terrain_geoms = np.flatnonzero(m.geom_bodyid == 0)
    assert np.all(m.geom_group[robot_geoms] == ROBOT_GEOM_GROUP)
    for a in robot_geoms:
        for b in robot_geoms:
            assert not (m.geom_contype[a] & m.geom_conaffinity[b])
        for b in terrain_geoms:
            assert m.geom_contype[b] & m.geom_conaffinity[a]


def test_stairs_become_one_box_per_level_with_its_height_on_top():
    stairs = scenario("stairs")
    boxes = terrain_geometry(stairs, (-1.0, 4.0), (-1.5, 1.5))
    assert len(boxes) == len(stairs.risers_x_m) + 1
    np.testing.assert_allclose([box.top_m for box in boxes], stairs.levels_m, atol=1e-12)
    lows = [box.center_w[0] - box.half_size_m[0] for box in boxes]
    highs = [box.center_w[0] + box.half_size_m[0] for box in boxes]
    np.testing.assert_allclose(lows[1:], stairs.risers_x_m, atol=1e-12)  # risers are the box faces
    np.testing.assert_allclose(highs[:-1], stairs.risers_x_m, atol=1e-12)
    assert lows[0] == -1.0 and highs[-1] == 4.0


def test_a_robot_without_a_urdf_is_refused_with_the_fix():
    with pytest.raises(SimulatorError, match="hyq()"):
        build_model(from_parameters(), scenario("flat"))
