"""Which convex angular mode agrees with the nonlinear formulation on trots, paces and crawls.

    python examples/gait_angular_modes.py            # the full sample (~10 min on 2 cores)
    python examples/gait_angular_modes.py --quick    # 16 problems (< 1 min)
    python examples/gait_angular_modes.py --stones   # HyQ crawls on tilted stones (~3 min)

The study itself, which problems are sampled, how each is solved and what is counted, is
:mod:`footholds.experiments.angular_modes`; this script runs it and prints one confusion matrix
per mode and robot, the solve times, the feasible counts per case and the critical tilts.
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
