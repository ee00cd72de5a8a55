"""footholds.check against the paper's solver stack: CVXPY, rebuilt for every solve, + ECOS.

The paper (Clemente et al., ICRA 2022) modelled its convex formulation in CVXPY, rebuilt the
problem for every candidate and solved it with ECOS: 2.90 s per optimization on an i7-8700.
Here the SAME QP as footholds' (sampled constraints, L_dot tracked or zero) is written in
CVXPY from the physical quantities, in physical units (N, N m), with moments about the initial
CoM (as footholds does):

    min  sum_k ||L_dot_k - L_dot_ref,k||^2 + ||c''_k||^2
    s.t. w0_k + wx_k x + [0; L_dot_k] = A f_k,   G_i f_ik <= 0,   n_i.f_ik <= f_max

and solved with ECOS when installed, else Clarabel (through CVXPY).

What is timed, per problem, median of --repeats runs:
  * footholds: ``footholds.check(problem)`` -- QP assembly, solve (piqp, clarabel fallback)
    and reading the result back.
  * CVXPY: creating the variables, expressions, constraints and ``cp.Problem`` and calling
    ``prob.solve()`` (CVXPY canonicalization + ECOS/Clarabel), i.e. the paper's stack.
Both sides EXCLUDE the foothold-independent Bezier algebra (``trajectory_terms``: CoM curve,
wrench nodes w0/wx, c'' affine terms, L_dot_ref), which footholds caches per trajectory and
which the CVXPY model reads from that same cache. Its uncached cost is printed separately.

Problems: ``crawl_transition()`` (degree 8, sampled, 3 phases x 10 samples, f_max 1500 N) with
the RF landing moved around the nominal landing, each with angular="tracked" and "zero".

    python benchmarks/bench_paper_stack.py [--repeats N] [--json OUT]
"""

from __future__ import annotations

import argparse
import platform
import sys
import time

import numpy as np

import footholds
from footholds.bench.paper_stack import PAPER_S, available, cvxpy_solver, solve_cvxpy
from footholds.examples import crawl_transition
from footholds.feasibility.convex.terms import compute_trajectory_terms
from footholds.io import write_json_atomic

PAPER_CONVEX_S = PAPER_S["convex"]
# RF landing offsets [m] from the nominal landing: near ones (all feasible, mostly the same
# cost) and far ones (costly when tracked, infeasible with angular="zero").
OFFSETS = [
    (0.0, 0.0),
    (0.1, 0.1),
    (-0.1, -0.1),
    (0.0, 0.3),
    (0.0, 0.4),
    (-0.4, 0.3),
    (0.4, 0.5),
    (0.0, 0.6),
    (-0.6, 0.0),
    (0.8, 0.6),
]


