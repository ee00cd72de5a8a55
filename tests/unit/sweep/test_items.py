"""Sweep items: their keys, the grid of patches, folders of problem files, and their validation."""

from __future__ import annotations

from pathlib import Path

import pytest

from footholds import ProblemError
from footholds.io.robots import RobotSource
from footholds.robot import load, robot_defaults
from footholds.sweep import CheckItem, PatchItem, folder_items, grid_items
from helpers import write_json


def test_a_key_depends_on_the_settings_and_the_content_not_on_how_the_path_is_spelled(problem_dir, monkeypatch):
    monkeypatch.chdir(problem_dir.parent)
    relative = CheckItem(Path("problems") / "a_feasible.json")
    absolute = CheckItem(problem_dir / "a_feasible.json")
    assert relative.key() == absolute.key()
    assert relative.key().startswith("a_feasible-")
    assert CheckItem(relative.path, "nonlinear").key() != relative.key()
    assert CheckItem(relative.path, verify=False).key() != relative.key()
    assert CheckItem(problem_dir / "c_weak.json").key() != relative.key()
    base = PatchItem("RF", (0.05, 0.0), "stairs")
    assert PatchItem("RF", [0.05, 0], "stairs").key() == base.key()
    assert PatchItem("RF", (0.05, 0.0), "stairs", cells=7).key() != base.key()
    assert PatchItem("RF", (0.1, 0.0), "stairs").key() != base.key()


def test_the_grid_is_every_terrain_leg_and_velocity_terrain_major(tmp_path):
    terrain = write_json(tmp_path / "steps.json", {"scenario": "stairs", "params": {"step_height_m": 0.06}})
    items = grid_items(
        ["RF", "LH"], [0.05, (0.1, 0.02)], scenarios=["flat"], terrain_files=[terrain], start_x_m={"flat": 0.1}, cells=7
    )
    assert len(items) == 2 * 2 * 2
    assert [(i.terrain_label, i.leg, i.velocity_w) for i in items[:4]] == [
        ("flat", "RF", (0.05, 0.0)),
        ("flat", "RF", (0.1, 0.02)),
        ("flat", "LH", (0.05, 0.0)),
        ("flat", "LH", (0.1, 0.02)),
    ]
    assert all(i.terrain_file == terrain for i in items[4:])
    assert [i.start_base_xy for i in (items[0], items[4])] == [(0.1, 0.0), (0.0, 0.0)]
    assert len({i.key() for i in items}) == 8


@pytest.mark.parametrize(
    "build, field",
    [
        (lambda: PatchItem("RF", (0.05, 0.0), "stairs", cells=4), "cells"),
        (lambda: PatchItem("XX", (0.05, 0.0), "stairs"), "leg"),
        (lambda: PatchItem("RF", (float("nan"), 0.0), "stairs"), "velocity_w"),
        (lambda: PatchItem("RF", (0.05, 0.0), "moon"), "scenario"),
        (lambda: PatchItem("RF", (0.05, 0.0), "stairs", angular="bounded"), "angular_bound_nm"),
        (lambda: PatchItem("RF", (0.05, 0.0), None), "scenario"),
        (lambda: CheckItem("p.json", "quadratic"), "formulation"),
        (lambda: grid_items(["RF", "RF"], [0.05], scenarios=["flat"]), "legs"),
        (lambda: grid_items(["RF"], [0.05, 0.05], scenarios=["flat"]), "velocities"),
        (lambda: grid_items(["RF"], [0.05], scenarios=[]), "scenarios"),
        (lambda: PatchItem("RF", (0.05, 0.0), "stairs", robot="spot"), "robot"),
        (lambda: PatchItem("RF", (0.05, 0.0), "flat", step_height_m=0.05), "step_height_m"),
        (lambda: PatchItem("RF", (0.05, 0.0), "stairs", tread_m=0.0), "tread_m"),
        (lambda: grid_items(["RF"], [0.05], scenarios=["flat"], stairs={"tread_m": 0.2}), "tread_m"),
        (lambda: CheckItem("p.json", robot="spot"), "robot"),
    ],
)
def test_bad_items_are_rejected_naming_the_field(build, field):
    with pytest.raises(ProblemError) as info:
        build()
    assert info.value.field == field


def test_folder_items_needs_a_folder_with_problem_files(tmp_path):
    with pytest.raises(ProblemError, match="folder not found"):
        folder_items(tmp_path / "absent")
    with pytest.raises(ProblemError, match=r"no .json problem files"):
        folder_items(tmp_path)
    write_json(tmp_path / ".p.json.tmp.json", "{}")  # hidden: e.g. a half-finished atomic write
    with pytest.raises(ProblemError, match=r"no .json problem files"):
        folder_items(tmp_path)


def test_hyq_items_keep_the_keys_of_sweeps_made_before_robots_were_named(problem_dir):
    stairs = PatchItem("RF", (0.05, 0.0), "stairs", start_base_xy=(0.35, 0.0))
    assert stairs.key() == "stairs_RF_0.05_0_convex-1c0eca26ae74"  # resumes such a sweep
    assert PatchItem("RF", (0.05, 0.0), "stairs", start_base_xy=(0.35, 0.0), robot="hyq").key() == stairs.key()
    check = CheckItem(problem_dir / "a_feasible.json")
    assert CheckItem(check.path, robot=RobotSource("hyq")).key() == check.key()
    assert check.describe()["robot"] == stairs.describe()["robot"] == "hyq"


def test_another_robot_is_a_new_item_with_its_own_patch_and_label(problem_dir):
    hyq_item = PatchItem("RF", (0.05, 0.0), "stairs")
    go2 = PatchItem("RF", (0.05, 0.0), "stairs", robot="go2")
    d = robot_defaults(load("go2"))
    assert (go2.cells, go2.resolution_m) == (d.patch_cells, d.patch_resolution_m)
    assert (hyq_item.cells, hyq_item.resolution_m) == (15, 0.02)
    assert go2.key().startswith("go2_stairs_RF_") and go2.key() != hyq_item.key()
    higher = PatchItem("RF", (0.05, 0.0), "stairs", robot="go2", step_height_m=0.03)
    assert higher.key() != go2.key() and higher.stairs_params == {"step_height_m": 0.03}
    check = CheckItem(problem_dir / "a_feasible.json", robot="go2")
    assert check.key().startswith("go2_a_feasible-") and check.key() != CheckItem(check.path).key()


def test_a_urdf_robot_enters_the_key_by_its_content_and_foot_frames(tmp_path):
    urdf = tmp_path / "robot.urdf"
    urdf.write_bytes(Path(load("go2").urdf_path).read_bytes())
    item = CheckItem(tmp_path / "p.json", robot=RobotSource(None, urdf))
    framed = CheckItem(tmp_path / "p.json", robot=RobotSource(None, urdf, ("FL_foot", "FR_foot", "RL_foot", "RR_foot")))
    assert item.key().startswith("robot_p-") and framed.key() != item.key()
    assert item.describe()["urdf"] == str(urdf) and item.describe()["robot"] is None
    key = item.key()
    urdf.write_text(urdf.read_text() + "\n<!-- changed -->\n")
    assert item.key() != key
