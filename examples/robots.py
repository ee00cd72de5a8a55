"""Every quadruped of example-robot-data: its derived defaults, a crawl plan and a stairs patch.

Prints the Markdown table of docs/robots.md (all but its closed-loop columns, which come from
``footholds simulate --robot NAME``):

    python examples/robots.py            # every robot
    python examples/robots.py go2 solo12 # some
"""

from __future__ import annotations

import sys
import time

import numpy as np

import footholds
from footholds.planning import plan_problem
from footholds.robot import ROBOTS, load, robot_defaults


def row(name: str) -> str:
    robot = load(name)
    d = robot_defaults(robot)
    gait = d.gait("crawl")
    plan = footholds.check(plan_problem(robot, gait, d.scenario("flat")))
    start = time.perf_counter()
    patch = footholds.evaluate_foothold_patch(
        robot, gait, d.scenario("stairs"), "RF", start_base_xy=(d.stairs_start_x_m, 0.0)
    )
    patch_s = time.perf_counter() - start
    safe, feasible = int(patch.geometry.safe.sum()), int(np.sum(patch.dynamics.feasible & patch.geometry.safe))
    moved_cm = 100.0 * float(np.linalg.norm(patch.selected_w[:2] - patch.nominal_w[:2])) if patch.selected else None
    selected = "none" if moved_cm is None else f"{moved_cm:.1f} cm from nominal"
    return (
        f"| {name} | {robot.mass_kg:.1f} | {robot.leg_length_m:.3f} | {robot.foot_radius_m * 100:.1f} "
        f"| {d.max_normal_force_n:.0f} | {d.crawl_period_s:.2f} | {100 * d.velocity_m_s:.1f} "
        f"| {d.patch_cells} × {100 * d.patch_resolution_m:.1f} | {100 * d.stairs_step_height_m:.1f} / "
        f"{100 * d.stairs_tread_m:.1f} | {plan.status} | {feasible}/{safe} of {patch.geometry.safe.size}, {selected} "
        f"| {1000 * patch_s:.0f} |"
    )


def main(names: list[str]) -> None:
    print(
        "| robot | mass [kg] | leg length [m] | foot radius [cm] | f_max [N] | crawl period [s] | speed [cm/s] "
        "| patch [cells × cm] | stairs step / tread [cm] | flat crawl plan | stairs RF patch: feasible/safe, selected "
        "| patch time [ms] |"
    )
    print("|" + "---|" * 12)
    for name in names:
        print(row(name), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:] or list(ROBOTS))
