"""Cells of a square grid as Quadruped-PyMPC's foothold slot names them: flat indices and a safe box.

The slot (docs/design/quadruped-pympc-slot.md) names a cell of its ``n × n`` height map by one
flat index and a convex safe region by the flat indices of two opposite corners of a box. The
indices are meant row-major, ``id = r · n + c``, but the caller decodes them with
``r = round(id / n)``, ``c = id % n`` (clamped to ``n − 1``), which puts every column past the
middle one row down. :class:`FlatIndex` says which of the two an evaluator writes;
:func:`pympc_decode` is the caller's decoding, to check against.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError


class FlatIndex(enum.StrEnum):
    """How a cell ``(r, c)`` of an ``n × n`` grid is written as one index.

    ``ROW_MAJOR``: ``r · n + c``, what the slot means (and what a caller decoding with
    ``divmod(id, n)`` reads). ``PYMPC_ROUND``: the index that Quadruped-PyMPC's present decoding
    (:func:`pympc_decode`) maps back to ``(r, c)``: ``r · n + c`` for ``c < n / 2``, else
    ``(r − 1) · n + c`` (negative in row 0, which Python's ``%`` still decodes to ``c``).
    """

    ROW_MAJOR = "row_major"
    PYMPC_ROUND = "pympc_round"


def flat_index(row: int, col: int, n: int, convention: FlatIndex = FlatIndex.ROW_MAJOR) -> np.int64:
    """Cell ``(row, col)`` of an ``n × n`` grid as one index (:class:`FlatIndex`), a numpy
    integer (the caller calls ``.item()`` on it)."""
    if not (0 <= row < n and 0 <= col < n):
        raise ProblemError("cell", f"({row}, {col}) is not a cell of a {n} x {n} grid")
    shift = n if FlatIndex(convention) is FlatIndex.PYMPC_ROUND and col > n / 2 else 0
    return np.int64(row * n + col - shift)


def pympc_decode(index, n: int) -> tuple[int, int]:
    """The cell Quadruped-PyMPC reads from a flat index, as its
    ``get_heightmap_coordinates_foothold_id`` does: ``round(index / n)`` and ``index % n``, each
    clamped to ``n − 1``. ``index`` is anything with ``.item()`` (a numpy scalar or a
    one-element array) or a Python int."""
    value = index.item() if hasattr(index, "item") else index
    r, c = round(value / n), round(value % n)
    return min(r, n - 1), min(c, n - 1)


@dataclass(frozen=True)
class SafeBox:
    """An axis-aligned box of cells ``[row_min, row_max] × [col_min, col_max]`` of an ``n × n``
    grid, the slot's convex region; ``x1`` and ``y2`` are the flat indices (``convention``) of
    its corners ``(row_min, col_min)`` and ``(row_max, col_max)``.

    Attributes:
        row_min, col_min, row_max, col_max: The box's first and last row and column (inclusive).
        n: Cells per side of the grid.
        convention: How ``x1`` and ``y2`` are written (:class:`FlatIndex`).
        safe: Every cell of the box is safe (False only for the one-cell box of a call that
            found no safe cell).
    """

    row_min: int
    col_min: int
    row_max: int
    col_max: int
    n: int
    convention: FlatIndex = FlatIndex.ROW_MAJOR
    safe: bool = True

    def __post_init__(self) -> None:
        if not (0 <= self.row_min <= self.row_max < self.n and 0 <= self.col_min <= self.col_max < self.n):
            raise ProblemError(
                "box",
                f"rows [{self.row_min}, {self.row_max}] and columns [{self.col_min}, {self.col_max}] "
                f"must be ordered and inside a {self.n} x {self.n} grid",
            )
        object.__setattr__(self, "convention", FlatIndex(self.convention))

    @property
    def x1(self) -> np.int64:
        """Flat index of the corner ``(row_min, col_min)``."""
        return flat_index(self.row_min, self.col_min, self.n, self.convention)

    @property
    def y2(self) -> np.int64:
        """Flat index of the opposite corner ``(row_max, col_max)``."""
        return flat_index(self.row_max, self.col_max, self.n, self.convention)

    @property
    def cells(self) -> int:
        """Number of cells in the box."""
        return (self.row_max - self.row_min + 1) * (self.col_max - self.col_min + 1)

    def contains(self, row: int, col: int) -> bool:
        """Cell ``(row, col)`` lies in the box."""
        return self.row_min <= row <= self.row_max and self.col_min <= col <= self.col_max


def largest_safe_box(safe: np.ndarray, cell: tuple[int, int], convention: FlatIndex = FlatIndex.ROW_MAJOR) -> SafeBox:
    """The box of most cells that contains ``cell`` and holds only safe cells of the square
    boolean map ``safe`` (ties: the squarer, then the first in row-major order of its first
    corner). Every box around the cell is counted with a summed-area table; a cell that is not
    safe gives its own one-cell box, marked ``safe=False``."""
    safe = np.asarray(safe, dtype=bool)
    n = safe.shape[0]
    r, c = cell
    if not safe[r, c]:
        return SafeBox(r, c, r, c, n, convention, safe=False)
    table = np.zeros((n + 1, n + 1), dtype=np.int64)
    table[1:, 1:] = np.cumsum(np.cumsum(~safe, axis=0), axis=1)  # unsafe cells above and left
    r0, r1, c0, c1 = np.meshgrid(np.arange(r + 1), np.arange(r, n), np.arange(c + 1), np.arange(c, n), indexing="ij")
    unsafe = table[r1 + 1, c1 + 1] - table[r0, c1 + 1] - table[r1 + 1, c0] + table[r0, c0]
    rows, cols = r1 - r0 + 1, c1 - c0 + 1
    area = np.where(unsafe == 0, rows * cols, -1)
    best = np.lexsort((-(r0 * n + c0).ravel(), np.minimum(rows, cols).ravel(), area.ravel()))[-1]
    return SafeBox(int(r0.flat[best]), int(c0.flat[best]), int(r1.flat[best]), int(c1.flat[best]), n, convention)
