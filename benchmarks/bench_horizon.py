"""Timing of whole horizons and of nonlinear re-solves.

  * One crawl gait cycle on the stairs scenario (4 sub-horizons, 12 phases x 10 samples),
    convex (L_dot tracked) and nonlinear, as a receding-horizon planner meets it: every
    solve is a new problem (the start moves 1 cm, so the states and footholds change), with
    the same structure (the NLP is built once, before timing; its build time is printed).
  * A per-candidate nonlinear re-solve: one sub-horizon (the built-in crawl transition), the
    RF landing moved by one 2 cm cell, warm-started from the neighbouring cell's solution.

The paper reports 2.90 s (convex) and 12.78 s (nonlinear) per optimization on an i7-8700.

    python benchmarks/bench_horizon.py [--repeats N] [--json OUT]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from footholds.examples import crawl_transition
from footholds.feasibility import solve_convex
from footholds.feasibility.nonlinear import solve_nonlinear
from footholds.gait import crawl
from footholds.io import write_json_atomic
from footholds.planning import plan_problem
from footholds.robot import hyq
from footholds.terrain import scenario

PAPER_S = {"convex": 2.90, "nonlinear": 12.78}


def timed(fn):
    start = time.perf_counter()
    out = fn()
    return out, 1e3 * (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--json", metavar="OUT")
    args = parser.parse_args()

    robot, stairs = hyq(), scenario("stairs")
    problems = [
        plan_problem(robot, crawl(), stairs, start_base_xy=(0.30 + 0.01 * i, 0.0)) for i in range(args.repeats + 1)
    ]
    _, build_ms = timed(lambda: solve_nonlinear(problems[0]))  # builds the NLP once
    report = {
        "cycle": {
            "subhorizons": problems[0].n_subhorizons,
            "phases": len(problems[0].phases),
            "nonlinear_first_call_ms": build_ms,
        }
    }
    for name, solve in (("convex", solve_convex), ("nonlinear", solve_nonlinear)):
        runs = [timed(lambda p=p, solve=solve: solve(p)) for p in problems[1:]]
        times = np.array([ms for _, ms in runs])
        results = [r for r, _ in runs]
        report["cycle"][name] = {
            "median_ms": float(np.median(times)),
            "min_ms": float(times.min()),
            "max_ms": float(times.max()),
            "feasible": int(sum(r.feasible for r in results)),
            "solves": len(results),
            "iterations_median": float(np.median([r.iterations for r in results])),
            "paper_s": PAPER_S[name],
        }

    nominal = crawl_transition().phases[-1].contacts["RF"]
    cells = [crawl_transition(landing_w=nominal + [0.02 * i, 0.0, 0.0]) for i in range(args.repeats + 1)]
    previous = solve_nonlinear(cells[0])
    warm = []
    for problem in cells[1:]:
        result, ms = timed(lambda p=problem, w=previous: solve_nonlinear(p, warm_start=w))
        warm.append((ms, result.iterations, result.feasible))
        previous = result
    cold = [timed(lambda p=p: solve_nonlinear(p))[1] for p in cells[1:]]
    report["resolve"] = {
        "warm_median_ms": float(np.median([w[0] for w in warm])),
        "warm_iterations_median": float(np.median([w[1] for w in warm])),
        "cold_median_ms": float(np.median(cold)),
        "feasible": int(sum(w[2] for w in warm)),
        "solves": len(warm),
    }

    c = report["cycle"]
    print(
        f"crawl cycle on stairs ({c['subhorizons']} sub-horizons, {c['phases']} phases), {args.repeats} new problems:"
    )
    for name in ("convex", "nonlinear"):
        r = c[name]
        print(
            f"  {name:<9}: median {r['median_ms']:.1f} ms (min {r['min_ms']:.1f}, max {r['max_ms']:.1f}), "
            f"{r['iterations_median']:.0f} iterations, {r['feasible']}/{r['solves']} feasible; "
            f"paper {r['paper_s']:.2f} s per optimization"
        )
    print(f"  (the first nonlinear call, which builds the NLP, took {c['nonlinear_first_call_ms']:.0f} ms)")
    r = report["resolve"]
    print(
        f"nonlinear re-solve, one sub-horizon, RF landing moved by one 2 cm cell: warm-started "
        f"{r['warm_median_ms']:.1f} ms median ({r['warm_iterations_median']:.0f} iterations), "
        f"from the convex start {r['cold_median_ms']:.1f} ms; {r['feasible']}/{r['solves']} feasible"
    )
    if args.json:
        write_json_atomic(args.json, report)  # never a half-written file


if __name__ == "__main__":
    main()
