"""The colour of each cell of a patch, by the layer the viewer shows: a geometric mask, safe,
feasible or the cost (the patch.json contract, docs/file-formats.md)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ...errors import ProblemError

PASS_RGB = (46, 160, 67)
"""A cell that passes the layer's check (green)."""
FAIL_RGB = (214, 39, 40)
"""A cell that fails it (red)."""
UNCHECKED_RGB = (150, 150, 150)
"""A cell the dynamic check did not evaluate (grey)."""
INFEASIBLE_RGB = (20, 20, 20)
"""An evaluated, infeasible cell on the cost layer (black, as in patch.png)."""

COST_STOPS_RGB = np.array([(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)], dtype=float)
"""Viridis at 0, 1/4, 1/2, 3/4, 1: the cost layer runs from the cheapest cell (purple) to the dearest
(yellow), as the cost map of patch.png."""

DYNAMIC_LAYERS = ("safe", "feasible", "cost")
"""The layers every patch has; each geometric mask of ``masks`` is a layer too."""


def cell_layers(patch: Mapping) -> tuple[str, ...]:
    """The layers of ``patch`` (a patch.json object): safe, feasible, cost, then each mask."""
    return DYNAMIC_LAYERS + tuple(patch["masks"])


def cell_colors(patch: Mapping, layer: str) -> np.ndarray:
    """The (rows, columns, 3) uint8 colours of the cells of ``patch`` on ``layer``.

    ``safe`` and a mask: :data:`PASS_RGB` where the cell passes, :data:`FAIL_RGB` where it fails.
    ``feasible``: pass or fail where evaluated, :data:`UNCHECKED_RGB` elsewhere. ``cost``: the
    feasible cells on :data:`COST_STOPS_RGB`, normalized from the patch's lowest cost to its
    highest; evaluated infeasible cells :data:`INFEASIBLE_RGB`, unevaluated ones grey.
    """
    if layer not in cell_layers(patch):
        raise ProblemError("layer", f"must be one of {list(cell_layers(patch))}, got {layer!r}")
    if layer == "cost":
        return _cost_colors(patch)
    source = {"safe": patch["safe"], "feasible": patch["feasible"]}.get(layer)
    passes = np.asarray(patch["masks"][layer] if source is None else source, dtype=bool)
    out = np.where(passes[..., None], np.array(PASS_RGB), np.array(FAIL_RGB))
    if layer == "feasible":
        out = np.where(np.asarray(patch["evaluated"], dtype=bool)[..., None], out, np.array(UNCHECKED_RGB))
    return out.astype(np.uint8)


def cost_color(fraction) -> np.ndarray:
    """The colour(s) of cost fraction(s) in [0, 1] (0 the cheapest), (..., 3) uint8, piecewise linear
    between :data:`COST_STOPS_RGB`."""
    f = np.clip(np.asarray(fraction, dtype=float), 0.0, 1.0)
    knots = np.linspace(0.0, 1.0, len(COST_STOPS_RGB))
    channels = [np.interp(f, knots, COST_STOPS_RGB[:, c]) for c in range(3)]
    return np.round(np.stack(channels, axis=-1)).astype(np.uint8)


def _cost_colors(patch: Mapping) -> np.ndarray:
    cost = np.array([[np.nan if c is None else float(c) for c in row] for row in patch["cost"]])
    evaluated = np.asarray(patch["evaluated"], dtype=bool)
    out = np.where(evaluated[..., None], np.array(INFEASIBLE_RGB), np.array(UNCHECKED_RGB)).astype(np.uint8)
    finite = np.isfinite(cost)
    if finite.any():
        low, high = float(cost[finite].min()), float(cost[finite].max())
        fraction = (cost - low) / (high - low) if high > low else np.zeros_like(cost)
        out[finite] = cost_color(fraction[finite])
    return out
