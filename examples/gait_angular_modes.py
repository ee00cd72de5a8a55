"""Which convex angular mode agrees with the nonlinear formulation on trots and paces.

    python examples/gait_angular_modes.py            # the full sample (~10 min on 2 cores)
    python examples/gait_angular_modes.py --quick    # 16 problems (< 1 min)
    python examples/gait_angular_modes.py --stones   # HyQ crawls on tilted stones (~5 min)

Transition problems of one gait cycle are planned as the closed loop plans them
(:func:`footholds.planning.plan_setup`, ``cycles=1``): HyQ trots at 0.2, 0.3 and 0.4 m/s and a
pace at 0.2 m/s, Go2 a trot and a pace at 0.4 m/s and, for comparison, each robot's crawl; on
flat ground and on the robot's stairs at three start positions (paces: one). In each, every leg
of the pair that lifts off first is moved, one at a time, to cells around its nominal foothold
(:func:`cell_offsets`): the nominal, its eight neighbours (HyQ 2 cm), four cells at the patch's
edge (HyQ 14 cm) and four beyond the patch, twice as far.

``--stones`` samples HyQ's crawl on tilted stones instead
(:class:`~footholds.terrain.scenarios.TiltedStones`, the randomized trials' course of
:func:`~footholds.closed_loop.trials.stones_course`): seeds 0-3 at friction 0.4, the base at
four positions over the stones, the planner's friction the pyramid inscribed in that cone and
its 3 cm edge margin there: where a free L_dot (``tracked``) may say yes to a stone no rotation
of the base stands on.

Each problem is solved by the convex QP in every angular mode — ``tracked``, ``bounded`` at fixed
bounds and at the robot's own bound for a tolerated tilt (:func:`robot_bound_nm`), ``zero`` — and
by the nonlinear formulation with L_dot tied to the base rotation (CasADi + IPOPT, angular mode
``tracked``), the reference. IPOPT starts from the convex solution; where that ends without a
solution it starts again from the hover guess, and the problem is NLP-feasible when either start
converges. Any other ending is an NLP-infeasible verdict, counted as solver trouble when it was
not IPOPT's own infeasibility report (iteration limit, "acceptable" level, restoration failure).
Every feasible answer, convex or nonlinear, is re-checked by ``verify()``. For each problem the
least bound the convex QP accepts is found by bisection and expressed as a tilt.

The report: one confusion matrix per mode and robot (convex feasible/infeasible x NLP
feasible/infeasible) for the trots and paces and for the crawls, the convex solve time per
problem (a structure's first solve, which builds its functions, not timed), the NLP's time (both
starts), and the critical tilts.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Sequence

from footholds.experiments.angular_modes import *  # noqa: F403 (the study's names, for this script and its test)
from footholds.experiments.angular_modes import (
    ROBOT_TILTS_DEG,
    cases,
    report_lines,
    robot_bound_nm,
    run,
    stones_cases,
    verification_failures,
)
from footholds.robot import load, robot_defaults


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="a few problems, under a minute")
    parser.add_argument("--stones", action="store_true", help="HyQ's crawl on tilted stones instead")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: 1 with --quick, else up to 2)")
    args = parser.parse_args(argv)
    if args.workers is None:
        args.workers = 1 if args.quick else min(2, os.cpu_count() or 1)
    began = time.perf_counter()
    rows = run(stones_cases() if args.stones else cases(args.quick), args.workers, quick=args.quick)
    for name in ("hyq", "go2"):
        robot = load(name)
        gait = robot_defaults(robot).gait("trot")
        bounds = ", ".join(f"{t:g} deg {robot_bound_nm(robot, gait, math.radians(t)):.3g} N m" for t in ROBOT_TILTS_DEG)
        print(f"{name} trot and pace: robot bounds {bounds}")
    for line in report_lines([r for r in rows if r.dynamic], "Trots and paces"):
        print(line)
    for line in report_lines([r for r in rows if not r.dynamic], "Crawls"):
        print(line)
    failures = verification_failures(rows)
    print(f"\nverify() failures on feasible answers: {len(failures)}")
    for line in failures:
        print("  " + line)
    print(f"wall time {time.perf_counter() - began:.0f} s, {args.workers} worker(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
