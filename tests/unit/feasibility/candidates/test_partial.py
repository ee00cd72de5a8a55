"""The partial relaxation (feasibility/partial.py): a QP without some phases, and what a point
asks of the phases it drops."""

import numpy as np
import scipy.sparse as sp
from conftest import two_step_horizon

from footholds.feasibility.convex.build import build_convex
from footholds.feasibility.candidates.partial import _select, dropped_wrenches, partial_relaxation
from footholds.feasibility.qp.backends import solve_qp


def test_a_submatrix_keeps_the_stored_entries_explicit_zeros_included_and_maps_them():
    matrix = sp.csc_matrix((np.array([1.0, 0.0, 3.0, 4.0, 5.0]), np.array([0, 2, 1, 0, 2]), np.array([0, 2, 3, 5])), shape=(3, 3))
    rows, cols = np.array([True, False, True]), np.array([True, False, True])
    sub, index = _select(matrix, rows, cols)
    assert sub.nnz == 4  # the explicit zero at (2, 0) stays: the pattern is structural
    np.testing.assert_array_equal(sub.toarray(), matrix.toarray()[np.ix_(rows, cols)])
    np.testing.assert_array_equal(index, [0, 1, -1, 2, 3])
    np.testing.assert_array_equal(sub.data[index[index >= 0]], matrix.data[index >= 0])


def test_the_dropped_phases_wrenches_are_what_the_full_optimums_forces_exert():
    problem = two_step_horizon().subproblems()[1]
    build = build_convex(problem)
    full = solve_qp(build.qp)
    partial = partial_relaxation(build.qp, build.blocks, [0, 2])
    kept = solve_qp(partial.qp)
    assert kept.found and partial.qp.objective(kept.z) <= build.qp.objective(full.z) + 1e-7
    eq_positions = np.arange(build.qp.A_eq.nnz)
    (eq_kept, where), _ = partial.kept(eq_positions, np.arange(build.qp.G.nnz))
    np.testing.assert_array_equal(partial.qp.A_eq.data[where], build.qp.A_eq.data[eq_kept])
    for block in partial.dropped:
        z = full.z.copy()
        z[block.forces] = 0.0
        wrenches = dropped_wrenches(build.qp, block, z[None])[0]  # E_k z - b_k
        forces = full.z[block.forces].reshape(block.n_nodes, -1)
        rows = build.qp.A_eq[block.dynamics_rows][:, block.forces].toarray().reshape(block.n_nodes, 6, -1)
        exerted = -np.einsum("kij,kj->ki", _node_blocks(rows, block), forces)  # the rows hold -A f
        np.testing.assert_allclose(wrenches, exerted, atol=1e-8)


def _node_blocks(rows, block):
    """Each node's (6, 3 n_legs) block of the dynamics rows on its own forces."""
    width = 3 * len(block.legs)
    return np.array([rows[k, :, width * k : width * (k + 1)] for k in range(block.n_nodes)])
