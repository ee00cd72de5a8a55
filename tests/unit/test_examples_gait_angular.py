"""examples/gait_angular_modes.py on two problems: the core that its confusion matrices count."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "gait_angular_modes.py"


@pytest.fixture(scope="module")
def script():
    pytest.importorskip("casadi")
    spec = importlib.util.spec_from_file_location("gait_angular_modes", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


@pytest.fixture(scope="module")
def rows(script):
    """The nominal foothold and an edge cell of the first swing leg of a HyQ trot on flat ground."""
    case = script.Case("hyq", "trot", 0.3, "flat", 0.0)
    samples = script.samples(case, script.default_modes, quick=True)
    chosen = [s for s in samples if s.offset_cells in ((0, 0), (7, 0))]
    assert len(chosen) == 2
    return [script.solve_sample(s) for s in chosen]


def test_every_feasible_answer_verifies(rows, script):
    assert script.verification_failures(rows) == []
    for row in rows:
        for verdict in (*row.convex.values(), row.nonlinear):
            assert (verdict.verified is None) == (not verdict.feasible)


def test_confusion_counts_add_up(rows, script):
    for mode in rows[0].mode_labels:
        counts = script.confusion(rows, mode)
        assert sum(counts.values()) == len(rows)
        assert counts["tp"] + counts["fn"] == sum(r.nonlinear.feasible for r in rows)
        assert counts["tp"] + counts["fp"] == sum(r.convex[mode].feasible for r in rows)


def test_the_modes_nest_on_a_level_base(rows):
    # The trot's designed orientation is constant (L_dot_ref = 0): zero ⊆ bounded ⊆ tracked,
    # and a larger bound never rejects what a smaller one accepts.
    order = ["zero", "bounded 5", "bounded 10", "bounded 25", "bounded 50", "bounded 100", "tracked"]
    for row in rows:
        feasible = [row.convex[mode].feasible for mode in order]
        assert feasible == sorted(feasible)


def test_robot_bound_scales_with_inertia_over_swing_squared(script):
    from footholds.robot import load, robot_defaults

    robot = load("hyq")
    gait = robot_defaults(robot).gait("trot")
    one = script.robot_bound_nm(robot, gait, math.radians(1.0))
    assert script.robot_bound_nm(robot, gait, math.radians(2.0)) == pytest.approx(2.0 * one)
    swing = (1.0 - gait.duty_factor) * gait.period_s
    i_min = min(robot.inertia_body[0][0], robot.inertia_body[1][1], robot.inertia_body[2][2])
    assert one == pytest.approx(2.0 * math.pi**2 * i_min * math.radians(1.0) / swing**2, rel=0.05)


def test_the_stones_sample_plans_crawls_on_the_stones_with_the_pyramid_inside_their_cone(script):
    cases = script.stones_cases()
    assert len(cases) == 16 and {c.terrain for c in cases} == {"tilted_stones"} and len({c.seed for c in cases}) == 4
    samples = script.samples(cases[5], script.default_modes, quick=True)
    assert samples and all(s.problem.friction == pytest.approx(script.STONES_FRICTION / math.sqrt(2)) for s in samples)
    row = script.solve_sample(samples[0])  # the nominal cell
    assert row.convex["tracked"].feasible and row.convex["tracked"].verified


def test_the_markdown_matrices_count_every_problem_once_per_mode(rows, script):
    text = script.confusion_markdown(rows, "Trots")
    assert text.startswith("**Trots** (2 problems")
    for mode in rows[0].mode_labels:
        (line,) = [row for row in text.splitlines() if row.startswith(f"| {mode} |")]
        counts = [int(x) for x in line.split("|")[2].split("/")]
        assert sum(counts) == len(rows)
    assert script.confusion_markdown([], "none") == ""
