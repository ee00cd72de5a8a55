"""The solutions behind a patch's cost map: each feasible cell's CoM trajectory and contact forces.

The patch's dynamic check (:func:`~footholds.selection.dynamic.evaluate_patch`) keeps only each
cell's verdict and cost: its fast paths settle a cell without reading back a trajectory. To show
*why* a cell is feasible, :func:`cell_trajectories` solves each feasible cell's affected
sub-horizons again by the straightforward path of the patch's formulation (``solve_convex``, or
``solve_nonlinear`` warm-started along the patch), on the cell's terrain normal and friction,
and samples the solution: the CoM curve on a uniform time grid and the contact forces at the
problem's own sample times. A cell whose full solve does not come back feasible (the fast path
and the full solve disagree; the selection's re-check would reject it too) has no trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError
from ..feasibility.convex.options import ConvexOptions
from ..feasibility.convex.solve import solve_convex
from ..feasibility.result import TransitionResult
from ..legs import LEGS
from ..validation import read_only
from .dynamic import serpentine
from .pipeline import FootholdPatch

COM_SAMPLE_STEP_S = 0.02
"""Largest spacing [s] of the CoM samples of :func:`cell_trajectories`."""


@dataclass(frozen=True, eq=False)
class CellTrajectories:
    """The solved trajectory of each feasible cell of one patch (arrays read-only).

    Times are gait times [s], the patch's ``touch_down_time_s`` among them; positions and
    forces are world frame; legs run in :data:`~footholds.legs.LEGS` order.

    Attributes:
        leg: The leg whose foothold the patch evaluates.
        formulation: The formulation solved ("convex" or "nonlinear").
        indices: (N, 2) cell indices (row i along x, column j along y) of the cells that have a
            trajectory.
        cost: (N,) each cell's cost from its full solve (the patch's cost map, up to the solver's
            tolerance).
        com_t_s: (T,) the CoM sample times [s], uniform over the affected sub-horizons.
        com_w: (N, T, 3) the CoM [m] of each cell at ``com_t_s``.
        force_t_s: (S,) the force sample times [s] (a time on a phase boundary once per phase).
        forces_w: (N, S, 4, 3) the ground's force on each foot [N]; NaN for a leg in swing.
        contacts_w: (N, S, 4, 3) where each foot stands [m] at the force samples; NaN in swing.
        pose_rpy: (3,) the base's planned ZYX angles (roll, pitch, yaw) [rad] at touch-down:
            zero roll, the way-points' pitch, the commanded heading (as the geometric checks pose
            the base).
        pose_feet_w: (4, 3) the planned contact points [m] at touch-down, the evaluated leg on its
            nominal foothold.
    """

    leg: str
    formulation: str
    indices: np.ndarray
    cost: np.ndarray
    com_t_s: np.ndarray
    com_w: np.ndarray
    force_t_s: np.ndarray
    forces_w: np.ndarray
    contacts_w: np.ndarray
    pose_rpy: np.ndarray
    pose_feet_w: np.ndarray

    def __post_init__(self) -> None:
        n, t, s = len(self.indices), len(self.com_t_s), len(self.force_t_s)
        shapes = {
            "indices": (n, 2),
            "cost": (n,),
            "com_t_s": (t,),
            "com_w": (n, t, 3),
            "force_t_s": (s,),
            "forces_w": (n, s, len(LEGS), 3),
            "contacts_w": (n, s, len(LEGS), 3),
            "pose_rpy": (3,),
            "pose_feet_w": (len(LEGS), 3),
        }
        for name, shape in shapes.items():
            value = np.array(getattr(self, name), dtype=int if name == "indices" else float)
            if value.shape != shape:
                raise ProblemError(f"trajectories.{name}", f"must have shape {shape}, got {value.shape}")
            object.__setattr__(self, name, read_only(value))
        if self.leg not in LEGS:
            raise ProblemError("trajectories.leg", f"must be one of {list(LEGS)}, got {self.leg!r}")

    def find(self, index) -> int | None:
        """The row of cell ``index`` (i, j) in these arrays, None if the cell has no trajectory."""
        hits = np.flatnonzero(np.all(self.indices == np.asarray(index, dtype=int), axis=1))
        return int(hits[0]) if hits.size else None

    def com_at(self, row: int, t_s: float) -> np.ndarray:
        """The CoM [m] of trajectory ``row`` at gait time ``t_s`` [s] (linear between samples)."""
        return np.array([np.interp(t_s, self.com_t_s, self.com_w[row, :, axis]) for axis in range(3)])


def cell_trajectories(
    patch: FootholdPatch, *, convex_options: ConvexOptions | None = None, com_step_s: float = COM_SAMPLE_STEP_S
) -> CellTrajectories:
    """Each feasible cell of ``patch`` solved again in full and sampled (see the module docstring).

    ``convex_options`` (convex patches) as for :func:`~footholds.selection.pipeline.evaluate_foothold_patch`;
    ``com_step_s`` [s] the largest spacing of the CoM samples. Cells are solved in serpentine
    order, so each nonlinear solve warm-starts from a neighbour's.
    """
    setup, dynamics, leg = patch.setup, patch.dynamics, patch.leg
    if dynamics.formulation not in ("convex", "nonlinear"):
        raise ProblemError("formulation", f"the patch was not checked dynamically ({dynamics.formulation!r})")
    span = dynamics.subhorizons
    local = setup.problem.subhorizon_slice(span.start, span.stop)
    t0_s = float(setup.state_times_s[span.start])  # the slice's time 0, in gait time
    duration_s = float(local.phase_start_times_s[-1])
    com_t = np.linspace(0.0, duration_s, max(2, int(np.ceil(duration_s / com_step_s)) + 1))
    rows, previous, force_t = [], None, None
    for index in serpentine(dynamics.feasible.shape):
        if not dynamics.feasible[index]:
            continue
        moved = patch.cell_problem(index)
        result = _solve(moved, dynamics.formulation, convex_options, previous)
        if not result.feasible:
            continue
        previous = result if dynamics.formulation == "nonlinear" else None
        times = np.array([sample.t_s for sample in result.samples])
        if force_t is None:
            force_t = times
        elif times.shape != force_t.shape or not np.allclose(times, force_t):  # the phases are the cells' own
            raise ProblemError("trajectories", "the cells' force samples fall at different times")
        forces = np.full((len(times), len(LEGS), 3), np.nan)
        contacts = np.full_like(forces, np.nan)
        for k, sample in enumerate(result.samples):
            for m, name in enumerate(LEGS):
                if name in sample.forces:
                    forces[k, m] = sample.forces[name]
                    contacts[k, m] = moved.phases[sample.phase].contacts[name]
        rows.append((index, float(result.cost), result.com_position(com_t), forces, contacts))
    td = patch.touch_down_time_s
    pitch = np.interp(td, setup.state_times_s, [state.orientation[1] for state in setup.states])
    feet = [patch.nominal_w if name == leg else setup.foothold_at(name, td) for name in LEGS]
    n_force = 0 if force_t is None else len(force_t)
    return CellTrajectories(
        leg=leg,
        formulation=dynamics.formulation,
        indices=np.array([row[0] for row in rows], dtype=int).reshape(-1, 2),
        cost=np.array([row[1] for row in rows]),
        com_t_s=t0_s + com_t,
        com_w=np.array([row[2] for row in rows]).reshape(-1, len(com_t), 3),
        force_t_s=t0_s + (np.zeros(0) if force_t is None else force_t),
        forces_w=np.array([row[3] for row in rows]).reshape(-1, n_force, len(LEGS), 3),
        contacts_w=np.array([row[4] for row in rows]).reshape(-1, n_force, len(LEGS), 3),
        pose_rpy=np.array([0.0, float(pitch), float(setup.base_yaw_at(td))]),
        pose_feet_w=np.array(feet, dtype=float),
    )


def _solve(problem, formulation: str, convex_options, warm_start) -> TransitionResult:
    """The straightforward path of ``formulation`` (nonlinear: warm-started from ``warm_start``)."""
    if formulation == "convex":
        return solve_convex(problem, convex_options)
    from ..feasibility.nonlinear.solve import solve_nonlinear  # CasADi, a heavy import: loaded at the first solve

    return solve_nonlinear(problem, warm_start=warm_start)
