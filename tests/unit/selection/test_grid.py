"""The patch of candidate cells around a nominal foothold: its layout and its validation."""

import numpy as np
import pytest

from footholds import ProblemError
from footholds.selection import PatchGrid
from footholds.terrain import StairsTerrain

STAIRS = StairsTerrain()  # risers at x = 0.8, 1.1 (up), 1.7, 2.0 (down); 8 cm each


def test_rows_run_along_x_and_columns_along_y_with_the_nominal_at_the_centre():
    grid = PatchGrid((1.0, -0.3, 0.5), cells=5, resolution_m=0.02)
    xy = grid.xy_w
    assert xy.shape == (5, 5, 2) and grid.centre_index == (2, 2)
    np.testing.assert_allclose(xy[2, 2], (1.0, -0.3))
    np.testing.assert_allclose(xy[4, 1], (1.04, -0.32))  # i - h = +2 along x, j - h = -1 along y
    assert grid.nearest_index((1.041, -0.319)) == (4, 1)
    assert grid.nearest_index((1.2, -0.3)) is None
    cells = grid.cells_w(STAIRS)
    np.testing.assert_allclose(cells[..., 2], STAIRS.height(xy[..., 0], xy[..., 1]))


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"cells": 14}, "cells"),
        ({"cells": 0}, "cells"),
        ({"cells": -3}, "cells"),
        ({"resolution_m": 0.0}, "resolution_m"),
        ({"resolution_m": -0.02}, "resolution_m"),
        ({"centre_w": (np.nan, 0.0, 0.0)}, "centre_w"),
        ({"centre_w": (0.0, 0.0)}, "centre_w"),
    ],
)
def test_a_malformed_patch_is_rejected_naming_the_argument(kwargs, field):
    with pytest.raises(ProblemError) as error:
        PatchGrid(**{"centre_w": (0.4, 0.3, 0.0), **kwargs})
    assert error.value.field == field
