"""The ``footholds`` command line: ``check`` problems, print a built-in ``example``.

Exit codes: 0 done (an infeasible verdict is a valid answer), 2 bad input (the message names
the field and what is allowed), 1 an internal error. Output files are written atomically.
"""

from __future__ import annotations

import argparse
import sys

from . import __version__
from .errors import FootholdsError, ProblemError, SolverNotFound
from .feasibility.problem import ANGULAR_MODES, CONSTRAINT_MODES

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE = 0, 1, 2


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

    example = sub.add_parser("example", help="print (or write) a built-in problem as JSON",
                             description="Write a built-in problem file to start from.")
    example.add_argument("name", nargs="?", default="crawl", choices=["crawl"], help="which example (default: crawl)")
    example.add_argument("-o", "--output", metavar="PROBLEM.json", help="write to a file instead of printing")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "check":
            return _check(args)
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
    except Exception as error:  # a bug: say so, without a traceback
        print(f"footholds: internal error (please report it): {type(error).__name__}: {error}", file=sys.stderr)
        return EXIT_INTERNAL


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
        print(_details(results[0], rows[0].get("verification")))
    print(_table(rows))
    if args.output:
        write_json_atomic(args.output, rows if as_list else rows[0])
        print(f"results written to {args.output}")
    return EXIT_OK


def _table(rows: list[dict]) -> str:
    header = f"{'#':>3}  {'name':<28} {'feasible':<8} {'status':<15} {'cost':>12} {'build ms':>9} {'solve ms':>9}  verified"
    lines = [header, "-" * len(header)]
    for i, row in enumerate(rows):
        cost = f"{row['cost']:.4g}" if row["cost"] is not None else "-"
        verified = "-"
        if "verification" in row:
            v = row["verification"]
            verified = "yes" if v["ok"] else f"NO ({v['reason']})"
            if v["ok"] and not v["dense_ok"]:
                verified += " (at samples; violated between them)"
        name = (row.get("name") or "")[:28]
        lines.append(
            f"{i:>3}  {name:<28} {str(row['feasible']).lower():<8} {row['status']:<15} {cost:>12} "
            f"{row['build_time_s'] * 1e3:>9.2f} {row['solve_time_s'] * 1e3:>9.2f}  {verified}"
        )
    return "\n".join(lines)


def _details(result, verification: dict | None) -> str:
    """A readable account of one problem and its answer."""
    import numpy as np

    problem = result.problem
    phases = " | ".join(f"{p.duration_s:.2f} s {' '.join(p.legs)}" for p in problem.phases)
    lines = [
        f"problem {problem.name or ''!r}: {problem.robot} {problem.mass_kg:.2f} kg, friction {problem.friction:g}, "
        f"max normal force {problem.max_normal_force_n or 'unbounded'}",
        f"  phases: {phases}",
        f"  CoM Bezier of degree {problem.curve_degree} ({', '.join(problem.boundary)} fixed at both ends), "
        f"angular {problem.angular}"
        + (f" (bound {problem.angular_bound_nm:g} N m)" if problem.angular == "bounded" else "")
        + f", constraints {problem.constraints}, {problem.samples_per_phase} samples per phase",
        f"verdict: {'FEASIBLE' if result.feasible else 'INFEASIBLE'} ({result.status}, solver {result.solver}, "
        f"{result.iterations} iterations)" + (f", cost {result.cost:.4g}" if result.feasible else ""),
    ]
    if result.feasible:
        start, end = result.com_position([0.0, problem.duration_s])
        acc = np.array([np.linalg.norm(result.com_position(s.t_s, 2)) for s in result.samples])
        peak = {}
        for s in result.samples:
            for leg, f in s.forces.items():
                peak[leg] = max(peak.get(leg, 0.0), float(f[2]))
        track = max(float(np.max(np.abs(s.l_dot - s.l_dot_ref))) for s in result.samples)
        l_dot = max(float(np.max(np.abs(s.l_dot))) for s in result.samples)
        lines += [
            f"  CoM {np.round(start, 3).tolist()} -> {np.round(end, 3).tolist()} m, peak |c''| {acc.max():.2f} m/s^2",
            "  peak vertical force: " + ", ".join(f"{leg} {v:.0f} N" for leg, v in peak.items()),
            f"  peak |L_dot| {l_dot:.2f} N m, peak |L_dot - L_dot_ref| {track:.2f} N m",
        ]
        if result.waypoint_offsets:
            moved = max(float(np.max(np.abs(c))) for c, _ in result.waypoint_offsets)
            lines.append(f"  way-points moved by up to {moved * 100:.1f} cm (enhanced states, nonlinear)")
    if verification is not None:
        v = verification
        lines.append(
            f"verification: {'ok' if v['ok'] else 'FAILED: ' + v['reason']} — at the samples: wrench residual "
            f"{v['max_wrench_residual']:.1e} N|N m, friction {v['max_friction_violation_n']:.1e} N, force bounds "
            f"{v['max_force_bound_violation_n']:.1e} N (tolerance {v['tolerance_n']:.1e} N); between them "
            f"({v['dense_times_checked']} LP checks): best residual {v['dense_max_wrench_residual']:.1e}"
        )
        if not v["dense_ok"]:
            lines.append("  (the constraints fail between the samples, which sampled mode does not promise; "
                         "--constraints continuous makes them hold for every t)")
    return "\n".join(lines)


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
