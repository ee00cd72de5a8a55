"""Terrain as simulator geometry: the terrain module's ground turned into planes, boxes and a grid.

:func:`terrain_geometry` is pure (numpy only): it says which solids make the ground over a
rectangle of the world, so it can be checked without MuJoCo; :mod:`footholds.sim.model` adds
them to the MuJoCo model. The top faces are the terrain's heights:

* :class:`~footholds.terrain.FlatTerrain`: one infinite plane at ``height_m``.
* Terrains that are piecewise constant along x (:class:`~footholds.terrain.StairsTerrain`,
  :class:`~footholds.terrain.GapTerrain`): one box per tread / level, spanning the whole y
  range, its top exactly at the level (vertical risers and walls, as in the terrain module).
* :class:`~footholds.terrain.SteppingStones` (the exact field, not the ``stepping_stones``
  HeightMap that ``scenario()`` returns): boxes for the two platforms, every stone and the
  floor of the pit.
* Anything else (:class:`~footholds.terrain.HeightMap`, :class:`~footholds.terrain.RoughBumps`,
  any object with a vectorized ``height(x, y)``): a height field sampled from ``height`` at the
  nodes of a ``resolution_m`` grid over the rectangle (MuJoCo interpolates it linearly on two
  triangles per cell, so it equals ``height`` at the nodes only). A HeightMap is sampled with
  the query clamped into its bounds, i.e. beyond its border the ground continues at the border
  height. A HeightMap whose friction layer varies becomes one height field per coefficient
  (:func:`friction_height_fields`), each carrying its coefficient, so that MuJoCo's per-geom
  friction is the layer's.

Outside the rectangle there is no ground except for the flat plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError
from ..terrain import (
    FlatTerrain,
    GapTerrain,
    HeightMap,
    RoughBumps,
    StairsTerrain,
    SteppingStones,
    Terrain,
)
from ..validation import MAX_ABS_COORDINATE_M, array, number

BASE_DEPTH_M = 0.2
"""Thickness [m] of the solid under the lowest ground level (boxes and the height field's base)."""


@dataclass(frozen=True)
class GroundPlane:
    """An infinite horizontal plane, top at ``height_m`` [m]."""

    height_m: float


@dataclass(frozen=True)
class GroundBox:
    """An axis-aligned box: centre [m] (world) and half sizes [m]; its top face is the ground."""

    center_w: np.ndarray
    half_size_m: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_w", array(self.center_w, "center_w", (3,), max_abs=MAX_ABS_COORDINATE_M))
        half = array(self.half_size_m, "half_size_m", (3,), max_abs=MAX_ABS_COORDINATE_M)
        if np.any(half <= 0.0):
            raise ProblemError("half_size_m", f"must be > 0 [m], got {half.tolist()}")
        object.__setattr__(self, "half_size_m", half)

    @property
    def top_m(self) -> float:
        """Height of the top face [m]."""
        return float(self.center_w[2] + self.half_size_m[2])


@dataclass(frozen=True)
class GroundHeightField:
    """Ground heights [m] at the nodes of a regular grid: node ``[i, j]`` is at world
    ``(x_m[j], y_m[i])`` (rows along y, columns along x, as :class:`~footholds.terrain.HeightMap`)."""

    heights_m: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    friction: float | None = None  # its Coulomb coefficient; None: the model's

    def __post_init__(self) -> None:
        heights = np.array(self.heights_m, dtype=float)
        x_m, y_m = np.array(self.x_m, dtype=float), np.array(self.y_m, dtype=float)
        if heights.ndim != 2 or heights.shape != (y_m.size, x_m.size) or min(heights.shape) < 2:
            raise ProblemError(
                "heights_m",
                f"must be (len(y_m), len(x_m)) >= (2, 2), got {heights.shape} for {y_m.size} y and {x_m.size} x nodes",
            )
        if not np.all(np.isfinite(heights)):
            raise ProblemError("heights_m", "must be finite")
        for value in (heights, x_m, y_m):
            value.setflags(write=False)
        object.__setattr__(self, "heights_m", heights)
        object.__setattr__(self, "x_m", x_m)
        object.__setattr__(self, "y_m", y_m)


GroundPiece = GroundPlane | GroundBox | GroundHeightField

TerrainLike = Terrain | SteppingStones | RoughBumps
"""What the simulator accepts as ground: a Terrain, or one of the exact fields the HeightMap
scenarios are sampled from."""


def terrain_geometry(
    terrain: TerrainLike, x_range_m=(-1.0, 4.0), y_range_m=(-1.5, 1.5), *, resolution_m: float = 0.02
) -> tuple[GroundPiece, ...]:
    """The solids whose top faces are ``terrain.height`` over ``x_range_m`` x ``y_range_m`` [m].

    See the module docstring for which terrain becomes what. ``resolution_m`` is the node
    spacing of a height field (ignored for planes and boxes).

    Raises:
        ProblemError: a bad range or resolution, or a terrain without ``height(x, y)``.
    """
    (x_lo, x_hi), (y_lo, y_hi) = _range(x_range_m, "x_range_m"), _range(y_range_m, "y_range_m")
    resolution_m = number(resolution_m, "resolution_m", low=0.0, low_open=True, high=min(x_hi - x_lo, y_hi - y_lo))
    if isinstance(terrain, FlatTerrain):
        return (GroundPlane(terrain.height_m),)
    if isinstance(terrain, StairsTerrain):
        return _steps_along_x(terrain, terrain.risers_x_m, (x_lo, x_hi), (y_lo, y_hi))
    if isinstance(terrain, GapTerrain):
        walls = (terrain.start_x_m, terrain.start_x_m + terrain.width_m)
        return _steps_along_x(terrain, walls, (x_lo, x_hi), (y_lo, y_hi))
    if isinstance(terrain, SteppingStones):
        return _stepping_stones(terrain, (x_lo, x_hi), (y_lo, y_hi))
    if not callable(getattr(terrain, "height", None)):
        raise ProblemError(
            "terrain",
            f"must have a vectorized height(x, y) (a footholds.terrain Terrain), got {type(terrain).__name__}",
        )
    x_m, y_m, x, y = _nodes(terrain, (x_lo, x_hi), (y_lo, y_hi), resolution_m)
    field = GroundHeightField(np.broadcast_to(np.asarray(terrain.height(x, y), dtype=float), x.shape), x_m, y_m)
    layer = getattr(terrain, "friction_layer", None)
    if layer is None:
        return (field,)
    if np.ndim(layer) == 0:
        return (GroundHeightField(field.heights_m, x_m, y_m, float(layer)),)
    return friction_height_fields(field, terrain.friction(x, y))


MAX_FRICTION_FIELDS = 256
"""At most this many height fields for a varying friction layer; a layer of more distinct
coefficients is rounded to 0.01 first (then to fewer steps if need be)."""


def friction_height_fields(field: GroundHeightField, frictions_at_nodes: np.ndarray) -> tuple[GroundHeightField, ...]:
    """``field`` split by the Coulomb coefficient at its nodes (same shape as its heights): one
    height field per coefficient, over the box of the nodes that have it grown by one node.

    Each keeps its nodes and their neighbours (8-connected) at their heights and lowers every
    other node to the lowest height. Lowering nodes only lowers the linear interpolant, and
    every triangle of the grid has all three nodes kept in the field of any of them, so the
    union of the fields is the original surface: contacts there take the coefficient of the
    field under them (within a node of a change, those of both)."""
    mus = np.asarray(frictions_at_nodes, dtype=float)
    if mus.shape != field.heights_m.shape or not np.all(np.isfinite(mus) & (mus > 0.0)):
        raise ProblemError("friction_layer", "must give a coefficient > 0 at every node of the height field")
    step = 0.01
    while np.unique(mus).size > MAX_FRICTION_FIELDS:
        mus = np.maximum(np.round(mus / step) * step, step)
        step *= 2.0
    floor_m = float(field.heights_m.min())
    fields = []
    for mu in np.unique(mus):
        kept = _grown(mus == mu)
        rows, cols = np.flatnonzero(kept.any(axis=1)), np.flatnonzero(kept.any(axis=0))
        box = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
        if rows.size < 2 or cols.size < 2:  # a field needs 2 x 2 nodes: grow the box on the grid
            box = tuple(_at_least_two(s, n) for s, n in zip(box, kept.shape))
        heights = np.where(kept, field.heights_m, floor_m)[box]
        fields.append(GroundHeightField(heights, field.x_m[box[1]], field.y_m[box[0]], float(mu)))
    return tuple(fields)


def _grown(mask: np.ndarray) -> np.ndarray:
    """``mask`` with every True node's 8 neighbours set."""
    padded = np.pad(mask, 1)
    out = np.zeros_like(mask)
    ny, nx = mask.shape
    for di in (0, 1, 2):
        for dj in (0, 1, 2):
            out |= padded[di : di + ny, dj : dj + nx]
    return out


def _at_least_two(part: slice, size: int) -> slice:
    if part.stop - part.start >= 2:
        return part
    start = min(part.start, size - 2)
    return slice(start, start + 2)


def _range(value, field: str) -> tuple[float, float]:
    lo, hi = array(value, field, (2,), max_abs=MAX_ABS_COORDINATE_M)
    if not hi > lo:
        raise ProblemError(field, f"must be (low, high) with high > low [m], got {tuple(value)}")
    return float(lo), float(hi)


def _box(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float]) -> GroundBox:
    """The box [x0, x1] x [y0, y1] x [z0, z1] [m]."""
    lo, hi = np.array([x[0], y[0], z[0]]), np.array([x[1], y[1], z[1]])
    return GroundBox(0.5 * (lo + hi), 0.5 * (hi - lo))


