"""Grid heightmaps: the terrain the geometric foothold checks look at (VFA-style cell queries).

A :class:`HeightMap` is a regular grid of ground heights. Cell ``[i, j]`` (row ``i``, column
``j``) is centred at world ``(x, y) = origin_xy_m + resolution_m * (j, i)``: columns run along
+x, rows along +y. Between cell centres the height is bilinear, so the map covers
``x in [x0, x0 + (nx - 1) * resolution_m]`` (likewise y), the hull of its cell centres;
a query outside that is a :class:`~footholds.errors.ProblemError`, never an extrapolation.

Cells may be unknown (NaN), as in a map from a sensor. Every query answers from
:attr:`HeightMap.filled_heights_m`, where each unknown cell has the height of the nearest known
one, so no NaN spreads into heights, normals, roughness or edges (filling by the nearest cell adds
no jump at a hole's border); :meth:`HeightMap.known_within` tells where the answer was measured,
and the geometric checks mark a cell whose footprint touches an unknown cell unsafe ("unknown").

Queries are vectorized like numpy (``x`` and ``y`` broadcast):

* ``height``: bilinear; exact at cell centres, linear along a row or column between them;
* ``normal`` / ``slope_rad``: from the gradient of that bilinear surface, i.e. finite
  differences over one cell (exact for a plane);
* ``roughness_m`` / ``height_range_m``: over a square window of cells (the VFA roughness check;
  ETH's ready thresholds are a 3x3 plane fit with RMS <= 0.02 m);
* ``friction``: the friction layer, when the map has one (one value, or one per cell);
* ``edge_distance``: horizontal distance to the nearest *edge cell*, a cell with a height jump
  of more than ``edge_threshold_m`` to one of its four neighbours. Both cells of the jump are
  edge cells, so the distance is 0 across the whole one-cell ramp a rasterized riser becomes
  and, beyond it, underestimates the distance to the true riser by less than one cell (the
  conservative side). At resolution r a smooth slope steeper than atan(edge_threshold_m / r)
  counts as an edge too (45 deg at 2 cm with the 2 cm default).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from ..errors import OffMapError, ProblemError
from ..validation import MAX_ABS_COORDINATE_M, array, number
from .base import Terrain, grid

DEFAULT_EDGE_THRESHOLD_M = 0.02
"""Height jump [m] between neighbouring cells above which both cells are edge cells."""

MAX_CELLS = 25_000_000
"""Largest map (200 MB of float64); more is almost surely a unit mistake in the resolution."""

HeightFunction = Callable[[np.ndarray, np.ndarray], np.ndarray]


def scipy_ndimage():
    """scipy.ndimage, imported at a height map's first filtering query (not with the library)."""
    import scipy.ndimage  # scipy.ndimage, a heavy import: loaded at the first filtering query

    return scipy.ndimage


