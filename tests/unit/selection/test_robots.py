"""The foothold patch for every quadruped, with the defaults derived from each robot."""

from __future__ import annotations

import numpy as np
import pytest

from footholds import evaluate_foothold_patch
from footholds.robot import ROBOTS, load, robot_defaults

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