def _steps_along_x(terrain, edges_x_m, x_range, y_range) -> tuple[GroundBox, ...]:
    """One full-width box per interval between consecutive edges inside the x range.

    Each interval's level is the terrain height at its midpoint, so the boxes follow the
    terrain's own definition of its levels (right-continuous risers put the edge itself in
    the box beyond it, as ``height`` does).
    """
    inner = [float(x) for x in edges_x_m if x_range[0] < x < x_range[1]]
    bounds = [x_range[0], *inner, x_range[1]]
    middles = 0.5 * (np.array(bounds[:-1]) + np.array(bounds[1:]))
    levels_m = np.asarray(terrain.height(middles, 0.0), dtype=float)
    bottom_m = float(levels_m.min()) - BASE_DEPTH_M
    return tuple(
        _box((x0, x1), y_range, (bottom_m, float(level))) for x0, x1, level in zip(bounds[:-1], bounds[1:], levels_m)
    )


def _stepping_stones(stones: SteppingStones, x_range, y_range) -> tuple[GroundBox, ...]:
    """Platforms (top 0), stones (top 0, standing on the pit floor) and the pit floor (top -depth)."""
    gap_m = stones.pitch_m - stones.stone_m
    field_start, field_end = stones.start_x_m, stones.start_x_m + stones.stones_x * stones.pitch_m + gap_m
    floor_m = -stones.gap_depth_m
    bottom_m = floor_m - BASE_DEPTH_M
    boxes = []

    def add(x0, x1, y0, y1, z0, z1):  # clipped to the rectangle; nothing if it falls outside
        x0, x1 = max(x0, x_range[0]), min(x1, x_range[1])
        y0, y1 = max(y0, y_range[0]), min(y1, y_range[1])
        if x1 > x0 and y1 > y0:
            boxes.append(_box((x0, x1), (y0, y1), (z0, z1)))

    add(x_range[0], field_start, *y_range, bottom_m, 0.0)
    add(field_end, x_range[1], *y_range, bottom_m, 0.0)
    add(field_start, field_end, *y_range, bottom_m, floor_m)
    half_m = 0.5 * stones.stone_m
    rows = range(
        int(np.floor((y_range[0] - half_m) / stones.pitch_m)), int(np.ceil((y_range[1] + half_m) / stones.pitch_m)) + 1
    )
    for k in range(stones.stones_x):
        x0 = field_start + k * stones.pitch_m + gap_m
        for m in rows:
            add(x0, x0 + stones.stone_m, m * stones.pitch_m - half_m, m * stones.pitch_m + half_m, floor_m, 0.0)
    return tuple(boxes)


def _nodes(terrain, x_range, y_range, resolution_m: float):
    """The height field's node axes (x_m, y_m) from the range's low corner, ``resolution_m``
    apart, as many as fit (the high end is rounded to the nearest node), and the points (x, y)
    to query there: the nodes, clamped into a HeightMap (it refuses queries off the map: its
    border continues)."""
    x_m = x_range[0] + resolution_m * np.arange(round((x_range[1] - x_range[0]) / resolution_m) + 1)
    y_m = y_range[0] + resolution_m * np.arange(round((y_range[1] - y_range[0]) / resolution_m) + 1)
    x, y = np.meshgrid(x_m, y_m)
    if isinstance(terrain, HeightMap):
        (mx_lo, mx_hi), (my_lo, my_hi) = terrain.bounds
        x, y = np.clip(x, mx_lo, mx_hi), np.clip(y, my_lo, my_hi)
    return x_m, y_m, x, y
