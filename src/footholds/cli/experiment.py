"""``footholds experiment``: foothold selectors compared in paired randomized closed-loop trials."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..closed_loop.planner import SELECTORS
from ..closed_loop.trials import TRIAL_SCENARIOS
from ..errors import ProblemError
from ..experiments.selectors import run_experiment, write_experiment
from ..robot import robot_defaults
from ..validation import number
from .common import ANGULAR_CHOICES, add_robot_options, robot_fields, robot_model
from .simulate import _planner, velocity_argument

DEFAULT_SELECTORS = "nominal,vfa,vfa+convex"


def selectors_argument(text: str) -> tuple[str, ...]:
    """``NAME,NAME,...`` as selector names (argparse type; checked against SELECTORS later)."""
    return tuple(part.strip() for part in text.split(",") if part.strip())


def add_experiment(sub) -> None:
    parser = sub.add_parser(
        "experiment",
        help="compare foothold selectors (reference only, geometry alone, geometry + dynamic check) in paired "
        "randomized closed-loop trials",
        description="Walk the same randomized trials (seeds S .. S+N-1: the same terrain, friction, push and state "
        "noise) once per foothold selector: nominal (the reference generator's footholds, no checks), vfa "
        "(geometric checks alone: the nearest safe cell), vfa+convex and vfa+nonlinear (geometric checks, then the "
        "dynamic check). Writes DIR/summary.json (per selector the successes, the failures' seeds and causes, "
        "falls, slips; McNemar's exact test for each pair), DIR/report.md and DIR/success.png.",
    )
    add_robot_options(parser)
    parser.add_argument(
        "--scenario",
        default="tilted_stones",
        choices=TRIAL_SCENARIOS,
        help="tilted_stones (default: stones tilted 14-28 degrees within the 30-degree slope limit, each with "
        "its own friction 0.3-0.5, the platforms' drawn in 0.3-0.5 per seed, read from the map), stairs (step "
        "height and tread drawn per seed) or flat",
    )
    parser.add_argument("--gait", default="crawl", choices=["crawl", "trot", "pace"], help="the gait (default: crawl)")
    parser.add_argument(
        "--selectors",
        type=selectors_argument,
        default=selectors_argument(DEFAULT_SELECTORS),
        metavar="LIST",
        help=f"comma-separated selectors from {', '.join(SELECTORS)} (default: {DEFAULT_SELECTORS})",
    )
    parser.add_argument("--trials", type=int, default=10, metavar="N", help="paired trials per selector (default 10)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the first trial (default 0)")
    parser.add_argument(
        "--velocity",
        type=velocity_argument,
        metavar="VX[,VY]",
        help="commanded velocity [m/s] (default: the robot's for the gait, HyQ crawl 0.05, trot and pace 0.2)",
    )
    parser.add_argument(
        "--formulation",
        default="convex",
        choices=["convex", "nonlinear"],
        help="the reference trajectories of every selector (default: convex)",
    )
    parser.add_argument(
        "--angular", choices=ANGULAR_CHOICES, help="angular mode of the convex problems (default: the gait's)"
    )
    parser.add_argument("--angular-bound", type=float, metavar="NM", help="angular_bound [N m] for --angular bounded")
    parser.add_argument(
        "--workers",
        type=int,
        default=1,
        metavar="N",
        help="processes walking the trials at once (default 1; the outcomes do not depend on it)",
    )
    parser.add_argument(
        "--out", default="experiment_out", metavar="DIR", help="output folder (default: experiment_out)"
    )
    parser.set_defaults(yaw_rate=0.0, commands=None)


def run_experiment_command(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ProblemError("--out", f"{out} exists and is not a folder")
    if args.angular == "bounded" and args.angular_bound is None:
        raise ProblemError("--angular-bound", "--angular bounded needs a bound [N m]")
    for name in args.selectors or ("",):
        if name not in SELECTORS:
            raise ProblemError("--selectors", f"unknown selector {name!r}; allowed: {', '.join(SELECTORS)}")
    if len(set(args.selectors)) != len(args.selectors):
        raise ProblemError("--selectors", f"name each selector once, got {','.join(args.selectors)}")
    number(args.trials, "--trials", low=1, high=1000, integer=True)
    number(args.seed, "--seed", low=0, high=2**31 - 1, integer=True)
    number(args.workers, "--workers", low=1, high=64, integer=True)
    robot = robot_model(args)
    gait = robot_defaults(robot).gait(args.gait)
    planner = _planner(args, robot, gait)

    def report(name: str, done: int, total: int, ok: bool) -> None:
        print(
            f"  {name}: trial {done}/{total} (seed {args.seed + done - 1}): {'ok' if ok else 'FAILED'}",
            file=sys.stderr,
            flush=True,
        )

    summary = run_experiment(
        robot, gait, args.scenario, args.selectors, args.trials, args.seed, planner, report, args.workers
    )
    summary["settings"] = {
        **robot_fields(args, robot),
        "velocity_m_s": list(planner.velocity_w),
        "formulation": args.formulation,
        "angular": planner.angular,
        "angular_bound_nm": planner.angular_bound_nm,
    }
    written = write_experiment(summary, out)
    for name, s in summary["selectors"].items():
        print(f"  {name:14} {s['successes']}/{s['trials']}  failed seeds: {s['failed_seeds'] or 'none'}")
    for c in summary["comparisons"]:
        print(f"  {c['a']} vs {c['b']}: {c['a_only']} vs {c['b_only']} discordant seeds, p = {c['p_value']:.3g}")
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0
