"""The benchmark sections: what they compare must agree (the fast and straightforward paths, C-CROC)."""

import pytest

from footholds.bench import ccroc, sections
from footholds.feasibility.batch import MIN_SHARE
from footholds.processes import process_count
from footholds.robot import load, robot_defaults


def test_the_fast_and_straightforward_paths_agree_on_the_benchmark_patch(robot):
    section = sections.convex_patch(robot, cells=3, workers=2, straightforward=5)
    assert section["candidates"] == 9 and section["straightforward"]["candidates"] == 5
    assert section["straightforward"]["verdicts_agree"] == 5
    assert section["mode"]["angular"] == "tracked" and section["mode"]["max_normal_force_n"] is not None


@pytest.mark.skipif(not ccroc.available(), reason=f"hpp-bezier-com-traj is not installed: {ccroc.INSTALL}")
def test_ccroc_and_our_fast_path_agree_on_the_same_candidates(robot):
    section = sections.versus_ccroc(robot, cells=3, workers=1)
    assert section["available"] and section["verdicts_agree"] == section["candidates"] == 9


def test_the_stairs_patch_section_says_what_settled_its_qps_and_agrees_with_the_cells_own_problems(robot):
    section = sections.stairs_patch(robot, workers=1, nonlinear=False, straightforward=4)
    settled = section["convex_settled_by"]
    assert sum(settled.values()) == section["safe_cells"] * section["subhorizons"]  # every cell feasible: all answered
    assert settled["partial"] > 0 and section["straightforward"] == {"cells": 4, "agree": 4}


def test_the_geometry_section_times_nested_patches_of_the_same_cells(robot):
    section = sections.geometry(robot, repeats=1, sizes=(5, 9))
    small, large = section["sizes"]["5"], section["sizes"]["9"]
    assert (small["cells"], large["cells"]) == (25, 81)
    # The 5 x 5 patch is the middle of the 9 x 9 one (same nominal, same cell size): a cell's
    # criteria do not depend on the patch around it.
    assert 0 < small["safe_cells"] <= large["safe_cells"] <= large["cells"] - (small["cells"] - small["safe_cells"])
    assert section["plan_setup_ms"] > 0.0


def test_the_advisor_section_advises_rfs_step_onto_the_stairs_as_a_controller_calls_it(robot):
    section = sections.advisor(robot, steps=2)
    assert section["legs"] == ["RF"] and section["verified"] == section["steps"] == 2
    assert 0.0 < section["advise_ms"] <= section["advise_max_ms"]
    assert section["planning_step_ms"] > 0.0  # the steps it is held to, timed in turn with it


def test_the_scaling_section_times_patches_and_horizons_of_every_size(robot):
    section = sections.scaling(robot, quick=True)
    assert [row["candidates"] for row in section["by_candidates"]] == [9, 25, 81]
    assert len(section["by_horizon"]) == 3


def test_another_robot_s_benchmark_times_its_own_problems():
    go2 = load("go2")
    d = robot_defaults(go2)
    section = sections.convex_patch(go2, cells=3, workers=1, straightforward=3)
    assert section["mode"]["max_normal_force_n"] == d.max_normal_force_n
    assert section["straightforward"]["verdicts_agree"] == 3
    stairs = sections.stairs_patch(go2, workers=1, nonlinear=False, straightforward=2)
    assert stairs["safe_cells"] > 0 and stairs["convex_feasible"] > 0
    assert stairs["straightforward"] == {"cells": 2, "agree": 2}


def test_check_on_a_list_is_timed_grouped_met_new_and_made_all_different_on_every_core():
    problems = ccroc.landing_patch_problems(7)[: 2 * MIN_SHARE]
    section = sections.public_check(problems, singles=2)
    assert section["problems"] == section["different"]["problems"] == len(problems)
    assert section["different"]["processes"] == process_count(None, len(problems), MIN_SHARE)
    assert all(section["verdicts"])  # near the nominal landing, every candidate is feasible
    assert section["different"]["check_one_process_ms"] > 0.0 and section["single_ms"] > 0.0
    assert section["single_solvers"].get("cwc", 0) >= 1  # L_dot = 0, no force bound: the wrench-cone route
