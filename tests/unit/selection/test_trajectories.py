"""Each feasible cell's solved trajectory (footholds.selection.trajectories) and its file
(footholds.io.trajectories)."""

from __future__ import annotations

import numpy as np
import pytest

from footholds import evaluate_foothold_patch
from footholds.errors import ProblemError
from footholds.io.trajectories import load_cell_trajectories, save_cell_trajectories
from footholds.legs import LEGS
from footholds.robot import robot_defaults
from footholds.selection.trajectories import cell_trajectories


@pytest.fixture(scope="module")
def flat_patch(robot):
    defaults = robot_defaults(robot)
    return evaluate_foothold_patch(
        robot, defaults.gait("crawl"), defaults.scenario("flat"), "RF", cells=3, resolution_m=0.04
    )


@pytest.fixture(scope="module")
def trajectories(flat_patch):
    return cell_trajectories(flat_patch)


def test_every_feasible_cell_has_a_trajectory_at_its_patch_cost(flat_patch, trajectories):
    feasible = {tuple(i) for i in np.argwhere(flat_patch.dynamics.feasible)}
    assert {tuple(i) for i in trajectories.indices} == feasible and feasible
    costs = [flat_patch.dynamics.cost[tuple(i)] for i in trajectories.indices]
    np.testing.assert_allclose(trajectories.cost, costs, rtol=1e-5, atol=1e-6)


def test_the_trajectories_span_the_touch_down_and_start_at_the_planned_state(flat_patch, trajectories):
    t = trajectories
    assert t.com_t_s[0] < flat_patch.touch_down_time_s < t.com_t_s[-1]
    assert t.force_t_s[0] >= t.com_t_s[0] - 1e-9 and t.force_t_s[-1] <= t.com_t_s[-1] + 1e-9
    span = flat_patch.dynamics.subhorizons
    start = flat_patch.setup.states[span.start].com
    for row in range(len(t.indices)):
        np.testing.assert_allclose(t.com_w[row, 0], start, atol=1e-6)


def test_forces_push_up_from_the_stance_feet_only_and_the_leg_stands_on_its_cell(flat_patch, trajectories):
    t = trajectories
    stance = np.all(np.isfinite(t.forces_w), axis=-1)
    assert np.array_equal(stance, np.all(np.isfinite(t.contacts_w), axis=-1))
    assert np.all(t.forces_w[..., 2][stance] > -1e-6)
    assert np.all(stance.sum(axis=-1) >= 2)  # a crawl keeps at least three feet down (two at a junction sample)
    leg = LEGS.index("RF")
    for row, index in enumerate(t.indices):
        on_cell = np.isclose(t.contacts_w[row, :, leg], flat_patch.cells_w[tuple(index)], atol=1e-9).all(axis=-1)
        assert on_cell.any()  # after touch-down, the foot is on the cell


def test_the_file_round_trips_and_names_itself_when_malformed(tmp_path, trajectories):
    path = tmp_path / "trajectories.npz"
    save_cell_trajectories(path, trajectories)
    back = load_cell_trajectories(path)
    assert back.leg == trajectories.leg and back.formulation == "convex"
    for name in ("indices", "com_t_s", "com_w", "force_t_s", "forces_w", "contacts_w", "pose_rpy", "pose_feet_w"):
        np.testing.assert_array_equal(getattr(back, name), getattr(trajectories, name))
    assert back.find(tuple(back.indices[0])) == 0 and back.find((99, 99)) is None
    np.savez(tmp_path / "bad.npz", leg="RF")
    with pytest.raises(ProblemError, match=r"bad\.npz"):
        load_cell_trajectories(tmp_path / "bad.npz")
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(ProblemError, match=r"text\.npz"):
        load_cell_trajectories(tmp_path / "text.npz")
