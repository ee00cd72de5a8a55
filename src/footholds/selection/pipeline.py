"""One foothold evaluation, end to end (paper Fig. 4's FRG -> VFA -> dynamic optimizer):

the horizon is planned with nominal footholds, a patch of cells is laid around the leg's next
nominal foothold, every cell is checked geometrically (VFA) and, where safe, dynamically over
the sub-horizons that foothold affects, and one cell is selected.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from ..errors import ProblemError
from ..feasibility.convex.options import ConvexOptions
from ..feasibility.problem import TransitionProblem
from ..feasibility.verify import VerificationReport
from ..gait import Gait
from ..legs import LEGS
from ..planning import PlanSetup, ground_pyramid_friction, plan_setup
from ..robot import RobotModel, robot_defaults
from ..terrain import Terrain
from ..validation import array, choice
from .dynamic import (
    SEARCH_MODES,
    SELECTION_RULES,
    DynamicMaps,
    confirm_selection,
    evaluate_patch,
    search_nearest_first,
)
from .geometric import GeometricMaps, GeometricSettings, PatchGrid, evaluate_geometry
from .infeasibility import CellInfeasibility, explain_infeasible

CRITERION_REASONS = {"known": "unknown"}
"""The reason a cell failing a geometric criterion is given, where it is not the criterion's name."""
INFEASIBLE_REASON = "infeasible"
"""The reason of a safe cell the dynamic check found infeasible."""


def cell_reasons(failed_criteria, refused: bool) -> list[str]:
    """Why a cell is not a foothold: the geometric criteria it fails, by their reasons
    (:data:`CRITERION_REASONS`), then :data:`INFEASIBLE_REASON` if the dynamic check refused it."""
    return [CRITERION_REASONS.get(name, name) for name in failed_criteria] + ([INFEASIBLE_REASON] if refused else [])


StanceBase = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
"""The planned base along a stance: gait times [s], shape (K,), to base-origin positions, world
frame [m], (K, 3), and ZYX angles (roll, pitch, yaw) [rad], (K, 3)."""


