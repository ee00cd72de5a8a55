"""Foothold selection (paper Fig. 4 and 6): the patch of candidate cells around a nominal
foothold (:mod:`.grid`), the geometric checks over it (VFA, :mod:`.geometric`), the dynamic
evaluation of its safe cells and the selection rule (:mod:`.dynamic`), and the whole pipeline —
plan, patch, checks, selection, re-check (:mod:`.pipeline`). The nominal footholds come from
the reference generator in :mod:`footholds.planning.nominal`.
"""

from ..planning.nominal import (
    EDGE_MARGIN_M,
    GRAVITY_M_S2,
    away_from_edges,
    reference_foothold,
)
from .dynamic import (
    SELECTION_RULES,
    DynamicMaps,
    evaluate_patch,
    select_foothold,
    with_foothold,
)
from .geometric import (
    CRITERIA,
    GeometricMaps,
    GeometricSettings,
    closest_safe_cell,
    evaluate_geometry,
    swing_trajectory,
)
from .grid import PatchGrid
from .pipeline import FootholdPatch, StanceBase, evaluate_foothold_patch

__all__ = [
    "CRITERIA",
    "EDGE_MARGIN_M",
    "GRAVITY_M_S2",
    "SELECTION_RULES",
    "DynamicMaps",
    "FootholdPatch",
    "GeometricMaps",
    "GeometricSettings",
    "PatchGrid",
    "StanceBase",
    "away_from_edges",
    "closest_safe_cell",
    "evaluate_foothold_patch",
    "evaluate_geometry",
    "evaluate_patch",
    "reference_foothold",
    "select_foothold",
    "swing_trajectory",
    "with_foothold",
]
