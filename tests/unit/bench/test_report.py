"""The benchmark report: targets are judged met only by figures on the right side."""

from footholds.bench.report import targets


def test_targets_are_met_only_by_figures_on_the_right_side():
    report = {
        "convex_patch": {"patch_parallel_ms": 40.0},
        "ccroc": {
            "available": True,
            "patch_ms": 60.0,
            "check_list": {"check_list_ms": 30.0, "single_ms": 1.2, "ccroc_single_ms": 1.0},
        },
        "nonlinear": {"candidate_warm_ms": 12.0, "cycle_ms": 20.0, "cycle_convex_ms": 5.5},
        "planning_step": {"total_ms": 19.0},
        "geometry": {"sizes": {"31": {"ms": 5.5}}},
        "memory": {"patch_peak_rss_mb": 301.0},
        "stairs_patch": {"convex_ms": 30.0, "nonlinear_ms": None},
        "closed_loop": {"loop_over_physics": 0.2},
    }
    met = {row["target"]: row["met"] for row in targets(report)}
    assert met == {
        "15x15 convex patch, default mode [ms]": True,
        "C-CROC patch time / ours (default mode)": False,  # 1.5x, not 2x
        "C-CROC sweep time / check(list)": True,  # 2x
        "C-CROC / check(one problem, met new)": False,  # 0.83x
        "nonlinear per warm-started candidate [ms]": False,
        "nonlinear per crawl cycle [ms]": True,
        "one planning step [ms]": True,
        "geometric checks, 31x31 stairs patch [ms]": False,
        "peak memory of a patch sweep [MB]": False,
        "convex crawl cycle [ms]": False,
        "stairs patch, convex [ms]": True,
        "stairs patch, trot, convex [ms]": None,  # not in this report
        "stairs patch, nonlinear [ms]": None,  # --quick: not run
        "closed loop / bare physics (speed)": True,  # 1/5 >= 1/8
    }
    report["ccroc"] = {"available": False}
    assert targets(report)[1]["met"] is None  # not measured is not "missed"
    report["quick"] = True  # a 9 x 9 patch says nothing about the 15 x 15 target
    assert targets(report)[0]["met"] is None
