"""Receding-horizon planning (paper Fig. 4): at each sub-horizon, re-plan from where the feet are.

At every sub-horizon boundary (the middle of a four-foot phase in a crawl, before the next leg
lifts off) the :class:`StepPlanner`

1. plans one gait cycle from that instant (:func:`~footholds.planning.plan_setup`) with the feet
   where they really stand and the previous plan's reference state as the start, nominal
   footholds from the reference generator (FRG);
2. evaluates the patch around the next swing leg's nominal foothold: geometric checks (VFA),
   then the dynamic check nearest first, the chosen cell re-solved and verified
   (:func:`~footholds.selection.pipeline.evaluate_foothold_patch`, ``search="nearest_first"``);
3. solves the horizon with the chosen foothold over ``reference_subhorizons`` sub-horizons with
   the chosen formulation; its CoM (and, nonlinear, base orientation) trajectory becomes the
   reference until the next boundary.

When no cell is both safe and feasible the nominal foothold is kept; when the chosen
formulation finds the reference horizon infeasible the convex formulation with L̇ tracked is
tried (it only asks the linear dynamics), and the step is marked ``fallback``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..feasibility.convex.solve import solve_convex
from ..feasibility.problem import BoundaryState
from ..gait import Gait
from ..legs import LEGS
from ..planning import plan_setup
from ..robot import RobotModel
from ..selection.dynamic import with_foothold
from ..selection.geometric import GeometricSettings
from ..selection.pipeline import evaluate_foothold_patch
from ..terrain import Terrain
from .reference import PlanReference

SHIN_CLEARANCE_M = 0.05
"""The closed loop's shin clearance in the geometric check (the patch command's default is 3 cm)."""


@dataclass(frozen=True)
class PlannerSettings:
    """How each step is planned.

    Attributes:
        formulation: "convex" or "nonlinear" for the reference trajectory.
        angular: Angular mode of the convex problems ("zero", "tracked", "bounded").
        angular_bound_nm: The bound for "bounded" [N m].
        velocity_w: Commanded base velocity, world xy [m/s].
        reference_subhorizons: Sub-horizons solved for the reference (2: the CSH of the
            coming swing and the next one).
        patch_cells, patch_resolution_m: The foothold patch.
        friction: Friction coefficient the planner assumes.
        geometric: The VFA settings. The default keeps the shin 5 cm (not 3 cm) above the
            ground: the geometric check models a level base, while the plans pitch the base
            on stairs, which brings the hind shins closer to the next riser's edge (seen in
            simulation with 3 cm).
    """

    formulation: str = "convex"
    angular: str = "tracked"
    angular_bound_nm: float | None = None
    velocity_w: tuple[float, float] = (0.05, 0.0)
    reference_subhorizons: int = 2
    patch_cells: int = 15
    patch_resolution_m: float = 0.02
    friction: float = 0.6
    geometric: GeometricSettings = field(default_factory=lambda: GeometricSettings(shin_clearance_m=SHIN_CLEARANCE_M))


@dataclass(frozen=True, eq=False)
class StepPlan:
    """What one planning step decided.

    Attributes:
        t0_s: Gait time [s] the plan starts at. leg: The leg that swings next.
        nominal_w, foothold_w: Its nominal and chosen landing [m] (contact point).
        touch_down_s: When it lands [s]. reference: The CoM/orientation reference.
        feasible: The reference horizon was feasible with the chosen formulation.
        fallback: The reference came from the fallback (module doc). verified: the chosen
            foothold passed the re-check. planning_time_s: wall time of the step [s].
    """

    t0_s: float
    leg: str | None
    nominal_w: np.ndarray | None
    foothold_w: np.ndarray | None
    touch_down_s: float | None
    reference: PlanReference
    feasible: bool
    fallback: bool
    verified: bool
    planning_time_s: float


class StepPlanner:
    """Plans each sub-horizon of ``gait`` over ``terrain`` for ``robot`` (see the module doc)."""

    def __init__(
        self, robot: RobotModel, gait: Gait, terrain: Terrain, settings: PlannerSettings | None = None
    ) -> None:
        self.robot, self.gait, self.terrain = robot, gait, terrain
        self.settings = settings or PlannerSettings()

    def plan(self, t0_s: float, base_xy_w, feet_w: dict[str, np.ndarray], start: BoundaryState) -> StepPlan:
        """One step from gait time ``t0_s``: the base at ``base_xy_w`` (plan frame), the feet on
        ``feet_w`` (contact points of the legs in stance), the CoM state ``start``."""
        began = time.perf_counter()
        s = self.settings
        fields = dict(angular=s.angular, angular_bound_nm=s.angular_bound_nm, friction=s.friction)
        setup = plan_setup(
            self.robot,
            self.gait,
            self.terrain,
            velocity_w=s.velocity_w,
            cycles=1,
            start_base_xy=base_xy_w,
            t_start_s=t0_s,
            initial_footholds=feet_w,
            initial_state=start,
            **fields,
        )
        leg = _next_swing_leg(self.gait, t0_s)
        problem, nominal, chosen, verified, touch_down = setup.problem, None, None, False, None
        if leg is not None:
            steps = [e for e in setup.footholds_of(leg) if e.touch_down_time_s > t0_s + 1e-9]
            nominal, touch_down = np.asarray(steps[0].foothold_w), steps[0].touch_down_time_s
            patch = evaluate_foothold_patch(
                self.robot,
                self.gait,
                self.terrain,
                leg,
                setup=setup,
                cells=s.patch_cells,
                resolution_m=s.patch_resolution_m,
                search="nearest_first",
                formulation="convex",
                geometric=s.geometric,
            )
            chosen = nominal if patch.selected_w is None else np.asarray(patch.selected_w)
            verified = patch.verification is not None and patch.verification.ok
            problem = with_foothold(problem, leg, nominal, chosen)
        horizon = problem.subhorizon_slice(0, min(s.reference_subhorizons, problem.n_subhorizons))
        result, fallback = self._solve(horizon), False
        if not result.feasible:
            result, fallback = solve_convex(horizon.replace(angular="tracked")), True
        reference = PlanReference.from_result(result, horizon, t0_s) if result.feasible else None
        return StepPlan(
            t0_s,
            leg,
            nominal,
            chosen,
            touch_down,
            reference,
            not fallback,
            fallback,
            verified,
            time.perf_counter() - began,
        )

    def _solve(self, horizon):
        if self.settings.formulation == "nonlinear":
            from ..feasibility.nonlinear.solve import (
                solve_nonlinear,
            )  # CasADi, a heavy import: loaded at the first nonlinear solve

            return solve_nonlinear(horizon)
        return solve_convex(horizon)


def _next_swing_leg(gait: Gait, t0_s: float) -> str | None:
    """The leg whose lift-off comes first after ``t0_s`` (in one gait period)."""
    for switch in gait.switches(t0_s, gait.period_s):
        if switch.lift_off and switch.time_s > t0_s + 1e-9:
            return sorted(switch.lift_off, key=LEGS.index)[0]
    return None
