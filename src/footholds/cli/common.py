"""What the subcommands share: exit codes, scenario names and defaults, terrain and progress."""

from __future__ import annotations

import argparse
import sys

from ..feasibility.problem import ANGULAR_MODES
from ..io.terrain import load_terrain
from ..terrain import scenario
from ..terrain.scenarios import STAIRS_START_X_M

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE = 0, 1, 2
EXIT_ITEMS_FAILED = 3  # sweep --strict: the sweep ran, and some of its items are recorded as errors
SCENARIO_NAMES = ["flat", "stairs", "gap", "stepping_stones", "rough"]  # footholds.terrain.SCENARIOS
PLAN_DEFAULT_SPEED = {"crawl": 0.05, "trot": 0.2}
PLAN_DEFAULT_START_X = {"stairs": 0.3}  # other scenarios start at 0
PATCH_DEFAULT_START_X = {"stairs": STAIRS_START_X_M}  # RF then lands on the first tread, near the second riser


def add_walking_options(parser: argparse.ArgumentParser, default_scenario: str) -> None:
    """Terrain, gait and dynamic-check options shared by plan and patch."""
    parser.add_argument(
        "--scenario",
        default=default_scenario,
        choices=SCENARIO_NAMES,
        help=f"terrain (default: {default_scenario}): flat; stairs (the paper's: two 8 cm steps up, a "
        "landing, two down; first riser at x = 0.8 m); gap; stepping_stones; rough (seeded bumps)",
    )
    parser.add_argument(
        "--terrain",
        metavar="FILE",
        help="a terrain file instead of --scenario: .json/.yaml scenario "
        "or height-map description, or .npz saved by footholds.io.terrain",
    )
    parser.add_argument(
        "--gait",
        default="crawl",
        choices=["crawl", "trot"],
        help="crawl (4 s period, duty 0.9; default) or trot (0.6 s, duty 0.6)",
    )
    parser.add_argument(
        "--formulation",
        default="convex",
        choices=["convex", "nonlinear"],
        help="dynamic check, as for check (default: convex)",
    )
    parser.add_argument("--angular", choices=ANGULAR_MODES, default="tracked", help="angular mode (default: tracked)")
    parser.add_argument("--angular-bound", type=float, metavar="NM", help="angular_bound [N m] for --angular bounded")


def terrain(args):
    """The terrain of --terrain FILE if given, else the built-in --scenario."""

    if args.terrain:
        return load_terrain(args.terrain)
    return scenario(args.scenario)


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
