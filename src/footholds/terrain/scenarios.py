"""Terrains: the ground the footholds are placed on (paper Sec. V, stairs scenario), by name.

The paper evaluates footholds while HyQ climbs "two steps of 8 cm each" and descends them again
(Sec. V, "Experiments"). :class:`StairsTerrain` is that scenario as a piecewise-constant height
along world +x: vertical risers at the step edges, horizontal treads between them.

Every terrain answers three vectorized queries at world ``(x, y)`` [m]:

* ``height(x, y)``: ground height [m];
* ``normal(x, y)``: unit ground normal, shape ``(..., 3)``;
* ``edge_distance(x, y)``: horizontal distance [m] to the nearest edge (riser), ``inf`` where
  there is none. The simple foothold generator keeps footholds a margin away from edges with it.

:func:`scenario` builds every built-in terrain by name (``SCENARIOS``): flat, stairs, gap and
high_steps (:class:`HighSteps`: stairs near the kinematic limit) are analytic here;
stepping_stones, rough, tilted_stones and narrow_stones are grid heightmaps
(:class:`~footholds.terrain.heightmap.HeightMap`, same interface) sampled from the exact height
fields :class:`SteppingStones`, :class:`RoughBumps`, :class:`TiltedStones` (whose friction
coefficients become the map's friction layer) and :class:`NarrowStones`. :func:`scenario_heightmap` samples any of
them on a grid. Every scenario leaves HyQ (feet +-0.37 m in x, +-0.32 m in y of the base) room to
stand on flat ground with its base at x = 0.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import cached_property
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..validation import MAX_ABS_COORDINATE_M, array, number
from .base import Terrain, grid
from .heightmap import HeightMap

_BORDER_M = 1e-9
"""Slack [m] that makes stone borders part of the stone despite rounding."""


@dataclass(frozen=True)
class FlatTerrain(Terrain):
    """Horizontal ground at ``height_m`` [m]."""

    name: ClassVar[str] = "flat"
    height_m: float = 0.0

    def __post_init__(self) -> None:
        value = number(self.height_m, "height_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M)
        object.__setattr__(self, "height_m", value)

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = grid(x, y)
        return np.full(x.shape, self.height_m)

    def height_bound(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        return self.height(x, y)


STAIRS_START_X_M = 0.35
"""Where a walk on the built-in stairs starts: the base at x = 0.35 m, 0.45 m before the first
riser (``footholds patch`` then finds RF landing on the first tread; ``footholds simulate``,
``reproduce`` and the randomized trials start there)."""


@dataclass(frozen=True)
class StairsTerrain(Terrain):
    """Steps up, a landing, steps down, along world +x (the paper's stairs, Sec. V "Experiments").

    Ground is at z = 0 for x < ``start_x_m``. Riser k of the way up is at
    ``start_x_m + k * tread_m`` (k = 0 .. steps_up - 1) and raises the ground by
    ``step_height_m``; the top level (the landing) is ``landing_m`` long; then ``steps_down``
    risers ``tread_m`` apart each lower it by ``step_height_m``. With the defaults: 0 m before
    x = 0.8, 0.08 m on [0.8, 1.1), 0.16 m on the landing [1.1, 1.7), 0.08 m on [1.7, 2.0) and 0 m
    from x = 2.0 on. The height is right-continuous: on a riser it is the level beyond it.

    The normal is +z everywhere: on a riser (a set of measure zero) it is undefined and +z is
    returned; use :meth:`edge_distance` to stay away from risers.

    Attributes:
        step_height_m: Rise of every step [m], > 0.
        tread_m: Depth of every tread but the landing [m], > 0.
        steps_up, steps_down: Number of steps up (>= 1) and down (>= 0).
        landing_m: Depth of the top level [m], > 0.
        start_x_m: x of the first riser [m].
    """

    name: ClassVar[str] = "stairs"
    step_height_m: float = 0.08
    tread_m: float = 0.30
    steps_up: int = 2
    landing_m: float = 0.60
    steps_down: int = 2
    start_x_m: float = 0.8

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        put("step_height_m", number(self.step_height_m, "step_height_m", low=0.0, low_open=True, high=10.0))
        put("tread_m", number(self.tread_m, "tread_m", low=0.0, low_open=True, high=100.0))
        put("landing_m", number(self.landing_m, "landing_m", low=0.0, low_open=True, high=1000.0))
        put("steps_up", number(self.steps_up, "steps_up", low=1, high=100, integer=True))
        put("steps_down", number(self.steps_down, "steps_down", low=0, high=100, integer=True))
        put("start_x_m", number(self.start_x_m, "start_x_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M))

    @cached_property
    def risers_x_m(self) -> np.ndarray:
        """x [m] of every riser, increasing (read-only)."""
        up = self.start_x_m + self.tread_m * np.arange(self.steps_up)
        top_end = up[-1] + self.landing_m
        down = top_end + self.tread_m * np.arange(self.steps_down)
        risers = np.concatenate([up, down])
        risers.setflags(write=False)
        return risers

    @cached_property
    def levels_m(self) -> np.ndarray:
        """Ground height [m] before the first riser and after each riser: ``len(risers) + 1``."""
        up = self.step_height_m * np.arange(self.steps_up + 1)
        down = self.step_height_m * (self.steps_up - np.arange(1, self.steps_down + 1))
        levels = np.concatenate([up, down])
        levels.setflags(write=False)
        return levels

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = grid(x, y)
        return self.levels_m[np.searchsorted(self.risers_x_m, x, side="right")]

    def edge_distance(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = grid(x, y)
        return np.min(np.abs(x[..., None] - self.risers_x_m), axis=-1)

    def height_bound(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """The highest level over ``[x - radius_m, x + radius_m]`` (exact)."""
        x, _ = grid(x, y)
        first = np.searchsorted(self.risers_x_m, x - radius_m, side="right")  # the level at x - r ...
        last = np.searchsorted(self.risers_x_m, x + radius_m, side="right")  # ... to the level at x + r
        return self._range_max_m[first, last]

    @cached_property
    def _range_max_m(self) -> np.ndarray:
        """The highest of levels i..j [m] at [i, j] (i <= j; a look-up for :meth:`height_bound`)."""
        levels = self.levels_m
        table = np.array([[np.max(levels[i : max(i, j) + 1]) for j in range(len(levels))] for i in range(len(levels))])
        table.setflags(write=False)
        return table


@dataclass(frozen=True)
class HighSteps(StairsTerrain):
    """Stairs whose steps are near the robot's kinematic limit (for HyQ: 18 cm steps on 45 cm
    treads, a 90 cm landing): about half of a 30 cm patch around the nominal foothold on the
    first step is out of the leg's reach at touch-down or along the stance (the geometric
    ``kinematics`` criterion), against 7 % on the paper's 8 cm steps. As :class:`StairsTerrain`
    otherwise (simulated as boxes, the loop starting before the first riser)."""

    name: ClassVar[str] = "high_steps"
    step_height_m: float = 0.18
    tread_m: float = 0.45
    landing_m: float = 0.90


@dataclass(frozen=True)
class GapTerrain(Terrain):
    """A trench across world y: z = -``depth_m`` for x in [``start_x_m``, ``start_x_m + width_m``),
    z = 0 elsewhere. Its two walls are the edges; the normal is +z (undefined on the walls)."""

    name: ClassVar[str] = "gap"
    width_m: float = 0.15
    depth_m: float = 0.30
    start_x_m: float = 0.8

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        put("width_m", number(self.width_m, "width_m", low=0.0, low_open=True, high=100.0))
        put("depth_m", number(self.depth_m, "depth_m", low=0.0, low_open=True, high=100.0))
        put("start_x_m", number(self.start_x_m, "start_x_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M))

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = grid(x, y)
        return np.where((x >= self.start_x_m) & (x < self.start_x_m + self.width_m), -self.depth_m, 0.0)

    def edge_distance(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = grid(x, y)
        return np.minimum(np.abs(x - self.start_x_m), np.abs(x - self.start_x_m - self.width_m))

    def height_bound(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """0, the ground either side of the trench (exact unless the disc is inside it)."""
        x, _ = grid(x, y)
        return np.zeros(x.shape)


@dataclass(frozen=True)
class SteppingStones:
    """Square stones on a square grid between a start and an end platform, along world +x.

    The exact height field the "stepping_stones" HeightMap is sampled from (not a Terrain: use
    ``scenario("stepping_stones")``). Platforms and stone tops are at z = 0, the gaps between
    stones at -``gap_depth_m``. The start platform ends at ``start_x_m``; stone column k covers
    x in [start + k * pitch + gap, start + (k + 1) * pitch) with gap = pitch - stone, for
    k < ``stones_x``; one more gap, then the end platform. Stone rows are centred on
    y = m * ``pitch_m`` (every integer m), so the field is symmetric about y = 0. Stones are
    closed (their border, to within 1 nm, is stone), so a grid with cell centres on the borders
    samples them symmetrically whatever the rounding of the centres. With the
    defaults HyQ standing at x = 0 has its front feet (x = 0.37) 0.23 m inside the start
    platform and its feet (y = +-0.32) over the stone rows y = +-0.32.
    """

    name: ClassVar[str] = "stepping_stones"
    stone_m: float = 0.22
    pitch_m: float = 0.32
    gap_depth_m: float = 0.20
    stones_x: int = 5
    start_x_m: float = 0.6

    def __post_init__(self) -> None:
        _check_stone_grid(self)

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, y = grid(x, y)
        gap_m = self.pitch_m - self.stone_m
        along_m = x - self.start_x_m
        in_field = (along_m >= 0.0) & (along_m < self.stones_x * self.pitch_m + gap_m)
        into_stone_m = np.mod(along_m - gap_m, self.pitch_m)  # from the start of the stone column
        on_column = (into_stone_m <= self.stone_m + _BORDER_M) | (into_stone_m >= self.pitch_m - _BORDER_M)
        on_row = np.abs(y - self.pitch_m * np.rint(y / self.pitch_m)) <= 0.5 * self.stone_m + _BORDER_M
        return np.where(in_field & ~(on_column & on_row), -self.gap_depth_m, 0.0)


@dataclass(frozen=True)
class RoughBumps:
    """Smooth seeded random bumps from ``start_x_m`` on, flat ground (z = 0) before.

    The exact height field the "rough" HeightMap is sampled from (not a Terrain: use
    ``scenario("rough")``): value noise, i.e. values in [-1, 1] at the nodes of a square
    lattice of spacing ``wavelength_m``, blended with the quintic smoothstep
    (6t^5 - 15t^4 + 10t^3, so C2), times ``amplitude_m``, faded in over one wavelength after
    ``start_x_m``: |z| <= ``amplitude_m``. Node values come from an integer hash of ``seed``
    and the node, so the field is the same at any resolution, on any platform, for one seed.
    The steepest slope is below 3.75 * amplitude / wavelength (20 deg with the defaults).
    """

    name: ClassVar[str] = "rough"
    amplitude_m: float = 0.03
    wavelength_m: float = 0.30
    seed: int = 0
    start_x_m: float = 0.6

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        put("amplitude_m", number(self.amplitude_m, "amplitude_m", low=0.0, high=10.0))
        put("wavelength_m", number(self.wavelength_m, "wavelength_m", low=0.0, low_open=True, high=1000.0))
        put("seed", number(self.seed, "seed", low=0, high=2**32 - 1, integer=True))
        put("start_x_m", number(self.start_x_m, "start_x_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M))

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, y = grid(x, y)
        s, t = x / self.wavelength_m, y / self.wavelength_m
        i, j = np.floor(s), np.floor(t)
        ws, wt = _smoothstep(s - i), _smoothstep(t - j)
        i, j = i.astype(np.int64), j.astype(np.int64)
        node = lambda di, dj: _lattice_value(i + di, j + dj, self.seed)
        bottom = node(0, 0) + ws * (node(1, 0) - node(0, 0))
        top = node(0, 1) + ws * (node(1, 1) - node(0, 1))
        fade_in = _smoothstep(np.clip((x - self.start_x_m) / self.wavelength_m, 0.0, 1.0))
        return self.amplitude_m * fade_in * (bottom + wt * (top - bottom)) + 0.0  # no -0.0 on the flat


@dataclass(frozen=True)
class TiltedStones:
    """Stepping stones whose tops are tilted planes, on ground of low friction: terrain where a
    geometrically safe foothold can be one no force distribution stands on.

    The exact height field the "tilted_stones" HeightMap is sampled from (not a Terrain: use
    ``scenario("tilted_stones")``). Square stones of ``stone_m`` on a square grid of ``pitch_m``
    between a start platform (up to ``start_x_m``) and an end platform, gaps ``gap_depth_m``
    deep: stone column k covers x in [start + k * pitch + gap, start + (k + 1) * pitch) with
    gap = pitch - stone, for k < ``stones_x``, and the stone rows are centred on y = (m + 1/2)
    ``pitch_m`` (HyQ's feet, y = +-0.32 m, stand 2.4 cm off the centre of a row with the
    defaults). Each stone's top is the plane through its centre at z = 0 tilted by
    ``min_tilt_deg`` + (``max_tilt_deg`` − ``min_tilt_deg``) u about a horizontal axis of random
    direction, u uniform in [0, 1) (an
    integer hash of ``seed`` and the stone, as :class:`RoughBumps`): every tilt stays within
    the geometric checks' 30° slope limit, while the ground's friction coefficients (the map's
    friction layer) can be below the steepest tilts' tangent (28°: 0.53): each stone draws its
    own uniform in ``friction_range`` (another hash of the seed and the stone; default 0.3–0.5)
    and ``friction`` is the platforms' and the gaps' (``friction_range`` None: everywhere). No
    geometric check can tell a slippery stone from a rough one. HyQ's 28 cm foothold patch
    holds one stone and the near edges of its neighbours.
    """

    name: ClassVar[str] = "tilted_stones"
    stone_m: float = 0.16
    pitch_m: float = 0.20
    gap_depth_m: float = 0.20
    stones_x: int = 4
    start_x_m: float = 0.6
    max_tilt_deg: float = 28.0
    min_tilt_deg: float = 0.0
    friction: float = 0.4
    seed: int = 0
    friction_range: tuple[float, float] | None = (0.3, 0.5)

    def __post_init__(self) -> None:
        _check_stone_grid(self)
        put = lambda name, value: object.__setattr__(self, name, value)
        put("max_tilt_deg", number(self.max_tilt_deg, "max_tilt_deg", low=0.0, high=60.0))
        put("min_tilt_deg", number(self.min_tilt_deg, "min_tilt_deg", low=0.0, high=self.max_tilt_deg))
        put("friction", number(self.friction, "friction", low=0.0, low_open=True, high=10.0))
        put("seed", number(self.seed, "seed", low=0, high=2**32 - 1, integer=True))
        if self.friction_range is not None:
            low, high = array(self.friction_range, "friction_range", (2,), max_abs=10.0)
            if not 0.0 < low <= high:
                raise ProblemError("friction_range", f"must be (low, high) with 0 < low <= high, got {[low, high]}")
            put("friction_range", (float(low), float(high)))

    def _stones(self, x, y):
        """(on a stone, its column, its row, the offsets dx, dy [m] from its centre, in the field)."""
        x, y = grid(x, y)
        gap_m = self.pitch_m - self.stone_m
        along_m = x - self.start_x_m - gap_m  # from the first stone column's start
        column, row = np.floor(along_m / self.pitch_m), np.floor(y / self.pitch_m)
        dx = along_m - (column * self.pitch_m + 0.5 * self.stone_m)  # from the stone's centre
        dy = y - (row + 0.5) * self.pitch_m
        half = 0.5 * self.stone_m + _BORDER_M
        in_field = (along_m >= -gap_m) & (along_m < self.stones_x * self.pitch_m)
        on_stone = in_field & (column >= 0) & (column < self.stones_x) & (np.abs(dx) <= half) & (np.abs(dy) <= half)
        return on_stone, column.astype(np.int64), row.astype(np.int64), dx, dy, in_field

    def friction_at(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """The Coulomb coefficient at ``(x, y)``: the stone's own on a stone when
        ``friction_range`` is given, else ``friction``."""
        on_stone, i, j, _, _, _ = self._stones(x, y)
        if self.friction_range is None:
            return np.full(on_stone.shape, self.friction)
        low, high = self.friction_range
        own = low + (high - low) * 0.5 * (_lattice_value(i, j, self.seed ^ 0x3C3C3C3C) + 1.0)
        return np.where(on_stone, own, self.friction)

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        on_stone, i, j, dx, dy, in_field = self._stones(x, y)
        u = 0.5 * (_lattice_value(i, j, self.seed) + 1.0)
        tilt = np.radians(self.min_tilt_deg + (self.max_tilt_deg - self.min_tilt_deg) * u)
        azimuth = np.pi * (_lattice_value(j, i, self.seed ^ 0x5A5A5A5A) + 1.0)
        top = np.tan(tilt) * (np.cos(azimuth) * dx + np.sin(azimuth) * dy)
        return np.where(on_stone, top, np.where(in_field, -self.gap_depth_m, 0.0))


@dataclass(frozen=True)
class NarrowStones:
    """Narrow stones, each a little off its grid place: terrain where the nominal foothold is
    often in a gap and the safe cells are few, small and scattered.

    The exact height field the "narrow_stones" HeightMap is sampled from (not a Terrain: use
    ``scenario("narrow_stones")``). Square stones of ``stone_m`` (HyQ's foot is 4 cm wide) with
    tops at z = 0 between a start platform (up to ``start_x_m``) and an end platform, gaps
    ``gap_depth_m`` deep. Stone (k, m) sits in the grid cell of column k (x from start + k *
    ``pitch_m``, k < ``stones_x``) and row m (y from m * ``pitch_m``), at the cell's centre moved
    by up to ``jitter_m`` along x and y (uniform, an integer hash of ``seed`` and the stone, as
    :class:`RoughBumps`); the jitter is at most half the gap, so stones never touch.
    """

    name: ClassVar[str] = "narrow_stones"
    stone_m: float = 0.10
    pitch_m: float = 0.20
    gap_depth_m: float = 0.20
    stones_x: int = 5
    start_x_m: float = 0.6
    jitter_m: float = 0.04
    seed: int = 0

    def __post_init__(self) -> None:
        _check_stone_grid(self)
        put = lambda name, value: object.__setattr__(self, name, value)
        put("jitter_m", number(self.jitter_m, "jitter_m", low=0.0, high=0.5 * (self.pitch_m - self.stone_m)))
        put("seed", number(self.seed, "seed", low=0, high=2**32 - 1, integer=True))

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, y = grid(x, y)
        along_m = x - self.start_x_m
        column, row = np.floor(along_m / self.pitch_m), np.floor(y / self.pitch_m)
        i, j = column.astype(np.int64), row.astype(np.int64)
        shift_x = self.jitter_m * _lattice_value(i, j, self.seed)
        shift_y = self.jitter_m * _lattice_value(j, i, self.seed ^ 0x0F0F0F0F)
        dx = along_m - (column + 0.5) * self.pitch_m - shift_x  # from the stone's centre
        dy = y - (row + 0.5) * self.pitch_m - shift_y
        half = 0.5 * self.stone_m + _BORDER_M
        in_field = (along_m >= 0.0) & (along_m < self.stones_x * self.pitch_m)
        on_stone = in_field & (np.abs(dx) <= half) & (np.abs(dy) <= half)
        return np.where(in_field & ~on_stone, -self.gap_depth_m, 0.0)


def _check_stone_grid(stones) -> None:
    """Validate (and store as floats, ints) the stone-grid fields both stone fields share."""
    put = lambda name, value: object.__setattr__(stones, name, value)
    put("stone_m", number(stones.stone_m, "stone_m", low=0.0, low_open=True, high=100.0))
    put("pitch_m", number(stones.pitch_m, "pitch_m", low=stones.stone_m, low_open=True, high=100.0))
    put("gap_depth_m", number(stones.gap_depth_m, "gap_depth_m", low=0.0, low_open=True, high=100.0))
    put("stones_x", number(stones.stones_x, "stones_x", low=1, high=1000, integer=True))
    limit = MAX_ABS_COORDINATE_M
    put("start_x_m", number(stones.start_x_m, "start_x_m", low=-limit, high=limit))


def _smoothstep(t: np.ndarray) -> np.ndarray:
    return t * t * t * (10.0 + t * (6.0 * t - 15.0))


def _lattice_value(i: np.ndarray, j: np.ndarray, seed: int) -> np.ndarray:
    """A pseudo-random value in [-1, 1) per integer node (i, j): a splitmix64-style hash."""
    u64 = np.uint64
    with np.errstate(over="ignore"):
        z = np.asarray(i).astype(u64) * u64(0x9E3779B97F4A7C15)
        z = z ^ (np.asarray(j).astype(u64) * u64(0xC2B2AE3D27D4EB4F))
        z = z ^ (u64(seed) * u64(0x165667B19E3779F9) + u64(0x27D4EB2F165667C5))
        z = (z ^ (z >> u64(30))) * u64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> u64(27))) * u64(0x94D049BB133111EB)
        z = z ^ (z >> u64(31))
    return (z >> u64(11)).astype(float) * 2.0**-52 - 1.0


_SCENARIO_TYPES: dict[str, type] = {
    "flat": FlatTerrain,
    "stairs": StairsTerrain,
    "gap": GapTerrain,
    "stepping_stones": SteppingStones,
    "rough": RoughBumps,
    "tilted_stones": TiltedStones,
    "narrow_stones": NarrowStones,
    "high_steps": HighSteps,
}
SCENARIOS: tuple[str, ...] = tuple(_SCENARIO_TYPES)
"""Names :func:`scenario` accepts. flat, stairs, gap and high_steps are analytic terrains;
stepping_stones, rough, tilted_stones and narrow_stones are HeightMaps (their scenario also
takes the ``RASTER_DEFAULTS`` keywords)."""

RASTER_DEFAULTS: dict[str, object] = {"resolution_m": 0.02, "x_range_m": (-1.0, 3.0), "y_range_m": (-1.0, 1.0)}
"""Grid of the HeightMap scenarios and of :func:`scenario_heightmap`: 2 cm cells (VFA) over
x in [-1, 3] m, y in [-1, 1] m, room for HyQ standing at x = 0 and a few metres of walking."""


def scenario_parameters(name: str) -> tuple[str, ...]:
    """The keyword parameters :func:`scenario` accepts for ``name``."""
    kind = _kind(name)
    own = tuple(f.name for f in fields(kind))
    return own if issubclass(kind, Terrain) else own + tuple(RASTER_DEFAULTS)


def scenario(name: str, **params) -> Terrain:
    """The built-in terrain ``name`` (one of ``SCENARIOS``) with keyword parameters ``params``.

    flat, stairs and gap are analytic (exact risers and walls); stepping_stones and rough are
    :class:`~footholds.terrain.heightmap.HeightMap` s sampled on the ``RASTER_DEFAULTS`` grid
    unless ``resolution_m``, ``x_range_m`` or ``y_range_m`` are given.

    Raises:
        ProblemError: unknown scenario (field "scenario"), unknown parameter (field "scenario",
            listing the allowed ones) or an invalid value (field = the parameter's name).
    """
    kind = _kind(name)
    _check_parameters(name, params, scenario_parameters(name))
    if issubclass(kind, Terrain):
        return kind(**params)
    raster = {key: params.pop(key) for key in RASTER_DEFAULTS if key in params}
    return scenario_heightmap(name, **raster, **params)


def scenario_heightmap(name: str, resolution_m: float = 0.02, x_range_m=(-1.0, 3.0), y_range_m=(-1.0, 1.0), **params):
    """A :class:`~footholds.terrain.heightmap.HeightMap` of any scenario: its exact height
    sampled at the cell centres of the given grid (risers and walls become one-cell ramps).

    Raises:
        ProblemError: as :func:`scenario`, or a bad grid (field = the grid argument's name).
    """
    kind = _kind(name)
    _check_parameters(name, params, tuple(f.name for f in fields(kind)))
    field = kind(**params)
    # A height field with a friction coefficient (a field of it): the map's friction layer.
    friction = field.friction if "friction" in {f.name for f in fields(kind)} else None
    friction = getattr(field, "friction_at", friction)  # (one that varies: sampled per cell)
    return HeightMap.from_function(field.height, x_range_m, y_range_m, resolution_m, name=name, friction_layer=friction)


def _kind(name: str) -> type:
    if not isinstance(name, str) or name not in _SCENARIO_TYPES:
        raise ProblemError("scenario", f"unknown terrain scenario {name!r}; allowed: {list(SCENARIOS)}")
    return _SCENARIO_TYPES[name]


def _check_parameters(name: str, params: dict, allowed: tuple[str, ...]) -> None:
    if unknown := sorted(set(params) - set(allowed)):
        raise ProblemError("scenario", f"unknown parameters {unknown} for {name!r}; allowed: {list(allowed)}")
