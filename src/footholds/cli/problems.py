"""``footholds check``, ``plan`` and ``example``: transition problems from a file, a gait or the examples."""

from __future__ import annotations

import numpy as np

from ..api import check
from ..errors import ProblemError
from ..examples import example_problem, gait_speed_m_s, plan_stairs_start_x_m
from ..io.files import check_writable, json_text, write_json_atomic
from ..io.problems import problem_to_dict, problems_from_data, read_json
from ..io.results import result_rows
from ..planning import plan_setup
from ..robot import robot_defaults
from .common import (
    ANGULAR_CHOICES,
    CONSTRAINT_CHOICES,
    EXIT_OK,
    add_robot_options,
    add_walking_options,
    robot_fields,
    robot_model,
    robot_source,
    start_x_m,
    terrain,
    terrain_fields,
)
from .report import details, table


def add_check(sub) -> None:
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
    check.add_argument(
        "-o", "--output", metavar="RESULTS.json", help="write the results (a list if the input was a list)"
    )
    check.add_argument(
        "--formulation",
        default="convex",
        choices=["convex", "nonlinear"],
        help="convex: the QP of paper Sec. IV-A (default); nonlinear: Sec. IV-B, way-points and "
        "base orientation optimized too (CasADi + IPOPT, sampled constraints only)",
    )
    check.add_argument(
        "--solver",
        default=None,
        help="QP solver: auto (default: the contact-wrench-cone route where L_dot = 0 and there is no force "
        "bound, else piqp within 60 iterations, clarabel where piqp does not settle), piqp, clarabel, or any "
        "qpsolvers backend",
    )
    check.add_argument("--angular", choices=ANGULAR_CHOICES, help="override every problem's angular mode")
    check.add_argument(
        "--angular-bound", type=float, metavar="NM", help="override angular_bound [N m] (for --angular bounded)"
    )
    check.add_argument("--constraints", choices=CONSTRAINT_CHOICES, help="override every problem's constraint mode")
    check.add_argument("--samples", type=int, metavar="N", help="override samples_per_phase")
    check.add_argument(
        "--time-limit", type=float, metavar="S", help="time limit per solve [s] (status time_limit when hit)"
    )
    check.add_argument("--no-verify", action="store_true", help="skip the independent re-check of feasible results")
    check.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="processes for a long list's problems and re-checks (default: every core; 1: this process alone)",
    )
    add_robot_options(
        check, "the robot of the problems that name none: their mass and inertia from its URDF (default: hyq)"
    )


def add_plan(sub) -> None:
    plan = sub.add_parser(
        "plan",
        help="build and solve the horizon problem of a gait over a terrain scenario",
        description="Plan CoM (and, nonlinear, base orientation) trajectories over whole gait cycles: nominal "
        "footholds from a simple Raibert-style reference generator (kept from stair edges: HyQ 8 cm, scaled), desired "
        "way-point states from the commanded velocity with the CoM height following the terrain, one "
        "sub-horizon per swing (paper Sec. III-A), solved with the chosen formulation and re-checked.",
    )
    add_walking_options(plan, default_scenario="flat")
    plan.add_argument("--cycles", type=int, default=1, metavar="N", help="gait cycles in the horizon (default 1)")
    plan.add_argument(
        "--velocity",
        type=float,
        metavar="V",
        help="commanded forward speed [m/s] (default: the robot's, HyQ crawl 0.05, trot 0.2)",
    )
    plan.add_argument(
        "--start-x",
        type=float,
        metavar="X",
        help="base x at the start [m] (default: 0 on flat; on stairs HyQ 0.3, scaled to the robot: "
        "the first cycle climbs the first step)",
    )
    plan.add_argument("-o", "--output", metavar="OUT.json", help="write the plan: settings, footholds and the result")
    plan.add_argument(
        "--emit-problem", metavar="PROBLEM.json", help="write the exact problem solved (replay it with footholds check)"
    )
    plan.add_argument("--no-verify", action="store_true", help="skip the independent re-check")


