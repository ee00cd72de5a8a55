"""The whole foothold evaluation (FRG -> VFA -> dynamic check -> selection) and `footholds patch`."""

import json

import numpy as np
import pytest

from footholds import LEGS, ProblemError, evaluate_foothold_patch
from footholds.cli import main
from footholds.feasibility.convex.build import build_convex
from footholds.gait import crawl
from footholds.planning import plan_setup
from footholds.robot import ROBOTS, hyq, load, robot_defaults
from footholds.terrain import scenario

STAIRS_START = (0.35, 0.0)
FAST_ROBOTS = ("hyq", "go2", "anymal_c", "solo12")
"""The robots whose stairs patch runs in the default suite; the others' run with ``-m slow``."""


@pytest.fixture(scope="module")
def stairs_zero():
    return evaluate_foothold_patch(
        hyq(),
        crawl(),
        scenario("stairs"),
        "RF",
        cells=9,
        resolution_m=0.035,
        start_base_xy=STAIRS_START,
        angular="zero",
    )


def test_on_the_stairs_some_geometrically_safe_cells_are_dynamically_infeasible(stairs_zero):
    safe, feasible = stairs_zero.geometry.safe, stairs_zero.dynamics.feasible
    assert safe.any() and (safe & ~feasible).any()  # the paper's observation (Fig. 6)
    assert not (feasible & ~stairs_zero.dynamics.evaluated).any()


def test_every_cell_gives_the_reasons_it_is_not_a_foothold(stairs_zero):
    geometry, dynamics, reasons = stairs_zero.geometry, stairs_zero.dynamics, stairs_zero.reasons
    assert (len(reasons), len(reasons[0])) == geometry.grid.shape
    for index in np.ndindex(*geometry.grid.shape):
        failed = [name for name, mask in geometry.masks.items() if not mask[index]]
        assert reasons[index[0]][index[1]][: len(failed)] == failed  # every criterion is known here
        refused = bool(dynamics.evaluated[index] and not dynamics.feasible[index])
        assert ("infeasible" in reasons[index[0]][index[1]]) == refused
        assert (reasons[index[0]][index[1]] == []) == bool(geometry.safe[index] and not refused)
    assert any("infeasible" in cell for row in reasons for cell in row)  # L-dot = 0 refuses some


def test_every_refused_cell_gets_a_checked_certificate_of_its_failing_subhorizon(stairs_zero):
    explained = stairs_zero.explained()
    span, refused = stairs_zero.dynamics.subhorizons, stairs_zero.refused
    assert set(explained.infeasibility) == {tuple(int(i) for i in cell) for cell in np.argwhere(refused)}
    for index, answer in explained.infeasibility.items():
        assert answer.status == "infeasible" and answer.subhorizon in span
        # The certificate holds on the cell's own QP, rebuilt through the public problem.
        sub = explained.cell_problem(index).subproblems()[answer.subhorizon - span.start]
        assert answer.certificate is not None and answer.certificate.holds(build_convex(sub).qp)
        plain = stairs_zero.reasons[index[0]][index[1]]
        assert explained.reasons[index[0]][index[1]] == plain + answer.reasons
    entries = explained.to_dict()["infeasibility"]
    assert [tuple(e["index"]) for e in entries] == sorted(explained.infeasibility)
    assert "infeasibility" not in stairs_zero.to_dict()  # only an explained patch carries them


def test_the_selected_foothold_is_safe_and_feasible(stairs_zero):
    chosen = stairs_zero.selected
    assert chosen is not None
    assert stairs_zero.geometry.safe[chosen] and stairs_zero.dynamics.feasible[chosen]
    np.testing.assert_allclose(stairs_zero.selected_w, stairs_zero.cells_w[chosen])


def test_on_flat_ground_the_nominal_foothold_is_selected():
    result = evaluate_foothold_patch(hyq(), crawl(), scenario("flat"), "LF", cells=5, resolution_m=0.04)
    centre = (2, 2)
    assert all(mask[centre] for mask in result.geometry.masks.values())
    assert result.selected == centre


