"""The foothold pipeline through the Python API: plan, patch, checks, selection, figure.

    python examples/foothold_patch.py [--leg RF] [--formulation convex|nonlinear] [--out DIR]

HyQ crawls onto the paper's stairs; the patch around the right-front foot's next landing is
checked geometrically and, where safe, dynamically with L_dot = 0 ("zero") and with the paper's
tracked L_dot, and the two verdicts are compared cell by cell.
"""

import argparse
from pathlib import Path

import numpy as np

from footholds import evaluate_foothold_patch
from footholds.gait import crawl
from footholds.robot import hyq
from footholds.terrain import scenario
from footholds.viz.patch import plot_patch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--leg", default="RF", choices=["LF", "RF", "LH", "RH"])
    parser.add_argument("--formulation", default="convex", choices=["convex", "nonlinear"])
    parser.add_argument("--out", default="example_out")
    args = parser.parse_args()

    robot, gait, stairs = hyq(), crawl(), scenario("stairs")
    out = Path(args.out)
    out.mkdir(exist_ok=True)
    for angular in ("zero", "tracked"):
        patch = evaluate_foothold_patch(
            robot,
            gait,
            stairs,
            args.leg,
            formulation=args.formulation,
            start_base_xy=(0.35, 0.0),
            angular=angular,
            workers=2,
        )
        safe, feasible = patch.geometry.safe, patch.dynamics.feasible
        print(
            f"angular {angular:<8}: {int(safe.sum())} safe cells, {int((safe & feasible).sum())} of them feasible; "
            f"cost {np.nanmin(patch.dynamics.cost):.0f} .. {np.nanmax(patch.dynamics.cost):.0f}; "
            f"selected {np.round(patch.selected_w, 3).tolist() if patch.selected else None}"
        )
        plot_patch(
            out / f"patch_{angular}.png",
            patch.cells_w,
            safe,
            patch.dynamics.evaluated,
            feasible,
            patch.dynamics.cost,
            patch.nominal_w,
            patch.selected_w,
            title=f"{args.leg}, angular {angular}",
        )
    print(f"figures in {out}/")


if __name__ == "__main__":
    main()
