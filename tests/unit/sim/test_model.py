"""The MuJoCo model of every robot: the same robot as pinocchio's and the robot model's (mass, CoM,
inertia, foot spheres, the geometric check's capsules), one motor per joint within its URDF
effort limit, the trunk box of the documented rule; the terrain exactly; collisions."""

import itertools
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from footholds.feasibility.model.dynamics import rotation_zyx
from footholds.robot import LEG_NAMES, ROBOTS, from_parameters, leg_forward_kinematics, load
from footholds.robot.kinematics import capsule_segments
from footholds.sim import (
    FOOT_FRAMES,
    JOINT_NAMES,
    QuadrupedSim,
    SimulatorError,
    build_model,
    joint_names,
    trunk_box,
)
from footholds.sim.model import ROBOT_GEOM_GROUP, TERRAIN_GEOM_GROUP, capsule_geom_name, foot_geom_name
from footholds.terrain import GapTerrain, SteppingStones, scenario
from helpers import random_configuration

TERRAIN_ONLY = np.array([g == TERRAIN_GEOM_GROUP for g in range(6)], dtype=np.uint8)


def ray_heights(model, x, y, start_z_m=5.0):
    """Height [m] of the first terrain surface straight below (x, y)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    hit = np.zeros(1, dtype=np.int32)
    down = np.array([0.0, 0.0, -1.0])
    return np.array(
        [
            start_z_m - mujoco.mj_ray(model, data, np.array([xi, yi, start_z_m]), down, TERRAIN_ONLY, 1, -1, hit)
            for xi, yi in zip(np.ravel(x), np.ravel(y))
        ]
    )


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
            np.testing.assert_allclose(
                data.oMf[model.getFrameId(frame)].translation,
                state.foot_pos_w[leg],
                atol=1e-6,
                err_msg=f"{leg} at {base_pos}, {rpy}",
            )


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
        terrain.height(x, y + 1e-4) - terrain.height(x, y - 1e-4)
    )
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


def test_a_robot_without_a_urdf_is_refused_with_the_fix():
    with pytest.raises(SimulatorError, match=r"hyq()"):
        build_model(from_parameters(), scenario("flat"))


# --------------------------------------------------------------------------- every robot


@pytest.fixture(scope="module", params=list(ROBOTS))
def robot_sim(request):
    """(robot, its simulator on flat ground) for each robot of example-robot-data."""
    pytest.importorskip("example_robot_data")
    robot = load(request.param)
    return robot, QuadrupedSim(robot, scenario("flat"))


def configurations(robot, count=3, seed=4):
    """The standing pose at the origin, then ``count`` random poses (base anywhere, joints within limits)."""
    rng = np.random.default_rng(seed)
    return [((0.0, 0.0, robot.standing_base_height_m), (0.0, 0.0, 0.0), None)] + [
        random_configuration(robot, rng) for _ in range(count)
    ]


def composite_inertia_w(model, data, com_w):
    """The whole body's inertia about ``com_w`` [kg m²], world axes, from MuJoCo's bodies."""
    total = np.zeros((3, 3))
    for body in range(1, model.nbody):
        R = data.ximat[body].reshape(3, 3)
        r = data.xipos[body] - com_w
        total += R @ np.diag(model.body_inertia[body]) @ R.T + model.body_mass[body] * (
            r @ r * np.eye(3) - np.outer(r, r)
        )
    return total


def test_every_robot_has_its_urdf_mass_com_and_inertia_in_mujoco(robot_sim):
    robot, sim = robot_sim
    model, data = sim.model, sim.data
    assert np.sum(model.body_mass) == pytest.approx(robot.mass_kg, rel=1e-9)
    sim.reset((0.0, 0.0, robot.standing_base_height_m))
    state = sim.state()
    np.testing.assert_allclose(state.com_w, state.base_pos_w + robot.com_in_base, atol=1e-9)
    # The inertias MuJoCo rejects (ANYmal C's cameras, 5e-4 kg m² off-diagonal) lose their
    # off-diagonal terms (prepare_urdf): within 5e-4 of the largest entry for every robot.
    inertia = composite_inertia_w(model, data, state.com_w)
    assert np.max(np.abs(inertia - robot.inertia_body)) <= 5e-4 * np.max(np.abs(robot.inertia_body))


def test_every_robots_foot_spheres_sit_on_its_foot_centres(robot_sim):
    robot, sim = robot_sim
    for leg in LEG_NAMES:
        assert sim.model.geom(foot_geom_name(leg)).size[0] == pytest.approx(robot.foot_radius_m, abs=1e-12)
    for base_pos, rpy, joints in configurations(robot):
        sim.reset(base_pos, rpy, joints)
        state = sim.state()
        for k, leg in enumerate(LEG_NAMES):
            q_leg = robot.legs[leg].standing_joints_rad if joints is None else joints[3 * k : 3 * k + 3]
            expected = state.base_pos_w + rotation_zyx(rpy) @ leg_forward_kinematics(robot.legs[leg], q_leg)
            np.testing.assert_allclose(state.foot_pos_w[leg], expected, atol=1e-9, err_msg=f"{robot.name} {leg}")
    sim.reset((0.0, 0.0, robot.standing_base_height_m))
    lowest = min(p[2] for p in sim.state().foot_pos_w.values())
    assert lowest == pytest.approx(robot.foot_radius_m, abs=1e-9)  # standing: the feet touch z = 0


def test_every_robots_leg_geoms_are_the_capsules_of_the_geometric_check(robot_sim):
    robot, sim = robot_sim
    model, data = sim.model, sim.data
    for base_pos, rpy, joints in configurations(robot, seed=5):
        sim.reset(base_pos, rpy, joints)
        R = rotation_zyx(rpy)
        for k, leg in enumerate(LEG_NAMES):
            q_leg = robot.legs[leg].standing_joints_rad if joints is None else joints[3 * k : 3 * k + 3]
            segments = capsule_segments(robot.legs[leg], q_leg)
            assert len(segments) == len(robot.legs[leg].capsules) >= 2
            for index, ((start, end, radius), piece) in enumerate(zip(segments, robot.legs[leg].capsules)):
                geom = model.geom(capsule_geom_name(leg, piece.link, index)).id
                axis_w = data.geom_xmat[geom].reshape(3, 3)[:, 2]
                half_m = model.geom_size[geom, 1]
                ends_w = np.array([data.geom_xpos[geom] - half_m * axis_w, data.geom_xpos[geom] + half_m * axis_w])
                expected_w = np.asarray(base_pos) + np.array([start, end]) @ R.T
                gap_m = min(np.abs(ends_w - expected_w).max(), np.abs(ends_w[::-1] - expected_w).max())
                assert gap_m < 1e-9, (robot.name, leg, index)  # the same segment (MuJoCo's axis may point back)
                assert model.geom_size[geom, 0] == pytest.approx(radius, abs=1e-12)


def test_every_robots_motors_drive_its_joints_within_their_urdf_effort_limits(robot_sim):
    robot, sim = robot_sim
    m = sim.model
    names = joint_names(robot)
    assert names == tuple(n for leg in LEG_NAMES for n in robot.joint_names[leg])
    assert m.nu == 12 and m.nq == 19 and m.nv == 18
    assert [m.joint(int(m.actuator_trnid[a, 0])).name for a in range(m.nu)] == list(names)
    efforts = {
        joint.get("name"): float(joint.find("limit").get("effort"))
        for joint in ET.parse(robot.urdf_path).getroot().iter("joint")
        if joint.find("limit") is not None
    }
    expected = np.array([efforts[name] for name in names])
    np.testing.assert_array_equal(m.actuator_ctrlrange, np.c_[-expected, expected])
    assert np.all(m.actuator_ctrllimited == 1)
    np.testing.assert_array_equal(sim.torque_limit_nm, expected)


def test_a_trunk_box_is_the_box_bounding_the_bases_collision_shapes():
    pytest.importorskip("example_robot_data")
    # A1's base carries its trunk's 0.267 x 0.194 x 0.114 m box and the 1 mm box of its IMU inside it.
    box = trunk_box(load("a1"))
    np.testing.assert_allclose(box.trunk_center_in_base_m, 0.0, atol=1e-12)
    np.testing.assert_allclose(box.trunk_half_size_m, [0.1335, 0.097, 0.057], atol=1e-12)
    # HyQ's base is a mesh: its box holds every vertex, and the trunk rests on the box's bottom.
    hyq_box = trunk_box(load("hyq"))
    assert hyq_box.trunk_half_size_m[0] > 0.5 and hyq_box.trunk_half_size_m[2] > 0.09


def ray_geoms(model, x, y, start_z_m=5.0):
    """The terrain geom first hit straight below each (x, y)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    hit, down, geoms = np.zeros(1, dtype=np.int32), np.array([0.0, 0.0, -1.0]), []
    for xi, yi in zip(np.ravel(x), np.ravel(y)):
        mujoco.mj_ray(model, data, np.array([xi, yi, start_z_m]), down, TERRAIN_ONLY, 1, -1, hit)
        geoms.append(int(hit[0]))
    return np.array(geoms)


