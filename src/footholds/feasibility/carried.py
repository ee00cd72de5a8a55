"""Whether a candidate foothold's feet carry a given wrench at every node: many candidates at once.

A sub-horizon the foothold affects has *touched* nodes, where the leg stands on it. Without
their dynamics rows the QP is the same for every candidate: its relaxation. When the nominal
foothold's optimum z_nom is the relaxation's (the same cost), it is the optimum of every
candidate whose feet can exert, at each touched node k, the wrench W_k that z_nom asks there:
z_nom is then feasible for the candidate and optimal for a relaxation of its problem. That
settles the candidate exactly, without a QP (:meth:`.candidates.CandidateEvaluator.screen`
uses it for every sub-horizon of a patch before anything else).

:func:`carried` shows it with explicit forces. It starts from the forces of z_nom at node k,
f*_k, an interior-point solution, and so central in the feet's cones. Moving the leg's foothold
by d changes only the leg's moment arm, which leaves the residual r = [0; d x f*_leg,k] in
A f = W_k. The minimum-norm correction df = -A^T (A A^T)^-1 r over all feet cancels it. If
f*_k + df lies in every foot's friction pyramid and force bound (the leg's with its cell's
normal), the forces exist and the candidate is carried. Every candidate and node of a phase is
one batch of 6 x 6 solves. At a node where the corrected forces miss a row, DAQP projects f*_k
onto the node's constraints (exact: it finds forces when there are any); only when that fails
too is nothing concluded, and the QP decides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import cross, skew
from .wrench_space import INFINITY

TOLERANCE = 1e-9
"""Slack on the rows G f <= h of the corrected forces, in the QP's scaled units (forces in
m |g|: ~1e-6 N for HyQ), below the solvers' own feasibility tolerance (1e-8)."""


@dataclass(frozen=True, eq=False)
class TouchedPhase:
    """One phase's touched nodes at the nominal optimum, in the QP's scaled units.

    Attributes:
        contact_matrix: A = [I ... I; [p_i - o]x ...] of the phase's feet at the nominal
            foothold, (6, 3 n_legs), moments about the sub-horizon's origin o.
        leg_index: The leg's place among the phase's feet.
        forces: (n_nodes, n_legs, 3): the nominal optimum's forces at the touched nodes.
        rows: (n_legs, per_leg, 3): each foot's pyramid (and force-bound) rows G_i f_i <= h.
        rhs: (per_leg,): their right-hand side h (zeros, then f_max when bounded).
    """

    contact_matrix: np.ndarray
    leg_index: int
    forces: np.ndarray
    rows: np.ndarray
    rhs: np.ndarray


def carried(phase: TouchedPhase, offsets: np.ndarray, leg_rows: np.ndarray, tolerance: float = TOLERANCE) -> np.ndarray:
    """Which candidates carry the phase's nominal wrenches: (M,) bool.

    ``offsets`` (M, 3): each candidate foothold minus the nominal one [m]; ``leg_rows``
    (M, per_leg, 3): the leg's rows on each candidate's terrain normal. True is a proof (the
    corrected forces satisfy every row); False only means the forces were not found this way.
    """
    offsets = np.asarray(offsets, dtype=float)
    m, i = offsets.shape[0], phase.leg_index
    n_nodes, n_legs, _ = phase.forces.shape
    a = np.repeat(phase.contact_matrix[None], m, axis=0)
    a[:, 3:, 3 * i : 3 * i + 3] += skew(offsets)  # [p - o]x = [p_nom - o]x + [d]x
    residual = np.zeros((m, 6, n_nodes))
    residual[:, 3:, :] = np.swapaxes(cross(offsets[:, None, :], phase.forces[None, :, i, :]), 1, 2)
    try:
        multipliers = np.linalg.solve(a @ np.swapaxes(a, 1, 2), residual)  # (A A^T)^-1 r
    except np.linalg.LinAlgError:  # feet on a line: no proof this way
        return np.zeros(m, dtype=bool)
    correction = -np.swapaxes(a, 1, 2) @ multipliers  # (M, 3 n_legs, n_nodes)
    forces = phase.forces.reshape(n_nodes, 3 * n_legs)[None] + np.swapaxes(correction, 1, 2)
    forces = forces.reshape(m, n_nodes, n_legs, 3)
    rows = np.repeat(phase.rows[None], m, axis=0)
    rows[:, i] = leg_rows
    values = np.einsum("mlrj,mklj->mklr", rows, forces)
    node_ok = np.all(values <= phase.rhs + tolerance, axis=(2, 3))  # (M, n_nodes)
    ok = node_ok.all(axis=1)
    wrenches = phase.forces.reshape(n_nodes, 3 * n_legs) @ phase.contact_matrix.T  # W_k, the same for every candidate
    for c in np.flatnonzero(~ok):  # exact where the correction missed: the nodes' projection QPs
        ok[c] = all(_projectable(a[c], rows[c], phase.rhs, wrenches[k], phase.forces[k].ravel())
                    for k in np.flatnonzero(~node_ok[c]))
    return ok


def _projectable(a: np.ndarray, rows: np.ndarray, rhs: np.ndarray, wrench: np.ndarray, start: np.ndarray) -> bool:
    """Whether forces f with A f = W and every foot's G_i f_i <= h exist: DAQP's projection of
    the nominal forces onto them (min |f - f*|^2) is optimal."""
    import daqp

    n_legs, per_leg, _ = rows.shape
    g = np.zeros((n_legs * per_leg, 3 * n_legs))
    for leg in range(n_legs):
        g[per_leg * leg : per_leg * (leg + 1), 3 * leg : 3 * leg + 3] = rows[leg]
    upper = np.r_[wrench, np.tile(rhs, n_legs)]
    lower = np.r_[wrench, np.full(n_legs * per_leg, -INFINITY)]
    sense = np.r_[np.full(6, EQUALITY), np.zeros(n_legs * per_leg)].astype(np.int32)
    _, _, flag, _ = daqp.solve(np.eye(3 * n_legs), -start, np.vstack([a, g]), upper, lower, sense)
    return flag == 1


EQUALITY = 5
"""DAQP's sense of an equality row (active and immutable)."""
