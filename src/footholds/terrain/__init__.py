"""Terrain block of the paper's pipeline: the ground the footholds are placed on."""

from .scenarios import SCENARIOS, FlatTerrain, StairsTerrain, Terrain, scenario

__all__ = ["SCENARIOS", "FlatTerrain", "StairsTerrain", "Terrain", "scenario"]
