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
        "with the convex formulation, print a summary table and optionally write the results. "
        "Every feasible result is re-checked independently (verify) unless --no-verify.",
    )
    source = check.add_mutually_exclusive_group(required=True)
    source.add_argument("problems", nargs="?", metavar="PROBLEMS.json", help="problem file (object or list)")
    source.add_argument("--example", choices=["crawl"], help="evaluate a built-in problem instead of a file")
    check.add_argument("-o", "--output", metavar="RESULTS.json", help="write the results (a list if the input was a list)")
    check.add_argument("--formulation", default="convex", choices=["convex"], help="optimization formulation (default: convex)")
    check.add_argument("--solver", default=None, help="QP solver: auto (default: piqp, clarabel where piqp does not settle), piqp, clarabel, or any qpsolvers backend")
    check.add_argument("--angular", choices=ANGULAR_MODES, help="override every problem's angular mode")
    check.add_argument("--angular-bound", type=float, metavar="NM", help="override angular_bound [N m] (for --angular bounded)")
    check.add_argument("--constraints", choices=CONSTRAINT_MODES, help="override every problem's constraint mode")
    check.add_argument("--samples", type=int, metavar="N", help="override samples_per_phase")
    check.add_argument("--time-limit", type=float, metavar="S", help="time limit per solve [s]")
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
