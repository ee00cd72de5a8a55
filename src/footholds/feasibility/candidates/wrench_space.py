"""A sub-horizon's convex QP in wrench space, for many candidate footholds of one leg.

The feet of a phase can exert a node's wrench W exactly when it lies in their wrench polytope
``H W <= h`` (:func:`~.wrench_cone.wrench_polytope`: friction pyramids and the normal-force
bound). The QP's dynamics rows give W = E z - b, affine in z = (x, L_dot) (the free CoM point
and the nodes' L_dot), so every foot's force can leave the QP but the candidate's:

  * at a node of a phase the candidate does not touch, ``H (E z - b) <= h`` with the polytope
    of all the phase's feet;
  * at a node where the leg stands on the candidate p, its force f stays:
    ``H (E z - b - [f; (p - o) x f]) <= h`` with the polytope of the other feet, and f in its
    own pyramid.

The polytopes are the same for every cell of a patch (the other feet do not move), so they are
computed once; per cell only the candidate's columns ``-H [I; [p - o]x]`` and pyramid rows
change. The cost is the QP's own (it is on x and L_dot alone). For the landing patch that is
123 variables and 650 rows against 423 variables and 726 rows with the forces.

:class:`WrenchSpaceSolver` answers a cell in up to two steps, both exact:

  1. **The relaxation's optimum.** Without the touched phases' rows the problem is the same for
     every cell; its optimum z* (unique: the cost is strictly convex in z) is solved once. A
     cell whose foot can carry z* (a small feasibility QP in the candidate's forces alone) has
     z* as its optimum: z* is feasible there and optimal for a relaxation of it.
  2. **The wrench-space QP** otherwise, by DAQP (dual active set, dense), from an empty working
     set each time, so that no answer depends on the cells solved before it (but for round-off:
     the candidate's forces have no cost, and DAQP's proximal steps for them start from the
     last point it found).

Math and solver calls only; :mod:`.candidates` decides where it applies and falls back to the
QP with its forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import daqp
import numpy as np

from ..model.dynamics import skew, wrench_generators
from ..problem import TransitionProblem
from ..status import SettledBy, Status
from .wrench_cone import wrench_polytope

INFINITY = 1e30
"""DAQP's infinity."""

MAX_ENTRIES = 200_000
"""Largest constraint matrix (rows x variables) handed to the dense solver: DAQP redoes its
factored form of the whole matrix for every cell it solves, so its cost grows with the entries.
On the stairs a four-foot stance's polytope has 200-400 facets (83 for three feet):
those sub-horizons keep their forces."""


