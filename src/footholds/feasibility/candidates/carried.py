"""Whether a candidate foothold's feet carry given wrenches at every node: many candidates at once.

A sub-horizon the foothold affects has *touched* nodes, where the leg stands on it. Without
their dynamics rows the QP is the same for every candidate: its relaxation. Its optimum z_R is
the optimum of every candidate whose feet can exert, at each touched node k, the wrench W_k
that z_R asks there: z_R is then feasible for the candidate and optimal for a relaxation of its
problem. That settles the candidate exactly, without a QP
(:meth:`.candidates.CandidateEvaluator.screen` uses it for every sub-horizon of a patch before
anything else; :mod:`.partial` the same way for the phases its smaller relaxation drops).

:func:`carried` shows it with explicit forces. It starts from forces f*_k at node k of a solved
QP (an *anchor*: the nominal optimum, or a candidate's), an interior-point solution, and so
central in the feet's cones. Moving the leg's foothold by d changes only the leg's moment arm,
which leaves the residual r = [0; d x f*_leg,k] in A f = W_k (plus the change of W_k, when the
wrenches to carry are not the anchor's own). The minimum-norm correction
df = -A^T (A A^T)^-1 r over all feet cancels it. If f*_k + df lies in every foot's friction
pyramid and force bound (the leg's with its cell's normal), the forces exist and the candidate
is carried. Every candidate and node of a phase is one batch of 6 x 6 solves. At a node where
the corrected forces miss a row, DAQP projects f*_k onto the node's constraints (exact: it
finds forces when there are any); only when that fails too is nothing concluded, and the QP
decides.
"""

from __future__ import annotations

from dataclasses import dataclass

import daqp
import numpy as np

from ..model.dynamics import cross, skew
from .wrench_space import INFINITY

TOLERANCE = 1e-9
"""Slack on the rows G f <= h of the corrected forces, in the QP's scaled units (forces in
m |g|: ~1e-6 N for HyQ), below the solvers' own feasibility tolerance (1e-8)."""


@dataclass(frozen=True, eq=False)
class TouchedPhase:
    """One phase's touched nodes at an anchor's optimum, in the QP's scaled units.

    Attributes:
        contact_matrix: A = [I ... I; [p_i - o]x ...] of the phase's feet with the leg on the
            anchor's foothold, (6, 3 n_legs), moments about the sub-horizon's origin o.
        leg_index: The leg's place among the phase's feet.
        forces: (n_nodes, n_legs, 3): the anchor optimum's forces at the touched nodes.
        rows: (n_legs, per_leg, 3): each foot's pyramid (and force-bound) rows G_i f_i <= h.
        rhs: (per_leg,): their right-hand side h (zeros, then f_max when bounded).
    """

    contact_matrix: np.ndarray
    leg_index: int
    forces: np.ndarray
    rows: np.ndarray
    rhs: np.ndarray


def carried(
    phase: TouchedPhase,
    offsets: np.ndarray,
    leg_rows: np.ndarray,
    wrenches: np.ndarray | None = None,
    tolerance: float = TOLERANCE,
) -> np.ndarray:
    """Which candidates carry wrenches at the phase's nodes: (M,) bool (:func:`carrying_forces`
    without the forces)."""
    return carrying_forces(phase, offsets, leg_rows, wrenches, tolerance)[0]