@dataclass(frozen=True, eq=False, repr=False)
class HeightMap(Terrain):
    """Ground heights on a regular grid (see the module docstring for the conventions).

    Attributes:
        heights_m: Ground height [m] of every cell, shape (ny, nx), both >= 2; row = y, column
            = x; NaN where unknown (at least one cell known, no infinities). Stored as a
            read-only float copy.
        resolution_m: Cell size [m] along x and y, > 0.
        origin_xy_m: World (x, y) [m] of the centre of cell [0, 0].
        name: Terrain name (used in problem names).
        edge_threshold_m: Jump [m] between neighbouring cells that makes an edge, > 0.
        friction_layer: The ground's friction coefficient, a layer of the map (as a grid_map
            layer): one number for the whole map, or one per cell, shape (ny, nx); None
            (default): not known (the planner's and the simulator's own then apply).
    """

    heights_m: np.ndarray
    resolution_m: float
    origin_xy_m: tuple[float, float] = (0.0, 0.0)
    name: str = "heightmap"
    edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M
    friction_layer: float | np.ndarray | None = None

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        put("heights_m", _heights(self.heights_m))
        put("resolution_m", number(self.resolution_m, "resolution_m", low=0.0, low_open=True, high=1000.0))
        origin = array(self.origin_xy_m, "origin_xy_m", (2,), max_abs=MAX_ABS_COORDINATE_M)
        put("origin_xy_m", (float(origin[0]), float(origin[1])))
        if not isinstance(self.name, str) or not self.name:
            raise ProblemError("name", f"must be a non-empty string, got {self.name!r}")
        put("edge_threshold_m", number(self.edge_threshold_m, "edge_threshold_m", low=0.0, low_open=True, high=100.0))
        put("friction_layer", _friction_layer(self.friction_layer, self.heights_m.shape))

    # ---- construction -------------------------------------------------------------------

    @classmethod
    def from_function(
        cls,
        height: HeightFunction,
        x_range_m,
        y_range_m,
        resolution_m: float,
        *,
        name: str = "heightmap",
        edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M,
        friction_layer: float | HeightFunction | None = None,
    ) -> HeightMap:
        """Sample a vectorized ``height(x, y)`` [m] at the cell centres of a new map, and its
        ``friction_layer`` if given: one coefficient, or a vectorized ``friction(x, y)`` sampled
        at the same centres.

        The first cell centre is at ``(x_range_m[0], y_range_m[0])``; there are as many cells as
        cover each range at ``resolution_m`` (the last centre is at or just beyond the range's
        upper end when the range is not a multiple of the resolution).
        """
        resolution_m = number(resolution_m, "resolution_m", low=0.0, low_open=True, high=1000.0)
        x_m = _axis(x_range_m, "x_range_m", resolution_m)
        y_m = _axis(y_range_m, "y_range_m", resolution_m)
        if x_m.size * y_m.size > MAX_CELLS:
            raise ProblemError(
                "resolution_m",
                f"{resolution_m} m gives {y_m.size} x {x_m.size} cells, more than "
                f"{MAX_CELLS}; use a coarser resolution or smaller ranges",
            )
        x, y = np.meshgrid(x_m, y_m)
        heights = np.broadcast_to(np.asarray(height(x, y), dtype=float), x.shape)
        if callable(friction_layer):
            friction_layer = np.broadcast_to(np.asarray(friction_layer(x, y), dtype=float), x.shape)
        return cls(heights, resolution_m, (x_m[0], y_m[0]), name, edge_threshold_m, friction_layer)

    @classmethod
    def from_terrain(
        cls,
        terrain: Terrain,
        x_range_m,
        y_range_m,
        resolution_m: float,
        *,
        edge_threshold_m: float = DEFAULT_EDGE_THRESHOLD_M,
    ) -> HeightMap:
        """Rasterize any terrain: its height at every cell centre (see :meth:`from_function`).

        A vertical riser becomes a one-cell ramp between the cell centres either side of it
        (bilinear interpolation), with tilted normals on the ramp; :meth:`edge_distance` marks
        both of those cells as edge cells, so it agrees with an analytic terrain's to within
        one cell and never exceeds it by more than rounding.
        """
        if not isinstance(terrain, Terrain):
            raise ProblemError("terrain", f"must be a Terrain (see footholds.terrain), got {type(terrain).__name__}")
        return cls.from_function(
            terrain.height, x_range_m, y_range_m, resolution_m, name=terrain.name, edge_threshold_m=edge_threshold_m
        )

    def mirrored_y(self) -> HeightMap:
        """The mirror image about the world plane y = 0: ``height'(x, y) = height(x, -y)``.

        Rows are reversed and the origin becomes ``(x0, -y_max)`` so the new map covers
        ``[-y_max, -y_min]``; normals get ``n_y -> -n_y``. Same name (for left/right symmetry
        tests the mirrored problem should differ only in geometry).
        """
        y_max = self.bounds[1][1]
        layer = self.friction_layer
        return HeightMap(
            self.heights_m[::-1],
            self.resolution_m,
            (self.origin_xy_m[0], -y_max),
            self.name,
            self.edge_threshold_m,
            layer[::-1] if isinstance(layer, np.ndarray) else layer,
        )

    def shifted(self, dx_m: float = 0.0, dy_m: float = 0.0, dz_m: float = 0.0) -> HeightMap:
        """The map translated by ``(dx_m, dy_m, dz_m)``: ``height'(x, y) = height(x - dx, y - dy) + dz``."""
        dx_m, dy_m, dz_m = (
            number(v, f, low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M)
            for v, f in ((dx_m, "dx_m"), (dy_m, "dy_m"), (dz_m, "dz_m"))
        )
        x0, y0 = self.origin_xy_m
        return HeightMap(
            self.heights_m + dz_m,
            self.resolution_m,
            (x0 + dx_m, y0 + dy_m),
            self.name,
            self.edge_threshold_m,
            self.friction_layer,
        )

    # ---- geometry of the grid -----------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx): rows (along y) and columns (along x)."""
        return self.heights_m.shape

    @property
    def x_m(self) -> np.ndarray:
        """World x [m] of every column's cell centres, shape (nx,)."""
        return self.origin_xy_m[0] + self.resolution_m * np.arange(self.shape[1])

    @property
    def y_m(self) -> np.ndarray:
        """World y [m] of every row's cell centres, shape (ny,)."""
        return self.origin_xy_m[1] + self.resolution_m * np.arange(self.shape[0])

    @property
    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((x_min, x_max), (y_min, y_max))`` [m]: the region the map answers queries in."""
        (x0, y0), (ny, nx) = self.origin_xy_m, self.shape
        return (x0, x0 + (nx - 1) * self.resolution_m), (y0, y0 + (ny - 1) * self.resolution_m)

    @cached_property
    def known_cells(self) -> np.ndarray:
        """Bool (ny, nx): the cells whose height is known (not NaN), read-only."""
        known = ~np.isnan(self.heights_m)
        known.setflags(write=False)
        return known

    @cached_property
    def filled_heights_m(self) -> np.ndarray:
        """The heights with every unknown cell given the height of the nearest known cell
        (ties: the first in scipy's distance transform), read-only: what every query, and the
        simulator's height field, uses. The heights themselves without unknown cells."""
        if self.known_cells.all():
            return self.heights_m
        nearest = scipy_ndimage().distance_transform_edt(~self.known_cells, return_distances=False, return_indices=True)
        filled = self.heights_m[tuple(nearest)]
        filled.setflags(write=False)
        return filled

    @cached_property
    def edge_cells(self) -> np.ndarray:
        """Bool (ny, nx): cells with a jump > ``edge_threshold_m`` to a 4-neighbour (read-only;
        over :attr:`filled_heights_m`)."""
        edges = np.zeros(self.shape, dtype=bool)
        jump_x = np.abs(np.diff(self.filled_heights_m, axis=1)) > self.edge_threshold_m
        jump_y = np.abs(np.diff(self.filled_heights_m, axis=0)) > self.edge_threshold_m
        edges[:, :-1] |= jump_x
        edges[:, 1:] |= jump_x
        edges[:-1, :] |= jump_y
        edges[1:, :] |= jump_y
        edges.setflags(write=False)
        return edges

    # ---- point queries ------------------------------------------------------------------

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """Bilinear height [m] over :attr:`filled_heights_m` (finite also over unknown cells)."""
        return _bilinear(self.filled_heights_m, *self._cells(x, y))

    def known_within(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """Bool: every cell the bilinear surface uses over the square of half-width ``radius_m``
        [m] around ``(x, y)`` is known (the square is cut at the map's border)."""
        u, v = self._cells(x, y)
        r = number(radius_m, "radius_m", low=0.0, high=1000.0) / self.resolution_m
        if self.known_cells.all():
            return np.ones(u.shape, dtype=bool)
        ny, nx = self.shape
        (lo_j, hi_j), (lo_i, hi_i) = _cells_spanned(u, r, nx), _cells_spanned(v, r, ny)
        s = self._unknown_sums  # s[i, j] = unknown cells in rows < i, columns < j
        count = s[hi_i + 1, hi_j + 1] - s[lo_i, hi_j + 1] - s[hi_i + 1, lo_j] + s[lo_i, lo_j]
        return count == 0

    def normal(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        dz_dx, dz_dy = self._gradient(x, y)
        n = np.stack([-dz_dx, -dz_dy, np.ones_like(dz_dx)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    @property
    def lowest_friction(self) -> float | None:
        """The friction layer's lowest value (None without a layer)."""
        layer = self.friction_layer
        return None if layer is None else float(np.min(layer))

    def friction(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """The friction layer at ``(x, y)``: the nearest cell's value (NaN without a layer)."""
        u, v = self._cells(x, y)
        layer = self.friction_layer
        if layer is None or not isinstance(layer, np.ndarray):
            return np.full(u.shape, np.nan if layer is None else layer)
        return layer[np.rint(v).astype(int), np.rint(u).astype(int)]

    def slope_rad(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """Angle [rad] between the ground normal and world +z."""
        return np.arctan(np.hypot(*self._gradient(x, y)))

    def edge_distance(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        u, v = self._cells(x, y)
        if self._edge_distance_grid_m is None:
            return np.full(u.shape, np.inf)
        return _bilinear(self._edge_distance_grid_m, u, v)

    def height_bound(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """The highest cell height whose cell can reach within ``radius_m`` of ``(x, y)``: the
        bilinear surface over a cell stays below its four corners. ``inf`` where the disc leaves
        the map (the heights there are not known)."""
        x, y = grid(x, y)
        radius_m = number(radius_m, "radius_m", low=0.0, high=1000.0)
        k = int(np.ceil(radius_m / self.resolution_m - 1e-9))
        filtered = self._max_filtered(k)  # the max over rows/columns within k of each cell
        ny, nx = self.shape
        u = (x - self.origin_xy_m[0]) / self.resolution_m
        v = (y - self.origin_xy_m[1]) / self.resolution_m
        r = radius_m / self.resolution_m
        with np.errstate(invalid="ignore"):
            off = ~((u - r >= -1e-9) & (u + r <= nx - 1 + 1e-9) & (v - r >= -1e-9) & (v + r <= ny - 1 + 1e-9))
        i = np.clip(np.floor(np.nan_to_num(u)), 0, nx - 2).astype(int)
        j = np.clip(np.floor(np.nan_to_num(v)), 0, ny - 2).astype(int)
        corners = np.maximum(
            np.maximum(filtered[j, i], filtered[j, i + 1]), np.maximum(filtered[j + 1, i], filtered[j + 1, i + 1])
        )
        return np.where(off, np.inf, corners)

    # ---- window queries -----------------------------------------------------------------

    def roughness_m(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """RMS residual [m] of the least-squares plane through the window's cell heights.

        The window is the square of cells whose centres are within ``radius_m`` (per axis) of
        the centre of the cell nearest ``(x, y)``: ``2k + 1`` cells a side, ``k =
        floor(radius_m / resolution_m)`` >= 1, cut at the map border. 0 on any plane. The plane
        fits of every window come from box sums (separable correlations) over the bounding box
        of the queried cells, so a whole patch costs a few filter passes.
        """
        (ci, cj), k, (rows, cols) = self._windows(x, y, radius_m)
        if ci.size == 0:
            return np.zeros(ci.shape)
        h = self.filled_heights_m[rows, cols]
        h = h - _plane(h, self.resolution_m)  # detrend: same residuals, less cancellation below
        d = self.resolution_m * np.arange(-k, k + 1.0)
        one = np.ones(2 * k + 1)
        mask = np.ones_like(h)
        ndimage = scipy_ndimage()

        def box(grid, along_y, along_x):  # sum over each window of grid * along_y(dy) * along_x(dx)
            out = ndimage.correlate1d(grid, along_y, axis=0, mode="constant")
            return ndimage.correlate1d(out, along_x, axis=1, mode="constant")[ci - rows.start, cj - cols.start]

        n, sx, sy = box(mask, one, one), box(mask, one, d), box(mask, d, one)
        normal_matrix = np.stack(
            [
                np.stack([n, sx, sy], -1),
                np.stack([sx, box(mask, one, d * d), box(mask, d, d)], -1),
                np.stack([sy, box(mask, d, d), box(mask, d * d, one)], -1),
            ],
            -2,
        )
        moments = np.stack([box(h, one, one), box(h, one, d), box(h, d, one)], -1)
        plane = np.linalg.solve(normal_matrix, moments[..., None])[..., 0]
        residual = box(h * h, one, one) - np.sum(plane * moments, axis=-1)
        return np.sqrt(np.maximum(residual, 0.0) / n)

    def height_range_m(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """Highest minus lowest cell height [m] in the window of :meth:`roughness_m`."""
        (ci, cj), k, (rows, cols) = self._windows(x, y, radius_m)
        if ci.size == 0:
            return np.zeros(ci.shape)
        h = self.filled_heights_m[rows, cols]
        # "nearest" repeats border cells, which are in every window they reach: max/min unchanged.
        size, ndimage = 2 * k + 1, scipy_ndimage()
        spread = ndimage.maximum_filter(h, size, mode="nearest") - ndimage.minimum_filter(h, size, mode="nearest")
        return spread[ci - rows.start, cj - cols.start]

    # ---- internals ----------------------------------------------------------------------

    def _cells(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Fractional (column, row) coordinates of ``(x, y)``; ProblemError off the map."""
        x, y = grid(x, y)
        (x_lo, x_hi), (y_lo, y_hi) = self.bounds
        tolerance = 1e-9 * max(1.0, abs(x_lo), abs(x_hi), abs(y_lo), abs(y_hi))
        covers = f"the map covers x in [{x_lo:g}, {x_hi:g}] m, y in [{y_lo:g}, {y_hi:g}] m"
        for field, value, lo, hi in (("x", x, x_lo, x_hi), ("y", y, y_lo, y_hi)):
            if not np.all(np.isfinite(value)):
                raise ProblemError(field, f"must be finite, got {value[~np.isfinite(value)].flat[0]!r}")
            outside = (value < lo - tolerance) | (value > hi + tolerance)
            if np.any(outside):
                raise OffMapError(field, f"{field} = {value[outside].flat[0]:g} m is off the map: {covers}")
        ny, nx = self.shape
        u = np.clip((x - self.origin_xy_m[0]) / self.resolution_m, 0.0, nx - 1.0)
        v = np.clip((y - self.origin_xy_m[1]) / self.resolution_m, 0.0, ny - 1.0)
        return u, v

    def _gradient(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(dz/dx, dz/dy) of the bilinear surface: one-cell differences blended across the cell."""
        u, v = self._cells(x, y)
        (j, fu), (i, fv), h = _split(u, self.shape[1]), _split(v, self.shape[0]), self.filled_heights_m
        dz_dx = (1 - fv) * (h[i, j + 1] - h[i, j]) + fv * (h[i + 1, j + 1] - h[i + 1, j])
        dz_dy = (1 - fu) * (h[i + 1, j] - h[i, j]) + fu * (h[i + 1, j + 1] - h[i, j + 1])
        return dz_dx / self.resolution_m, dz_dy / self.resolution_m

    def _windows(self, x, y, radius_m):
        """Nearest cells (rows, columns), half-width k and the slices of their windows' bounding box."""
        radius_m = number(radius_m, "radius_m", low=0.0, low_open=True, high=1000.0)
        k = int(np.floor(radius_m / self.resolution_m + 1e-9))
        if k < 1:
            raise ProblemError(
                "radius_m",
                f"must be >= resolution_m = {self.resolution_m:g} m (a window of at "
                f"least 3 x 3 cells), got {radius_m:g}",
            )
        u, v = self._cells(x, y)
        ci, cj = np.rint(v).astype(int), np.rint(u).astype(int)
        if ci.size == 0:
            return (ci, cj), k, (slice(0, 0), slice(0, 0))
        ny, nx = self.shape
        rows = slice(max(int(ci.min()) - k, 0), min(int(ci.max()) + k + 1, ny))
        cols = slice(max(int(cj.min()) - k, 0), min(int(cj.max()) + k + 1, nx))
        return (ci, cj), k, (rows, cols)

    def _max_filtered(self, k: int) -> np.ndarray:
        """The heights' maximum over the (2k + 1)² cells around each cell (cached per k)."""
        cache = self._max_filters
        if k not in cache:
            cache[k] = scipy_ndimage().maximum_filter(self.filled_heights_m, 2 * k + 1, mode="nearest")
        return cache[k]

    @cached_property
    def _max_filters(self) -> dict[int, np.ndarray]:
        return {}

    @cached_property
    def _unknown_sums(self) -> np.ndarray:
        """The summed-area table of the unknown cells, shape (ny + 1, nx + 1)."""
        sums = np.zeros((self.shape[0] + 1, self.shape[1] + 1), dtype=np.int64)
        sums[1:, 1:] = np.cumsum(np.cumsum(~self.known_cells, axis=0), axis=1)
        return sums

    @cached_property
    def _edge_distance_grid_m(self) -> np.ndarray | None:
        """Distance [m] from every cell centre to the nearest edge cell's; None without edges."""
        if not np.any(self.edge_cells):
            return None
        distance = scipy_ndimage().distance_transform_edt(~self.edge_cells) * self.resolution_m
        distance.setflags(write=False)
        return distance

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, HeightMap):
            return NotImplemented
        return (self.resolution_m, self.origin_xy_m, self.name, self.edge_threshold_m) == (
            other.resolution_m,
            other.origin_xy_m,
            other.name,
            other.edge_threshold_m,
        ) and np.array_equal(self.heights_m, other.heights_m, equal_nan=True)

    def __hash__(self) -> int:
        return hash((self.heights_m.shape, self.heights_m.tobytes(), self.resolution_m, self.origin_xy_m, self.name))

    def __repr__(self) -> str:
        (x_lo, x_hi), (y_lo, y_hi) = self.bounds
        missing = int(np.sum(~self.known_cells))
        unknown = f", {missing} unknown cells" if missing else ""
        return (
            f"HeightMap(name={self.name!r}, shape={self.shape}, resolution_m={self.resolution_m:g}, "
            f"x in [{x_lo:g}, {x_hi:g}], y in [{y_lo:g}, {y_hi:g}], "
            f"z in [{np.nanmin(self.heights_m):g}, {np.nanmax(self.heights_m):g}]{unknown})"
        )


def _friction_layer(value, shape: tuple[int, int]) -> float | np.ndarray | None:
    """None, one friction coefficient in (0, 10], or a read-only (ny, nx) grid of them."""
    if value is None:
        return None
    if np.ndim(value) == 0:
        return number(value, "friction_layer", low=0.0, low_open=True, high=10.0)
    layer = array(value, "friction_layer", shape, max_abs=10.0)
    if not np.all(layer > 0.0):
        raise ProblemError("friction_layer", "every cell must have a friction coefficient > 0")
    layer.setflags(write=False)
    return layer


def _heights(value) -> np.ndarray:
    try:
        heights = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ProblemError("heights_m", f"must be a 2-D array of numbers, got {type(value).__name__}") from None
    if heights.ndim != 2 or min(heights.shape) < 2:
        raise ProblemError("heights_m", f"must be a 2-D array (ny, nx) with ny, nx >= 2, got shape {heights.shape}")
    if heights.size > MAX_CELLS:
        raise ProblemError("heights_m", f"has {heights.size} cells, more than {MAX_CELLS}")
    bad = np.isinf(heights)
    if np.any(bad):
        row, column = np.argwhere(bad)[0]
        count = int(bad.sum())
        raise ProblemError(
            "heights_m",
            f"must be finite or NaN (unknown): {count} cell{'s are' if count > 1 else ' is'} infinite, "
            f"the first is [{row}, {column}] = {float(heights[row, column])}",
        )
    if np.all(np.isnan(heights)):
        raise ProblemError("heights_m", "has no known cell: every height is NaN (unknown)")
    if np.nanmax(np.abs(heights)) > MAX_ABS_COORDINATE_M:
        raise ProblemError("heights_m", f"values must be within +-{MAX_ABS_COORDINATE_M:g} m")
    heights.setflags(write=False)
    return heights


def _axis(range_m, field: str, resolution_m: float) -> np.ndarray:
    """Cell-centre coordinates covering ``range_m = (low, high)`` at ``resolution_m``."""
    low, high = array(range_m, field, (2,), max_abs=MAX_ABS_COORDINATE_M)
    if not high > low:
        raise ProblemError(field, f"must be (low, high) with low < high, got {list(map(float, range_m))}")
    count = int(np.ceil((high - low) / resolution_m - 1e-9)) + 1
    if count > MAX_CELLS:
        raise ProblemError("resolution_m", f"{resolution_m} m gives {count} cells along {field}, more than {MAX_CELLS}")
    return low + resolution_m * np.arange(count)


def _split(u: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Integer cell index in [0, n - 2] and the fraction in [0, 1] of fractional coordinates."""
    index = np.clip(np.floor(u), 0, n - 2).astype(int)
    return index, u - index


def _cells_spanned(u: np.ndarray, r: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The first and last cell index (in [0, n - 1]) the bilinear surface uses over the fractional
    coordinates [u - r, u + r]."""
    return (
        np.clip(np.floor(u - r + 1e-9), 0, n - 1).astype(int),
        np.clip(np.ceil(u + r - 1e-9), 0, n - 1).astype(int),
    )


def _bilinear(grid: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    (j, fu), (i, fv) = _split(u, grid.shape[1]), _split(v, grid.shape[0])
    return (1 - fv) * ((1 - fu) * grid[i, j] + fu * grid[i, j + 1]) + fv * (
        (1 - fu) * grid[i + 1, j] + fu * grid[i + 1, j + 1]
    )


def _plane(h: np.ndarray, resolution_m: float) -> np.ndarray:
    """The least-squares plane through a grid of heights, evaluated on the grid."""
    rows, cols = np.indices(h.shape) * resolution_m
    design = np.stack([np.ones(h.size), cols.ravel(), rows.ravel()], axis=1)
    coefficients = np.linalg.lstsq(design, h.ravel(), rcond=None)[0]
    return (design @ coefficients).reshape(h.shape)
