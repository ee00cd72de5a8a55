"""The partial relaxation: a sub-horizon's QP without the phases on more feet, and the
certificate that makes its optimum a candidate's.

A crawl sub-horizon stands the leg on the candidate foothold in a three-foot phase and in the
four-foot phases around it. What the candidate's position limits is nearly always the
three-foot phase: on the stairs patch, the four-foot phases bind in 3 of the 190 sub-horizon
QPs that the screen (:mod:`.carried`) leaves. Without the four-foot phases' forces, dynamics
rows and contact rows, the QP is a relaxation of the candidate's (fewer constraints, the same
cost: the forces carry none) with well under half the variables (docs/design/partial-relaxation.md).

Its optimum z_P = (x, L_dot) is the candidate's optimum when the dropped phases' feet, with the
leg on the candidate, can exert the wrenches W_k = E_k z_P - b_k that z_P asks of them at their
nodes (the dropped dynamics rows E_k z - A f = b_k): z_P, with those forces, is then feasible for
the candidate's QP and optimal for a relaxation of it. :func:`.carried.carried` decides that
for many candidates at once, from the nominal optimum's forces. Where it does not prove it,
the QP with every phase decides.

Math only; :mod:`.candidates` decides where it applies and solves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..qp.program import QuadraticProgram


@dataclass(frozen=True, eq=False)
class PartialRelaxation:
    """A QP without some of its phases.

    Attributes:
        qp: The kept rows and columns of the full QP.
        columns: The full QP's variables it keeps, in order.
        eq_index, g_index: For each entry of the full QP's ``A_eq.data`` / ``G.data``, its
            position in the partial QP's (-1 where dropped).
        dropped: The blocks (:class:`~.convex.PhaseBlock`) of the dropped phases.
    """

    qp: QuadraticProgram
    columns: np.ndarray
    eq_index: np.ndarray
    g_index: np.ndarray
    dropped: tuple

    def kept(self, eq_positions: np.ndarray, g_positions: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
        """Of entries at ``eq_positions`` in the full QP's A_eq data and ``g_positions`` in its G
        data: for each, (which the partial QP keeps, where those sit in its data)."""
        out = []
        for index, positions in ((self.eq_index, eq_positions), (self.g_index, g_positions)):
            mapped = index[positions]
            out.append((mapped >= 0, mapped[mapped >= 0]))
        return tuple(out)


def partial_relaxation(qp: QuadraticProgram, blocks, dropped: list[int]) -> PartialRelaxation | None:
    """``qp`` without the forces, dynamics rows and contact rows of ``blocks[j]`` for j in
    ``dropped``; None where that would not be a relaxation with the same cost (the cost or a
    finite bound on those forces, other rows on them) or drops nothing."""
    if not dropped:
        return None
    n = qp.n_variables
    drop_cols, drop_eq, drop_g = np.zeros(n, bool), np.zeros(qp.A_eq.shape[0], bool), np.zeros(qp.G.shape[0], bool)
    for j in dropped:
        drop_cols[blocks[j].forces] = True
        drop_eq[blocks[j].dynamics_rows] = True
        drop_g[blocks[j].contact_rows] = True
    if (
        np.any(drop_cols[_entry_columns(qp.P)])
        or np.any(qp.q[drop_cols])
        or np.any(np.isfinite(qp.lb[drop_cols]) | np.isfinite(qp.ub[drop_cols]))
    ):
        return None
    for matrix, drop_rows in ((qp.A_eq, drop_eq), (qp.G, drop_g)):
        if np.any(drop_cols[_entry_columns(matrix)] & ~drop_rows[matrix.indices]):
            return None  # the dropped forces appear in rows that stay
    keep_cols = ~drop_cols
    a_eq, eq_index = select_submatrix(qp.A_eq, ~drop_eq, keep_cols)
    g, g_index = select_submatrix(qp.G, ~drop_g, keep_cols)
    p, _ = select_submatrix(qp.P, keep_cols, keep_cols)
    columns = np.flatnonzero(keep_cols)
    partial = QuadraticProgram(
        p, qp.q[columns], a_eq, qp.b_eq[~drop_eq], g, qp.h[~drop_g], qp.lb[columns], qp.ub[columns], qp.r
    )
    return PartialRelaxation(partial, columns, eq_index, g_index, tuple(blocks[j] for j in dropped))


def _entry_columns(matrix: sp.csc_matrix) -> np.ndarray:
    return np.repeat(np.arange(matrix.shape[1]), np.diff(matrix.indptr))


def select_submatrix(
    matrix: sp.csc_matrix, keep_rows: np.ndarray, keep_cols: np.ndarray
) -> tuple[sp.csc_matrix, np.ndarray]:
    """The submatrix of the kept rows and columns (boolean masks) with the full matrix's stored
    entries in their order (explicit zeros too: the pattern is structural), and for each entry
    of ``matrix.data`` its position in the submatrix's (-1 where not kept)."""
    columns = _entry_columns(matrix)
    kept = keep_rows[matrix.indices] & keep_cols[columns]
    counts = np.bincount(columns[kept], minlength=matrix.shape[1])[keep_cols]
    new_rows = np.cumsum(keep_rows) - 1
    sub = sp.csc_matrix(
        (matrix.data[kept], new_rows[matrix.indices[kept]], np.r_[0, np.cumsum(counts)]),
        shape=(int(keep_rows.sum()), int(keep_cols.sum())),
    )
    index = np.full(matrix.nnz, -1)
    index[kept] = np.arange(int(kept.sum()))
    return sub, index


def dropped_wrenches(qp: QuadraticProgram, block, z: np.ndarray) -> np.ndarray:
    """The wrenches W_k = E_k z - b_k (scaled units) that the points ``z`` (M, n) of the full
    QP's variables ask at ``block``'s nodes, (M, n_nodes, 6); the block's forces in ``z`` must
    be zero (E_k is the dynamics rows' part on every other variable)."""
    rows = block.dynamics_rows
    wrenches = (qp.A_eq[rows] @ z.T).T - qp.b_eq[rows]
    return wrenches.reshape(len(z), block.n_nodes, 6)
