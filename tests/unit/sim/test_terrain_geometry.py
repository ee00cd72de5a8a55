"""The terrain as MuJoCo geometry: boxes whose tops are the terrain's levels."""

import numpy as np

from footholds.sim import terrain_geometry
from footholds.terrain import scenario


def test_stairs_become_one_box_per_level_with_its_height_on_top():
    stairs = scenario("stairs")
    boxes = terrain_geometry(stairs, (-1.0, 4.0), (-1.5, 1.5))
    assert len(boxes) == len(stairs.risers_x_m) + 1
    np.testing.assert_allclose([box.top_m for box in boxes], stairs.levels_m, atol=1e-12)
    lows = [box.center_w[0] - box.half_size_m[0] for box in boxes]
    highs = [box.center_w[0] + box.half_size_m[0] for box in boxes]
    np.testing.assert_allclose(lows[1:], stairs.risers_x_m, atol=1e-12)  # risers are the box faces
    np.testing.assert_allclose(highs[:-1], stairs.risers_x_m, atol=1e-12)
    assert lows[0] == -1.0 and highs[-1] == 4.0
