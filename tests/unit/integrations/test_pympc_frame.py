"""The map frame: the caller's cell (r, c) at x = s (h - r), y = s (h - c), maps reversed."""

from __future__ import annotations

import numpy as np

from footholds.integrations.pympc_frame import BeyondPatch, map_terrain, patch_cell, to_caller
from footholds.selection import PatchGrid


def test_the_callers_cells_are_the_patch_cells_reversed_with_their_heights():
    n, spacing_m = 7, 0.04
    heights = np.arange(n * n, dtype=float).reshape(n, n) / 100.0  # caller's rows front to back
    terrain = map_terrain(heights, spacing_m, 1.0, BeyondPatch.BORDER)
    cells_w = PatchGrid(np.zeros(3), n, spacing_m).cells_w(terrain)
    for r in range(n):
        for c in range(n):
            i, j = patch_cell(r, c, n)
            np.testing.assert_allclose(cells_w[i, j], [spacing_m * (3 - r), spacing_m * (3 - c), heights[r, c]])
            assert patch_cell(i, j, n) == (r, c)
    np.testing.assert_allclose(to_caller(cells_w[..., 2]), heights)


def test_the_ground_beyond_the_grid_continues_or_is_unknown():
    heights = np.zeros((3, 3))
    border = map_terrain(heights, 0.04, 0.5, BeyondPatch.BORDER)
    unknown = map_terrain(heights, 0.04, 0.5, BeyondPatch.UNKNOWN)
    assert border.known_cells.all() and unknown.known_cells.sum() == 9
    assert float(border.height(0.4, -0.4)) == float(unknown.height(0.4, -0.4)) == 0.0
