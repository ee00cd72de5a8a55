"""Sparse assembly for QPs whose sparsity pattern depends only on their structure.

Blocks are accumulated as COO triplets whose positions never depend on the numbers (structural
patterns, not ``np.nonzero`` of the values), so problems of the same structure — every
candidate of a foothold patch — share one pattern; the CSC ordering is computed once per pattern.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class Rows:
    """Accumulates sparse constraint rows as COO triplets; one conversion at the end."""

    def __init__(self) -> None:
        self.rows, self.cols, self.vals, self.rhs = [], [], [], []
        self.height = 0

    def add(self, rows, cols, vals, rhs) -> None:
        self.rows.append(np.asarray(rows) + self.height)
        self.cols.append(np.asarray(cols))
        self.vals.append(np.asarray(vals, dtype=float))
        self.rhs.append(np.asarray(rhs, dtype=float))
        self.height += len(self.rhs[-1])

    def matrix(self, n_cols: int) -> tuple[sp.csc_matrix, np.ndarray]:
        if not self.rhs:
            return sp.csc_matrix((0, n_cols)), np.zeros(0)
        rows, cols, vals = (np.concatenate(x) for x in (self.rows, self.cols, self.vals))
        return csc(rows, cols, vals, (self.height, n_cols)), np.concatenate(self.rhs)


_CSC_ORDER_CACHE: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def csc(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, shape) -> sp.csc_matrix:
    """CSC matrix from COO triplets without duplicates.

    The sparsity pattern only depends on the problem's structure (which feet, how many nodes,
    which modes), never on its numbers, so the CSC ordering is computed once per pattern and
    reused: every candidate of a patch then shares one pattern.
    """
    key = np.array(shape).tobytes() + rows.tobytes() + cols.tobytes()
    cached = _CSC_ORDER_CACHE.get(key)
    if cached is None:
        order = np.lexsort((rows, cols))
        indptr = np.searchsorted(cols[order], np.arange(shape[1] + 1))
        cached = (order, rows[order].astype(np.int32), indptr.astype(np.int32))
        if len(_CSC_ORDER_CACHE) >= 256:
            _CSC_ORDER_CACHE.pop(next(iter(_CSC_ORDER_CACHE)))
        _CSC_ORDER_CACHE[key] = cached
    order, indices, indptr = cached
    return sp.csc_matrix((vals[order], indices, indptr), shape=shape)


def nonzero_pattern(block: np.ndarray) -> np.ndarray:
    return block != 0.0


def repeat_block(block: np.ndarray, count: int, row0: int, col0: int, pattern: np.ndarray | None = None):
    """COO triplets of kron(I_count, block) at (row0, col0), entries where ``pattern`` is True.

    ``pattern`` is the block's structural sparsity (default: dense), so that the triplets do not
    depend on the values: a contact at y = 0 has the same pattern as one at y = 0.1.
    """
    i, j = np.nonzero(pattern) if pattern is not None else np.indices(block.shape).reshape(2, -1)
    k = np.arange(count)[:, None]
    rows = (row0 + k * block.shape[0] + i).ravel()
    cols = (col0 + k * block.shape[1] + j).ravel()
    return rows, cols, np.tile(block[i, j], count)


def dense_block(block: np.ndarray, row0: int, col0: int):
    """COO triplets of a dense block placed at (row0, col0)."""
    return repeat_block(block, 1, row0, col0)


def concat(*triplets):
    return tuple(np.concatenate(parts) for parts in zip(*triplets))


def data_positions(matrix: sp.csc_matrix, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Indices into ``matrix.data`` of the entries (rows[i], cols[i]), which must be structural.

    ``matrix`` comes from :func:`csc` (row indices sorted within each column).
    """
    n_rows = matrix.shape[0]
    entry_cols = np.repeat(np.arange(matrix.shape[1]), np.diff(matrix.indptr))
    keys = entry_cols.astype(np.int64) * n_rows + matrix.indices
    wanted = np.asarray(cols, np.int64) * n_rows + np.asarray(rows, np.int64)
    positions = np.searchsorted(keys, wanted)
    if np.any(positions >= keys.size) or np.any(keys[np.minimum(positions, keys.size - 1)] != wanted):
        raise ValueError("an entry is not in the matrix's sparsity pattern")
    return positions
