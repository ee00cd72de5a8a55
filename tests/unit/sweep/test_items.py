"""Sweep items: their keys, the grid of patches, folders of problem files, and their validation."""

from __future__ import annotations

from pathlib import Path

import pytest

from footholds import ProblemError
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
