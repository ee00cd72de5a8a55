"""The terrain interface every ground implements: height, normal and distance to edges at world
(x, y), vectorized (the analytic scenarios and the grid heightmaps build on it)."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
import numpy.typing as npt

UP = np.array([0.0, 0.0, 1.0])

PATH_SAMPLE_STEP_M = 0.005
"""Largest spacing [m] of the ground samples of :func:`path_terrain_max_m` by default (the swing
trajectories' and the geometric swing check's)."""


def grid(x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``x`` and ``y`` [m] as float arrays broadcast to one shape."""
    return np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))


def path_terrain_max_m(terrain: Terrain, start_w, end_w, step_m: float = PATH_SAMPLE_STEP_M):
    """Highest ``terrain.height`` [m] sampled on the horizontal segment from ``start_w`` to
    ``end_w`` (ends included, at most ``step_m`` apart): a float for one end (3,), one per row
    for ends (C, 3), every segment sampled as densely as the longest."""
    start, ends = np.asarray(start_w, dtype=float), np.asarray(end_w, dtype=float)
    rows = ends.reshape(-1, ends.shape[-1])
    length = float(np.max(np.linalg.norm(rows[:, :2] - start[:2], axis=-1), initial=0.0))
    s = np.linspace(0.0, 1.0, max(2, int(np.ceil(length / step_m)) + 1))[:, None, None]
    xy = start[:2] + s * (rows[None, :, :2] - start[:2])  # (samples, ends, 2)
    highest = np.max(terrain.height(xy[..., 0], xy[..., 1]), axis=0)
    return float(highest[0]) if ends.ndim == 1 else highest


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
        x, _ = grid(x, y)
        return np.broadcast_to(UP, x.shape + (3,)).copy()

    def edge_distance(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """Horizontal distance [m] from ``(x, y)`` to the nearest edge; ``inf`` without edges."""
        x, _ = grid(x, y)
        return np.full(x.shape, np.inf)

    def friction(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """The ground's friction coefficient at ``(x, y)``; NaN where the terrain does not say
        (the default: the planner's and the simulator's own coefficients then apply)."""
        x, _ = grid(x, y)
        return np.full(x.shape, np.nan)

    @property
    def lowest_friction(self) -> float | None:
        """The lowest friction coefficient the terrain reports anywhere, None if it reports none
        (a terrain with a friction layer overrides it)."""
        return None

    def known_within(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """Bool: the ground within ``radius_m`` [m] of ``(x, y)`` (per axis) was measured; True
        everywhere by default (a map with unknown cells overrides it)."""
        x, _ = grid(x, y)
        return np.ones(x.shape, dtype=bool)

    def height_bound(self, x: npt.ArrayLike, y: npt.ArrayLike, radius_m: float) -> np.ndarray:
        """An upper bound [m] of the ground height within ``radius_m`` [m] horizontally of
        ``(x, y)``; ``inf`` where none is known (the default). Collision checks use it to skip
        the points high above the ground before they sample the ground around the rest."""
        x, _ = grid(x, y)
        return np.full(x.shape, np.inf)
