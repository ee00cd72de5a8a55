"""The closed loop on the stairs against its targets: crossing, tracking, real-time factor.

Runs `footholds simulate --scenario stairs` with the convex and the nonlinear formulation
(44 s simulated each) and prints the metrics next to the targets: crossed, CoM tracking RMS
<= 3 cm, pitch RMS <= 0.05 rad, >= 1x real time with the convex formulation.

    python benchmarks/bench_closed_loop.py [--json OUT]
"""

from __future__ import annotations

import argparse

from footholds.closed_loop import LoopSettings, PlannerSettings, metrics, run_closed_loop
from footholds.closed_loop.metrics import STAIRS_START_X_M, stairs_goal_x_m
from footholds.gait import crawl
from footholds.io import write_json_atomic
from footholds.robot import hyq
from footholds.terrain import scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", metavar="OUT")
    args = parser.parse_args()
    robot, stairs = hyq(), scenario("stairs")
    goal = stairs_goal_x_m(stairs)
    report = {}
    for formulation in ("convex", "nonlinear"):
        result = run_closed_loop(
            robot,
            crawl(),
            stairs,
            PlannerSettings(formulation=formulation),
            LoopSettings(duration_s=44.0, start_xy_w=(STAIRS_START_X_M, 0.0)),
        )
        m = report[formulation] = metrics(result, goal_x_m=goal, duration_s=44.0)
        print(
            f"{formulation:9}: crossed {m['success']}, CoM RMS {100 * m['com_tracking_rms_m']:.2f} cm (<= 3), "
            f"pitch RMS {m['pitch_tracking_rms_rad']:.4f} rad (<= 0.05), real time {m['real_time_factor']:.2f}x "
            f"(>= 1 convex), planner {1e3 * m['planner_time_per_step_s']['median']:.0f} ms/step"
        )
    if args.json:
        write_json_atomic(args.json, report)  # never a half-written file


if __name__ == "__main__":
    main()
