"""Why refused cells are infeasible, and Quadruped-PyMPC's foothold slot: time per cell, per call.

Times `explain_infeasible` (the cell solved again and its failing sub-horizon's Farkas
certificate found and re-checked) on every refused cell of HyQ's stairs patch of 15 x 6 cm cells,
checked dynamically whether safe or not, with L_dot = 0 and with L_dot bounded at 26.28 N m; then
ten calls of `PyMPCFootholdEvaluator` on a flat 7 x 7 map (Go2, trot, 0.3 m/s).

    python benchmarks/bench_reasons_and_slot.py
"""

from __future__ import annotations

import time

import numpy as np

from footholds.integrations import PyMPCFootholdEvaluator
from footholds.robot import load, robot_defaults
from footholds.selection.infeasibility import explain_infeasible
from footholds.selection.pipeline import evaluate_foothold_patch

MODES = {"L_dot = 0": {"angular": "zero"}, "L_dot bounded 26.28 N m": {"angular": "bounded", "angular_bound_nm": 26.28}}


def certificates() -> None:
    robot = load("hyq")
    defaults = robot_defaults(robot)
    for name, fields in MODES.items():
        patch = evaluate_foothold_patch(
            robot,
            defaults.gait("crawl"),
            defaults.scenario("stairs"),
            "RF",
            cells=15,
            resolution_m=0.06,
            evaluate_all=True,
            start_base_xy=(defaults.stairs_start_x_m, 0.0),
            **fields,
        )
        span = patch.dynamics.subhorizons
        starts = patch.setup.state_times_s[span.start : span.stop]
        times, certified = [], 0
        for index in (tuple(int(i) for i in cell) for cell in np.argwhere(patch.refused)):
            began = time.perf_counter()
            answer = explain_infeasible(patch.cell_problem(index), first_subhorizon=span.start, start_times_s=starts)
            times.append(time.perf_counter() - began)
            certified += answer is not None and answer.certificate is not None
        print(
            f"{name}: {len(times)} refused cells, {certified} certified; "
            f"{1e3 * np.median(times):.1f} ms a cell median, max {1e3 * max(times):.1f}"
        )


def slot_calls(count: int = 10) -> None:
    evaluator = PyMPCFootholdEvaluator("FR")
    heights = np.full((7, 7), -0.29)  # flat ground 0.29 m below the hip, as Go2 stands
    call = (heights, np.array([0.3, 0.0, 0.0]), np.zeros(3), np.zeros(3), 0.0, True)
    evaluator(*call)  # the solvers' structures are built at the first call
    times, statuses = [], set()
    for _ in range(count):
        began = time.perf_counter()
        statuses.add(str(evaluator(*call)[3]["status"]))
        times.append(time.perf_counter() - began)
    print(
        f"PyMPCFootholdEvaluator: {1e3 * np.median(times):.1f} ms a call median, max {1e3 * max(times):.1f}; {statuses}"
    )


if __name__ == "__main__":
    certificates()
    slot_calls()