@dataclass(frozen=True, eq=False)
class FootholdPatch:
    """Everything one patch evaluation found (see :func:`evaluate_foothold_patch`)."""

    leg: str
    touch_down_time_s: float
    nominal_w: np.ndarray
    cells_w: np.ndarray
    geometry: GeometricMaps
    dynamics: DynamicMaps
    selected: tuple[int, ...] | None
    rule: str
    setup: PlanSetup
    verification: VerificationReport | None = None
    search: str = "full"
    normals_w: np.ndarray | None = None  # the terrain normal at each cell: its friction pyramid's axis
    frictions: np.ndarray | None = None  # the pyramid coefficient at each cell (NaN: the problem's)
    infeasibility: Mapping[tuple[int, ...], CellInfeasibility] | None = None  # see explained()

    @property
    def selected_w(self) -> np.ndarray | None:
        return None if self.selected is None else self.cells_w[self.selected]

    @property
    def geometric_w(self) -> np.ndarray:
        """Where the geometric checks alone put the foot [m]: the safe cell nearest the nominal
        foothold (whatever the dynamic check found there), the nominal foothold without one."""
        index = _nearest_safe(self.cells_w, self.geometry.safe, self.nominal_w)
        return self.nominal_w if index is None else self.cells_w[index]

    @property
    def reasons(self) -> list:
        """Why each cell is not a foothold, nested lists over the cell grid: the geometric
        criteria it fails (:data:`~footholds.selection.geometric.CRITERIA`; a cell over unknown
        ground "unknown"), then "infeasible" if the dynamic check refused it, followed in an
        :meth:`explained` patch by what its certificate names
        (:attr:`.infeasibility.CellInfeasibility.reasons`); empty for a cell that is safe and
        feasible or was not checked dynamically."""
        masks, refused, explained = self.geometry.masks, self.refused, self.infeasibility or {}

        def cell(index) -> list[str]:
            reasons = cell_reasons([name for name, mask in masks.items() if not mask[index]], bool(refused[index]))
            return reasons + (explained[index].reasons if index in explained else [])

        rows, columns = self.geometry.grid.shape
        return [[cell((i, j)) for j in range(columns)] for i in range(rows)]

    @property
    def refused(self) -> np.ndarray:
        """Cells the dynamic check found infeasible (evaluated and not feasible)."""
        return self.dynamics.evaluated & ~self.dynamics.feasible

    def explained(self) -> FootholdPatch:
        """This patch with every refused cell's :class:`.infeasibility.CellInfeasibility` (in
        :attr:`infeasibility`, and so in :attr:`reasons` and patch.json): its problem solved
        again in full, and the failing sub-horizon's certificate read (~20 ms a cell)."""
        span = self.dynamics.subhorizons
        starts = self.setup.state_times_s[span.start : span.stop]
        found = {}
        for index in (tuple(int(i) for i in cell) for cell in np.argwhere(self.refused)):
            answer = explain_infeasible(
                self.cell_problem(index), self.dynamics.formulation, first_subhorizon=span.start, start_times_s=starts
            )
            if answer is not None:
                found[index] = answer
        return replace(self, infeasibility=found)

    def cell_problem(self, index: tuple[int, ...]) -> TransitionProblem:
        """The problem the dynamic check solves for cell ``index``: the affected sub-horizons
        (``dynamics.subhorizons``) with the leg on the cell, on its terrain normal and friction."""
        normal = None if self.normals_w is None else self.normals_w[index]
        cell_w, friction = self.cells_w[index], self.friction_at(index)
        return self._affected_problem.with_foothold(self.leg, self.nominal_w, cell_w, normal, friction)

    @cached_property
    def _affected_problem(self) -> TransitionProblem:
        """The horizon's affected sub-horizons with the nominal foothold (sliced once per patch)."""
        span = self.dynamics.subhorizons
        return self.setup.problem.subhorizon_slice(span.start, span.stop)

    def friction_at(self, index: tuple[int, ...]) -> float | None:
        """The pyramid coefficient of cell ``index``: the friction layer's, None where the
        terrain has none (the problem's applies)."""
        value = np.nan if self.frictions is None else float(self.frictions[index])
        return value if np.isfinite(value) else None

    def to_dict(self) -> dict:
        """The patch.json contract: cells, masks, cost (null where not feasible/evaluated)."""

        def grid(values):
            return np.asarray(values).tolist()

        cost = [[None if not np.isfinite(c) else float(c) for c in row] for row in self.dynamics.cost]
        return {
            "leg": self.leg,
            "touch_down_time_s": self.touch_down_time_s,
            "cells": grid(self.cells_w),
            "normals": None if self.normals_w is None else grid(self.normals_w),
            "frictions": _frictions_json(self.frictions),
            "masks": {name: grid(mask) for name, mask in self.geometry.masks.items()},
            "safe": grid(self.geometry.safe),
            "reasons": self.reasons,
            "evaluated": grid(self.dynamics.evaluated),
            "feasible": grid(self.dynamics.feasible),
            "cost": cost,
            "nominal": self.nominal_w.tolist(),
            "selected": None
            if self.selected is None
            else {
                "index": list(self.selected),
                "position": self.selected_w.tolist(),
                "verified": bool(self.verification is not None and self.verification.ok),
            },
            "rule": self.rule,
            "search": self.search,
            "formulation": self.dynamics.formulation,
            "subhorizons": [self.dynamics.subhorizons.start, self.dynamics.subhorizons.stop],
            "dynamic_time_s": self.dynamics.solve_time_s,
            **(
                {}
                if self.infeasibility is None
                else {
                    "infeasibility": [
                        {"index": list(index), **answer.to_dict()}
                        for index, answer in sorted(self.infeasibility.items())
                    ]
                }
            ),
        }


