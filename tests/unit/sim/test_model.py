"""HyQ's MuJoCo model: the same robot as pinocchio's, one motor per joint, the terrain exactly, collisions."""

import itertools

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from footholds.feasibility.model.dynamics import rotation_zyx
from footholds.robot import LEG_NAMES, from_parameters
from footholds.sim import FOOT_FRAMES, JOINT_NAMES, SimulatorError, build_model
from footholds.sim.model import ROBOT_GEOM_GROUP, TERRAIN_GEOM_GROUP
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
