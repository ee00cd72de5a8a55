"""The partial relaxation (:mod:`footholds.feasibility.candidates.partial`): a QP without some
phases, and what a point asks of the phases it drops."""

from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from footholds.feasibility import build_convex
from footholds.feasibility.candidates.partial import dropped_wrenches, partial_relaxation, select_submatrix
from footholds.feasibility.qp.backends import solve_qp
from footholds.selection import with_foothold
from helpers import moved_horizon, two_step_horizon


def test_a_submatrix_keeps_the_stored_entries_explicit_zeros_included_and_maps_them():
    matrix = sp.csc_matrix(
        (np.array([1.0, 0.0, 3.0, 4.0, 5.0]), np.array([0, 2, 1, 0, 2]), np.array([0, 2, 3, 5])), shape=(3, 3)
    )
    rows, cols = np.array([True, False, True]), np.array([True, False, True])
    sub, index = select_submatrix(matrix, rows, cols)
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


def test_the_partial_relaxation_is_a_relaxation_that_keeps_the_three_foot_phase():
    horizon, nominal = moved_horizon([0.0, 0.45, 0.0])
    for dy in (0.0, -0.2, -0.45):
        problem = with_foothold(horizon, "RF", nominal, nominal + [0.0, dy, 0.0]).subproblems()[1]
        build = build_convex(problem)
        assert [len(block.legs) for block in build.blocks] == [4, 3, 4]
        partial = partial_relaxation(build.qp, build.blocks, [0, 2])
        assert partial.qp.n_variables == build.qp.n_variables - 3 * 4 * (
            build.blocks[0].n_nodes + build.blocks[2].n_nodes
        )
        full, relaxed = solve_qp(build.qp), solve_qp(partial.qp)
        assert relaxed.found
        if full.found:  # a relaxation's optimum is no higher
            assert partial.qp.objective(relaxed.z) <= build.qp.objective(full.z) + 1e-7 * build.qp.objective(full.z)
    assert partial_relaxation(build.qp, build.blocks, []) is None
    forces = np.arange(build.blocks[0].forces.start, build.blocks[0].forces.stop)
    costly = replace(build.qp, q=build.qp.q + np.isin(np.arange(build.qp.n_variables), forces))
    assert partial_relaxation(costly, build.blocks, [0]) is None  # forces with a cost cannot leave
