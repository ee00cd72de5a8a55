"""Timing of the convex formulation: one candidate, and a 15x15 patch of RF landing candidates.

The problem is the paper's convex formulation (degree-8 CoM Bezier, L_dot tracked, sampled
constraints, 10 samples per phase) on HyQ: 4-stance -> 3-stance (RF swings) -> 4-stance of the
built-in crawl, with the RF landing moved over a 15 x 15 grid within +-0.15 m of the nominal
landing. Times include building the QP and reading the solution back; verification is not
timed. The paper reports 2.90 s per optimization (CVXPY + ECOS on an i7-8700).

    python benchmarks/bench_convex.py [--repeats N] [--angular MODE] [--constraints MODE] [--json OUT]
"""

from __future__ import annotations

import argparse
import platform
import time
from dataclasses import replace

import numpy as np

import footholds
from footholds.examples import crawl_transition
from footholds.feasibility import build_convex
from footholds.feasibility.qp.backends import solve_qp
from footholds.io import write_json_atomic

PAPER_CONVEX_S = 2.90


def patch_problems(grid: int = 15, half_width_m: float = 0.15, **fields) -> list:
    nominal = crawl_transition(**fields).phases[-1].contacts["RF"]
    offsets = np.linspace(-half_width_m, half_width_m, grid)
    return [crawl_transition(landing_w=nominal + [dx, dy, 0.0], **fields) for dx in offsets for dy in offsets]


def timings_ms(fn, repeats: int) -> np.ndarray:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e3 * np.array(times)


def median_ms(fn, repeats: int) -> float:
    return float(np.median(timings_ms(fn, repeats)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200, help="repetitions of the single check")
    parser.add_argument("--patch-repeats", type=int, default=7, help="repetitions of the patch")
    parser.add_argument("--angular", default="tracked", choices=["zero", "tracked", "bounded"])
    parser.add_argument("--angular-bound", type=float, default=30.0)
    parser.add_argument("--constraints", default="sampled", choices=["sampled", "continuous"])
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--json", metavar="OUT", help="also write the figures as JSON")
    args = parser.parse_args()

    fields = dict(
        angular=args.angular,
        constraints=args.constraints,
        angular_bound_nm=args.angular_bound if args.angular == "bounded" else None,
    )
    problem = crawl_transition(**fields)
    footholds.check(problem, solver=args.solver)  # warm up imports and caches

    build = build_convex(problem)
    # New problems, nothing cached: the start moves by 0.1 mm each time.
    fresh = [
        replace(problem, initial=replace(problem.initial, com=problem.initial.com + [1e-4 * i, 0.0, 0.0]))
        for i in range(1, args.repeats + 1)
    ]
    fresh_ms = float(
        np.median(np.concatenate([timings_ms(lambda p=p: footholds.check(p, solver=args.solver), 1) for p in fresh]))
    )
    single = {
        "fresh_check_ms": fresh_ms,
        "check_ms": median_ms(lambda: footholds.check(problem, solver=args.solver), args.repeats),
        "build_ms": median_ms(lambda: build_convex(problem), args.repeats),
        "solve_ms": median_ms(lambda: solve_qp(build.qp, args.solver), args.repeats),
        "variables": build.qp.n_variables,
        "equalities": build.qp.A_eq.shape[0],
        "inequalities": build.qp.G.shape[0],
    }
    problems = patch_problems(**fields)
    results = footholds.check(problems, solver=args.solver)
    patch_runs = timings_ms(lambda: footholds.check(problems, solver=args.solver), args.patch_repeats)
    per_candidate = np.concatenate(
        [timings_ms(lambda p=p: footholds.check(p, solver=args.solver), 1) for p in problems]
    )
    patch_ms = float(np.median(patch_runs))
    patch = {
        "candidates": len(problems),
        "feasible": int(sum(r.feasible for r in results)),
        "total_ms": patch_ms,
        "total_ms_best": float(patch_runs.min()),
        "per_candidate_ms": patch_ms / len(problems),
        "per_candidate_ms_median": float(np.median(per_candidate)),
        "per_candidate_ms_p90": float(np.percentile(per_candidate, 90)),
    }
    report = {
        "machine": f"{platform.machine()} {platform.processor() or ''} python {platform.python_version()}".strip(),
        "problem": {
            "degree": problem.curve_degree,
            "phases": len(problem.phases),
            "samples_per_phase": problem.samples_per_phase,
            **fields,
        },
        "solver": args.solver,
        "single": single,
        "patch": patch,
        "paper_convex_s": PAPER_CONVEX_S,
        "speedup_vs_paper": PAPER_CONVEX_S * 1e3 / single["check_ms"],
    }
    print(
        f"convex formulation: degree {problem.curve_degree}, {args.angular}, {args.constraints}, "
        f"{len(problem.phases)} phases x {problem.samples_per_phase} samples, solver {args.solver}"
    )
    print(
        f"  QP size: {single['variables']} variables, {single['equalities']} equalities, "
        f"{single['inequalities']} inequalities"
    )
    print(
        f"  one candidate (build + solve + read back): {single['check_ms']:.2f} ms median "
        f"(build {single['build_ms']:.2f} ms, solve {single['solve_ms']:.2f} ms); a new problem each time "
        f"(nothing cached): {single['fresh_check_ms']:.2f} ms"
    )
    print(
        f"  15x15 RF patch: {patch_ms:.1f} ms total (median of {args.patch_repeats} runs; best "
        f"{patch['total_ms_best']:.1f} ms) = {patch['per_candidate_ms']:.2f} ms per candidate; "
        f"{patch['feasible']}/{patch['candidates']} feasible"
    )
    print(
        f"  per candidate, timed one by one over the patch: median {patch['per_candidate_ms_median']:.2f} ms, "
        f"90th percentile {patch['per_candidate_ms_p90']:.2f} ms"
    )
    print(f"  paper: {PAPER_CONVEX_S:.2f} s per optimization -> {report['speedup_vs_paper']:.0f}x faster")
    if args.json:
        write_json_atomic(args.json, report)  # never a half-written file


if __name__ == "__main__":
    main()
