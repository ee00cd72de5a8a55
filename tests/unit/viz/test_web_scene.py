"""A patch folder's scene and a simulate folder's replay, as the browser viewer builds them
(footholds.viz.web.folders, .scene, .replay), without a browser or viser."""

from __future__ import annotations

import json

import numpy as np
import pytest

from footholds import evaluate_foothold_patch
from footholds.cli import main
from footholds.errors import ProblemError
from footholds.io.trajectories import TRAJECTORIES_FILE, save_cell_trajectories
from footholds.legs import LEGS
from footholds.robot import leg_forward_kinematics, robot_defaults
from footholds.selection.trajectories import cell_trajectories
from footholds.viz.web.colors import PASS_RGB
from footholds.viz.web.folders import FolderKind, folder_terrain, read_folder, solve_trajectories
from footholds.viz.web.replay import replay_frames
from footholds.viz.web.scene import build_patch_scene, cell_detail

START_X = 0.35


@pytest.fixture(scope="module")
def stairs_patch(robot):
    defaults = robot_defaults(robot)
    ground = defaults.scenario("stairs")
    patch = evaluate_foothold_patch(
        robot, defaults.gait("crawl"), ground, "RF", cells=5, resolution_m=0.04, start_base_xy=(START_X, 0.0)
    )
    return patch, ground


def write_patch_folder(folder, patch, ground, with_trajectories: bool):
    folder.mkdir()
    settings = {"robot": "hyq", "scenario": "stairs", "terrain_file": None, "step_height_m": ground.step_height_m,
                "tread_m": ground.tread_m, "resolution_m": 0.04, "start_base_xy": [START_X, 0.0]}  # fmt: skip
    (folder / "patch.json").write_text(json.dumps({**patch.to_dict(), "settings": settings}))
    if with_trajectories:
        save_cell_trajectories(folder / TRAJECTORIES_FILE, cell_trajectories(patch))
    return read_folder(folder)


def feet_of(robot, pose) -> np.ndarray:
    """The foot centres [m] (LEGS order) of a pose, by the legs' forward kinematics."""
    w, x, y, z = pose.base_wxyz
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    joints = [[pose.joints_rad[name] for name in robot.joint_names[leg]] for leg in LEGS]
    return np.array([pose.base_pos_w + R @ leg_forward_kinematics(robot.legs[leg], q) for leg, q in zip(LEGS, joints)])


def test_the_scene_holds_the_stairs_the_cells_and_the_robot_on_its_planned_feet(tmp_path, robot, stairs_patch):
    patch, ground = stairs_patch
    folder = write_patch_folder(tmp_path / "patch", patch, ground, with_trajectories=True)
    assert folder.kind is FolderKind.PATCH and folder.trajectories is not None
    terrain, note = folder_terrain(folder.settings, robot)
    assert note == "" and terrain.step_height_m == ground.step_height_m
    scene = build_patch_scene(folder, robot, terrain)
    assert scene.terrain is not None and scene.cells_w.shape == (5, 5, 3)
    assert scene.layers[:3] == ("safe", "feasible", "cost") and set(patch.geometry.masks) <= set(scene.layers)
    assert np.array_equal(np.all(scene.colors["safe"] == PASS_RGB, axis=-1), patch.geometry.safe)
    assert scene.pose.reachable and "touch-down" in scene.pose_note
    contacts = np.array(folder.trajectories.pose_feet_w)
    contacts[LEGS.index("RF")] = patch.selected_w
    np.testing.assert_allclose(feet_of(robot, scene.pose), contacts + [0.0, 0.0, robot.foot_radius_m], atol=1e-6)


def test_clicking_a_feasible_cell_gives_its_trajectory_forces_and_the_robot_on_it(tmp_path, robot, stairs_patch):
    patch, ground = stairs_patch
    folder = write_patch_folder(tmp_path / "patch", patch, ground, with_trajectories=True)
    index = tuple(int(v) for v in np.argwhere(patch.dynamics.feasible)[-1])
    detail = cell_detail(folder, robot, index)
    assert detail.has_trajectory and f"cell {index}" in detail.text and "feasible, cost" in detail.text
    assert detail.com_w.shape == (len(detail.com_t_s), 3)
    arrows = detail.force_arrows(0, 1e-3)
    assert arrows.shape[1:] == (2, 3) and len(arrows) >= 3  # a crawl starts on three or four feet
    assert np.all(arrows[:, 1, 2] > arrows[:, 0, 2])  # the ground pushes up
    on_cell = feet_of(robot, detail.pose)[LEGS.index("RF")]
    np.testing.assert_allclose(on_cell, patch.cells_w[index] + [0.0, 0.0, robot.foot_radius_m], atol=1e-6)
    unsafe = np.argwhere(~patch.dynamics.feasible)
    if len(unsafe):
        assert not cell_detail(folder, robot, tuple(unsafe[0])).has_trajectory


