"""Analytic terrains: the ground the footholds are placed on (paper Sec. V, stairs scenario).

The paper evaluates footholds while HyQ climbs "two steps of 8 cm each" and descends them again
(Sec. V, "Experiments"). :class:`StairsTerrain` is that scenario as a piecewise-constant height
along world +x: vertical risers at the step edges, horizontal treads between them.

Every terrain answers three vectorized queries at world ``(x, y)`` [m]:

* ``height(x, y)``: ground height [m];
* ``normal(x, y)``: unit ground normal, shape ``(..., 3)``;
* ``edge_distance(x, y)``: horizontal distance [m] to the nearest edge (riser), ``inf`` where
  there is none. The simple foothold generator keeps footholds a margin away from edges with it.

A later grid heightmap implements the same interface (subclass :class:`Terrain`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..validation import MAX_ABS_COORDINATE_M, number

_UP = np.array([0.0, 0.0, 1.0])


def _grid(x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``x`` and ``y`` [m] as float arrays broadcast to one shape."""
    return np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))


class Terrain(ABC):
    """The ground: height, normal and distance to edges at world (x, y), vectorized.

    Subclasses set ``name`` and implement :meth:`height`; the default normal is +z and the
    default terrain has no edges.
    """

    name: str

    @abstractmethod
    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """Ground height [m] at world ``(x, y)`` [m]; the broadcast shape of ``x`` and ``y``."""

    def normal(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """Unit ground normal (world frame) at ``(x, y)``: shape ``broadcast(x, y).shape + (3,)``."""
        x, _ = _grid(x, y)
        return np.broadcast_to(_UP, x.shape + (3,)).copy()

    def edge_distance(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """Horizontal distance [m] from ``(x, y)`` to the nearest edge; ``inf`` without edges."""
        x, _ = _grid(x, y)
        return np.full(x.shape, np.inf)


@dataclass(frozen=True)
class FlatTerrain(Terrain):
    """Horizontal ground at ``height_m`` [m]."""

    name: ClassVar[str] = "flat"
    height_m: float = 0.0

    def __post_init__(self) -> None:
        value = number(self.height_m, "height_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M)
        object.__setattr__(self, "height_m", value)

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = _grid(x, y)
        return np.full(x.shape, self.height_m)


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
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        put("step_height_m", number(self.step_height_m, "step_height_m", low=0.0, low_open=True, high=10.0))
        put("tread_m", number(self.tread_m, "tread_m", low=0.0, low_open=True, high=100.0))
        put("landing_m", number(self.landing_m, "landing_m", low=0.0, low_open=True, high=1000.0))
        put("steps_up", number(self.steps_up, "steps_up", low=1, high=100, integer=True))
        put("steps_down", number(self.steps_down, "steps_down", low=0, high=100, integer=True))
        put("start_x_m", number(self.start_x_m, "start_x_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M))

    @property
    def risers_x_m(self) -> np.ndarray:
        """x [m] of every riser, increasing (read-only)."""
        up = self.start_x_m + self.tread_m * np.arange(self.steps_up)
        top_end = up[-1] + self.landing_m
        down = top_end + self.tread_m * np.arange(self.steps_down)
        risers = np.concatenate([up, down])
        risers.setflags(write=False)
        return risers

    @property
    def levels_m(self) -> np.ndarray:
        """Ground height [m] before the first riser and after each riser: ``len(risers) + 1``."""
        up = self.step_height_m * np.arange(self.steps_up + 1)
        down = self.step_height_m * (self.steps_up - np.arange(1, self.steps_down + 1))
        levels = np.concatenate([up, down])
        levels.setflags(write=False)
        return levels

    def height(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = _grid(x, y)
        return self.levels_m[np.searchsorted(self.risers_x_m, x, side="right")]

    def edge_distance(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        x, _ = _grid(x, y)
        return np.min(np.abs(x[..., None] - self.risers_x_m), axis=-1)


_SCENARIO_TYPES: dict[str, type[Terrain]] = {"flat": FlatTerrain, "stairs": StairsTerrain}
SCENARIOS: tuple[str, ...] = tuple(_SCENARIO_TYPES)


def scenario(name: str, **params) -> Terrain:
    """The built-in terrain ``name`` (one of ``SCENARIOS``) with keyword parameters ``params``.

    Raises:
        ProblemError: unknown scenario (field "scenario"), unknown parameter (field "scenario",
            listing the allowed ones) or an invalid value (field = the parameter's name).
    """
    if not isinstance(name, str) or name not in _SCENARIO_TYPES:
        raise ProblemError("scenario", f"unknown terrain scenario {name!r}; allowed: {list(SCENARIOS)}")
    kind = _SCENARIO_TYPES[name]
    allowed = [f.name for f in fields(kind)]
    if unknown := sorted(set(params) - set(allowed)):
        raise ProblemError("scenario", f"unknown parameters {unknown} for {name!r}; allowed: {allowed}")
    return kind(**params)