def add_example(sub) -> None:
    example = sub.add_parser(
        "example",
        help="print (or write) a built-in problem as JSON",
        description="Write a built-in problem file to start from.",
    )
    example.add_argument("name", nargs="?", default="crawl", choices=["crawl"], help="which example (default: crawl)")
    example.add_argument("-o", "--output", metavar="PROBLEM.json", help="write to a file instead of printing")
    add_robot_options(example, "the robot of the example: its mass, inertia, crawl and f_max (default: hyq)")


def run_check(args) -> int:
    if args.output:
        check_writable(args.output)  # before any work: a bad path is a usage error
    source = robot_source(args)
    if args.example:
        data = example_problem(args.example, robot_model(args))
    else:
        data = read_json(args.problems)
        if not isinstance(data, (dict, list)):
            raise ProblemError(args.problems, "must hold a JSON object (one problem) or a list of objects")
        robot = source.name if source.urdf is None else robot_model(args)  # a name loads only if needed
        problems = problems_from_data(data, robot)
        data = problems if isinstance(data, list) else problems[0]
    results = check(
        data,
        args.formulation,
        solver=args.solver,
        time_limit_s=args.time_limit,
        angular=args.angular,
        angular_bound=args.angular_bound,
        constraints=args.constraints,
        samples_per_phase=args.samples,
        workers=args.workers,
    )
    as_list = isinstance(results, list)
    results = results if as_list else [results]
    rows = result_rows(results, verify=not args.no_verify, workers=args.workers)
    if len(results) == 1:
        print(details(results[0], rows[0].get("verification")))
    print(table(rows))
    if args.output:
        write_json_atomic(args.output, rows if as_list else rows[0])
        print(f"results written to {args.output}")
    return EXIT_OK


def run_plan(args) -> int:
    for path in (args.output, args.emit_problem):
        if path:
            check_writable(path)
    robot = robot_model(args)
    speed = gait_speed_m_s(robot, args.gait) if args.velocity is None else args.velocity
    start_x = start_x_m(args, robot, plan_stairs_start_x_m(robot))
    ground = terrain(args, robot)
    setup = plan_setup(
        robot,
        robot_defaults(robot).gait(args.gait),
        ground,
        velocity_w=(speed, 0.0),
        cycles=args.cycles,
        start_base_xy=(start_x, 0.0),
        angular=args.angular,
        angular_bound_nm=args.angular_bound,
    )
    problem = setup.problem
    result = check(problem, args.formulation)
    entry = result.to_dict()
    if result.feasible and not args.no_verify:
        entry["verification"] = result.verify().to_dict()
    where = args.terrain or args.scenario
    print(
        f"plan: {robot.name} {args.gait} on {where}, {args.cycles} cycle(s) at {speed:g} m/s from x = {start_x:g} m, "
        f"{problem.n_subhorizons} sub-horizons ({len(problem.phases)} phases), formulation {args.formulation}"
    )
    for event in setup.footholds:
        print(f"  {event.leg} at t = {event.touch_down_time_s:5.2f} s: {np.round(event.foothold_w, 3).tolist()}")
    print(details(result, entry.get("verification")))
    if args.emit_problem:
        write_json_atomic(args.emit_problem, problem_to_dict(problem))
        print(f"problem written to {args.emit_problem}")
    if args.output:
        write_json_atomic(
            args.output,
            {
                **robot_fields(args, robot),
                **terrain_fields(args, ground),
                "gait": args.gait,
                "formulation": args.formulation,
                "cycles": args.cycles,
                "velocity": [speed, 0.0],
                "start_base_xy": [start_x, 0.0],
                "footholds": [
                    {"leg": e.leg, "t_touch_down": e.touch_down_time_s, "position": e.foothold_w.tolist()}
                    for e in setup.footholds
                ],
                "result": entry,
            },
        )
        print(f"plan written to {args.output}")
    return EXIT_OK


def run_example(args) -> int:
    data = problem_to_dict(example_problem(args.name, robot_model(args)))
    if args.output:
        write_json_atomic(args.output, data)
        print(f"example {args.name!r} written to {args.output}")
    else:
        print(json_text(data))
    return EXIT_OK