def test_an_older_folder_without_trajectories_shows_its_cells_and_says_so_on_click(tmp_path, robot, stairs_patch):
    patch, ground = stairs_patch
    folder = write_patch_folder(tmp_path / "old", patch, ground, with_trajectories=False)
    assert folder.trajectories is None and TRAJECTORIES_FILE in folder.note
    scene = build_patch_scene(folder, robot, ground)
    assert "standing" in scene.pose_note and folder.note in scene.notes
    np.testing.assert_allclose(scene.pose.base_pos_w[:2], [START_X, 0.0])
    detail = cell_detail(folder, robot, patch.selected)
    assert not detail.has_trajectory and "no trajectory" in detail.text


def test_a_folder_without_trajectories_gets_them_solved_from_its_settings(tmp_path, robot):
    argv = ["patch", "--scenario", "stairs", "--cells", "5", "--resolution", "0.04", "--workers", "1"]
    assert main([*argv, "--out", str(tmp_path / "plain")]) == 0
    assert main([*argv, "--trajectories", "--out", str(tmp_path / "written")]) == 0
    plain, written = read_folder(tmp_path / "plain"), read_folder(tmp_path / "written")
    assert plain.trajectories is None and written.trajectories is not None
    ground, _ = folder_terrain(plain.settings, robot)
    solved = solve_trajectories(plain, robot, ground).trajectories
    assert solved is not None and len(solved.indices) == int(np.sum(plain.patch["feasible"]))
    np.testing.assert_array_equal(solved.indices, written.trajectories.indices)
    np.testing.assert_allclose(solved.cost, written.trajectories.cost, rtol=1e-6)
    np.testing.assert_allclose(solved.com_w, written.trajectories.com_w, atol=1e-6)
    # A patch.json that its settings no longer reproduce gets no trajectories, and says why.
    data = json.loads((tmp_path / "plain" / "patch.json").read_text())
    data["feasible"] = [[not v for v in row] for row in data["feasible"]]
    (tmp_path / "plain" / "patch.json").write_text(json.dumps(data))
    changed = solve_trajectories(read_folder(tmp_path / "plain"), robot, ground)
    assert changed.trajectories is None and "does not give the file's feasible cells" in changed.note


def synthetic_log(robot, logged: bool) -> dict:
    """Two seconds of a standing robot swaying in x at 500 Hz, as log.npz holds it."""
    t = np.arange(-0.5, 1.5, 0.002)
    base = np.column_stack([0.05 * np.sin(t), np.zeros_like(t), np.full_like(t, robot.standing_base_height_m)])
    feet = np.array([robot.legs[leg].foot_in_base_standing for leg in LEGS]) + [0.0, 0.0, robot.standing_base_height_m]
    log = {
        "t_s": t,
        "com": base + robot.com_in_base,
        "rpy": np.zeros((len(t), 3)),
        "feet_w": np.repeat(feet[None], len(t), axis=0),  # the feet stay where they stood at x = 0
    }
    if logged:
        log["base_pos_w"] = base
        log["base_quat_wxyz"] = np.tile([1.0, 0.0, 0.0, 0.0], (len(t), 1))
        log["joint_pos"] = np.tile(np.concatenate([robot.legs[leg].standing_joints_rad for leg in LEGS]), (len(t), 1))
    return log


def test_replay_frames_are_the_logged_rows_thirty_per_second(robot):
    log = synthetic_log(robot, logged=True)
    frames = replay_frames(log, robot)
    assert frames.logged and len(frames) == pytest.approx(2.0 * 30, abs=2)
    assert frames.t_s[-1] == log["t_s"][-1] and np.all(np.diff(frames.t_s) > 0)
    rows = np.searchsorted(log["t_s"], frames.t_s)
    np.testing.assert_array_equal(frames.base_pos_w, log["base_pos_w"][rows])
    assert frames.frame_at(frames.t_s[5] + 1e-4) == 5 and frames.frame_at(-10.0) == 0


def test_an_older_log_is_replayed_with_joints_that_put_the_feet_where_it_logged_them(robot):
    log = synthetic_log(robot, logged=False)
    frames = replay_frames(log, robot)
    assert not frames.logged
    for frame in (0, len(frames) // 2, len(frames) - 1):
        row = int(np.searchsorted(log["t_s"], frames.t_s[frame]))
        np.testing.assert_allclose(feet_of(robot, frames.pose(frame, robot)), log["feet_w"][row], atol=1e-6)


def test_a_folder_that_is_neither_kind_or_missing_is_refused_by_name(tmp_path):
    with pytest.raises(ProblemError, match="does not exist"):
        read_folder(tmp_path / "nowhere")
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ProblemError, match="not a folder"):
        read_folder(tmp_path / "file.txt")
    with pytest.raises(ProblemError, match="neither a patch folder"):
        read_folder(tmp_path)
    (tmp_path / "patch.json").write_text(json.dumps({"leg": "RF"}))
    with pytest.raises(ProblemError, match="lacks"):
        read_folder(tmp_path)
