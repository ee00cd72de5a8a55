"""``footholds bench``: every speed figure and target in one run."""

from __future__ import annotations

import sys

from ..bench.runner import format_report, run
from ..io.files import check_writable, write_json_atomic
from ..validation import number
from ..viz.bench import plot_scaling
from .common import EXIT_OK, add_robot_options, robot_model, robot_source


def add_bench(sub) -> None:
    bench = sub.add_parser(
        "bench",
        help="measure the evaluator's speed next to C-CROC and the paper's stack, in one run",
        description="Run every speed benchmark in this process, side by side on the same problems: the convex "
        "patch (fast and straightforward paths, one core and --workers processes), hpp-bezier-com-traj (C-CROC) on "
        "the same candidates when installed (and footholds.check on them: as a list, one problem per call timed next to "
        "C-CROC's call on it, and as a list "
        "made all different, every core and one), the "
        "paper's stack (CVXPY rebuilt per solve + ECOS, the NLP rebuilt per "
        'solve) when cvxpy is installed (pip install "footholds[bench]"), the nonlinear path per candidate and per '
        "crawl cycle (and the convex one), the geometric checks of the stairs patch (15x15 and 31x31 cells), one "
        "planning step, the stairs patch of footholds patch (convex and "
        "nonlinear, NLP building included; the trot's convex), the scaling with candidates and horizon length, the "
        "peak memory of a patch in a fresh process, and the closed loop's split next to bare MuJoCo physics. "
        "Prints a table with the ratios and the speed targets, and a calibration "
        "(a fixed workload timed before and after: the machine's speed during the run). The problems are HyQ's "
        "(the paper's, which the targets are for) unless --robot or --urdf names another robot.",
    )
    add_robot_options(
        bench, "the robot whose problems are timed: its crawl, stairs, patch and f_max (default: hyq, the targets')"
    )
    bench.add_argument(
        "--quick", action="store_true", help="9x9 patches, fewer repeats and no nonlinear stairs patch (a quicker run)"
    )
    bench.add_argument("--json", metavar="OUT.json", help="also write every figure as JSON")
    bench.add_argument("--plot", metavar="OUT.png", help="also plot time vs candidates and vs horizon length")
    bench.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="processes for the parallel patch (default: 2, or 1 on a one-core machine)",
    )


def run_bench(args) -> int:
    for path in (args.json, args.plot):
        if path:
            check_writable(path)
    workers = None if args.workers is None else number(args.workers, "--workers", low=1, high=64, integer=True)
    robot_model(args)  # a bad robot is a usage error before any timing
    report = run(quick=args.quick, workers=workers, progress=_say, robot=robot_source(args))
    print(format_report(report))
    if args.json:
        write_json_atomic(args.json, report)
    if args.plot:
        plot_scaling(report, args.plot)
    return EXIT_OK


def _say(name: str) -> None:
    print(f"bench: {name}", file=sys.stderr)