def test_a_varying_friction_layer_becomes_geoms_of_its_coefficients_over_the_same_surface(robot):
    layered = scenario("tilted_stones", friction=0.7, friction_range=(0.3, 0.5), seed=4)
    split, single = (
        build_model(robot, layered),
        build_model(robot, scenario("tilted_stones", friction=0.7, seed=4, friction_range=None)),
    )
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-0.95, 2.95, 400), rng.uniform(-0.95, 0.95, 400)  # anywhere, between nodes too
    np.testing.assert_allclose(ray_heights(split, x, y), ray_heights(single, x, y), atol=1e-6)
    # Nodes whose 3 x 3 neighbourhood has one coefficient lie in that coefficient's geom only.
    layer = layered.friction_layer
    same = np.ones(layer.shape, bool)
    for di, dj in itertools.product((-1, 0, 1), repeat=2):
        same[1:-1, 1:-1] &= (
            layer[1 + di : layer.shape[0] - 1 + di, 1 + dj : layer.shape[1] - 1 + dj] == layer[1:-1, 1:-1]
        )
    rows, cols = np.nonzero(same[1:-1, 1:-1])
    pick = rng.choice(len(rows), 300, replace=False)
    i, j = rows[pick] + 1, cols[pick] + 1
    nx, ny = -1.0 + 0.02 * j, -1.0 + 0.02 * i
    np.testing.assert_allclose(split.geom_friction[ray_geoms(split, nx, ny), 0], layer[i, j], rtol=1e-12)
    assert len(np.unique(layer[i, j])) > 10  # many stones, each its own coefficient
    uniform = build_model(robot, layered, friction=0.9, friction_layer=False)
    terrain_geoms = uniform.geom_group == TERRAIN_GEOM_GROUP
    np.testing.assert_array_equal(uniform.geom_friction[terrain_geoms, 0], 0.9)
