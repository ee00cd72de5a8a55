"""Fig. 5 revisited: where do L_dot = 0 references pitch the base more than nonlinear ones?

    python examples/fig5_revisited.py            # crawls 0.05-0.2 m/s and a trot, up and down the stairs (~15 min)
    python examples/fig5_revisited.py --quick    # the crawl at 0.1 m/s only

The paper's Fig. 5 compares the base's pitch rate while HyQ crawls over the stairs with
references planned with L_dot = 0 (convex, ``angular="zero"``) and with the nonlinear
formulation (the base orientation optimized): the L_dot = 0 references pitch the base more. At
the paper's 0.05 m/s crawl the reproduction measures a peak ratio of 0.88 (``footholds
reproduce``): a slow crawl asks almost no angular momentum. This script runs both formulations
over the stairs at faster crawls and, for a trot, the trot's own default (L_dot bounded) against
the nonlinear references (L_dot = 0 cannot trot: every trot problem is infeasible with it, so
the loop would run on its fallback), and prints, per run, whether it crossed and the peak and RMS
pitch rate, and per pair the ratios zero (or bounded) over nonlinear.
"""

from __future__ import annotations

import argparse
import sys
import time

from footholds.closed_loop import LoopSettings, PlannerSettings, metrics, run_closed_loop
from footholds.closed_loop.metrics import stairs_goal_x_m
from footholds.robot import hyq, robot_defaults

CRAWL_SPEEDS_M_S = (0.05, 0.1, 0.15, 0.2)
TROT_SPEED_M_S = 0.2


def runs(quick: bool) -> list[tuple[str, float, PlannerSettings, PlannerSettings]]:
    """(gait, speed, the L_dot = 0 or bounded settings, the nonlinear settings) per comparison."""
    out = []
    for speed in (0.1,) if quick else CRAWL_SPEEDS_M_S:
        velocity = (speed, 0.0)
        out.append(
            (
                "crawl",
                speed,
                PlannerSettings(angular="zero", velocity_w=velocity),
                PlannerSettings(formulation="nonlinear", velocity_w=velocity),
            )
        )
    if not quick:
        velocity = (TROT_SPEED_M_S, 0.0)
        out.append(
            (
                "trot",
                TROT_SPEED_M_S,
                PlannerSettings(velocity_w=velocity),
                PlannerSettings(formulation="nonlinear", velocity_w=velocity),
            )
        )
    return out


def walk(gait_name: str, speed: float, planner: PlannerSettings) -> dict:
    """One crossing of HyQ's stairs; its metrics."""
    robot = hyq()
    defaults = robot_defaults(robot)
    stairs, gait = defaults.stairs(), defaults.gait(gait_name)
    distance = stairs_goal_x_m(stairs, robot=robot) - defaults.stairs_start_x_m
    periods = -(-distance * 1.05 // (speed * gait.period_s))
    duration = float(periods * gait.period_s)
    loop = LoopSettings(duration_s=duration, start_xy_w=(defaults.stairs_start_x_m, 0.0))
    result = run_closed_loop(robot, gait, stairs, planner, loop)
    return metrics(result, goal_x_m=stairs_goal_x_m(stairs, robot=robot), duration_s=duration)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="the crawl at 0.1 m/s only")
    args = parser.parse_args(argv)
    began = time.perf_counter()
    print(
        f"{'gait':6} {'speed':>6}  {'references':12} {'crossed':>7}  {'peak pitch rate':>15}  {'RMS':>6}  {'fallbacks':>9}"
    )
    for gait, speed, baseline, nonlinear in runs(args.quick):
        figures = {}
        for label, settings in (("zero" if gait == "crawl" else "bounded", baseline), ("nonlinear", nonlinear)):
            m = walk(gait, speed, settings)
            figures[label] = m
            print(
                f"{gait:6} {speed:6.2f}  {label:12} {'yes' if m['success'] else 'no':>7}  "
                f"{m['peak_pitch_rate_rad_s']:15.3f}  {m['pitch_rate_rms_rad_s']:6.3f}  {m['fallback_steps']:9d}",
                flush=True,
            )
        (a, b) = figures.values()
        print(
            f"{'':6} {'':6}  ratio peak {a['peak_pitch_rate_rad_s'] / b['peak_pitch_rate_rad_s']:.2f}, "
            f"RMS {a['pitch_rate_rms_rad_s'] / b['pitch_rate_rms_rad_s']:.2f}",
            flush=True,
        )
    print(f"wall time {time.perf_counter() - began:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
