"""Foothold selection block of the paper's pipeline: the reference generator (FRG, Fig. 4) and
the geometric checks (VFA) over a patch of candidate cells around each nominal foothold.

:func:`reference_foothold` places the nominal foothold (keeping a margin from terrain edges);
:func:`evaluate_geometry` labels the cells of a :class:`PatchGrid` by terrain roughness,
kinematic reachability, shin collision and swing collision; :func:`closest_safe_cell` is the
VFA's choice among them. The dynamic evaluation of a patch and the selection rule are in
:mod:`footholds.selection.patch`, the whole pipeline (plan, patch, checks, selection) in
:mod:`footholds.selection.evaluate` (import them explicitly: they use the planner, which uses
this package).
"""

from .geometric import (
    CRITERIA,
    GeometricMaps,
    GeometricSettings,
    closest_safe_cell,
    evaluate_geometry,
    swing_trajectory,
)
from .patch_grid import PatchGrid
from .reference import EDGE_MARGIN_M, GRAVITY_M_S2, away_from_edges, reference_foothold

__all__ = [
    "CRITERIA",
    "EDGE_MARGIN_M",
    "GRAVITY_M_S2",
    "GeometricMaps",
    "GeometricSettings",
    "PatchGrid",
    "away_from_edges",
    "closest_safe_cell",
    "evaluate_geometry",
    "reference_foothold",
    "swing_trajectory",
]
