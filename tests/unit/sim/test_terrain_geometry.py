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


def test_a_friction_layer_splits_the_height_field_into_fields_whose_union_is_the_surface():
    stones = scenario("tilted_stones", friction=0.6, friction_range=(0.3, 0.5), seed=2)
    pieces = terrain_geometry(stones, (-1.0, 3.0), (-1.0, 1.0))
    whole = terrain_geometry(
        scenario("tilted_stones", friction=0.6, seed=2, friction_range=None), (-1.0, 3.0), (-1.0, 1.0)
    )
    (single,) = whole
    assert single.friction == 0.6  # one coefficient: one field that carries it
    assert len(pieces) > 10 and len({p.friction for p in pieces}) == len(pieces)
    union = np.full(single.heights_m.shape, -np.inf)
    for piece in pieces:
        i0 = int(np.searchsorted(single.y_m, piece.y_m[0] - 1e-9))
        j0 = int(np.searchsorted(single.x_m, piece.x_m[0] - 1e-9))
        ny, nx = piece.heights_m.shape
        window = union[i0 : i0 + ny, j0 : j0 + nx]
        np.maximum(window, piece.heights_m, out=window)
        assert np.all(piece.heights_m <= single.heights_m[i0 : i0 + ny, j0 : j0 + nx] + 1e-12)  # never above
        x, y = np.meshgrid(piece.x_m, piece.y_m)
        own = stones.friction(x, y) == piece.friction
        np.testing.assert_array_equal(piece.heights_m[own], single.heights_m[i0 : i0 + ny, j0 : j0 + nx][own])
    np.testing.assert_array_equal(union, single.heights_m)
