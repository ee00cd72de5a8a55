"""Terrain block of the paper's pipeline: the ground the footholds are placed on.

The interface (:mod:`.base`), analytic terrains and the built-in scenarios (:mod:`.scenarios`),
grid heightmaps (:mod:`.heightmap`). Loading and saving terrain files is in
:mod:`footholds.io.terrain` (nothing here touches files).
"""

from .base import Terrain, path_terrain_max_m
from .heightmap import DEFAULT_EDGE_THRESHOLD_M, HeightMap
from .scenarios import (
    RASTER_DEFAULTS,
    SCENARIOS,
    FlatTerrain,
    GapTerrain,
    HighSteps,
    NarrowStones,
    RoughBumps,
    StairsTerrain,
    SteppingStones,
    TiltedStones,
    scenario,
    scenario_heightmap,
    scenario_parameters,
)

__all__ = [
    "DEFAULT_EDGE_THRESHOLD_M",
    "RASTER_DEFAULTS",
    "SCENARIOS",
    "FlatTerrain",
    "GapTerrain",
    "HeightMap",
    "HighSteps",
    "NarrowStones",
    "RoughBumps",
    "StairsTerrain",
    "SteppingStones",
    "Terrain",
    "TiltedStones",
    "path_terrain_max_m",
    "scenario",
    "scenario_heightmap",
    "scenario_parameters",
]
