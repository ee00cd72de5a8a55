"""The benchmark runner's sections: what they compare must agree; targets are judged right."""

import pytest

from footholds.bench import ccroc, runner
from footholds.cli import main
from footholds.robot import hyq


@pytest.fixture(scope="module")
def robot():
    return hyq()


def test_the_fast_and_straightforward_paths_agree_on_the_benchmark_patch(robot):
    section = runner.convex_patch(robot, cells=3, workers=2, straightforward=5)
    assert section["candidates"] == 9 and section["straightforward"]["candidates"] == 5
    assert section["straightforward"]["verdicts_agree"] == 5
    assert section["mode"]["angular"] == "tracked" and section["mode"]["max_normal_force_n"] is not None


@pytest.mark.skipif(not ccroc.available(), reason=f"hpp-bezier-com-traj is not installed: {ccroc.INSTALL}")
def test_ccroc_and_our_fast_path_agree_on_the_same_candidates(robot):
    section = runner.versus_ccroc(robot, cells=3, workers=1)
    assert section["available"] and section["verdicts_agree"] == section["candidates"] == 9


def test_targets_are_met_only_by_figures_on_the_right_side():
    report = {
        "convex_patch": {"patch_parallel_ms": 40.0},
        "ccroc": {"available": True, "patch_ms": 60.0},
        "nonlinear": {"candidate_warm_ms": 12.0, "cycle_ms": 50.0, "cycle_convex_ms": 5.5},
        "planning_step": {"total_ms": 99.0},
        "memory": {"patch_peak_rss_mb": 301.0},
        "stairs_patch": {"convex_ms": 90.0, "nonlinear_ms": None},
    }
    met = {row["target"]: row["met"] for row in runner.targets(report)}
    assert met == {
        "15x15 convex patch, default mode [ms]": True,
        "C-CROC patch time / ours (default mode)": False,  # 1.5x, not 2x
        "nonlinear per warm-started candidate [ms]": False,
        "nonlinear per crawl cycle [ms]": True,
        "one planning step [ms]": True,
        "peak memory of a patch sweep [MB]": False,
        "horizon issue: convex crawl cycle [ms]": False,
        "horizon issue: nonlinear crawl cycle [ms]": True,
        "horizon issue: nonlinear re-solve [ms]": True,  # 12 <= 20, though > 10 above
        "foothold issue: stairs patch, convex [ms]": True,
        "foothold issue: stairs patch, nonlinear [ms]": None,  # --quick: not run
    }
    report["ccroc"] = {"available": False}
    assert runner.targets(report)[1]["met"] is None  # not measured is not "missed"
    report["quick"] = True  # a 9 x 9 patch says nothing about the 15 x 15 target
    assert runner.targets(report)[0]["met"] is None


@pytest.mark.parametrize("argv, message", [
    (["bench", "--json", "/nonexistent/x.json"], "does not exist"),
    (["bench", "--workers", "0"], "--workers"),
])
def test_bench_rejects_bad_options_before_running(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_the_stairs_patch_section_says_what_settled_its_qps_and_agrees_with_the_cells_own_problems(robot):
    section = runner.stairs_patch(robot, workers=1, nonlinear=False, straightforward=4)
    settled = section["convex_settled_by"]
    assert sum(settled.values()) == section["safe_cells"] * section["subhorizons"]  # every cell feasible: all answered
    assert settled["partial"] > 0 and section["straightforward"] == {"cells": 4, "agree": 4}
