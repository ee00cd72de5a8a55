"""The planner's settings completed for the robot: HyQ keeps the paper's numbers, the others get theirs."""

import pytest

from footholds.closed_loop import PlannerSettings
from footholds.closed_loop.planner import SHIN_CLEARANCE_M
from footholds.robot import ROBOTS, load, robot_defaults
from footholds.selection import GeometricSettings


def test_hyqs_planner_settings_are_the_papers(robot):
    settings = PlannerSettings().for_robot(robot)
    assert settings.velocity_w == (0.05, 0.0)
    assert (settings.patch_cells, settings.patch_resolution_m, settings.max_normal_force_n) == (15, 0.02, 1500.0)
    assert settings.geometric == GeometricSettings(shin_clearance_m=SHIN_CLEARANCE_M)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_every_robot_plans_with_its_own_speed_patch_and_force_limit(name):
    pytest.importorskip("example_robot_data")
    robot = load(name)
    defaults = robot_defaults(robot)
    settings = PlannerSettings(formulation="nonlinear").for_robot(robot)
    assert settings.formulation == "nonlinear"  # what was given stays
    assert settings.velocity_w == (defaults.velocity_m_s, 0.0)
    assert settings.patch_cells == defaults.patch_cells and settings.max_normal_force_n == defaults.max_normal_force_n
    assert settings.geometric.edge_margin_m == GeometricSettings.for_robot(robot).edge_margin_m
    given = PlannerSettings(velocity_w=(0.01, 0.0), patch_cells=5).for_robot(robot)
    assert given.velocity_w == (0.01, 0.0) and given.patch_cells == 5
