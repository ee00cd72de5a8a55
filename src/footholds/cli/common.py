"""What the subcommands share: exit codes, the robot, scenario names and defaults, terrain and progress.

Every default that depends on the robot comes from :func:`footholds.robot.robot_defaults` of the
robot of ``--robot``/``--urdf`` (HyQ: the paper's numbers).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import ProblemError, RobotModelError
from ..feasibility.problem import ANGULAR_MODES, CONSTRAINT_MODES
from ..io.robots import RobotSource, parse_foot_frames
from ..io.terrain import load_terrain
from ..robot import DEFAULT_ROBOT, ROBOTS, RobotModel, robot_defaults
from ..terrain import Terrain
from ..validation import number

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE = 0, 1, 2
EXIT_ITEMS_FAILED = 3  # sweep --strict: the sweep ran, and some of its items are recorded as errors
SCENARIO_NAMES = [
    "flat",
    "stairs",
    "gap",
    "stepping_stones",
    "rough",
    "tilted_stones",
    "narrow_stones",
    "high_steps",
]  # footholds.terrain.SCENARIOS
STAIRS_OPTIONS = {"step_height_m": "--step-height", "tread_m": "--tread"}

ANGULAR_CHOICES = [mode.value for mode in ANGULAR_MODES]
"""The angular modes' names, as argparse lists them in its messages (not the enums' reprs)."""
CONSTRAINT_CHOICES = [mode.value for mode in CONSTRAINT_MODES]
"""The constraint modes' names, likewise."""


ROBOT_HELP = (
    "the robot, from example-robot-data (default: hyq); the gait's period and speed, f_max, the patch and the "
    "stairs are scaled to it"
)


def add_robot_options(parser: argparse.ArgumentParser, robot_help: str = ROBOT_HELP) -> None:
    """--robot NAME, or --urdf PATH with --foot-frames: the robot a subcommand works with."""
    group = parser.add_argument_group("robot")
    which = group.add_mutually_exclusive_group()
    which.add_argument("--robot", choices=list(ROBOTS), help=robot_help)
    which.add_argument("--urdf", metavar="PATH", help="a quadruped's URDF instead of --robot")
    group.add_argument(
        "--foot-frames",
        metavar="LF=a,RF=b,LH=c,RH=d",
        help="with --urdf: the foot frame of each leg, or four frames (put on the legs by position) "
        '(default: the four body frames whose name ends in "foot")',
    )


def robot_source(args) -> RobotSource:
    """Where the robot of --robot / --urdf / --foot-frames comes from (every option checked)."""
    if args.urdf is None:
        if args.foot_frames is not None:
            raise ProblemError("--foot-frames", "applies to --urdf only")
        return RobotSource(args.robot or DEFAULT_ROBOT)
    if not Path(args.urdf).is_file():
        raise ProblemError("--urdf", f"{args.urdf}: file not found")
    frames = None
    if args.foot_frames is not None:
        try:
            frames = parse_foot_frames(args.foot_frames)
        except ProblemError as error:
            raise ProblemError("--foot-frames", error.reason) from None
    return RobotSource(None, Path(args.urdf), frames)


def robot_model(args) -> RobotModel:
    """The robot of --robot / --urdf / --foot-frames; errors name the option."""
    try:
        return robot_source(args).load()
    except RobotModelError as error:
        if args.urdf is None:
            option = "--robot"
        else:  # a frame the URDF lacks, or four feet not found: the frames are what to fix
            option = "--foot-frames" if args.foot_frames is not None and "frame" in str(error) else "--urdf"
        raise ProblemError(option, str(error)) from None


def robot_fields(args, robot: RobotModel) -> dict:
    """The robot as output files name it: ``robot`` (its name) and, for --urdf, ``urdf`` and ``foot_frames``."""
    return {**robot_source(args).to_dict(), "robot": robot.name}


def add_stairs_options(parser: argparse.ArgumentParser) -> None:
    """--step-height and --tread of the stairs scenario (default: scaled to the robot)."""
    parser.add_argument(
        "--step-height",
        type=float,
        metavar="M",
        help="stairs: the height of every step [m] (default: the robot's, HyQ 0.08)",
    )
    parser.add_argument(
        "--tread", type=float, metavar="M", help="stairs: the depth of every tread [m] (default: the robot's, HyQ 0.30)"
    )


