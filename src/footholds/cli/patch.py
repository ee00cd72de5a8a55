"""``footholds patch``: the paper's Fig. 6 for one leg's foothold."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ProblemError
from ..examples import gait_speed_m_s
from ..io.files import write_json_atomic
from ..io.patch import evaluate_from_settings
from ..io.trajectories import TRAJECTORIES_FILE, save_cell_trajectories
from ..legs import LEGS
from ..processes import available_cores
from ..robot import robot_defaults
from ..selection.trajectories import cell_trajectories
from ..viz.patch import plot_patch
from .common import (
    EXIT_OK,
    add_walking_options,
    progress,
    robot_fields,
    robot_model,
    start_x_m,
    terrain,
    terrain_fields,
)


def add_patch(sub) -> None:
    patch = sub.add_parser(
        "patch",
        help="evaluate a patch of footholds around a leg's nominal foothold (the paper's Fig. 6)",
        description="Plan two gait cycles, lay a patch of cells around the leg's next nominal foothold, check "
        "every cell geometrically (VFA: terrain roughness/edges, kinematic reachability over the stance, shin "
        "collision, swing collision) and, where safe, dynamically over the sub-horizons that foothold affects; "
        "select a foothold; write DIR/patch.png (geometric map left, cost map right, infeasible black) and "
        "DIR/patch.json (cells, every mask, cost, reasons, nominal and selected foothold, settings); with "
        "--trajectories also DIR/trajectories.npz (each feasible cell's CoM trajectory and contact forces).",
    )
    add_walking_options(patch, default_scenario="stairs")
    patch.add_argument("--leg", default="RF", choices=LEGS, help="the leg whose foothold is evaluated (default RF)")
    patch.add_argument(
        "--cells", type=int, metavar="N", help="cells per side of the patch, odd (default: the robot's, HyQ 15)"
    )
    patch.add_argument("--resolution", type=float, metavar="M", help="cell size [m] (default: the robot's, HyQ 0.02)")
    patch.add_argument(
        "--start-x",
        type=float,
        metavar="X",
        help="base x at the start [m] (default: 0 off the stairs; on them HyQ 0.35, scaled to the robot)",
    )
    patch.add_argument(
        "--rule",
        default="closest",
        choices=["closest", "cost"],
        help="selection: closest = the safe feasible cell nearest the nominal (default); cost = the cheapest",
    )
    patch.add_argument("--all-cells", action="store_true", help="check every cell dynamically, not only the safe ones")
    patch.add_argument(
        "--search",
        default="full",
        choices=["full", "nearest_first"],
        help="full: check every safe cell, the whole cost map (default); nearest_first: with --rule "
        "closest, check the safe cells ring by ring outwards from the nominal foothold and stop at the "
        "first ring with a feasible cell that passes the re-check (the same choice, a fraction of the "
        "checks: what an online planner needs; unchecked cells are left out of the maps)",
    )
    patch.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="processes for the dynamic checks (default: the cores this process may run on, at most 8; a patch whose "
        "checks would take under 0.1 s stays in one process)",
    )
    patch.add_argument(
        "--trajectories",
        action="store_true",
        help="also write DIR/trajectories.npz: every feasible cell solved again in full for its CoM trajectory "
        "and contact forces (~10 ms a cell); footholds view otherwise solves them itself from patch.json",
    )
    patch.add_argument(
        "--no-certificates",
        action="store_true",
        help="do not read an infeasibility certificate for each infeasible cell (its problem solved again in "
        "full, ~20 ms a cell); their reasons then say only 'infeasible'",
    )
    patch.add_argument("--out", default="patch_out", metavar="DIR", help="output folder (default: patch_out)")


def run_patch(args) -> int:
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ProblemError("--out", f"{out} exists and is not a folder")
    robot = robot_model(args)
    defaults = robot_defaults(robot)
    workers = args.workers if args.workers is not None else min(available_cores(), 8)
    start_x = start_x_m(args, robot)
    speed = gait_speed_m_s(robot, args.gait)
    cells = defaults.patch_cells if args.cells is None else args.cells
    resolution = defaults.patch_resolution_m if args.resolution is None else args.resolution
    ground = terrain(args, robot)
    settings = {
        **robot_fields(args, robot),
        **terrain_fields(args, ground),
        "gait": args.gait,
        "leg": args.leg,
        "formulation": args.formulation,
        "angular": args.angular,
        "angular_bound": args.angular_bound,
        "cells": cells,
        "resolution_m": resolution,
        "velocity": [speed, 0.0],
        "start_base_xy": [start_x, 0.0],
        "rule": args.rule,
        "all_cells": args.all_cells,
        "workers": workers,
    }
    result = evaluate_from_settings(settings, robot, ground, search=args.search, workers=workers, progress=progress)
    out.mkdir(parents=True, exist_ok=True)
    if not args.no_certificates:
        result = result.explained()
    data = {**result.to_dict(), "settings": settings}
    title = (
        f"{args.leg} foothold on {args.terrain or args.scenario} ({args.gait}, {args.formulation}, angular {args.angular}): "
        f"{int(result.geometry.safe.sum())} safe, {int(result.dynamics.feasible.sum())} safe and feasible"
    )
    plot_patch(
        out / "patch.png",
        result.cells_w,
        result.geometry.safe,
        result.dynamics.evaluated,
        result.dynamics.feasible,
        result.dynamics.cost,
        result.nominal_w,
        result.selected_w,
        title,
        unknown=~result.geometry.masks["known"],
    )
    write_json_atomic(out / "patch.json", data)
    written = [out / "patch.png", out / "patch.json"]
    if args.trajectories and result.dynamics.formulation != "none":
        save_cell_trajectories(out / TRAJECTORIES_FILE, cell_trajectories(result))
        written.append(out / TRAJECTORIES_FILE)
    else:  # an earlier run's trajectories would no longer match this patch.json
        (out / TRAJECTORIES_FILE).unlink(missing_ok=True)
    safe, feasible = result.geometry.safe, result.dynamics.feasible
    print(
        f"patch of {safe.size} cells on {args.terrain or args.scenario} around {args.leg}'s foothold "
        f"at t = {result.touch_down_time_s:.2f} s, "
        f"nominal {np.round(result.nominal_w, 3).tolist()}"
    )
    for name, mask in result.geometry.masks.items():
        print(f"  {name:<16} safe {int(mask.sum()):>4}/{mask.size}")
    checked = "" if args.search == "full" else f" of {int(result.dynamics.evaluated.sum())} checked nearest first"
    print(
        f"  geometrically safe {int(safe.sum())}; dynamically feasible among them {int((feasible & safe).sum())}{checked} "
        f"({args.formulation}, sub-horizons {result.dynamics.subhorizons.start}-{result.dynamics.subhorizons.stop - 1}, "
        f"{result.dynamics.solve_time_s:.2f} s)"
    )
    chosen = "none" if result.selected is None else np.round(result.selected_w, 3).tolist()
    print(f"  selected ({args.rule}): {chosen}")
    print(f"wrote {', '.join(str(path) for path in written[:-1])} and {written[-1]}")
    return EXIT_OK
