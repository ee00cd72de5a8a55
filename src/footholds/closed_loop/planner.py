"""Receding-horizon planning (paper Fig. 4): at each sub-horizon, re-plan from where the feet are.

At every sub-horizon boundary (the middle of a four-foot phase in a crawl, before the next leg
lifts off) the :class:`StepPlanner`

1. plans one gait cycle from that instant (:func:`~footholds.planning.plan_setup`) with the feet
   where they really stand and the previous plan's reference state as the start, nominal
   footholds from the reference generator (FRG);
2. evaluates the patch around the nominal foothold of each leg that lifts off next (one in a
   crawl, a pair in a trot or pace, the others at their nominal footholds): geometric checks
   (VFA), then the dynamic check nearest first, the chosen cell re-solved and verified
   (:func:`~footholds.selection.pipeline.evaluate_foothold_patch`, ``search="nearest_first"``).
   The geometric checks pose the base along the leg's stance where the loop will take it: on
   the CoM trajectory of the cycle solved with the nominal footholds (convex), which sways over
   the support triangles by up to a third of the stance width (HyQ: ±10 cm sideways, −7 cm
   along the path, against the straight path of the reference generator's model). A pair's
   footholds are then solved and verified together, the next candidates taking over from a
   pair that fails (:func:`~footholds.selection.joint.select_jointly`). Other selectors
   (``PlannerSettings.selector``) choose by the geometric checks alone or by the nonlinear
   check, or take the FRG's footholds unchecked;
3. solves the horizon with the chosen foothold over ``reference_subhorizons`` sub-horizons with
   the chosen formulation; its CoM (and, nonlinear, base orientation) trajectory becomes the
   reference until the next boundary.

When no cell is both safe and feasible (or no pair passes together) the leg's own choice, else
the geometric checks' (the nearest safe cell), else its nominal foothold, is kept and the step is
not ``verified``; when the chosen
formulation finds the reference horizon infeasible the convex formulation with L̇ tracked is
tried (it only asks the linear dynamics), and the step is marked ``fallback``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ProblemError
from ..feasibility.convex.build import BuildMethod
from ..feasibility.convex.solve import solve_convex
from ..feasibility.model.dynamics import inscribed_pyramid_friction, rotation_zyx
from ..feasibility.problem import BoundaryState
from ..gait import Gait
from ..legs import LEGS
from ..planning import plan_setup, stance_phase
from ..planning.path import BasePath, CommandSchedule
from ..robot import RobotModel, robot_defaults
from ..robot.defaults import angular_bound_nm, round_to
from ..selection.dynamic import SELECTION_CONVEX, with_foothold
from ..selection.geometric import GeometricSettings
from ..selection.joint import select_jointly
from ..selection.pipeline import FootholdPatch, evaluate_foothold_patch
from ..terrain import Terrain
from ..validation import choice
from .reference import PlanReference

PLANNER_CONVEX = replace(SELECTION_CONVEX, build=BuildMethod.NUMPY, reuse=True)
"""The planner's convex solves: PIQP's regularization floored at 1e-8, which settles a trot's and
a pace's QPs in a few iterations (:class:`~footholds.feasibility.convex.options.ConvexOptions`;
the planner needs verdicts and references, not an NLP's starting point), and the QPs built by
NumPy: each of a receding horizon's structures comes back only a few times, too few to repay
its CasADi assembler (~0.4 s to make; a trot's first steps took up to 3 s with them); and the
answers reused within a step (``reuse``): its cycle, the chosen footholds' checks and the
reference solve the same sub-horizons again."""

SELECTOR_FORMULATIONS: dict[str, str | None] = {
    "nominal": None,
    "vfa": None,
    "vfa+convex": "convex",
    "vfa+nonlinear": "nonlinear",
}
"""How each foothold selector chooses a swing leg's landing (``PlannerSettings.selector``):
``nominal`` the reference generator's foothold, no checks; ``vfa`` the nearest cell the
geometric checks call safe; ``vfa+convex`` and ``vfa+nonlinear`` the nearest safe cell the
dynamic check (that formulation) finds feasible, pairs verified together. The value is the
dynamic check's formulation (None: none)."""

SELECTORS: tuple[str, ...] = tuple(SELECTOR_FORMULATIONS)

PLANNER_FRICTION = 0.6
"""The friction coefficient the planner assumes on ground without a friction layer."""

SHIN_CLEARANCE_M = 0.05
"""HyQ's shin clearance [m] in the closed loop's geometric check (the patch command's 3 cm is the
geometric default); it applies to legs without collision capsules (every URDF leg has them)."""


@dataclass(frozen=True)
class PlannerSettings:
    """How each step is planned. A field left None is the robot's (:meth:`for_robot`) or, for the
    angular mode, the gait's (:meth:`for_gait`).

    Attributes:
        formulation: "convex" or "nonlinear" for the reference trajectory.
        angular: Angular mode of the convex problems ("zero", "tracked", "bounded"); None: the
            gait's (:meth:`for_gait`): "tracked" for a gait that swings one leg at a time (the
            crawl: the nonlinear formulation refutes none of its verdicts), "bounded" at the
            robot's bound for one that swings pairs (trot, pace: "tracked" accepts trots and
            paces the nonlinear formulation refutes; docs/formulations.md, "Trots and paces").
        angular_bound_nm: The bound for "bounded" [N m]; None: the robot's for the gait
            (:func:`~footholds.robot.defaults.angular_bound_nm`, a 3° tilt within one swing:
            HyQ's trot 73 N m).
        velocity_w: Commanded base velocity [m/s] in the heading frame (world xy at gait time
            0, where the heading is 0); None: the robot's crawl speed
            (``robot_defaults(robot).velocity_m_s`` along x, HyQ 0.05 m/s).
        yaw_rate_rad_s: Commanded yaw rate [rad/s]: the heading turns from 0 at gait time 0
            and the velocity with it (:meth:`StepPlanner.base_path`).
        commands: Velocity steps and turns instead: (t [s], vx, vy [m/s] in the heading frame,
            yaw rate [rad/s]) rows by increasing time, the first at gait time 0
            (:class:`~footholds.planning.path.CommandSchedule`); ``velocity_w`` and
            ``yaw_rate_rad_s`` are then not used.
        reference_subhorizons: Sub-horizons solved for the reference (2: the CSH of the
            coming swing and the next one).
        patch_cells, patch_resolution_m: The foothold patch; None: the robot's
            (:func:`~footholds.robot.robot_defaults`, HyQ 15 cells of 2 cm).
        friction: Friction (pyramid) coefficient the planner assumes where the terrain reports
            none (every foot on a friction layer takes the layer's own there,
            :func:`~footholds.planning.ground_pyramid_friction`); None: the pyramid inscribed
            in the terrain's lowest Coulomb coefficient, if it has a friction layer
            (:meth:`for_terrain`), else :data:`PLANNER_FRICTION`.
        max_normal_force_n: f_max of the transition problems [N]; None: the robot's
            (:func:`~footholds.robot.robot_defaults`, HyQ 1500 N).
        lead_in_s: Four-foot lead-in before the gait starts [s] (:meth:`StepPlanner.lead_in`;
            the loop stands, then leads in); None: the gait's (:meth:`for_gait`): a period for
            a gait that swings pairs, 0 for one that swings one leg at a time (the crawl). A
            pace's CoM must already sway sideways when the first pair lifts off, which no CoM at
            rest reaches within the gait's own four-foot phase (HyQ's 0.6 s keeps the feet
            within 6 mm, where 0.5 s slides the unloaded ones 2.6 cm); a trot's must stand where
            the support diagonals cross (from rest, Go1's and A1's first trot steps found no
            feasible reference without it).
        selector: How the swing legs' footholds are chosen (:data:`SELECTORS`): ``"vfa+convex"``
            (default: geometric checks, then the convex dynamic check, as the paper), ``"vfa"``
            (geometric checks alone), ``"vfa+nonlinear"`` or ``"nominal"`` (the reference
            generator's footholds, unchecked). Every selector's reference is solved alike.
        edge_margin_m: The reference generator's clearance from terrain edges [m]; None: the
            robot's (HyQ 8 cm, :func:`~footholds.planning.plan_setup`). 0 proposes the raw
            Raibert foothold wherever it falls (stones smaller than twice the margin would push
            every nominal foothold off them) and leaves the choice to the checks.
        time_budget_s: The planning step's time [s] after which its nearest-first dynamic
            searches stop: each leg's search gets what is left of it once the cycle's plan, the
            stance base, its geometric checks and the legs before it have taken theirs. A search
            out of time starts no new ring of cells (a ring in progress finishes) and keeps the
            geometric checks' choice, unverified (``dynamics.out_of_time``). The swing pair's
            joint check and the reference's solve still run after it. None: no budget.
        geometric: The VFA settings; None: :meth:`GeometricSettings.for_robot` with the shin
            clearance :data:`SHIN_CLEARANCE_M` scaled by the robot's leg length (HyQ 5 cm, not
            3 cm: the shin-axis test has no shin radius, and a pitched base on the stairs brings
            the hind shins closer to the next riser's edge). Legs with collision capsules are
            checked by their capsules instead (``leg_clearance_margin_m``).
    """

    formulation: str = "convex"
    angular: str | None = None
    angular_bound_nm: float | None = None
    velocity_w: tuple[float, float] | None = None
    yaw_rate_rad_s: float = 0.0
    commands: tuple[tuple[float, float, float, float], ...] | None = None
    reference_subhorizons: int = 2
    patch_cells: int | None = None
    patch_resolution_m: float | None = None
    friction: float | None = None
    max_normal_force_n: float | None = None
    geometric: GeometricSettings | None = None
    lead_in_s: float | None = None
    selector: str = "vfa+convex"
    edge_margin_m: float | None = None
    time_budget_s: float | None = None

    def for_robot(self, robot: RobotModel) -> PlannerSettings:
        """These settings with every None field set to ``robot``'s value (see the attributes)."""
        defaults = robot_defaults(robot)
        fill = {
            "velocity_w": (defaults.velocity_m_s, 0.0),
            "patch_cells": defaults.patch_cells,
            "patch_resolution_m": defaults.patch_resolution_m,
            "max_normal_force_n": defaults.max_normal_force_n,
            "geometric": replace(
                GeometricSettings.for_robot(robot),
                shin_clearance_m=round_to(SHIN_CLEARANCE_M * defaults.length_scale),
            ),
        }
        return replace(self, **{name: value for name, value in fill.items() if getattr(self, name) is None})

    @property
    def top_speed_m_s(self) -> float:
        """The largest commanded speed [m/s]: of ``commands`` if given, else of ``velocity_w``
        (0 when it is still None)."""
        if self.commands is not None:
            return max(float(np.hypot(row[1], row[2])) for row in self.commands)
        return 0.0 if self.velocity_w is None else float(np.hypot(*self.velocity_w))

    def for_terrain(self, terrain: Terrain) -> PlannerSettings:
        """These settings with the friction of ``terrain`` where left None: the pyramid inscribed
        in the Coulomb cone of its friction layer's lowest value
        (:func:`~footholds.feasibility.model.dynamics.inscribed_pyramid_friction`, μ / √2), else
        :data:`PLANNER_FRICTION`. It is what the planner assumes where the terrain says nothing,
        and what sets a pace's stance width; each contact on the layer has the layer's own."""
        if self.friction is not None:
            return self
        lowest = terrain.lowest_friction
        return replace(self, friction=PLANNER_FRICTION if lowest is None else inscribed_pyramid_friction(lowest))

    def for_gait(self, robot: RobotModel, gait: Gait) -> PlannerSettings:
        """These settings with the angular mode (and bound) and the lead-in of ``gait`` for
        ``robot`` where left None (see the attributes)."""
        lead_in = self.lead_in_s
        if lead_in is None:
            lead_in = gait.period_s if gait.swings_pairs else 0.0
        angular = self.angular
        if angular is None:
            angular = "bounded" if gait.swings_pairs else "tracked"
        bound = self.angular_bound_nm
        if angular == "bounded" and bound is None:
            bound = angular_bound_nm(robot, gait)
        return replace(self, angular=angular, angular_bound_nm=bound, lead_in_s=lead_in)


@dataclass(frozen=True, eq=False)
class SwingStep:
    """One leg's next step in a plan: ``leg`` lands at ``touch_down_s`` [s] on ``foothold_w``
    [m] (contact point) instead of its nominal ``nominal_w``; ``geometric_w`` is where the
    geometric checks alone would have put it (the nearest safe cell; None: the step was not
    checked), so a dynamic check moved the foot where ``foothold_w`` differs from it."""

    leg: str
    nominal_w: np.ndarray
    foothold_w: np.ndarray
    touch_down_s: float
    geometric_w: np.ndarray | None = None

    @property
    def moved_by_check(self) -> bool:
        """The dynamic check put the foot elsewhere than the geometric checks alone would."""
        return self.geometric_w is not None and not np.array_equal(self.foothold_w, self.geometric_w)


@dataclass(frozen=True, eq=False)
class StepPlan:
    """What one planning step decided.

    Attributes:
        t0_s: Gait time [s] the plan starts at.
        swings: The legs that lift off next, together (one in a crawl, two in a trot or pace).
        leg, nominal_w, foothold_w, touch_down_s: The first of them (None if none swings).
        reference: The CoM/orientation reference.
        feasible: The reference horizon was feasible with the chosen formulation.
        fallback: The reference came from the fallback (module doc). verified: the chosen
            footholds passed the re-check, all moved at once.
        planning_time_s: wall time of the step [s].
        planned_base: The geometric checks posed the base on the nominal cycle's CoM trajectory;
            False: on the reference generator's straight path (that cycle was infeasible, or no
            leg swings next).
        rejected_combinations: Combinations of the swing legs' candidates that failed when
            solved together before one passed (:func:`~footholds.selection.joint.select_jointly`).
        patches: Each checked swing leg's evaluated patch (empty for the nominal selector and
            without a swing).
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
    planned_base: bool = False
    swings: tuple[SwingStep, ...] = ()
    rejected_combinations: int = 0
    patches: Mapping[str, FootholdPatch] = field(default_factory=dict)

    @property
    def footholds_w(self) -> dict[str, np.ndarray]:
        """The chosen landing of each swing leg [m]."""
        return {step.leg: step.foothold_w for step in self.swings}


class StepPlanner:
    """Plans each sub-horizon of ``gait`` over ``terrain`` for ``robot`` (see the module doc).

    ``path`` (a :class:`~footholds.planning.path.BasePath`) replaces the settings' commanded
    motion, e.g. to start at another heading and time (:class:`~footholds.closed_loop.advisor.FootholdAdvisor`).
    ``settings`` (default :class:`PlannerSettings`) are completed for the robot and the gait
    (:meth:`PlannerSettings.for_robot`, :meth:`PlannerSettings.for_gait`,
    :meth:`PlannerSettings.for_terrain`): :attr:`settings` has no None field left but
    ``commands`` (and the bound of a mode other than "bounded").
    """

    def __init__(
        self,
        robot: RobotModel,
        gait: Gait,
        terrain: Terrain,
        settings: PlannerSettings | None = None,
        path: BasePath | None = None,
    ) -> None:
        self.robot, self.gait, self.terrain = robot, gait, terrain
        self.settings = (settings or PlannerSettings()).for_robot(robot).for_gait(robot, gait).for_terrain(terrain)
        choice(self.settings.selector, "selector", SELECTORS)
        if path is not None and not isinstance(path, BasePath):
            raise ProblemError("path", f"must be a BasePath (footholds.planning.path), got {type(path).__name__}")
        # the commanded motion (``path``: from its own start time and heading; default: the settings'
        # from gait time 0, heading 0), re-anchored at each step's base position
        self._path = self.base_path(np.zeros(2)) if path is None else path

    def base_path(self, start_xy_w) -> BasePath | CommandSchedule:
        """The commanded base motion from ``start_xy_w`` [m] at gait time 0, heading 0: the
        settings' commands, or their velocity turning at their yaw rate (a straight line
        without one)."""
        s = self.settings
        if s.commands is not None:
            return CommandSchedule.of(s.commands, start_xy_w)
        return BasePath(np.asarray(start_xy_w, dtype=float), s.velocity_w, s.yaw_rate_rad_s)

    def lead_in(self, t0_s: float, base_xy_w, feet_w: dict[str, np.ndarray], start: BoundaryState) -> StepPlan:
        """The lead-in from ``start`` at gait time ``t0_s`` < 0 to the gait's start: one
        four-foot phase on ``feet_w`` (all four feet's contact points), ending at gait time 0 in
        the desired state the first cycle starts from, at rest but for a pace's sideways sway
        (the first cycle starts walking, climbing and turning, as a gait without a lead-in does
        from rest). A trot's CoM then stands where the support diagonals cross, and a pace's
        already sways sideways (:mod:`~footholds.planning.pendulum`), pushed off by the feet
        that lift off first. No leg swings, so no foothold is evaluated; ``base_xy_w`` is the
        base's position on the commanded path at gait time 0."""
        began = time.perf_counter()
        duration = round(-float(t0_s), 9)
        if not duration > 0.0:
            raise ValueError(f"a lead-in starts before gait time 0, got t0_s={t0_s}")
        setup = self._cycle(0.0, base_xy_w, feet_w)
        desired = setup.states[0]  # still (the first cycle starts walking, climbing, turning), swaying
        sway = desired.com_vel - [*setup.base_velocity_w, desired.com_vel[2]]
        final = replace(desired, com_vel=sway, orientation_rate=np.zeros(3))
        problem = setup.problem.replace(
            phases=(stance_phase(self.terrain, duration, {leg: feet_w[leg] for leg in LEGS}),),
            subhorizon_phases=(1,),
            initial=start,
            final=final,
            waypoints=(),
            name=f"{self.gait.name} lead-in",
        )
        reference, fallback = self._reference(problem, t0_s)
        return StepPlan(
            t0_s, None, None, None, None, reference, not fallback, fallback, False, time.perf_counter() - began
        )

    def _cycle(self, t0_s: float, base_xy_w, feet_w: dict[str, np.ndarray], start: BoundaryState | None = None):
        """One gait cycle from gait time ``t0_s`` planned with the settings' problem fields (its
        :class:`~footholds.planning.PlanSetup`): the base at ``base_xy_w`` on the commanded path,
        the feet on ``feet_w``, from the CoM state ``start`` (None: the desired one)."""
        s = self.settings
        return plan_setup(
            self.robot,
            self.gait,
            self.terrain,
            cycles=1,
            start_base_xy=base_xy_w,
            t_start_s=t0_s,
            initial_footholds=feet_w,
            initial_state=start,
            base_path=self._path,
            angular=s.angular,
            angular_bound_nm=s.angular_bound_nm,
            friction=s.friction,
            max_normal_force_n=s.max_normal_force_n,
            edge_margin_m=s.edge_margin_m,
        )

    def _reference(self, problem, t0_s: float) -> tuple[PlanReference | None, bool]:
        """(the reference of ``problem`` from gait time ``t0_s``, whether it came from the
        fallback): the chosen formulation, else the convex one with L̇ tracked (module doc);
        None where neither is feasible."""
        result, fallback = self._solve(problem), False
        if not result.feasible:
            result, fallback = solve_convex(problem.replace(angular="tracked"), PLANNER_CONVEX), True
        return (PlanReference.from_result(result, problem, t0_s) if result.feasible else None), fallback

    def plan(self, t0_s: float, base_xy_w, feet_w: dict[str, np.ndarray], start: BoundaryState) -> StepPlan:
        """One step from gait time ``t0_s``: the base at ``base_xy_w`` (on the commanded path,
        :meth:`base_path`, with its heading then), the feet on ``feet_w`` (contact points of the
        legs in stance), the CoM state ``start``."""
        began = time.perf_counter()
        s = self.settings
        setup = self._cycle(t0_s, base_xy_w, feet_w, start)
        legs = next_swing_legs(self.gait, t0_s)
        problem, swings, verified, rejected = setup.problem, (), False, 0
        formulation = SELECTOR_FORMULATIONS[s.selector]
        checked = legs and s.selector != "nominal"
        stance_base = self._planned_base(setup) if checked else None
        if checked:
            patches = {
                leg: evaluate_foothold_patch(
                    self.robot,
                    self.gait,
                    self.terrain,
                    leg,
                    setup=setup,
                    cells=s.patch_cells,
                    resolution_m=s.patch_resolution_m,
                    search="nearest_first",
                    formulation=formulation,
                    geometric=s.geometric,
                    stance_base=stance_base,
                    convex_options=PLANNER_CONVEX,
                    time_budget_s=None
                    if s.time_budget_s is None
                    else max(0.0, s.time_budget_s - (time.perf_counter() - began)),
                )
                for leg in legs
            }
            if formulation is None:  # geometry alone: each leg's nearest safe cell, nothing verified
                chosen = {leg: p.geometric_w for leg, p in patches.items()}
            else:
                joint = select_jointly(setup.problem, patches, formulation=formulation, convex_options=PLANNER_CONVEX)
                chosen, verified, rejected = joint.footholds_w, joint.verified, joint.rejected
            swings = tuple(
                SwingStep(leg, patch.nominal_w, chosen[leg], patch.touch_down_time_s, patch.geometric_w)
                for leg, patch in patches.items()
            )
        elif legs:  # the reference footholds, unchecked
            swings = tuple(SwingStep(leg, *_next_foothold(setup, leg, t0_s)) for leg in legs)
        for step in swings:
            problem = with_foothold(problem, step.leg, step.nominal_w, step.foothold_w)
        horizon = problem.subhorizon_slice(0, min(s.reference_subhorizons, problem.n_subhorizons))
        reference, fallback = self._reference(horizon, t0_s)
        first = swings[0] if swings else None
        return StepPlan(
            t0_s,
            None if first is None else first.leg,
            None if first is None else first.nominal_w,
            None if first is None else first.foothold_w,
            None if first is None else first.touch_down_s,
            reference,
            not fallback,
            fallback,
            verified,
            time.perf_counter() - began,
            stance_base is not None,
            swings,
            rejected,
            patches if checked else {},
        )

    def _planned_base(self, setup):
        """The base along the cycle solved with the nominal footholds (a
        :data:`~footholds.selection.pipeline.StanceBase`): the CoM trajectory less the CoM's
        offset in the base, with the designed orientation; held after the cycle's end. None
        (the reference generator's straight path) when that cycle is infeasible."""
        result = solve_convex(setup.problem, PLANNER_CONVEX)
        if not result.feasible:
            return None
        reference = PlanReference.from_result(result, setup.problem, setup.state_times_s[0])
        com_in_base = np.asarray(self.robot.com_in_base, dtype=float)

        def base(times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            at = [reference.at(t) for t in times_s]
            rpy = np.array([r.rpy for r in at])
            com_w = np.array([r.com_w for r in at])
            return com_w - rotation_zyx(rpy) @ com_in_base, rpy

        return base

    def _solve(self, horizon):
        if self.settings.formulation == "nonlinear":
            from ..feasibility.nonlinear.solve import (
                solve_nonlinear,
            )  # CasADi, a heavy import: loaded at the first nonlinear solve

            return solve_nonlinear(horizon)
        return solve_convex(horizon, PLANNER_CONVEX)


def _next_foothold(setup, leg: str, t0_s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(nominal, chosen = nominal, touch-down time) of ``leg``'s first touch-down after ``t0_s``."""
    event = next(e for e in setup.footholds_of(leg) if e.touch_down_time_s > t0_s + 1e-9)
    return event.foothold_w, event.foothold_w, event.touch_down_time_s


def next_swing_legs(gait: Gait, t0_s: float) -> tuple[str, ...]:
    """The legs whose lift-off comes first after ``t0_s`` (in one gait period), in LF, RF, LH,
    RH order; empty if none lifts off."""
    for switch in gait.switches(t0_s, gait.period_s):
        if switch.lift_off and switch.time_s > t0_s + 1e-9:
            return tuple(sorted(switch.lift_off, key=LEGS.index))
    return ()