def stairs_params(args) -> dict:
    """The stairs parameters given on the command line (positive, [m]); an error for another terrain."""
    given = {}
    for key, value in (("step_height_m", args.step_height), ("tread_m", args.tread)):
        if value is None:
            continue
        if getattr(args, "terrain", None) or args.scenario != "stairs":
            raise ProblemError(STAIRS_OPTIONS[key], "applies to --scenario stairs only")
        given[key] = number(value, STAIRS_OPTIONS[key], low=0.0, low_open=True, high=10.0)
    return given


def add_walking_options(parser: argparse.ArgumentParser, default_scenario: str) -> None:
    """Robot, terrain, gait and dynamic-check options shared by plan and patch."""
    add_robot_options(parser)
    parser.add_argument(
        "--scenario",
        default=default_scenario,
        choices=SCENARIO_NAMES,
        help=f"terrain (default: {default_scenario}): flat; stairs (the paper's, scaled to the robot: for HyQ two "
        "8 cm steps up, a landing, two down; first riser at x = 0.8 m); gap; stepping_stones; rough (seeded bumps); "
        "tilted_stones (stones tilted up to 28 degrees, each with its own friction 0.3-0.5; platforms 0.4); "
        "narrow_stones (10 cm stones, jittered); high_steps (18 cm steps, near the kinematic limit)",
    )
    parser.add_argument(
        "--terrain",
        metavar="FILE",
        help="a terrain file instead of --scenario: a .json/.yaml scenario or height-map description, an .npz "
        "(saved by footholds.io.terrain, or a legged_gym height field), a GeoTIFF (.tif), or a ROS 2 bag of grid_map "
        "messages (a folder, .mcap or .db3); unknown (NaN) cells are unsafe",
    )
    add_stairs_options(parser)
    parser.add_argument(
        "--gait",
        default="crawl",
        choices=["crawl", "trot"],
        help="crawl (duty 0.9; default) or trot (duty 0.6); the period is the robot's (HyQ: crawl 4 s, trot 0.6 s)",
    )
    parser.add_argument(
        "--formulation",
        default="convex",
        choices=["convex", "nonlinear"],
        help="dynamic check, as for check (default: convex)",
    )
    parser.add_argument("--angular", choices=ANGULAR_CHOICES, default="tracked", help="angular mode (default: tracked)")
    parser.add_argument("--angular-bound", type=float, metavar="NM", help="angular_bound [N m] for --angular bounded")


def terrain(args, robot: RobotModel) -> Terrain:
    """The terrain of --terrain FILE if given, else the built-in --scenario (stairs scaled to
    ``robot`` unless --step-height / --tread say otherwise)."""

    params = stairs_params(args)
    if getattr(args, "terrain", None):
        return load_terrain(args.terrain)
    return robot_defaults(robot).scenario(args.scenario, **params)


def terrain_fields(args, ground: Terrain) -> dict:
    """The terrain as output files name it: ``scenario`` or ``terrain_file`` and, on the stairs
    scenario, their ``step_height_m`` and ``tread_m``."""
    fields = {"scenario": args.scenario}
    if hasattr(args, "terrain"):  # the subcommands that read terrain files
        fields = {"scenario": None if args.terrain else args.scenario, "terrain_file": args.terrain}
    if fields["scenario"] == "stairs":
        fields.update(step_height_m=ground.step_height_m, tread_m=ground.tread_m)
    return fields


def start_x_m(args, robot: RobotModel, stairs_x_m: float | None = None) -> float:
    """--start-x, else 0 off the stairs and on them ``stairs_x_m`` [m] (default: where the robot's
    walks over the stairs start, HyQ 0.35)."""
    if getattr(args, "start_x", None) is not None:  # simulate has no --start-x
        return args.start_x
    if args.scenario != "stairs":
        return 0.0
    return robot_defaults(robot).stairs_start_x_m if stairs_x_m is None else stairs_x_m


def draw_bar(label: str, done: float, total: float, count: str) -> None:
    """One progress line on stderr, redrawn in place: ``  label [####    ] count``."""
    bar = "#" * int(30 * done / max(total, 1e-9))
    print(f"\r  {label} [{bar:<30}] {count}", end="\n" if done >= total else "", file=sys.stderr, flush=True)


def progress(done: int, total: int) -> None:
    """The patch's dynamic checks: a bar on a terminal; the final count only otherwise."""
    if sys.stderr.isatty():
        if done == total or done % max(1, total // 50) == 0:
            draw_bar("dynamic evaluation", done, total, f"{done}/{total} cells")
    elif done == total:
        print(f"  dynamic evaluation: {done}/{total} cells", file=sys.stderr, flush=True)
