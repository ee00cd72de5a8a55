"""The patch of candidate footholds around a nominal one (VFA, Villarreal et al. 2019; paper Fig. 6).

The geometric checks and the dynamic evaluation label the cells of a square grid centred on the
nominal foothold. VFA uses about 15 x 15 cells of 2 cm (shared notes), the defaults here.

Index convention, used by every map over the patch: cell ``(i, j)`` has its centre at

    x = centre_x + (i − h) · resolution_m,   y = centre_y + (j − h) · resolution_m,   h = cells // 2,

i.e. **row i ↔ world x, column j ↔ world y**, both increasing with the index, and the centre
cell ``(h, h)`` is the nominal foothold itself (hence an odd number of cells). To draw a map with
x to the right and y up, use ``imshow(mask.T, origin="lower")``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..planning.nominal import planar
from ..terrain import Terrain
from ..validation import MAX_ABS_COORDINATE_M, array, number

MAX_CELLS = 201
"""Largest number of cells per side (a 201 x 201 patch at 2 cm is 4 m wide)."""


@dataclass(frozen=True, eq=False)
class PatchGrid:
    """Square grid of candidate foothold cells centred on ``centre_w`` (see the module docstring).

    Attributes:
        centre_w: The nominal foothold, world frame [m], shape (3,); its z is not used (cell
            heights come from the terrain).
        cells: Cells per side, odd and in [1, MAX_CELLS], so the nominal is a cell centre.
        resolution_m: Distance between neighbouring cell centres [m], in (0, 1].

    Equality is identity (``eq=False``): the numpy field makes field-wise ``==`` ambiguous.
    """

    centre_w: np.ndarray
    cells: int = 15
    resolution_m: float = 0.02

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre_w", array(self.centre_w, "centre_w", (3,), max_abs=MAX_ABS_COORDINATE_M))
        cells = number(self.cells, "cells", low=1, high=MAX_CELLS, integer=True)
        if cells % 2 == 0:
            raise ProblemError("cells", f"must be odd so that the nominal foothold is a cell centre, got {cells}")
        object.__setattr__(self, "cells", cells)
        resolution_m = number(self.resolution_m, "resolution_m", low=0.0, low_open=True, high=1.0)
        object.__setattr__(self, "resolution_m", resolution_m)

    @property
    def centre_index(self) -> tuple[int, int]:
        """Index ``(h, h)`` of the centre cell, the nominal foothold."""
        h = self.cells // 2
        return (h, h)

    @property
    def shape(self) -> tuple[int, int]:
        """Shape ``(cells, cells)`` of every map over the patch."""
        return (self.cells, self.cells)

    @property
    def offsets_m(self) -> np.ndarray:
        """Cell-centre offsets from the centre along x (rows) and y (columns) [m], shape (cells,)."""
        return (np.arange(self.cells) - self.cells // 2) * self.resolution_m

    @property
    def xy_w(self) -> np.ndarray:
        """Cell centres, world xy [m], shape (cells, cells, 2): ``xy_w[i, j] = (x_i, y_j)``."""
        x, y = np.meshgrid(self.centre_w[0] + self.offsets_m, self.centre_w[1] + self.offsets_m, indexing="ij")
        xy = np.stack([x, y], axis=-1)
        xy.setflags(write=False)
        return xy

    def cells_w(self, terrain: Terrain) -> np.ndarray:
        """Cell centres on the ground, world frame [m], shape (cells, cells, 3); z = terrain height."""
        if not isinstance(terrain, Terrain):
            raise ProblemError("terrain", f"must be a Terrain (see footholds.terrain), got {type(terrain).__name__}")
        xy = self.xy_w
        heights_m = np.asarray(terrain.height(xy[..., 0], xy[..., 1]), dtype=float)
        points = np.concatenate([xy, heights_m[..., None]], axis=-1)
        points.setflags(write=False)
        return points

    def nearest_index(self, xy_w: npt.ArrayLike) -> tuple[int, int] | None:
        """Index of the cell whose square contains world ``xy_w`` [m], None outside the patch."""
        xy = planar(xy_w, "xy_w")
        ij = np.rint((xy - self.centre_w[:2]) / self.resolution_m).astype(int) + self.cells // 2
        return (int(ij[0]), int(ij[1])) if np.all((ij >= 0) & (ij < self.cells)) else None
