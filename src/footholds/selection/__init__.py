"""Foothold selection block of the paper's pipeline: the reference generator (FRG, Fig. 4).

The geometric checks (VFA) come later; until then :func:`reference_foothold` keeps footholds a
margin away from terrain edges.
"""

from .reference import EDGE_MARGIN_M, GRAVITY_M_S2, away_from_edges, reference_foothold

__all__ = ["EDGE_MARGIN_M", "GRAVITY_M_S2", "away_from_edges", "reference_foothold"]