def median_s(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per problem and side")
    parser.add_argument("--json", metavar="OUT", help="also write the figures as JSON")
    args = parser.parse_args()
    if not available():
        print(
            "cvxpy is not installed: `pip install cvxpy` (and `pip install ecos` for the paper's "
            "solver) to run this benchmark."
        )
        return 0
    import cvxpy

    solver = cvxpy_solver()
    nominal = crawl_transition().phases[-1].contacts["RF"]
    rows = []
    for angular in ("tracked", "zero"):
        for dx, dy in OFFSETS:
            problem = crawl_transition(landing_w=nominal + [dx, dy, 0.0], angular=angular)
            ours = footholds.check(problem)  # also warms the trajectory cache and imports
            feasible, cost, status, _ = solve_cvxpy(problem, solver)
            solve_times = []

            def run_cvxpy(problem=problem, solve_times=solve_times):
                solve_times.append(solve_cvxpy(problem, solver)[3])

            rows.append(
                {
                    "angular": angular,
                    "offset_m": [dx, dy],
                    "footholds_feasible": ours.feasible,
                    "cvxpy_feasible": feasible,
                    "cvxpy_status": status,
                    "footholds_cost": ours.cost,
                    "cvxpy_cost": cost,
                    "rel_cost_diff": abs(ours.cost - cost) / max(abs(ours.cost), 1e-12)
                    if ours.feasible and feasible
                    else None,
                    "footholds_s": median_s(lambda problem=problem: footholds.check(problem), args.repeats),
                    "cvxpy_s": median_s(run_cvxpy, args.repeats),
                }
            )
            rows[-1]["cvxpy_solver_s"] = float(np.median(solve_times))
    terms_s = median_s(lambda: compute_trajectory_terms(crawl_transition()), args.repeats)

    print(
        f"footholds.check vs CVXPY rebuilt per solve + {solver} (CVXPY {cvxpy.__version__}); "
        f"median of {args.repeats} runs per problem"
    )
    print(
        f"{'angular':8} {'offset [m]':>12} {'verdicts':>14} {'cost':>10} {'rel diff':>9} "
        f"{'footholds':>10} {'CVXPY':>9} {'(solver)':>9} {'ratio':>6}"
    )
    for r in rows:
        verdicts = (
            f"{'ok' if r['footholds_feasible'] else 'infeas'}/{'ok' if r['cvxpy_feasible'] else r['cvxpy_status'][:6]}"
        )
        cost = f"{r['footholds_cost']:.3f}" if r["footholds_cost"] is not None else "-"
        diff = f"{r['rel_cost_diff']:.1e}" if r["rel_cost_diff"] is not None else "-"
        print(
            f"{r['angular']:8} {r['offset_m'][0]:+5.2f},{r['offset_m'][1]:+5.2f} {verdicts:>14} {cost:>10} "
            f"{diff:>9} {1e3 * r['footholds_s']:8.2f}ms {1e3 * r['cvxpy_s']:7.1f}ms "
            f"{1e3 * r['cvxpy_solver_s']:7.1f}ms {r['cvxpy_s'] / r['footholds_s']:5.0f}x"
        )
    agree = sum(r["footholds_feasible"] == r["cvxpy_feasible"] for r in rows)
    diffs = [r["rel_cost_diff"] for r in rows if r["rel_cost_diff"] is not None]
    ours_s = float(np.median([r["footholds_s"] for r in rows]))
    theirs_s = float(np.median([r["cvxpy_s"] for r in rows]))
    summary = {
        "problems": len(rows),
        "verdicts_agree": agree,
        "feasible": sum(r["footholds_feasible"] for r in rows),
        "max_rel_cost_diff": max(diffs) if diffs else None,
        "costs_match_1e-4": all(d <= 1e-4 for d in diffs),
        "footholds_median_s": ours_s,
        "cvxpy_median_s": theirs_s,
        "cvxpy_solver_median_s": float(np.median([r["cvxpy_solver_s"] for r in rows])),
        "ratio": theirs_s / ours_s,
        "trajectory_terms_uncached_s": terms_s,
    }
    print(
        f"\nverdicts agree: {agree}/{len(rows)} ({summary['feasible']} feasible); max relative cost "
        f"difference {summary['max_rel_cost_diff']:.1e} (<= 1e-4: {summary['costs_match_1e-4']})"
    )
    print(
        f"per-solve median: footholds {1e3 * ours_s:.2f} ms, CVXPY+{solver} {1e3 * theirs_s:.1f} ms "
        f"(of which {solver} itself {1e3 * summary['cvxpy_solver_median_s']:.1f} ms) -> {summary['ratio']:.0f}x"
    )
    print(
        f"excluded from both: trajectory_terms (uncached) {1e3 * terms_s:.2f} ms; "
        f"paper: {PAPER_CONVEX_S:.2f} s per optimization (CVXPY + ECOS, i7-8700)"
    )
    if args.json:
        report = {
            "machine": f"{platform.machine()} {platform.processor() or ''} python {platform.python_version()}".strip(),
            "cvxpy_solver": solver,
            "cvxpy_version": cvxpy.__version__,
            "repeats": args.repeats,
            "paper_convex_s": PAPER_CONVEX_S,
            "summary": summary,
            "problems": rows,
        }
        write_json_atomic(args.json, report)  # never a half-written file
    return 0


if __name__ == "__main__":
    sys.exit(main())