@dataclass(frozen=True, eq=False)
class WrenchSpaceQP:
    """min 1/2 v'Pv + q'v + r  s.t.  lower <= (v; A v) <= upper, with v = (z, candidate forces).

    Attributes:
        p, q, a, upper, lower, r: The QP (dense; bounds on v first, then on the rows of A).
            ``a`` holds the nominal foothold's entries.
        n_z: Variables before the candidate's forces (x, then L_dot in the QP's order).
        arm_blocks: Per touched phase (H of the other feet, flat positions in ``a`` of its
            nodes' candidate columns, node by node).
        pyramid_positions: Flat positions in ``a`` of the candidate's pyramid rows (node by node,
            as :func:`~.convex.contact_rows` in each node's force columns).
        touched_rows: The rows that involve the candidate's forces.
    """

    p: np.ndarray
    q: np.ndarray
    a: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    r: float
    n_z: int
    arm_blocks: tuple[tuple[np.ndarray, np.ndarray], ...]
    pyramid_positions: np.ndarray
    touched_rows: np.ndarray

    def write(self, a: np.ndarray, arm_w: np.ndarray, pyramid_rows: np.ndarray) -> None:
        """Write the candidate at ``arm_w`` = p - o [m] with its pyramid rows (flattened, node
        by node) into ``a`` (a copy of :attr:`a`)."""
        flat = a.reshape(-1)
        moment = skew(arm_w)
        for facets, positions in self.arm_blocks:
            block = -(facets[:, :3] + facets[:, 3:] @ moment)  # -H [I; [p - o]x]
            flat[positions] = np.tile(block.ravel(), len(positions) // block.size)
        flat[self.pyramid_positions] = pyramid_rows


def wrench_space_qp(
    problem: TransitionProblem,
    build,
    leg: str,
    touched: list[int],
    arm_w: np.ndarray,
    pyramid_rows: np.ndarray,
    f_max_scaled: float | None,
) -> WrenchSpaceQP | None:
    """``build``'s QP (:func:`~..convex.build.build_convex`) in wrench space for candidates of ``leg``
    in its ``touched`` phases, with the nominal foothold's entries (at ``arm_w`` = p - o [m],
    its ``pyramid_rows`` flattened node by node) written in.

    None where it does not apply or pay: a polytope that is not full-dimensional (two feet or
    fewer besides the candidate), a cost that is not diagonal in z (continuous constraints with
    L_dot: DAQP's work per cell would grow with the square of the variables), or a matrix larger
    than :data:`MAX_ENTRIES`. (The L_dot bound of the "bounded" mode is a box on z: sampled
    constraints put the nodes at the samples.)
    """
    qp, blocks = build.qp, build.blocks
    z_cols = np.concatenate(
        [np.arange(3)] + [np.arange(b.l_dot.start, b.l_dot.stop) for b in blocks if b.l_dot is not None]
    )
    p_z = qp.P[z_cols][:, z_cols].toarray()
    if np.any(p_z != np.diag(np.diag(p_z))):
        return None
    if sum(b.contact_rows.stop - b.contact_rows.start for b in blocks) != qp.G.shape[0]:
        return None  # rows on L_dot (bounded, continuous: excluded above already)
    n_z = len(z_cols)
    n = n_z + 3 * sum(blocks[j].n_nodes for j in touched)
    per_node = 4 + (f_max_scaled is not None)  # the candidate's pyramid (and bound) rows
    feet = [[g for g in phase.legs if not (j in touched and g == leg)] for j, phase in enumerate(problem.phases)]
    if min(len(f) for f in feet) < 3:
        return None  # two feet or fewer: their wrench set is not full-dimensional
    polytopes, n_rows = {}, 0
    for j in sorted(range(len(blocks)), key=lambda j: len(feet[j])):  # the cheap ones first
        phase = problem.phases[j]
        generators = wrench_generators(phase, problem.friction, build.origin_w).T.reshape(len(phase.legs), 4, 6)
        try:
            polytopes[j] = wrench_polytope(
                np.vstack([generators[phase.legs.index(g)] for g in feet[j]]), len(feet[j]), f_max_scaled
            )
        except ValueError:
            return None  # feet on a line, or fewer
        n_rows += blocks[j].n_nodes * (len(polytopes[j][0]) + per_node * (j in touched))
        if n_rows * n > MAX_ENTRIES:
            return None

    a_eq = qp.A_eq.tocsr()
    a, rhs = np.zeros((n_rows, n)), np.zeros(n_rows)
    arm_blocks, pyramid_positions, force_cols = [], [], {}
    row, col = 0, n_z
    for j, block in enumerate(blocks):  # each node's polytope rows
        facets, bound = polytopes[j]
        e = a_eq[block.dynamics_rows][:, z_cols].toarray().reshape(block.n_nodes, 6, n_z)  # W = e z - b
        b = qp.b_eq[block.dynamics_rows].reshape(block.n_nodes, 6)
        height = block.n_nodes * len(facets)
        a[row : row + height, :n_z] = np.einsum("fd,kdc->kfc", facets, e).reshape(height, n_z)
        rhs[row : row + height] = (bound + b @ facets.T).ravel()
        if j in touched:
            force_cols[j] = col + 3 * np.arange(block.n_nodes)[:, None] + np.arange(3)
            arm_blocks.append((facets, _block_positions(row, len(facets), force_cols[j], n)))
            col += 3 * block.n_nodes
        row += height
    for j in touched:  # the candidate's pyramid rows
        pyramid_positions.append(_block_positions(row, per_node, force_cols[j], n))
        rhs[row : row + per_node * blocks[j].n_nodes] = np.tile(
            np.r_[np.zeros(4), [f_max_scaled] * (per_node - 4)], blocks[j].n_nodes
        )
        row += per_node * blocks[j].n_nodes

    p, q = np.zeros((n, n)), np.zeros(n)
    p[:n_z, :n_z], q[:n_z] = p_z, qp.q[z_cols]
    lower, upper = np.full(n, -INFINITY), np.full(n, INFINITY)
    lower[:n_z], upper[:n_z] = np.maximum(qp.lb[z_cols], -INFINITY), np.minimum(qp.ub[z_cols], INFINITY)
    positions = np.concatenate([pos for _, pos in arm_blocks] + pyramid_positions)
    out = WrenchSpaceQP(
        p,
        q,
        np.ascontiguousarray(a),
        np.r_[upper, rhs],
        np.r_[lower, np.full(len(rhs), -INFINITY)],
        qp.r,
        n_z,
        tuple(arm_blocks),
        np.concatenate(pyramid_positions),
        np.unique(positions // n),
    )
    out.write(out.a, arm_w, pyramid_rows)
    return out


def _block_positions(first_row: int, height: int, cols: np.ndarray, n_cols: int) -> np.ndarray:
    """Flat positions in a row-major (., n_cols) matrix of node k's (height x 3) block at rows
    first_row + k height + (0..height) and columns cols[k], nodes k of ``cols`` (n_nodes, 3)."""
    rows = first_row + height * np.arange(len(cols))[:, None, None] + np.arange(height)[None, :, None]
    return (rows * n_cols + cols[:, None, :]).reshape(-1)


class WrenchSpaceSolver:
    """The two exact steps of the module docstring for one :class:`WrenchSpaceQP`."""

    def __init__(self, qp: WrenchSpaceQP) -> None:
        """Set up with the nominal foothold's entries (those in ``qp.a``)."""
        self.qp = qp
        self.a = qp.a.copy()  # rewritten per cell
        n, n_z = len(qp.q), qp.n_z
        self.model = daqp.Model()
        self._cold = np.zeros(len(qp.upper), dtype=np.int32)
        self.set_up = self.model.setup(qp.p, qp.q, self.a, qp.upper, qp.lower, self._cold.copy())[0] == 1
        # The relaxation: the rows without the candidate's forces, on z alone.
        others = np.setdiff1d(np.arange(self.a.shape[0]), qp.touched_rows)
        bounds = [np.r_[b[:n_z], b[n + others]] for b in (qp.upper, qp.lower)]
        z, value, flag, _ = daqp.solve(
            np.ascontiguousarray(qp.p[:n_z, :n_z]), qp.q[:n_z], np.ascontiguousarray(self.a[others, :n_z]), *bounds
        )
        self.relaxed = {1: Status.OPTIMAL, -1: Status.INFEASIBLE}.get(flag, Status.UNSETTLED)
        self.relaxed_cost = float(value + qp.r)
        self.check = None
        if self.relaxed == Status.OPTIMAL:  # can a cell's foot carry z*: rows on its forces alone
            self._check_rhs = qp.upper[n + qp.touched_rows] - self.a[qp.touched_rows, :n_z] @ z
            self._check_cold = np.zeros(len(qp.touched_rows), dtype=np.int32)
            self.check = daqp.Model()
            ready = self.check.setup(
                np.eye(n - n_z),
                np.zeros(n - n_z),
                self._check_matrix(),
                self._check_rhs,
                np.full(len(qp.touched_rows), -INFINITY),
                self._check_cold.copy(),
            )[0]
            if ready != 1:  # DAQP keeps no model after a failed set-up (the nominal's check is
                self.check = None  # infeasible): the cells go to the wrench-space QP instead

    def _check_matrix(self) -> np.ndarray:
        return np.ascontiguousarray(self.a[self.qp.touched_rows, self.qp.n_z :])

    def solve(self, arm_w: np.ndarray, pyramid_rows: np.ndarray) -> tuple[Status, float, int, SettledBy]:
        """(status, cost, iterations, step) with the candidate at ``arm_w`` = p - o [m] and its
        pyramid rows; status ``UNSETTLED`` when DAQP did not settle it: the caller then solves
        the QP with its forces. Iterations are DAQP's, over both steps; ``step`` says which
        answered: "relaxation" or "wrench_space"."""
        if self.relaxed == Status.INFEASIBLE:
            return Status.INFEASIBLE, float("nan"), 0, SettledBy.RELAXATION  # infeasible without the candidate already
        self.qp.write(self.a, arm_w, pyramid_rows)
        iterations = 0
        if self.check is not None:
            self.check.update(A=self._check_matrix(), sense=self._check_cold.copy())
            _, _, flag, info = self.check.solve()
            iterations += int(info["iterations"])
            if flag == 1:
                return Status.OPTIMAL, self.relaxed_cost, iterations, SettledBy.RELAXATION
        if not self.set_up:
            return Status.UNSETTLED, float("nan"), iterations, SettledBy.WRENCH_SPACE
        self.model.update(A=self.a, sense=self._cold.copy())
        _, value, flag, info = self.model.solve()
        iterations += int(info["iterations"])
        if flag == 1:
            return Status.OPTIMAL, float(value + self.qp.r), iterations, SettledBy.WRENCH_SPACE
        return (Status.INFEASIBLE if flag == -1 else Status.UNSETTLED), float("nan"), iterations, SettledBy.WRENCH_SPACE