def test_patch_json_and_figure_are_written(tmp_path, capsys):
    out = tmp_path / "patch"
    code = main(
        [
            "patch",
            "--scenario",
            "stairs",
            "--leg",
            "RF",
            "--cells",
            "7",
            "--resolution",
            "0.04",
            "--angular",
            "zero",
            "--out",
            str(out),
        ]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    data = json.loads((out / "patch.json").read_text())
    assert np.array(data["cells"]).shape == (7, 7, 3)
    normals = np.array(data["normals"])  # each cell's terrain normal: unit, up on the treads
    np.testing.assert_allclose(np.linalg.norm(normals, axis=-1), 1.0)
    assert np.allclose(normals[np.array(data["safe"])], [0.0, 0.0, 1.0])
    assert set(data["masks"]) == {"known", "roughness", "kinematics", "leg_collision", "swing_collision"}
    safe = np.array(data["safe"])
    assert np.array_equal(safe, np.logical_and.reduce([np.array(m) for m in data["masks"].values()]))
    for i, row in enumerate(data["cost"]):
        for j, cost in enumerate(row):
            assert (cost is None) == (not data["feasible"][i][j])
    assert data["selected"] is None or data["safe"][data["selected"]["index"][0]][data["selected"]["index"][1]]
    assert data["settings"]["leg"] == "RF" and data["settings"]["formulation"] == "convex"
    png = (out / "patch.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert sorted(p.name for p in out.iterdir()) == ["patch.json", "patch.png"]


def test_the_nearest_first_search_picks_the_same_stairs_foothold(stairs_zero):
    lazy = evaluate_foothold_patch(
        hyq(),
        crawl(),
        scenario("stairs"),
        "RF",
        cells=9,
        resolution_m=0.035,
        start_base_xy=STAIRS_START,
        angular="zero",
        search="nearest_first",
    )
    assert lazy.selected == stairs_zero.selected and lazy.verification.ok
    assert lazy.dynamics.evaluated.sum() < stairs_zero.dynamics.evaluated.sum()
    with pytest.raises(ProblemError, match="search"):
        evaluate_foothold_patch(hyq(), crawl(), scenario("flat"), "RF", cells=5, rule="cost", search="nearest_first")


def _straight_stance_base(robot, setup, calls):
    """The reference generator's base model (the pipeline's default) as a ``stance_base``."""

    def base(times_s):
        calls.append(np.asarray(times_s))
        xy = np.array([setup.base_xy_at(t) for t in times_s])
        heights = [np.mean([setup.foothold_at(k, t)[2] for k in LEGS]) + robot.standing_base_height_m for t in times_s]
        pitches = np.interp(times_s, setup.state_times_s, [state.orientation[1] for state in setup.states])
        return np.column_stack([xy, heights]), np.column_stack([0.0 * pitches, pitches, 0.0 * pitches])

    return base


def test_a_planned_stance_base_poses_the_geometric_checks():
    robot, gait, stairs = hyq(), crawl(), scenario("stairs")
    setup = plan_setup(robot, gait, stairs, cycles=2, start_base_xy=STAIRS_START)
    patch = {"cells": 9, "resolution_m": 0.035, "setup": setup, "search": "nearest_first"}
    default = evaluate_foothold_patch(robot, gait, stairs, "RF", **patch)
    calls = []
    given = evaluate_foothold_patch(
        robot, gait, stairs, "RF", stance_base=_straight_stance_base(robot, setup, calls), **patch
    )
    for name in default.geometry.masks:
        assert np.array_equal(default.geometry.masks[name], given.geometry.masks[name]), name
    (times_s,) = calls  # the stance's samples, from touch-down to lift-off
    assert times_s[0] == pytest.approx(default.touch_down_time_s)
    assert times_s[-1] - times_s[0] == pytest.approx(gait.duty_factor * gait.period_s)

    def lagging(times_s):
        positions_w, angles = _straight_stance_base(robot, setup, [])(times_s)
        return positions_w - [0.1, 0.0, 0.0], angles

    moved = evaluate_foothold_patch(robot, gait, stairs, "RF", stance_base=lagging, **patch)
    assert not np.array_equal(moved.geometry.safe, default.geometry.safe)
    with pytest.raises(ProblemError) as error:
        evaluate_foothold_patch(
            robot, gait, stairs, "RF", stance_base=lambda t: (np.zeros((len(t), 3)), np.zeros(3)), **patch
        )
    assert error.value.field == "stance_base angles"


@pytest.mark.parametrize(
    "name", [n if n in FAST_ROBOTS else pytest.param(n, marks=pytest.mark.slow) for n in sorted(ROBOTS)]
)
def test_every_robot_selects_a_safe_feasible_verified_foothold_on_its_own_stairs(name, tmp_path, capsys):
    out = tmp_path / "patch"
    code = main(["patch", "--robot", name, "--scenario", "stairs", "--leg", "RF", "--workers", "1", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    data = json.loads((out / "patch.json").read_text())
    d = robot_defaults(load(name))
    settings = data["settings"]
    assert settings["robot"] == name
    assert (settings["step_height_m"], settings["tread_m"]) == (d.stairs_step_height_m, d.stairs_tread_m)
    assert (settings["cells"], settings["resolution_m"]) == (d.patch_cells, d.patch_resolution_m)
    assert settings["start_base_xy"] == [d.stairs_start_x_m, 0.0]
    assert data["nominal"][2] == pytest.approx(d.stairs_step_height_m)  # RF lands on the first step
    chosen = data["selected"]
    assert chosen is not None and chosen["verified"]
    i, j = chosen["index"]
    assert data["safe"][i][j] and data["feasible"][i][j]
    assert chosen["position"][2] == pytest.approx(d.stairs_step_height_m)


def test_patch_json_carries_certificates_unless_told_not_to(tmp_path, capsys):
    argv = ["patch", "--scenario", "stairs", "--cells", "5", "--resolution", "0.08", "--angular", "zero", "--all-cells"]
    runs = {}
    for name, extra in (("with", []), ("without", ["--no-certificates"])):
        assert main([*argv, *extra, "--out", str(tmp_path / name)]) == 0
        runs[name] = json.loads((tmp_path / name / "patch.json").read_text())
    refused = [
        [i, j]
        for i, row in enumerate(runs["with"]["evaluated"])
        for j, done in enumerate(row)
        if done and not runs["with"]["feasible"][i][j]
    ]
    assert refused and [e["index"] for e in runs["with"]["infeasibility"]] == refused
    assert "infeasibility" not in runs["without"]
    for i, j in refused:
        plain, told = runs["without"]["reasons"][i][j], runs["with"]["reasons"][i][j]
        assert plain[-1] == "infeasible" and told[: len(plain)] == plain and len(told) > len(plain)
