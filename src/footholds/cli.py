"""The ``footholds`` command line: ``check``, ``plan``, ``patch``, ``sweep``, ``bench``, ``simulate``,
``reproduce`` and ``example``.

Exit codes: 0 done (an infeasible verdict is a valid answer), 2 bad input (the message names
the field and what is allowed), 1 an internal error. Output files are written atomically.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from . import __version__
from .cli_simulate import add_reproduce, add_simulate, run_reproduce, run_simulate
from .errors import FootholdsError, ProblemError, SolverNotFound
from .feasibility.problem import ANGULAR_MODES, CONSTRAINT_MODES
from .textreport import details, table

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE = 0, 1, 2
SCENARIO_NAMES = ["flat", "stairs", "gap", "stepping_stones", "rough"]  # footholds.terrain.SCENARIOS


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="footholds",
        description="Dynamic foothold evaluation for quadruped robots (Clemente et al., ICRA 2022).",
    )
    parser.add_argument("--version", action="version", version=f"footholds {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    check = sub.add_parser(
        "check",
        help="decide the transition feasibility of problems in a JSON file",
        description="Evaluate one or many transition-feasibility problems (a JSON object or a list) "
        "with the convex or the nonlinear formulation, print a summary table and optionally write the results. "
        "Every feasible result is re-checked independently (verify) unless --no-verify.",
    )
    source = check.add_mutually_exclusive_group(required=True)
    source.add_argument("problems", nargs="?", metavar="PROBLEMS.json", help="problem file (object or list)")
    source.add_argument("--example", choices=["crawl"], help="evaluate a built-in problem instead of a file")
    check.add_argument("-o", "--output", metavar="RESULTS.json", help="write the results (a list if the input was a list)")
    check.add_argument("--formulation", default="convex", choices=["convex", "nonlinear"],
                       help="convex: the QP of paper Sec. IV-A (default); nonlinear: Sec. IV-B, way-points and "
                       "base orientation optimized too (CasADi + IPOPT, sampled constraints only)")
    check.add_argument("--solver", default=None, help="QP solver: auto (default: piqp, clarabel where piqp does not settle), piqp, clarabel, or any qpsolvers backend")
    check.add_argument("--angular", choices=ANGULAR_MODES, help="override every problem's angular mode")
    check.add_argument("--angular-bound", type=float, metavar="NM", help="override angular_bound [N m] (for --angular bounded)")
    check.add_argument("--constraints", choices=CONSTRAINT_MODES, help="override every problem's constraint mode")
    check.add_argument("--samples", type=int, metavar="N", help="override samples_per_phase")
    check.add_argument("--time-limit", type=float, metavar="S", help="time limit per solve [s] (status time_limit when hit)")
    check.add_argument("--no-verify", action="store_true", help="skip the independent re-check of feasible results")

    plan = sub.add_parser(
        "plan",
        help="build and solve the horizon problem of a gait over a terrain scenario",
        description="Plan CoM (and, nonlinear, base orientation) trajectories over whole gait cycles: nominal "
        "footholds from a simple Raibert-style reference generator (kept 8 cm from stair edges), desired "
        "way-point states from the commanded velocity with the CoM height following the terrain, one "
        "sub-horizon per swing (paper Sec. III-A), solved with the chosen formulation and re-checked.",
    )
    _add_walking_options(plan, default_scenario="flat")
    plan.add_argument("--cycles", type=int, default=1, metavar="N", help="gait cycles in the horizon (default 1)")
    plan.add_argument("--velocity", type=float, metavar="V", help="commanded forward speed [m/s] (default: crawl 0.05, trot 0.2)")
    plan.add_argument("--start-x", type=float, metavar="X", help="base x at the start [m] (default: 0 on flat, 0.3 on stairs: the first cycle climbs the first step)")
    plan.add_argument("-o", "--output", metavar="OUT.json", help="write the plan: settings, footholds and the result")
    plan.add_argument("--emit-problem", metavar="PROBLEM.json", help="write the exact problem solved (replay it with footholds check)")
    plan.add_argument("--no-verify", action="store_true", help="skip the independent re-check")

    patch = sub.add_parser(
        "patch",
        help="evaluate a patch of footholds around a leg's nominal foothold (the paper's Fig. 6)",
        description="Plan two gait cycles, lay a patch of cells around the leg's next nominal foothold, check "
        "every cell geometrically (VFA: terrain roughness/edges, kinematic reachability over the stance, shin "
        "collision, swing collision) and, where safe, dynamically over the sub-horizons that foothold affects; "
        "select a foothold; write DIR/patch.png (geometric map left, cost map right, infeasible black) and "
        "DIR/patch.json (cells, every mask, cost, nominal and selected foothold, settings).",
    )
    _add_walking_options(patch, default_scenario="stairs")
    patch.add_argument("--leg", default="RF", choices=["LF", "RF", "LH", "RH"], help="the leg whose foothold is evaluated (default RF)")
    patch.add_argument("--cells", type=int, default=15, metavar="N", help="cells per side of the patch, odd (default 15)")
    patch.add_argument("--resolution", type=float, default=0.02, metavar="M", help="cell size [m] (default 0.02)")
    patch.add_argument("--start-x", type=float, metavar="X", help="base x at the start [m] (default: 0.35 on stairs, 0 on flat)")
    patch.add_argument("--rule", default="closest", choices=["closest", "cost"],
                       help="selection: closest = the safe feasible cell nearest the nominal (default); cost = the cheapest")
    patch.add_argument("--all-cells", action="store_true", help="check every cell dynamically, not only the safe ones")
    patch.add_argument("--search", default="full", choices=["full", "nearest_first"],
                       help="full: check every safe cell, the whole cost map (default); nearest_first: with --rule "
                       "closest, check the safe cells ring by ring outwards from the nominal foothold and stop at the "
                       "first ring with a feasible cell that passes the re-check (the same choice, a fraction of the "
                       "checks: what an online planner needs; unchecked cells are left out of the maps)")
    patch.add_argument("--workers", type=int, default=None, metavar="N",
                       help="processes for the dynamic checks (default: the machine's cores)")
    patch.add_argument("--out", default="patch_out", metavar="DIR", help="output folder (default: patch_out)")

    _add_sweep(sub)
    _add_bench(sub)
    add_simulate(sub)
    add_reproduce(sub)

    example = sub.add_parser("example", help="print (or write) a built-in problem as JSON",
                             description="Write a built-in problem file to start from.")
    example.add_argument("name", nargs="?", default="crawl", choices=["crawl"], help="which example (default: crawl)")
    example.add_argument("-o", "--output", metavar="PROBLEM.json", help="write to a file instead of printing")
    return parser


def _add_walking_options(parser: argparse.ArgumentParser, default_scenario: str) -> None:
    """Terrain, gait and dynamic-check options shared by plan and patch."""
    parser.add_argument("--scenario", default=default_scenario, choices=SCENARIO_NAMES,
                        help=f"terrain (default: {default_scenario}): flat; stairs (the paper's: two 8 cm steps up, a "
                        "landing, two down; first riser at x = 0.8 m); gap; stepping_stones; rough (seeded bumps)")
    parser.add_argument("--terrain", metavar="FILE", help="a terrain file instead of --scenario: .json/.yaml scenario "
                        "or height-map description, or .npz saved by footholds.terrain.io")
    parser.add_argument("--gait", default="crawl", choices=["crawl", "trot"],
                        help="crawl (4 s period, duty 0.9; default) or trot (0.6 s, duty 0.6)")
    parser.add_argument("--formulation", default="convex", choices=["convex", "nonlinear"],
                        help="dynamic check, as for check (default: convex)")
    parser.add_argument("--angular", choices=ANGULAR_MODES, default="tracked", help="angular mode (default: tracked)")
    parser.add_argument("--angular-bound", type=float, metavar="NM", help="angular_bound [N m] for --angular bounded")


def _add_sweep(sub) -> None:
    """The sweep subcommand: a folder of problem files, or a grid of patches."""
    sweep = sub.add_parser(
        "sweep",
        help="evaluate a folder of problem files or a grid of foothold patches, resumably, on processes or Ray",
        description="Evaluate many items: every problem file of a folder (as footholds check), or every "
        "terrain x leg x velocity of a grid of foothold patches (as footholds patch). One JSON line per finished "
        "item is appended to DIR/results.jsonl; running the same command again skips the items already there "
        "(resume after an interruption). A failing item is recorded as an error and the others go on; "
        "DIR/summary.json counts them. Everything is checked before the sweep starts.",
    )
    source = sweep.add_mutually_exclusive_group(required=True)
    source.add_argument("problem_dir", nargs="?", metavar="PROBLEM_DIR",
                        help="a folder of problem files: every *.json directly in it is one item")
    source.add_argument("--grid", action="store_true", help="a grid of patches: every terrain x leg x velocity is one item")
    sweep.add_argument("--out", required=True, metavar="DIR", help="output folder: results.jsonl, summary.json (required; "
                       "give the same folder to resume)")
    sweep.add_argument("--formulation", default="convex", choices=["convex", "nonlinear"],
                       help="convex (default) or nonlinear, as for check and patch")
    sweep.add_argument("--no-verify", action="store_true",
                       help="PROBLEM_DIR only: skip the independent re-check of feasible results")
    grid = sweep.add_argument_group("grid (with --grid only)")
    grid.add_argument("--scenarios", metavar="LIST", help=f"built-in terrains, comma-separated, from {', '.join(SCENARIO_NAMES)} "
                      "(default: stairs, unless --terrains is given)")
    grid.add_argument("--terrains", metavar="FILES", help="terrain files (.json/.yaml/.npz, as patch --terrain), comma-separated; "
                      "with or instead of --scenarios")
    grid.add_argument("--legs", metavar="LIST", help="legs, comma-separated, from LF, RF, LH, RH (default: RF)")
    grid.add_argument("--velocities", metavar="LIST", help="commanded velocities [m/s], comma-separated, each VX or VX:VY "
                      "(e.g. 0.05,0.1:0.02; default: the gait's speed, crawl 0.05, trot 0.2)")
    grid.add_argument("--gait", choices=["crawl", "trot"], help="crawl (default) or trot")
    grid.add_argument("--angular", choices=ANGULAR_MODES, help="angular mode (default: tracked)")
    grid.add_argument("--angular-bound", type=float, metavar="NM", help="angular_bound [N m] for --angular bounded")
    grid.add_argument("--cells", type=int, metavar="N", help="cells per side of each patch, odd (default 15)")
    grid.add_argument("--resolution", type=float, metavar="M", help="cell size [m] (default 0.02)")
    grid.add_argument("--start-x", type=float, metavar="X", help="base x at the start [m] for every terrain (default: as "
                      "patch, 0.35 on stairs, 0 elsewhere)")
    grid.add_argument("--rule", choices=["closest", "cost"], help="selection rule, as for patch (default: closest)")
    run = sweep.add_argument_group("execution")
    run.add_argument("--executor", default="process", choices=["process", "ray", "serial"],
                     help='process: a local process pool (default); ray: Ray tasks (pip install "footholds[ray]"; '
                     "a local Ray unless --ray-address; the cluster's nodes need footholds installed); serial: in this process")
    run.add_argument("--workers", type=int, metavar="N", help="items evaluated at a time (default: the machine's cores; "
                     "ray: the cluster's CPUs)")
    run.add_argument("--ray-address", metavar="ADDR", help='the Ray cluster to join, e.g. "auto" or "ray://head:10001" '
                     "(with --executor ray)")
    run.add_argument("--save-details", action="store_true", help="also write each item's full result: DIR/checks/<key>.json "
                     "(as check -o) or DIR/patches/<key>.json (as patch.json)")
    run.add_argument("--retry-errors", action="store_true", help="evaluate again the items recorded as errors by an earlier run")


def _add_bench(sub) -> None:
    bench = sub.add_parser(
        "bench",
        help="measure the evaluator's speed next to C-CROC and the paper's stack, in one run",
        description="Run every speed benchmark in this process, side by side on the same problems: the convex "
        "patch (fast and straightforward paths, one core and --workers processes), hpp-bezier-com-traj (C-CROC) on "
        "the same candidates when installed, the paper's stack (CVXPY rebuilt per solve + ECOS, the NLP rebuilt per "
        "solve) when cvxpy is installed (pip install \"footholds[bench]\"), the nonlinear path per candidate and per "
        "crawl cycle, one planning step, the scaling with candidates and horizon length, and the peak memory of a "
        "patch in a fresh process. Prints a table with the ratios and the targets.",
    )
    bench.add_argument("--quick", action="store_true", help="9x9 patches and fewer repeats (about 20 s instead of a minute)")
    bench.add_argument("--json", metavar="OUT.json", help="also write every figure as JSON")
    bench.add_argument("--plot", metavar="OUT.png", help="also plot time vs candidates and vs horizon length")
    bench.add_argument("--workers", type=int, metavar="N", help="processes for the parallel patch (default: 2, or 1 "
                       "on a one-core machine)")


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "check":
            return _check(args)
        if args.command == "plan":
            return _plan(args)
        if args.command == "patch":
            return _patch(args)
        if args.command == "sweep":
            return _sweep(args)
        if args.command == "bench":
            return _bench(args)
        if args.command == "simulate":
            return run_simulate(args)
        if args.command == "reproduce":
            return run_reproduce(args)
        return _example(args)
    except (ProblemError, SolverNotFound) as error:
        print(f"footholds: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except FootholdsError as error:
        print(f"footholds: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("footholds: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`): not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except Exception as error:  # a bug: say so, without a traceback
        print(f"footholds: internal error (please report it): {type(error).__name__}: {error}", file=sys.stderr)
        return EXIT_INTERNAL


def _bench(args) -> int:
    from .bench.runner import format_report, run
    from .io import check_writable, write_json_atomic
    from .validation import number

    for path in (args.json, args.plot):
        if path:
            check_writable(path)
    workers = None if args.workers is None else number(args.workers, "--workers", low=1, high=64, integer=True)
    report = run(quick=args.quick, workers=workers, progress=lambda name: print(f"bench: {name}", file=sys.stderr))
    print(format_report(report))
    if args.json:
        write_json_atomic(args.json, report)
    if args.plot:
        from .viz.bench import plot_scaling

        plot_scaling(report, args.plot)
    return EXIT_OK


def _check(args) -> int:
    from .api import check
    from .examples import example_problem
    from .feasibility.solvers import DEFAULT_SOLVER
    from .io import check_writable, problems_from_data, read_json, write_json_atomic

    if args.output:
        check_writable(args.output)  # before any work: a bad path is a usage error
    if args.example:
        data = example_problem(args.example)
    else:
        data = read_json(args.problems)
        if not isinstance(data, (dict, list)):
            raise ProblemError(args.problems, "must hold a JSON object (one problem) or a list of objects")
        data = problems_from_data(data) if isinstance(data, list) else problems_from_data(data)[0]
    results = check(
        data, args.formulation, solver=args.solver or DEFAULT_SOLVER, time_limit_s=args.time_limit,
        angular=args.angular, angular_bound=args.angular_bound, constraints=args.constraints,
        samples_per_phase=args.samples,
    )
    as_list = isinstance(results, list)
    results = results if as_list else [results]
    rows = []
    for result in results:
        entry = result.to_dict()
        if result.feasible and not args.no_verify:
            report = result.verify()
            entry["verification"] = report.to_dict()
        rows.append(entry)
    if len(results) == 1:
        print(details(results[0], rows[0].get("verification")))
    print(table(rows))
    if args.output:
        write_json_atomic(args.output, rows if as_list else rows[0])
        print(f"results written to {args.output}")
    return EXIT_OK


PLAN_DEFAULT_SPEED = {"crawl": 0.05, "trot": 0.2}


def _terrain(args):
    """The terrain of --terrain FILE if given, else the built-in --scenario."""
    from .terrain import scenario

    if args.terrain:
        from .terrain.io import load_terrain

        return load_terrain(args.terrain)
    return scenario(args.scenario)
PLAN_DEFAULT_START_X = {"stairs": 0.3}  # other scenarios start at 0


def _plan(args) -> int:
    from .api import check
    from .gait import gait_by_name
    from .io import check_writable, problem_to_dict, write_json_atomic
    from .planning import plan_setup
    from .robot import hyq

    for path in (args.output, args.emit_problem):
        if path:
            check_writable(path)
    speed = PLAN_DEFAULT_SPEED[args.gait] if args.velocity is None else args.velocity
    start_x = PLAN_DEFAULT_START_X.get(args.scenario, 0.0) if args.start_x is None else args.start_x
    setup = plan_setup(
        hyq(), gait_by_name(args.gait), _terrain(args), velocity_w=(speed, 0.0), cycles=args.cycles,
        start_base_xy=(start_x, 0.0), angular=args.angular, angular_bound_nm=args.angular_bound,
    )
    problem = setup.problem
    result = check(problem, args.formulation)
    entry = result.to_dict()
    if result.feasible and not args.no_verify:
        entry["verification"] = result.verify().to_dict()
    where = args.terrain or args.scenario
    print(f"plan: {args.gait} on {where}, {args.cycles} cycle(s) at {speed:g} m/s from x = {start_x:g} m, "
          f"{problem.n_subhorizons} sub-horizons ({len(problem.phases)} phases), formulation {args.formulation}")
    for event in setup.footholds:
        print(f"  {event.leg} at t = {event.touch_down_time_s:5.2f} s: {np.round(event.foothold_w, 3).tolist()}")
    print(details(result, entry.get("verification")))
    if args.emit_problem:
        write_json_atomic(args.emit_problem, problem_to_dict(problem))
        print(f"problem written to {args.emit_problem}")
    if args.output:
        write_json_atomic(args.output, {
            "scenario": None if args.terrain else args.scenario, "terrain_file": args.terrain, "gait": args.gait,
            "formulation": args.formulation, "cycles": args.cycles,
            "velocity": [speed, 0.0], "start_base_xy": [start_x, 0.0],
            "footholds": [{"leg": e.leg, "t_touch_down": e.touch_down_time_s, "position": e.foothold_w.tolist()}
                          for e in setup.footholds],
            "result": entry,
        })
        print(f"plan written to {args.output}")
    return EXIT_OK


PATCH_DEFAULT_START_X = {"stairs": 0.35}  # RF then lands on the first tread, near the second riser


def _progress(done: int, total: int) -> None:
    """A one-line progress bar on a terminal; the final count only otherwise."""
    if sys.stderr.isatty():
        if done == total or done % max(1, total // 50) == 0:
            bar = "#" * (30 * done // max(total, 1))
            print(f"\r  dynamic evaluation [{bar:<30}] {done}/{total} cells", end="\n" if done == total else "",
                  file=sys.stderr, flush=True)
    elif done == total:
        print(f"  dynamic evaluation: {done}/{total} cells", file=sys.stderr, flush=True)


def _patch(args) -> int:
    from pathlib import Path

    from .gait import gait_by_name
    from .io import write_json_atomic
    from .robot import hyq
    from .selection.evaluate import evaluate_foothold_patch
    from .viz.patch import plot_patch

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ProblemError("--out", f"{out} exists and is not a folder")
    speed = PLAN_DEFAULT_SPEED[args.gait]
    workers = args.workers if args.workers is not None else max(1, min(os.cpu_count() or 1, 8))
    start_x = PATCH_DEFAULT_START_X.get(args.scenario, 0.0) if args.start_x is None else args.start_x
    result = evaluate_foothold_patch(
        hyq(), gait_by_name(args.gait), _terrain(args), args.leg, formulation=args.formulation,
        cells=args.cells, resolution_m=args.resolution, velocity_w=(speed, 0.0), start_base_xy=(start_x, 0.0),
        evaluate_all=args.all_cells, rule=args.rule, search=args.search, progress=_progress, workers=workers,
        angular=args.angular,
        angular_bound_nm=args.angular_bound,
    )
    out.mkdir(parents=True, exist_ok=True)
    settings = {"scenario": args.scenario if not args.terrain else None, "terrain_file": args.terrain, "gait": args.gait, "leg": args.leg, "formulation": args.formulation,
                "angular": args.angular, "angular_bound": args.angular_bound, "cells": args.cells,
                "resolution_m": args.resolution, "velocity": [speed, 0.0], "start_base_xy": [start_x, 0.0],
                "rule": args.rule, "all_cells": args.all_cells, "workers": workers}
    data = {**result.to_dict(), "settings": settings}
    title = (f"{args.leg} foothold on {args.terrain or args.scenario} ({args.gait}, {args.formulation}, angular {args.angular}): "
             f"{int(result.geometry.safe.sum())} safe, {int(result.dynamics.feasible.sum())} safe and feasible")
    plot_patch(out / "patch.png", result.cells_w, result.geometry.safe, result.dynamics.evaluated,
               result.dynamics.feasible, result.dynamics.cost, result.nominal_w, result.selected_w, title)
    write_json_atomic(out / "patch.json", data)
    safe, feasible = result.geometry.safe, result.dynamics.feasible
    print(f"patch of {safe.size} cells on {args.terrain or args.scenario} around {args.leg}'s foothold at t = {result.touch_down_time_s:.2f} s, "
          f"nominal {np.round(result.nominal_w, 3).tolist()}")
    for name, mask in result.geometry.masks.items():
        print(f"  {name:<16} safe {int(mask.sum()):>4}/{mask.size}")
    checked = "" if args.search == "full" else f" of {int(result.dynamics.evaluated.sum())} checked nearest first"
    print(f"  geometrically safe {int(safe.sum())}; dynamically feasible among them {int((feasible & safe).sum())}{checked} "
          f"({args.formulation}, sub-horizons {result.dynamics.subhorizons.start}-{result.dynamics.subhorizons.stop - 1}, "
          f"{result.dynamics.solve_time_s:.2f} s)")
    chosen = "none" if result.selected is None else np.round(result.selected_w, 3).tolist()
    print(f"  selected ({args.rule}): {chosen}")
    print(f"wrote {out / 'patch.png'} and {out / 'patch.json'}")
    return EXIT_OK


GRID_OPTIONS = {"scenarios": "--scenarios", "terrains": "--terrains", "legs": "--legs", "velocities": "--velocities",
                "gait": "--gait", "angular": "--angular", "angular_bound": "--angular-bound", "cells": "--cells",
                "resolution": "--resolution", "start_x": "--start-x", "rule": "--rule"}
GRID_FIELD_OPTIONS = {"scenario": "--scenarios", "scenarios": "--scenarios", "terrain_files": "--terrains",
                      "legs": "--legs", "leg": "--legs", "velocities": "--velocities", "velocity_w": "--velocities",
                      "angular_bound_nm": "--angular-bound", "cells": "--cells", "resolution_m": "--resolution",
                      "start_base_xy": "--start-x"}


def _sweep(args) -> int:
    from pathlib import Path

    from .sweep import folder_items, run_sweep

    out = Path(args.out)
    if args.grid:
        if args.no_verify:
            raise ProblemError("--no-verify", "applies to a PROBLEM_DIR sweep only (patches have no verification)")
        items, what = _grid_items(args)
    else:
        given = [option for name, option in GRID_OPTIONS.items() if getattr(args, name) is not None]
        if given:
            raise ProblemError(given[0], "applies to --grid only, not to a PROBLEM_DIR sweep")
        items = folder_items(args.problem_dir, formulation=args.formulation, verify=not args.no_verify)
        what = f"{len(items)} problem files of {args.problem_dir}"
        if out.exists() and out.resolve() == Path(args.problem_dir).resolve():
            raise ProblemError("--out", "must not be the problem folder (its summary.json would be read as a problem)")
    if args.workers is not None and args.workers < 1:
        raise ProblemError("--workers", f"must be >= 1, got {args.workers}")
    if args.ray_address is not None and args.executor != "ray":
        raise ProblemError("--ray-address", f"applies to --executor ray only, not {args.executor}")
    default_workers = "the cluster's CPUs" if args.executor == "ray" else os.cpu_count() or 1
    workers = "" if args.executor == "serial" else f", workers: {args.workers or default_workers}"
    header = f"sweep: {what}, {args.formulation}, executor {args.executor}{workers}, into {out}"
    try:
        summary = run_sweep(items, out, executor=args.executor, workers=args.workers, ray_address=args.ray_address,
                            progress=_sweep_progress(header, len(items), out), save_details=args.save_details,
                            retry_errors=args.retry_errors)
    except KeyboardInterrupt:
        print(f"footholds: interrupted: the finished items are in {out / 'results.jsonl'}; run the same command "
              "again to resume", file=sys.stderr)
        return 130
    print(f"swept {summary.items} items in {summary.wall_time_s:.1f} s: {summary.evaluated} evaluated, "
          f"{summary.skipped} resumed; verdicts feasible {summary.feasible}, infeasible {summary.infeasible}; "
          f"errors {summary.errors}")
    for key, message in summary.failures[:10]:
        print(f"  error in {key}: {message}")
    if summary.errors > 10:
        print(f"  ... and {summary.errors - 10} more in {out / 'summary.json'}")
    print(f"wrote {out / 'results.jsonl'} and {out / 'summary.json'}")
    return EXIT_OK


def _grid_items(args):
    """The patch items of --grid, every option checked (ProblemErrors name the option)."""
    from .sweep import grid_items

    scenarios = _names(args.scenarios, "--scenarios", SCENARIO_NAMES, "scenario")
    terrains = [] if args.terrains is None else _split(args.terrains, "--terrains")
    if args.scenarios is None and not terrains:
        scenarios = ["stairs"]
    legs = _names(args.legs, "--legs", ["LF", "RF", "LH", "RH"], "leg") if args.legs is not None else ["RF"]
    gait = args.gait or "crawl"
    velocities = _velocities(args.velocities) if args.velocities is not None else [PLAN_DEFAULT_SPEED[gait]]
    start_x = PATCH_DEFAULT_START_X if args.start_x is None else args.start_x
    settings = {"gait": gait, "formulation": args.formulation, "angular": args.angular or "tracked",
                "angular_bound_nm": args.angular_bound, "rule": args.rule or "closest"}
    settings.update({k: v for k, v in (("cells", args.cells), ("resolution_m", args.resolution)) if v is not None})
    try:
        items = grid_items(legs, velocities, scenarios=scenarios, terrain_files=terrains, start_x_m=start_x, **settings)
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
    import math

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
                print(f"  resuming: {items - total} of {items} items already in {out / 'results.jsonl'}",
                      file=sys.stderr, flush=True)
            if total == 0:
                print("  nothing left to evaluate", file=sys.stderr, flush=True)
            return
        if sys.stderr.isatty():
            if done == total or done % max(1, total // 50) == 0:
                bar = "#" * (30 * done // max(total, 1))
                print(f"\r  sweep [{bar:<30}] {done}/{total} items", end="\n" if done == total else "",
                      file=sys.stderr, flush=True)
        elif done == total or done * 10 // total > (done - 1) * 10 // total:
            print(f"  sweep: {done}/{total} items", file=sys.stderr, flush=True)
    return report


def _example(args) -> int:
    import json

    from .examples import example_problem
    from .io import problem_to_dict, write_json_atomic

    data = problem_to_dict(example_problem(args.name))
    if args.output:
        write_json_atomic(args.output, data)
        print(f"example {args.name!r} written to {args.output}")
    else:
        print(json.dumps(data, indent=2))
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
