"""The rows of a convex QP: SRBD dynamics at every node, each contact's friction pyramid and
force bound, the L_dot bound, and the cost blocks (paper Sec. IV-A, eq. 1).

Forces and L_dot are in the QP's scaled units (divided by s = m |g|); moments are about the
sub-horizon's initial CoM.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..model.dynamics import contact_matrix, friction_pyramid_rows
from ..problem import TransitionProblem
from ..qp.sparse import Placement, Rows, entries_of


@dataclass(frozen=True)
class PhaseBlock:
    """Where one phase's variables live in the QP vector z.

    Attributes:
        legs: Feet in contact, in the order of the force variables.
        n_nodes: Constraint nodes (samples, or wrench control points).
        forces: Slice of z holding the scaled forces, reshaped (n_nodes, n_legs, 3).
        l_dot: Slice holding scaled L_dot, reshaped (n_nodes, 3); None in "zero" mode.
        sample_map: (n_samples, n_nodes): values at the samples = sample_map @ node values.
        dynamics_rows: Rows of A_eq holding this phase's dynamics, 6 per node.
        contact_rows: Rows of G holding its contacts' friction (and force bound) rows, node
            by node, contact by contact.
    """

    legs: tuple[str, ...]
    n_nodes: int
    forces: slice
    l_dot: slice | None
    sample_map: np.ndarray
    dynamics_rows: slice
    contact_rows: slice

    def forces_at_samples(self, z: np.ndarray, scale_n: float) -> np.ndarray:
        """Contact forces [N] at the samples, (n_samples, n_legs, 3)."""
        forces = z[self.forces].reshape(self.n_nodes, -1)
        return scale_n * (self.sample_map @ forces).reshape(-1, len(self.legs), 3)

    def l_dot_at_samples(self, z: np.ndarray, scale_n: float) -> np.ndarray:
        """L_dot [N m] at the samples, (n_samples, 3); zeros in "zero" mode."""
        if self.l_dot is None:
            return np.zeros((self.sample_map.shape[0], 3))
        return scale_n * (self.sample_map @ z[self.l_dot].reshape(self.n_nodes, 3))


def dynamics_rows(points, w0, wx, forces: slice, l_dot: slice | None, scale: float):
    """Rows of  wx x / s + [0; l] - A f = -w0 / s  at every node (scaled by s = m |g|)."""
    n_nodes = w0.shape[0]
    placements = [
        Placement(wx.reshape(6 * n_nodes, 3) / scale, 1, 0, 0),
        Placement(-contact_matrix(points), n_nodes, 0, forces.start, _contact_matrix_entries(len(points))),
    ]
    if l_dot is not None:
        placements.append(Placement(_L_DOT_SELECT, n_nodes, 0, l_dot.start, _L_DOT_ENTRIES))
    return placements, -w0.reshape(-1) / scale


_L_DOT_SELECT = np.vstack([np.zeros((3, 3)), np.eye(3)])


_L_DOT_ENTRIES = entries_of(_L_DOT_SELECT != 0.0)


@lru_cache(maxsize=8)
def _contact_matrix_entries(n_legs: int) -> tuple[np.ndarray, np.ndarray]:
    """Structural nonzeros of A = [I ... I; [p]x ... [p]x]: the identities and off-diagonals."""
    return entries_of(contact_matrix(np.ones((n_legs, 3))) != 0.0)


def phase_contact_rows(problem: TransitionProblem, phase, n_nodes: int, forces: slice, scale: float):
    """Friction pyramid and f.n <= f_max of every contact at every node (G f <= h).

    f.n >= 0 needs no row of its own: the two rows |f.t1| <= mu f.n add up to it.
    """
    normals = tuple(tuple(phase.normals[leg].tolist()) for leg in phase.legs)
    frictions = problem.contact_frictions(phase)
    node, rhs, entries = _contact_node_block(normals, frictions, scaled_force_bound(problem, scale))
    return [Placement(node, n_nodes, 0, forces.start, entries)], np.concatenate([rhs] * n_nodes)


def scaled_force_bound(problem: TransitionProblem, scale: float) -> float | None:
    """The normal-force bound in the QP's scaled units (None: unbounded)."""
    return None if problem.max_normal_force_n is None else problem.max_normal_force_n / scale


def contact_rows(normal_w, friction: float, f_max_scaled: float | None) -> np.ndarray:
    """One contact's rows of G: its friction pyramid, then f.n <= f_max when bounded."""
    rows = friction_pyramid_rows(normal_w, friction)
    return rows if f_max_scaled is None else np.vstack([rows, np.asarray(normal_w, float)[None, :]])


@lru_cache(maxsize=256)
def _contact_node_block(normals: tuple, frictions: tuple, f_max_scaled: float | None):
    """The rows of one node, block-diagonal over the contacts: (G, h, structural entries)."""
    per_leg = 4 if f_max_scaled is None else 5
    n_legs = len(normals)
    node = np.zeros((per_leg * n_legs, 3 * n_legs))
    rhs = np.zeros(per_leg * n_legs)
    for i, (normal, friction) in enumerate(zip(normals, frictions)):
        if f_max_scaled is not None:
            rhs[per_leg * i + 4] = f_max_scaled
        node[per_leg * i : per_leg * (i + 1), 3 * i : 3 * i + 3] = contact_rows(normal, friction, f_max_scaled)
    for array in (node, rhs):
        array.setflags(write=False)
    return node, rhs, _block_diagonal_entries(n_legs, per_leg, 3)


@lru_cache(maxsize=32)
def _block_diagonal_entries(n_blocks: int, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    return entries_of(np.kron(np.eye(n_blocks, dtype=bool), np.ones((rows, cols), dtype=bool)))


def bound_rows(l_dot: slice, sample_map, ref_scaled, bound: float):
    """|sample_map @ l - ref| <= bound per axis at the samples (scaled units)."""
    m = np.kron(sample_map, np.eye(3))
    centre = ref_scaled.reshape(-1)
    return [Placement(np.vstack([m, -m]), 1, 0, l_dot.start)], np.concatenate([bound + centre, bound - centre])


class Cost:
    """Accumulates 1/2 z'Pz + q'z + r = sum ||L_dot - ref||^2 + ||c''||^2 over the samples."""

    def __init__(self, x_quad: float, x_lin: np.ndarray, constant: float) -> None:
        """Start from sum ||c''||^2 = x_quad |x|^2 + 2 x_lin.x + constant."""
        self.x_quad, self.x_lin, self.constant = x_quad, x_lin, constant
        self.blocks = []

    def add_tracking(self, l_dot: slice, hessian: np.ndarray, linear: np.ndarray, constant: float, entries) -> None:
        """||L_dot - L_dot_ref||^2 at the samples, in the scaled variables l of ``l_dot``."""
        self.blocks.append((l_dot, hessian, linear, entries))
        self.constant += constant

    def rows(self, n: int) -> tuple[Rows, np.ndarray]:
        """P as placements (n x n) and q."""
        q = np.zeros(n)
        q[:3] = 2.0 * self.x_lin
        placements = [Placement(np.array([[2.0 * self.x_quad]]), 3, 0, 0)]
        for cols, hessian, linear, entries in self.blocks:
            placements.append(Placement(hessian, 1, cols.start, cols.start, entries))
            q[cols] = linear
        hessian = Rows()
        hessian.add(placements, np.zeros(0))
        return hessian, q