def evaluate_foothold_patch(
    robot: RobotModel,
    gait: Gait,
    terrain: Terrain,
    leg: str,
    *,
    formulation: str | None = "convex",
    cells: int | None = None,
    resolution_m: float | None = None,
    velocity_w=None,
    start_base_xy=(0.0, 0.0),
    cycles: int = 2,
    evaluate_all: bool = False,
    rule: str = "closest",
    search: str = "full",
    geometric: GeometricSettings | None = None,
    progress: Callable[[int, int], None] | None = None,
    workers: int = 1,
    setup: PlanSetup | None = None,
    stance_base: StanceBase | None = None,
    convex_options: ConvexOptions | None = None,
    time_budget_s: float | None = None,
    **problem_fields,
) -> FootholdPatch:
    """Plan ``cycles`` gait periods, then evaluate the patch around ``leg``'s first touch-down.

    ``cycles`` should leave room after the touch-down: the foothold matters for every
    sub-horizon in which the leg stands on it, up to its next lift-off. ``workers`` processes
    share the dynamic checks (see :func:`~footholds.selection.dynamic.evaluate_patch`). A given
    ``setup`` (from :func:`~footholds.planning.plan_setup`, e.g. with the robot's real footholds)
    is evaluated instead of planning one; ``velocity_w``, ``start_base_xy``, ``cycles`` and
    ``problem_fields`` are then not used.

    The geometric checks pose the base along the leg's stance. By default it moves on the
    commanded path (straight, or an arc with a yaw rate: ``setup.base_path``) with its heading,
    its height following the ground under the feet and its pitch the
    way-points' (the reference generator's model). ``stance_base`` gives the planned base instead.
    It maps gait times [s], shape (K,), to base-origin positions, world frame [m], (K, 3), and
    ZYX angles (roll, pitch, yaw) [rad], (K, 3). A closed loop passes its solved CoM trajectory,
    which sways over the support polygons.

    ``convex_options`` (:class:`~footholds.feasibility.convex.options.ConvexOptions`) solve the
    chosen cell in full (the straightforward path; default
    :data:`~footholds.selection.dynamic.SELECTION_CONVEX`: PIQP's regularization floored at 1e-8,
    as for the candidates' QPs).
    ``time_budget_s`` bounds the nearest-first search
    (:func:`~footholds.selection.dynamic.search_nearest_first`; ``dynamics.out_of_time``).

    ``formulation=None`` runs the geometric checks alone: the selection is the safe cell nearest
    the nominal foothold (``rule`` and ``search`` aside), no cell is checked dynamically
    (``dynamics.evaluated`` is all False, its formulation ``"none"``) and nothing is verified;
    it is what geometry alone would choose.

    Defaults come from the robot (:func:`footholds.robot.robot_defaults`; HyQ's are the paper's):
    ``cells`` and ``resolution_m`` its patch (HyQ 15 × 2 cm), ``velocity_w`` its crawl speed along
    +x (HyQ 0.05 m/s), ``geometric`` :meth:`GeometricSettings.for_robot`, and the problems'
    ``max_normal_force_n`` its f_max (HyQ 1500 N).
    """
    choice(leg, "leg", LEGS)
    choice(rule, "rule", SELECTION_RULES)
    choice(search, "search", SEARCH_MODES)
    if search == "nearest_first" and (rule != "closest" or evaluate_all):
        raise ProblemError("search", 'nearest_first serves the rule "closest" on the safe cells only')
    if setup is None:
        setup = plan_setup(
            robot, gait, terrain, velocity_w=velocity_w, cycles=cycles, start_base_xy=start_base_xy, **problem_fields
        )
    elif not isinstance(setup, PlanSetup):
        raise ProblemError(
            "setup", f"must be a PlanSetup from footholds.planning.plan_setup, got {type(setup).__name__}"
        )
    velocity_w = setup.base_velocity_w
    t0 = setup.state_times_s[0]
    steps = [e for e in setup.footholds_of(leg) if e.touch_down_time_s > t0 + 1e-9]
    if not steps:
        raise ProblemError("leg", f"{leg} does not touch down in the planned horizon")
    step = steps[0]
    nominal = np.asarray(step.foothold_w, dtype=float)
    derived = robot_defaults(robot)
    grid = PatchGrid(
        nominal,
        cells=derived.patch_cells if cells is None else cells,
        resolution_m=derived.patch_resolution_m if resolution_m is None else resolution_m,
    )
    cells_w = grid.cells_w(terrain)
    normals_w = terrain.normal(cells_w[..., 0], cells_w[..., 1])  # each cell's friction pyramid stands on it
    frictions = ground_pyramid_friction(terrain, cells_w[..., 0], cells_w[..., 1])  # and has the layer's coefficient
    previous = [e for e in setup.footholds_of(leg) if e.touch_down_time_s < step.touch_down_time_s][-1]
    stance_s = gait.duty_factor * gait.period_s
    base_xy = setup.base_xy_at(step.touch_down_time_s)
    settings = geometric or GeometricSettings.for_robot(robot)
    times = step.touch_down_time_s + np.linspace(0.0, stance_s, settings.stance_samples)
    if stance_base is None:
        # The base height along the stance follows the ground under the feet, as the planner's
        # CoM, and its pitch the planned way-point orientations (the stairs pitch the base).
        heights = [np.mean([setup.foothold_at(k, t)[2] for k in LEGS]) + robot.standing_base_height_m for t in times]
        pitches = np.interp(times, setup.state_times_s, [state.orientation[1] for state in setup.states])
        pose = {
            "base_positions_w": np.column_stack([setup.base_xy_at(times), heights]),
            "base_pitch": pitches,
            "base_yaw": setup.base_yaw_at(times),
        }
    else:
        positions_w, angles = stance_base(times)
        angles = array(angles, "stance_base angles", (len(times), 3))
        pose = {
            "base_positions_w": positions_w,
            "base_roll": angles[:, 0],
            "base_pitch": angles[:, 1],
            "base_yaw": angles[:, 2],
        }
    geometry = evaluate_geometry(
        robot,
        terrain,
        leg,
        grid,
        lift_off_w=previous.foothold_w,
        base_xy_at_touchdown=base_xy,
        velocity_w=velocity_w,
        stance_duration_s=stance_s,
        settings=settings,
        **pose,
    )
    if formulation is None:
        selected, dynamics, report = _nearest_safe(cells_w, geometry.safe, nominal), _unchecked(geometry.safe), None
    elif search == "nearest_first":
        selected, dynamics, report = search_nearest_first(
            setup.problem,
            leg,
            nominal,
            cells_w,
            geometry.safe,
            formulation=formulation,
            normals_w=normals_w,
            convex_options=convex_options,
            frictions=frictions,
            time_budget_s=time_budget_s,
        )
    else:
        mask = None if evaluate_all else geometry.safe
        dynamics = evaluate_patch(
            setup.problem,
            leg,
            nominal,
            cells_w,
            formulation=formulation,
            mask=mask,
            progress=progress,
            workers=workers,
            normals_w=normals_w,
            frictions=frictions,
        )
        selected, dynamics, report = confirm_selection(
            setup.problem, leg, nominal, cells_w, geometry.safe, dynamics, rule, normals_w, convex_options, frictions
        )
    return FootholdPatch(
        leg,
        step.touch_down_time_s,
        nominal,
        cells_w,
        geometry,
        dynamics,
        selected,
        rule,
        setup,
        report,
        search,
        normals_w,
        frictions,
    )


def _frictions_json(frictions: np.ndarray | None):
    """The cells' pyramid coefficients for patch.json: null without a friction layer, null
    cells where the layer says nothing."""
    if frictions is None or not np.isfinite(frictions).any():
        return None
    return [[float(v) if np.isfinite(v) else None for v in row] for row in np.asarray(frictions)]


def _unchecked(safe: np.ndarray) -> DynamicMaps:
    """The dynamic maps of a patch no cell of which was checked dynamically."""
    shape = np.shape(safe)
    return DynamicMaps(np.zeros(shape, bool), np.zeros(shape, bool), np.full(shape, np.nan), range(0), "none", 0.0)


def _nearest_safe(cells_w: np.ndarray, safe: np.ndarray, nominal_w: np.ndarray) -> tuple[int, ...] | None:
    """The index of the safe cell nearest ``nominal_w`` horizontally (the first in index order
    among equally near ones), None without a safe cell."""
    safe = np.asarray(safe, dtype=bool)
    if not safe.any():
        return None
    distance = np.where(safe, np.linalg.norm(cells_w[..., :2] - nominal_w[:2], axis=-1), np.inf)
    return tuple(int(i) for i in np.unravel_index(int(np.argmin(distance)), safe.shape))
