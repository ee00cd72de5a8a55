"""The three angular modes and two constraint modes on one problem, through the Python API.

    python examples/angular_modes.py

The built-in crawl transition is solved as it is and with the start of the swing made harder
(the CoM leaning 18 cm towards the swing leg): L_dot = 0 ("zero") and a tight L_dot bound reject
it, while "tracked" accepts it, because a free L_dot can always balance the moments — tracked
mode only checks the linear dynamics (see the README). Every feasible answer is verified.
"""

from dataclasses import replace

import numpy as np

import footholds
from footholds.examples import crawl_transition

MODES = [("zero", None), ("bounded", 5.0), ("bounded", 50.0), ("tracked", None)]


def main() -> None:
    base = crawl_transition()
    leaning = replace(
        base,
        initial=replace(base.initial, com=base.initial.com + np.array([0.0, -0.18, 0.0])),
        name="leaning towards RF",
    )
    print(f"{'problem':<24} {'angular':<14} {'constraints':<11} {'feasible':<9} {'cost':>9}  peak |L_dot| [N m]")
    for problem in (base, leaning):
        for angular, bound in MODES:
            for constraints in ("sampled", "continuous"):
                result = footholds.check(problem, angular=angular, angular_bound=bound, constraints=constraints)
                label = angular if bound is None else f"{angular} {bound:g}"
                peak = "-"
                if result.feasible:
                    assert result.verify().ok
                    peak = f"{max(np.abs(s.l_dot).max() for s in result.samples):.1f}"
                cost = f"{result.cost:.1f}" if result.feasible else "-"
                print(f"{problem.name:<24} {label:<14} {constraints:<11} {result.feasible!s:<9} {cost:>9}  {peak}")


if __name__ == "__main__":
    main()
