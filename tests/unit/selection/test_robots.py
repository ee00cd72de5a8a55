"""The foothold patch for every quadruped, with the defaults derived from each robot."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from footholds import evaluate_foothold_patch
from footholds.planning import plan_setup
from footholds.robot import ROBOTS, load, robot_defaults
from footholds.selection import CRITERIA
from footholds.terrain import Terrain

pytest.importorskip("example_robot_data")


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_on_flat_ground_every_cell_around_the_nominal_is_geometrically_safe(name):
    robot = load(name)
    d = robot_defaults(robot)
    patch = evaluate_foothold_patch(robot, d.gait("crawl"), d.scenario("flat"), "RF")
    centre = patch.geometry.grid.centre_index
    assert patch.geometry.grid.cells == d.patch_cells
    for criterion, mask in patch.geometry.masks.items():
        assert mask[centre], criterion  # the nominal foothold: reachable, legs clear, swing clear
    assert patch.geometry.masks["leg_collision"].all()
    assert patch.selected == centre
    assert bool(patch.dynamics.feasible[centre])


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_on_the_robot_s_stairs_a_safe_and_feasible_foothold_is_selected(name):
    robot = load(name)
    d = robot_defaults(robot)
    patch = evaluate_foothold_patch(
        robot, d.gait("crawl"), d.scenario("stairs"), "RF", start_base_xy=(d.stairs_start_x_m, 0.0)
    )
    assert patch.selected is not None
    assert bool(patch.geometry.safe[patch.selected]) and bool(patch.dynamics.feasible[patch.selected])
    problem = patch.setup.problem
    assert problem.mass_kg == pytest.approx(robot.mass_kg)
    assert problem.max_normal_force_n == pytest.approx(d.max_normal_force_n)
    # The patch is on the stairs: some cells are rejected for the edges, the selected one is not near one.
    assert not patch.geometry.masks["roughness"].all()
    x = patch.selected_w[0]
    stairs = d.scenario("stairs")
    assert np.min(np.abs(stairs.risers_x_m - x)) >= patch.geometry.settings.edge_margin_m - 1e-9


@dataclass(frozen=True)
class _Unbounded(Terrain):
    """Another terrain's ground without its height bound (the base class's: unknown), so the
    geometric checks sample the ground around every swing point and leg-capsule point."""

    ground: Terrain
    name: ClassVar[str] = "unbounded"

    def height(self, x, y):
        return self.ground.height(x, y)

    def normal(self, x, y):
        return self.ground.normal(x, y)

    def edge_distance(self, x, y):
        return self.ground.edge_distance(x, y)

    def known_within(self, x, y, radius_m):
        return self.ground.known_within(x, y, radius_m)


@pytest.mark.parametrize(("name", "terrain"), [("hyq", "stairs"), ("hyq", "high_steps"), ("go2", "stairs")])
def test_the_terrain_s_height_bound_skips_ground_samples_without_changing_a_mask(name, terrain):
    robot = load(name)
    d = robot_defaults(robot)
    ground = d.scenario(terrain)
    setup = plan_setup(robot, d.gait("crawl"), ground, cycles=2, start_base_xy=(d.stairs_start_x_m, 0.0))

    def masks(t):
        patch = evaluate_foothold_patch(robot, d.gait("crawl"), t, "RF", formulation=None, cells=31, setup=setup)
        return patch.geometry.masks

    bounded, sampled = masks(ground), masks(_Unbounded(ground))
    assert robot.legs["RF"].capsules  # the capsule test, not the shin-axis one
    for criterion in CRITERIA:
        np.testing.assert_array_equal(bounded[criterion], sampled[criterion], err_msg=criterion)
    # The patch exercises what the bound skips: collisions found, and clear cells.
    for criterion in ("leg_collision", "swing_collision"):
        assert 0 < bounded[criterion].sum() < bounded[criterion].size, criterion