def carrying_forces(
    phase: TouchedPhase,
    offsets: np.ndarray,
    leg_rows: np.ndarray,
    wrenches: np.ndarray | None = None,
    tolerance: float = TOLERANCE,
) -> tuple[np.ndarray, np.ndarray]:
    """Which candidates carry wrenches at the phase's nodes, (M,) bool, and the forces that do,
    (M, n_nodes, n_legs, 3) in the QP's scaled units (meaningful where True).

    ``offsets`` (M, 3): each candidate foothold minus the anchor's [m]; ``leg_rows``
    (M, per_leg, 3): the leg's rows on each candidate's terrain normal; ``wrenches``
    (M, n_nodes, 6): what each must carry (scaled units; None: the anchor optimum's own,
    A f* at each node). The correction starts from the anchor's forces f* either way. True is a
    proof (the corrected forces satisfy every row); False only means the forces were not found
    this way.
    """
    offsets = np.asarray(offsets, dtype=float)
    m, i = offsets.shape[0], phase.leg_index
    n_nodes, n_legs, _ = phase.forces.shape
    a = np.repeat(phase.contact_matrix[None], m, axis=0)
    a[:, 3:, 3 * i : 3 * i + 3] += skew(offsets)  # [p - o]x = [p_anchor - o]x + [d]x
    own = phase.forces.reshape(n_nodes, 3 * n_legs) @ phase.contact_matrix.T  # A f* at each node
    target = np.broadcast_to(own, (m, n_nodes, 6)) if wrenches is None else np.asarray(wrenches, dtype=float)
    residual = np.swapaxes(own[None] - target, 1, 2).copy()  # A_candidate f* - W: the arm's change, and the wrench's
    residual[:, 3:, :] += np.swapaxes(cross(offsets[:, None, :], phase.forces[None, :, i, :]), 1, 2)
    try:
        multipliers = np.linalg.solve(a @ np.swapaxes(a, 1, 2), residual)  # (A A^T)^-1 r
    except np.linalg.LinAlgError:  # feet on a line: no proof this way
        return np.zeros(m, dtype=bool), np.full((m, n_nodes, n_legs, 3), np.nan)
    correction = -np.swapaxes(a, 1, 2) @ multipliers  # (M, 3 n_legs, n_nodes)
    forces = phase.forces.reshape(n_nodes, 3 * n_legs)[None] + np.swapaxes(correction, 1, 2)
    forces = forces.reshape(m, n_nodes, n_legs, 3)
    # Each foot's rows at every node; only the leg's differ between candidates.
    n_rows = phase.rows.shape[1]
    every_foot = np.zeros((n_legs, 3, n_legs, n_rows))  # block diagonal: foot l's rows on its forces
    every_foot[np.arange(n_legs), :, np.arange(n_legs), :] = np.swapaxes(phase.rows, 1, 2)
    values = (forces.reshape(m * n_nodes, 3 * n_legs) @ every_foot.reshape(3 * n_legs, n_legs * n_rows)).reshape(
        m, n_nodes, n_legs, n_rows
    )
    values[:, :, i, :] = forces[:, :, i, :] @ np.swapaxes(leg_rows, 1, 2)
    node_ok = np.all(values <= phase.rhs + tolerance, axis=(2, 3))  # (M, n_nodes)
    ok = node_ok.all(axis=1)
    if ok.all():
        return ok, forces
    projection = Projection(phase)
    for c in np.flatnonzero(~ok):  # exact where the correction missed: the nodes' projection QPs
        for k in np.flatnonzero(~node_ok[c]):
            found = projection.forces(a[c], leg_rows[c], target[c, k], phase.forces[k].ravel())
            if found is None:
                break
            forces[c, k] = found.reshape(n_legs, 3)
        else:
            ok[c] = True
    return ok, forces


def carried_in_all(phases, offsets: np.ndarray, leg_rows: np.ndarray, wrenches=None) -> np.ndarray:
    """:func:`carried` in every one of ``phases``, (M,) bool; ``wrenches``: None, or one
    (M, n_nodes, 6) array per phase. A candidate that fails one phase is not tried in the next."""
    return carrying_in_all(phases, offsets, leg_rows, wrenches)[0]


def carrying_in_all(phases, offsets: np.ndarray, leg_rows: np.ndarray, wrenches=None) -> tuple[np.ndarray, list]:
    """:func:`carried_in_all`, and per phase the forces that carry (as :func:`carrying_forces`;
    NaN for a candidate not tried there)."""
    ok = np.ones(len(offsets), dtype=bool)
    found = []
    for index, phase in enumerate(phases):
        forces = np.full((len(offsets), *phase.forces.shape), np.nan)
        left = np.flatnonzero(ok)
        if left.size:
            part = None if wrenches is None else wrenches[index][left]
            ok[left], forces[left] = carrying_forces(phase, offsets[left], leg_rows[left], part)
        found.append(forces)
    return ok, found


class Projection:
    """The projection QPs of one phase: whether forces f with A f = W and every foot's
    G_i f_i <= h exist, by DAQP's projection of the anchor's forces onto them (min |f - f*|^2:
    optimal exactly when there are such forces)."""

    def __init__(self, phase: TouchedPhase) -> None:
        n_legs, per_leg, _ = phase.rows.shape
        self.leg_rows = slice(per_leg * phase.leg_index, per_leg * (phase.leg_index + 1))
        self.leg_cols = slice(3 * phase.leg_index, 3 * phase.leg_index + 3)
        self.matrix = np.zeros((6 + n_legs * per_leg, 3 * n_legs))  # (A; G), A and the leg's rows per call
        for leg in range(n_legs):
            self.matrix[6 + per_leg * leg : 6 + per_leg * (leg + 1), 3 * leg : 3 * leg + 3] = phase.rows[leg]
        self.upper = np.r_[np.zeros(6), np.tile(phase.rhs, n_legs)]
        self.lower = np.r_[np.zeros(6), np.full(n_legs * per_leg, -INFINITY)]
        self.sense = np.r_[np.full(6, EQUALITY), np.zeros(n_legs * per_leg)].astype(np.int32)
        self.hessian = np.eye(3 * n_legs)

    def forces(self, a: np.ndarray, leg_rows: np.ndarray, wrench: np.ndarray, start: np.ndarray) -> np.ndarray | None:
        """Forces with which the feet of contact matrix ``a`` and the leg's ``leg_rows`` exert
        ``wrench``: DAQP's projection of ``start`` onto them, (3 n_legs,); None where it finds
        none (the projection is optimal exactly when there are such forces)."""
        self.matrix[:6] = a
        self.matrix[6 + self.leg_rows.start : 6 + self.leg_rows.stop, self.leg_cols] = leg_rows
        self.upper[:6] = self.lower[:6] = wrench
        x, _, flag, _ = daqp.solve(self.hessian, -start, self.matrix, self.upper, self.lower, self.sense.copy())
        return np.array(x) if flag == 1 else None


EQUALITY = 5
"""DAQP's sense of an equality row (active and immutable)."""
