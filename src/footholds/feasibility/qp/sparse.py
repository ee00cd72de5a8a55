"""Sparse assembly for QPs whose sparsity pattern depends only on their structure.

A QP's matrices are described as :class:`Placement` s — a block repeated along a diagonal at
some offset, with a *structural* pattern (never ``np.nonzero`` of the values), so problems of
the same structure (which feet, how many nodes, which modes) have the same entries in the same
order. :class:`Rows` accumulates them; the CSC :class:`Pattern` (the ordering from the
placements' order to CSC order) is computed once per structure, after which assembling a new
problem of that structure only computes the values.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp


@lru_cache(maxsize=128)
def _dense_entries(rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    entries = np.indices((rows, cols)).reshape(2, -1)
    entries.setflags(write=False)
    return entries[0], entries[1]


def entries_of(pattern: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The (row, column) index arrays of a boolean structural pattern, read-only."""
    i, j = np.nonzero(pattern)
    for array in (i, j):
        array.setflags(write=False)
    return i, j


@dataclass(frozen=True, eq=False)
class Placement:
    """kron(I_count, block) with its top-left corner at (row0, col0), restricted to ``entries``.

    Attributes:
        block: The block's values.
        count: How many times it repeats down the diagonal.
        row0, col0: Where the first copy sits.
        entries: Structural (row, column) indices within the block (None: every entry), so
            that a contact at y = 0 has the same pattern as one at y = 0.1.
    """

    block: np.ndarray
    count: int
    row0: int
    col0: int
    entries: tuple[np.ndarray, np.ndarray] | None = None

    def values(self) -> np.ndarray:
        v = self.block.reshape(-1) if self.entries is None else self.block[self.entries]
        return v if self.count == 1 else np.concatenate([v] * self.count)  # (np.tile: twice as slow)

    def indices(self) -> tuple[np.ndarray, np.ndarray]:
        i, j = self.entries if self.entries is not None else _dense_entries(*self.block.shape)
        k = np.arange(self.count)[:, None]
        rows = (self.row0 + k * self.block.shape[0] + i).ravel()
        cols = (self.col0 + k * self.block.shape[1] + j).ravel()
        return rows, cols


class Rows:
    """Accumulates constraint rows as placements (row offsets relative to the rows so far)."""

    def __init__(self) -> None:
        self.placements: list[tuple[int, Placement]] = []
        self.rhs: list[np.ndarray] = []
        self.height = 0

    def add(self, placements, rhs) -> None:
        self.placements.extend((self.height, p) for p in placements)
        self.rhs.append(np.asarray(rhs, dtype=float))
        self.height += len(self.rhs[-1])

    def values(self) -> np.ndarray:
        """The entries' values, in placement order (the order :meth:`pattern` maps from)."""
        return np.concatenate([p.values() for _, p in self.placements]) if self.placements else np.zeros(0)

    def right_hand_side(self) -> np.ndarray:
        return np.concatenate(self.rhs) if self.rhs else np.zeros(0)

    def pattern(self, n_cols: int, n_rows: int | None = None) -> Pattern:
        """The CSC pattern of these rows (computed from the placements' indices); ``n_rows``
        overrides the height (a square matrix such as a Hessian, whose placements have no
        right-hand side)."""
        shape = (self.height if n_rows is None else n_rows, n_cols)
        if not self.placements:
            return Pattern.of(np.zeros(0, int), np.zeros(0, int), shape)
        rows, cols = [], []
        for height, p in self.placements:
            r, c = p.indices()
            rows.append(r + height)
            cols.append(c)
        return Pattern.of(np.concatenate(rows), np.concatenate(cols), shape)


@dataclass(frozen=True, eq=False)
class Pattern:
    """A CSC sparsity pattern and the permutation from the placements' entry order to it."""

    order: np.ndarray
    indices: np.ndarray
    indptr: np.ndarray
    shape: tuple[int, int]

    @classmethod
    def of(cls, rows: np.ndarray, cols: np.ndarray, shape) -> Pattern:
        """From COO entries without duplicates (rows sorted within each column)."""
        order = np.lexsort((rows, cols))
        indptr = np.searchsorted(cols[order], np.arange(shape[1] + 1))
        return cls(order, rows[order].astype(np.int32), indptr.astype(np.int32), tuple(shape))

    def matrix(self, values: np.ndarray) -> sp.csc_matrix:
        """The CSC matrix with these values (in placement order)."""
        if values.shape != self.order.shape:
            raise ValueError(f"{values.size} values for a pattern of {self.order.size} entries")
        return sp.csc_matrix((values[self.order], self.indices, self.indptr), shape=self.shape)


def dense_columns(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, n_rows: int, count: int) -> np.ndarray:
    """The first ``count`` columns, dense (n_rows, count), of the CSC matrix of these arrays (a
    scipy matrix's, or a :class:`Pattern`'s with values in its CSC order)."""
    out = np.zeros((n_rows, count))
    for column in range(count):
        span = slice(indptr[column], indptr[column + 1])
        out[indices[span], column] = data[span]
    return out


def data_positions(matrix: sp.csc_matrix, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Indices into ``matrix.data`` of the entries (rows[i], cols[i]), which must be structural.

    ``matrix`` comes from a :class:`Pattern` (row indices sorted within each column).
    """
    n_rows = matrix.shape[0]
    entry_cols = np.repeat(np.arange(matrix.shape[1]), np.diff(matrix.indptr))
    keys = entry_cols.astype(np.int64) * n_rows + matrix.indices
    wanted = np.asarray(cols, np.int64) * n_rows + np.asarray(rows, np.int64)
    positions = np.searchsorted(keys, wanted)
    if np.any(positions >= keys.size) or np.any(keys[np.minimum(positions, keys.size - 1)] != wanted):
        raise ValueError("an entry is not in the matrix's sparsity pattern")
    return positions
