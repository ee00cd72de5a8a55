"""``footholds sweep``: many problems or patches, resumable, on processes or Ray."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from .. import sweep as sweeps
from ..errors import ProblemError
from ..examples import gait_speed_m_s
from ..legs import LEGS
from ..processes import available_cores
from ..robot import robot_defaults
from ..sweep import folder_items, grid_items
from .common import (
    ANGULAR_CHOICES,
    EXIT_ITEMS_FAILED,
    EXIT_OK,
    SCENARIO_NAMES,
    STAIRS_OPTIONS,
    add_robot_options,
    add_stairs_options,
    draw_bar,
    robot_model,
    robot_source,
)


def add_sweep(sub) -> None:
    """The sweep subcommand: a folder of problem files, or a grid of patches."""
    sweep = sub.add_parser(
        "sweep",
        help="evaluate a folder of problem files or a grid of foothold patches, resumably, on processes or Ray",
        description="Evaluate many items: every problem file of a folder (as footholds check), or every "
        "terrain x leg x velocity of a grid of foothold patches (as footholds patch). One JSON line per finished "
        "item is appended to DIR/results.jsonl; running the same command again skips the items already there "
        "(resume after an interruption). A failing item is recorded as an error and the others go on; "
        "DIR/summary.json counts them. Everything is checked before the sweep starts; a second sweep into a "
        "folder another sweep is writing to is refused.",
    )
    source = sweep.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "problem_dir",
        nargs="?",
        metavar="PROBLEM_DIR",
        help="a folder of problem files: every *.json directly in it is one item",
    )
    source.add_argument(
        "--grid", action="store_true", help="a grid of patches: every terrain x leg x velocity is one item"
    )
    sweep.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="output folder: results.jsonl, summary.json (required; give the same folder to resume)",
    )
    sweep.add_argument(
        "--formulation",
        default="convex",
        choices=["convex", "nonlinear"],
        help="convex (default) or nonlinear, as for check and patch",
    )
    sweep.add_argument(
        "--no-verify", action="store_true", help="PROBLEM_DIR only: skip the independent re-check of feasible results"
    )
    add_robot_options(
        sweep,
        "the robot of every patch (its gait, f_max, patch and stairs scaled to it) and of the problems of "
        "PROBLEM_DIR that name none (default: hyq)",
    )
    grid = sweep.add_argument_group("grid (with --grid only)")
    grid.add_argument(
        "--scenarios",
        metavar="LIST",
        help=f"built-in terrains, comma-separated, from {', '.join(SCENARIO_NAMES)} "
        "(default: stairs, unless --terrains is given)",
    )
    grid.add_argument(
        "--terrains",
        metavar="FILES",
        help="terrain files (.json/.yaml/.npz, as patch --terrain), comma-separated; with or instead of --scenarios",
    )
    grid.add_argument("--legs", metavar="LIST", help="legs, comma-separated, from LF, RF, LH, RH (default: RF)")
    grid.add_argument(
        "--velocities",
        metavar="LIST",
        help="commanded velocities [m/s], comma-separated, each VX or VX:VY "
        "(e.g. 0.05,0.1:0.02; default: the gait's speed for the robot, HyQ crawl 0.05, trot 0.2)",
    )
    add_stairs_options(grid)
    grid.add_argument("--gait", choices=["crawl", "trot"], help="crawl (default) or trot")
    grid.add_argument("--angular", choices=ANGULAR_CHOICES, help="angular mode (default: tracked)")
    grid.add_argument("--angular-bound", type=float, metavar="NM", help="angular_bound [N m] for --angular bounded")
    grid.add_argument(
        "--cells", type=int, metavar="N", help="cells per side of each patch, odd (default: the robot's, HyQ 15)"
    )
    grid.add_argument("--resolution", type=float, metavar="M", help="cell size [m] (default: the robot's, HyQ 0.02)")
    grid.add_argument(
        "--start-x",
        type=float,
        metavar="X",
        help="base x at the start [m] for every terrain (default: as patch, 0 off the stairs; "
        "on them HyQ 0.35, scaled to the robot)",
    )
    grid.add_argument("--rule", choices=["closest", "cost"], help="selection rule, as for patch (default: closest)")
    run = sweep.add_argument_group("execution")
    run.add_argument(
        "--executor",
        default="process",
        choices=["process", "ray", "serial"],
        help='process: a local process pool (default); ray: Ray tasks (pip install "footholds[ray]"; '
        "a local Ray unless --ray-address; the cluster's nodes need footholds installed); serial: in this process",
    )
    run.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="items evaluated at a time (default: the cores this process may run on; ray: the cluster's CPUs)",
    )
    run.add_argument(
        "--ray-address",
        metavar="ADDR",
        help='the Ray cluster to join, e.g. "auto" or "ray://head:10001" (with --executor ray)',
    )
    run.add_argument(
        "--save-details",
        action="store_true",
        help="also write each item's full result: DIR/checks/<key>.json "
        "(as check -o) or DIR/patches/<key>.json (as patch.json)",
    )
    run.add_argument(
        "--retry-errors", action="store_true", help="evaluate again the items recorded as errors by an earlier run"
    )
    run.add_argument(
        "--strict",
        action="store_true",
        help=f"exit with code {EXIT_ITEMS_FAILED} when any item of the sweep is recorded as an error "
        "(default: exit 0, the errors are listed and counted in summary.json)",
    )


GRID_OPTIONS = {
    "scenarios": "--scenarios",
    "terrains": "--terrains",
    "legs": "--legs",
    "velocities": "--velocities",
    "step_height": "--step-height",
    "tread": "--tread",
    "gait": "--gait",
    "angular": "--angular",
    "angular_bound": "--angular-bound",
    "cells": "--cells",
    "resolution": "--resolution",
    "start_x": "--start-x",
    "rule": "--rule",
}
GRID_FIELD_OPTIONS = {
    "scenario": "--scenarios",
    "scenarios": "--scenarios",
    "terrain_files": "--terrains",
    "legs": "--legs",
    "leg": "--legs",
    "velocities": "--velocities",
    "velocity_w": "--velocities",
    "angular_bound_nm": "--angular-bound",
    "cells": "--cells",
    "resolution_m": "--resolution",
    "start_base_xy": "--start-x",
    "robot": "--robot",
    "foot_frames": "--foot-frames",
    **STAIRS_OPTIONS,
}


def run_sweep(args) -> int:
    out = Path(args.out)
    source = robot_source(args)
    robot = robot_model(args) if args.grid or source.urdf is not None else None  # checked before the sweep
    if args.grid:
        if args.no_verify:
            raise ProblemError("--no-verify", "applies to a PROBLEM_DIR sweep only (patches have no verification)")
        items, what = _grid_items(args, robot)
    else:
        given = [option for name, option in GRID_OPTIONS.items() if getattr(args, name) is not None]
        if given:
            raise ProblemError(given[0], "applies to --grid only, not to a PROBLEM_DIR sweep")
        items = folder_items(args.problem_dir, formulation=args.formulation, verify=not args.no_verify, robot=source)
        what = f"{len(items)} problem files of {args.problem_dir}"
        if out.exists() and out.resolve() == Path(args.problem_dir).resolve():
            raise ProblemError("--out", "must not be the problem folder (its summary.json would be read as a problem)")
    if args.workers is not None and args.workers < 1:
        raise ProblemError("--workers", f"must be >= 1, got {args.workers}")
    if args.ray_address is not None and args.executor != "ray":
        raise ProblemError("--ray-address", f"applies to --executor ray only, not {args.executor}")
    default_workers = "the cluster's CPUs" if args.executor == "ray" else available_cores()
    workers = "" if args.executor == "serial" else f", workers: {args.workers or default_workers}"
    header = f"sweep: {what}, {args.formulation}, {source.label}, executor {args.executor}{workers}, into {out}"
    try:
        summary = sweeps.run_sweep(
            items,
            out,
            executor=args.executor,
            workers=args.workers,
            ray_address=args.ray_address,
            progress=_sweep_progress(header, len(items), out),
            save_details=args.save_details,
            retry_errors=args.retry_errors,
        )
    except KeyboardInterrupt:
        print(
            f"footholds: interrupted: the finished items are in {out / 'results.jsonl'}; run the same command "
            "again to resume",
            file=sys.stderr,
        )
        return 130
    print(
        f"swept {summary.items} items in {summary.wall_time_s:.1f} s: {summary.evaluated} evaluated, "
        f"{summary.skipped} resumed; verdicts feasible {summary.feasible}, infeasible {summary.infeasible}; "
        f"errors {summary.errors}"
    )
    for key, message in summary.failures[:10]:
        print(f"  error in {key}: {message}")
    if summary.errors > 10:
        print(f"  ... and {summary.errors - 10} more in {out / 'summary.json'}")
    print(f"wrote {out / 'results.jsonl'} and {out / 'summary.json'}")
    return EXIT_ITEMS_FAILED if args.strict and summary.errors else EXIT_OK


def _grid_items(args, robot):
    """The patch items of --grid for ``robot``, every option checked (ProblemErrors name the option)."""

    scenarios = _names(args.scenarios, "--scenarios", SCENARIO_NAMES, "scenario")
    terrains = [] if args.terrains is None else _split(args.terrains, "--terrains")
    if args.scenarios is None and not terrains:
        scenarios = ["stairs"]
    legs = _names(args.legs, "--legs", list(LEGS), "leg") if args.legs is not None else ["RF"]
    gait = args.gait or "crawl"
    velocities = _velocities(args.velocities) if args.velocities is not None else [gait_speed_m_s(robot, gait)]
    start_x = {"stairs": robot_defaults(robot).stairs_start_x_m} if args.start_x is None else args.start_x
    stairs = {key: v for key, v in (("step_height_m", args.step_height), ("tread_m", args.tread)) if v is not None}
    settings = {
        "robot": robot_source(args),
        "gait": gait,
        "formulation": args.formulation,
        "angular": args.angular or "tracked",
        "angular_bound_nm": args.angular_bound,
        "rule": args.rule or "closest",
    }
    settings.update({k: v for k, v in (("cells", args.cells), ("resolution_m", args.resolution)) if v is not None})
    try:
        items = grid_items(
            legs, velocities, scenarios=scenarios, terrain_files=terrains, start_x_m=start_x, stairs=stairs, **settings
        )
    except ProblemError as error:
        field = GRID_FIELD_OPTIONS.get(error.field.split("[")[0], error.field)
        raise ProblemError(field, error.reason) from None
    counts = f"{len(scenarios) + len(terrains)} terrains x {len(legs)} legs x {len(velocities)} velocities"
    return items, f"{len(items)} patches ({counts})"


def _split(text: str, option: str) -> list[str]:
    parts = [part.strip() for part in text.split(",")]
    if not all(parts):
        raise ProblemError(option, f"must be a comma-separated list without empty entries, got {text!r}")
    return parts


def _names(text: str | None, option: str, allowed: list[str], what: str) -> list[str]:
    if text is None:
        return []
    names = _split(text, option)
    for name in names:
        if name not in allowed:
            raise ProblemError(option, f"unknown {what} {name!r}; allowed: {', '.join(allowed)}")
    return names


def _velocities(text: str) -> list[tuple[float, float]]:
    """VX or VX:VY entries [m/s], comma-separated."""

    out = []
    for entry in _split(text, "--velocities"):
        parts = entry.split(":")
        try:
            values = [float(part) for part in parts]
        except ValueError:
            values = []
        if len(values) not in (1, 2) or len(values) != len(parts):
            raise ProblemError("--velocities", f"{entry!r} is not VX or VX:VY (numbers in m/s), e.g. 0.05 or 0.1:0.02")
        if not all(math.isfinite(v) for v in values):
            raise ProblemError("--velocities", f"{entry!r}: velocities must be finite")
        out.append((values[0], values[1] if len(values) == 2 else 0.0))
    return out


def _sweep_progress(header: str, items: int, out):
    """Progress on stderr once the sweep starts (after every check): the header, what resumes,
    then a bar on a terminal or a line per tenth of the items otherwise."""

    def report(done: int, total: int) -> None:
        if done == 0:
            print(header, file=sys.stderr, flush=True)
            if items > total:
                print(
                    f"  resuming: {items - total} of {items} items already in {out / 'results.jsonl'}",
                    file=sys.stderr,
                    flush=True,
                )
            if total == 0:
                print("  nothing left to evaluate", file=sys.stderr, flush=True)
            return
        if sys.stderr.isatty():
            if done == total or done % max(1, total // 50) == 0:
                draw_bar("sweep", done, total, f"{done}/{total} items")
        elif done == total or done * 10 // total > (done - 1) * 10 // total:
            print(f"  sweep: {done}/{total} items", file=sys.stderr, flush=True)

    return report
