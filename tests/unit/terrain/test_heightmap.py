"""Grid heightmaps: bilinear height, normals, slope, roughness, edges, and their validation."""

import math

import numpy as np
import pytest

from footholds import ProblemError
from footholds.terrain import HeightMap, StairsTerrain, Terrain, scenario, scenario_heightmap
from helpers import random_points

RESOLUTION_M = 0.02


STAIRS = StairsTerrain()


def plane_map(slope_x=0.3, slope_y=-0.2, offset_m=0.1, shape=(41, 61), origin=(-0.5, -0.4)):
    """A map of the plane z = offset + slope_x * x + slope_y * y."""
    y, x = np.indices(shape) * RESOLUTION_M
    x, y = x + origin[0], y + origin[1]
    return HeightMap(offset_m + slope_x * x + slope_y * y, RESOLUTION_M, origin)


# ---- point queries ----------------------------------------------------------------------


def test_bilinear_height_is_exact_at_cell_centres_and_linear_between_them():
    heights = np.random.default_rng(0).uniform(-0.1, 0.1, (5, 7))
    m = HeightMap(heights, 0.1, (1.0, -2.0))
    x, y = np.meshgrid(m.x_m, m.y_m)
    np.testing.assert_allclose(m.height(x, y), heights, atol=1e-12)
    t = np.linspace(0.0, 1.0, 11)
    along_x = m.height(m.x_m[2] + 0.1 * t, m.y_m[3])
    np.testing.assert_allclose(along_x, heights[3, 2] + t * (heights[3, 3] - heights[3, 2]), atol=1e-12)
    along_y = m.height(m.x_m[4], m.y_m[1] + 0.1 * t)
    np.testing.assert_allclose(along_y, heights[1, 4] + t * (heights[2, 4] - heights[1, 4]), atol=1e-12)


def test_a_plane_map_reproduces_the_plane_everywhere():
    m = plane_map()
    x, y = random_points(m)
    np.testing.assert_allclose(m.height(x, y), 0.1 + 0.3 * x - 0.2 * y, atol=1e-12)


def test_normals_of_a_tilted_plane_equal_the_plane_normal():
    m = plane_map(slope_x=0.3, slope_y=-0.2)
    x, y = random_points(m)
    expected = np.array([-0.3, 0.2, 1.0]) / math.sqrt(1 + 0.3**2 + 0.2**2)
    np.testing.assert_allclose(m.normal(x, y), np.broadcast_to(expected, (x.size, 3)), atol=1e-12)


@pytest.mark.parametrize("heading_rad", [0.0, 0.7, 2.0, -2.5])
def test_slope_of_a_30_degree_plane_is_30_degrees_whatever_its_heading(heading_rad):
    rise = math.tan(math.radians(30.0))
    m = plane_map(rise * math.cos(heading_rad), rise * math.sin(heading_rad))
    x, y = random_points(m)
    np.testing.assert_allclose(np.degrees(m.slope_rad(x, y)), 30.0, atol=1e-9)


def test_flat_map_normals_point_up_and_slope_is_zero():
    m = scenario_heightmap("flat")
    x, y = random_points(m)
    np.testing.assert_allclose(m.normal(x, y), np.broadcast_to([0.0, 0.0, 1.0], (x.size, 3)))
    np.testing.assert_array_equal(m.slope_rad(x, y), 0.0)


def test_queries_are_vectorized_and_broadcast_like_numpy():
    m = scenario("rough")
    x = np.linspace(0.0, 2.5, 12).reshape(3, 4)
    y = np.linspace(-0.5, 0.5, 4)
    for query in (m.height, m.edge_distance, m.slope_rad):
        out = query(x, y)
        assert out.shape == (3, 4)
        assert out[1, 2] == query(x[1, 2], y[2])
    assert m.normal(x, y).shape == (3, 4, 3)
    for window_query in (m.roughness_m, m.height_range_m):
        out = window_query(x, y, 0.06)
        assert out.shape == (3, 4) and out[2, 1] == pytest.approx(window_query(x[2, 1], y[1], 0.06), rel=1e-9)
    assert np.ndim(m.height(1.0, 0.0)) == 0


# ---- window queries ---------------------------------------------------------------------


def brute_force_window(m, x, y, radius_m):
    """Heights and local coordinates of the window cells of one point, cut at the border."""
    k = math.floor(radius_m / m.resolution_m + 1e-9)
    i = round((y - m.origin_xy_m[1]) / m.resolution_m)
    j = round((x - m.origin_xy_m[0]) / m.resolution_m)
    rows = range(max(i - k, 0), min(i + k + 1, m.shape[0]))
    cols = range(max(j - k, 0), min(j + k + 1, m.shape[1]))
    cells = [(r, c) for r in rows for c in cols]
    return np.array([m.heights_m[r, c] for r, c in cells]), np.array(cells, dtype=float) * m.resolution_m


@pytest.mark.parametrize("slopes", [(0.0, 0.0), (0.5, -0.3), (-1.5, 2.0)])
@pytest.mark.parametrize("radius_m", [0.02, 0.05, 0.14])
def test_roughness_is_zero_on_any_plane_even_where_the_window_is_cut_by_the_border(slopes, radius_m):
    m = plane_map(*slopes)
    x, y = random_points(m)
    (x_lo, x_hi), (y_lo, y_hi) = m.bounds
    x, y = np.append(x, [x_lo, x_hi, x_lo]), np.append(y, [y_lo, y_hi, y_hi])  # corners
    np.testing.assert_allclose(m.roughness_m(x, y, radius_m), 0.0, atol=1e-9)


def test_roughness_is_positive_on_bumps_and_matches_a_direct_plane_fit():
    m = scenario("rough", amplitude_m=0.05, wavelength_m=0.2)
    x, y = random_points(m, count=40)
    x = np.clip(x, 0.9, None)  # on the bumps, past the flat start
    roughness = m.roughness_m(x, y, 0.1)
    assert np.all(roughness > 1e-5)
    for xi, yi, rough in zip(x, y, roughness):
        heights, yx = brute_force_window(m, xi, yi, 0.1)
        design = np.column_stack([np.ones(len(heights)), yx])
        residual = heights - design @ np.linalg.lstsq(design, heights, rcond=None)[0]
        assert rough == pytest.approx(math.sqrt(np.mean(residual**2)), rel=1e-9, abs=1e-12)


def test_height_range_is_the_highest_minus_the_lowest_cell_in_the_window():
    m = scenario("rough")
    x, y = random_points(m, count=50)
    (x_lo, _), (y_lo, _) = m.bounds
    x, y = np.append(x, x_lo), np.append(y, y_lo)
    for xi, yi, spread in zip(x, y, m.height_range_m(x, y, 0.1)):
        heights, _ = brute_force_window(m, xi, yi, 0.1)
        assert spread == pytest.approx(heights.max() - heights.min(), abs=1e-15)


def test_window_smaller_than_a_cell_is_rejected():
    with pytest.raises(ProblemError) as error:
        plane_map().roughness_m(0.0, 0.0, 0.5 * RESOLUTION_M)
    assert error.value.field == "radius_m" and "3 x 3" in error.value.reason


# ---- edges --------------------------------------------------------------------------------


def test_edge_distance_is_zero_at_a_rasterized_riser_and_within_a_cell_of_the_analytic_one():
    m = HeightMap.from_terrain(STAIRS, (-1.0, 3.0), (-0.5, 0.5), RESOLUTION_M)
    np.testing.assert_array_equal(m.edge_distance(STAIRS.risers_x_m, 0.1), 0.0)
    x, y = random_points(m, count=300)
    analytic = STAIRS.edge_distance(x, y)
    gridded = m.edge_distance(x, y)
    assert np.all(gridded <= analytic + 1e-9)  # conservative: both cells of a jump are edges
    assert np.all(analytic - gridded <= RESOLUTION_M + 1e-9)


def test_maps_without_height_jumps_have_no_edges():
    for m in (plane_map(0.5, 0.5), scenario("rough"), scenario_heightmap("flat")):
        assert not m.edge_cells.any()
        assert np.all(np.isinf(m.edge_distance(*random_points(m, count=20))))


def test_edge_threshold_decides_which_jumps_are_edges():
    heights = np.zeros((4, 6))
    heights[:, 3:] = 0.03
    assert HeightMap(heights, 0.1).edge_cells[:, 2:4].all()
    assert not HeightMap(heights, 0.1, edge_threshold_m=0.05).edge_cells.any()


# ---- the map's domain ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "x, y, field",
    [
        (3.01, 0.0, "x"),
        (-1.2, 0.0, "x"),
        (0.0, 1.5, "y"),
        (0.0, -1.01, "y"),
        ([0.0, 5.0], 0.0, "x"),
        (float("nan"), 0.0, "x"),
    ],
)
def test_off_map_queries_raise_naming_the_coordinate_and_the_map_extent(x, y, field):
    m = scenario_heightmap("stairs")
    np.testing.assert_allclose(m.bounds, [[-1.0, 3.0], [-1.0, 1.0]], atol=1e-12)
    for query in (m.height, m.normal, m.edge_distance, m.slope_rad, lambda x, y: m.roughness_m(x, y, 0.1)):
        with pytest.raises(ProblemError) as error:
            query(x, y)
        assert error.value.field == field
    if not np.isnan(np.sum(x)):
        assert "off the map" in error.value.reason and "x in [-1, 3]" in error.value.reason


def test_the_map_answers_up_to_its_outermost_cell_centres():
    m = scenario_heightmap("stairs")
    (x_lo, x_hi), (y_lo, y_hi) = m.bounds
    np.testing.assert_array_equal(m.height([x_lo, x_hi], [y_lo, y_hi]), [0.0, 0.0])


# ---- construction and transforms ----------------------------------------------------------


def test_from_terrain_samples_the_analytic_stairs_at_cell_centres():
    m = HeightMap.from_terrain(STAIRS, (-1.0, 3.0), (-1.0, 1.0), RESOLUTION_M)
    assert m.shape == (101, 201) and m.name == "stairs" and isinstance(m, Terrain)
    x, y = np.meshgrid(m.x_m, m.y_m)
    np.testing.assert_array_equal(m.heights_m, STAIRS.height(x, y))
    np.testing.assert_allclose(m.height(x, y), STAIRS.height(x, y), atol=1e-12)


def test_from_terrain_covers_ranges_that_are_not_a_multiple_of_the_resolution():
    m = HeightMap.from_terrain(STAIRS, (0.0, 0.05), (0.0, 0.1), RESOLUTION_M)
    assert m.shape == (6, 4) and m.bounds[0][1] >= 0.05


def test_mirrored_y_mirrors_heights_normals_and_edges():
    m = scenario("stepping_stones", y_range_m=(-0.7, 1.0)).shifted(dy_m=0.05)
    mirror = m.mirrored_y()
    assert mirror.bounds[1] == pytest.approx((-m.bounds[1][1], -m.bounds[1][0]))
    x, y = random_points(m)
    np.testing.assert_allclose(mirror.height(x, -y), m.height(x, y), atol=1e-12)
    np.testing.assert_allclose(mirror.edge_distance(x, -y), m.edge_distance(x, y), atol=1e-12)
    np.testing.assert_allclose(mirror.normal(x, -y), m.normal(x, y) * [1.0, -1.0, 1.0], atol=1e-12)
    assert mirror.mirrored_y() == m


def test_shifted_translates_the_map():
    m = scenario("rough")
    moved = m.shifted(0.3, -0.1, 0.05)
    x, y = random_points(m)
    x, y = np.clip(x, None, 2.6), np.clip(y, -0.8, None)
    np.testing.assert_allclose(moved.height(x + 0.3, y - 0.1), m.height(x, y) + 0.05, atol=1e-12)


def test_heightmaps_are_frozen_read_only_copies_and_compare_by_value():
    heights = np.zeros((3, 3))
    m = HeightMap(heights, 0.1)
    heights[0, 0] = 1.0
    assert m.heights_m[0, 0] == 0.0
    with pytest.raises(ValueError):
        m.heights_m[0, 0] = 1.0
    with pytest.raises(AttributeError):
        m.resolution_m = 0.2  # type: ignore[misc]
    assert m == HeightMap(np.zeros((3, 3)), 0.1) and hash(m) == hash(HeightMap(np.zeros((3, 3)), 0.1))
    assert m != HeightMap(np.zeros((3, 3)), 0.2)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(heights_m=np.zeros(5)), "heights_m"),
        (dict(heights_m=np.zeros((1, 5))), "heights_m"),
        (dict(heights_m=np.array([[0.0, np.inf], [0.0, 0.0]])), "heights_m"),
        (dict(heights_m=np.full((2, 2), np.nan)), "heights_m"),  # no known cell
        (dict(heights_m="ab"), "heights_m"),
        (dict(resolution_m=0.0), "resolution_m"),
        (dict(resolution_m=-0.02), "resolution_m"),
        (dict(resolution_m=float("inf")), "resolution_m"),
        (dict(origin_xy_m=(0.0,)), "origin_xy_m"),
        (dict(origin_xy_m=(0.0, float("nan"))), "origin_xy_m"),
        (dict(edge_threshold_m=0.0), "edge_threshold_m"),
        (dict(name=""), "name"),
    ],
)
def test_invalid_heightmaps_are_rejected_by_field(kwargs, field):
    arguments = dict(heights_m=np.zeros((3, 3)), resolution_m=0.02) | kwargs
    with pytest.raises(ProblemError) as error:
        HeightMap(**arguments)
    assert error.value.field == field


def test_from_terrain_rejects_bad_grids_by_name():
    for kwargs, field in [
        (dict(x_range_m=(1.0, 0.0)), "x_range_m"),
        (dict(y_range_m=(0.0,)), "y_range_m"),
        (dict(resolution_m=0.0), "resolution_m"),
        (dict(resolution_m=1e-6), "resolution_m"),
    ]:
        arguments = dict(x_range_m=(0.0, 1.0), y_range_m=(0.0, 1.0), resolution_m=0.02) | kwargs
        with pytest.raises(ProblemError) as error:
            HeightMap.from_terrain(STAIRS, **arguments)
        assert error.value.field == field
    with pytest.raises(ProblemError) as error:
        HeightMap.from_terrain("stairs", (0, 1), (0, 1), 0.02)
    assert error.value.field == "terrain"


def test_footholds_planned_on_rasterized_stairs_are_within_a_cell_of_the_analytic_ones():
    from footholds.gait import gait_by_name
    from footholds.planning import plan_setup
    from footholds.robot import hyq

    def footholds(terrain):
        setup = plan_setup(hyq(), gait_by_name("crawl"), terrain, velocity_w=(0.05, 0.0), start_base_xy=(0.3, 0.0))
        return np.array([event.foothold_w for event in setup.footholds])

    np.testing.assert_allclose(footholds(scenario_heightmap("stairs")), footholds(STAIRS), atol=RESOLUTION_M + 1e-9)


def test_a_friction_layer_is_one_value_or_one_per_cell_and_moves_with_the_map():

    heights = np.zeros((3, 4))
    assert np.isnan(HeightMap(heights, 0.1).friction(0.1, 0.1)) and HeightMap(heights, 0.1).lowest_friction is None
    uniform = HeightMap(heights, 0.1, friction_layer=0.45)
    assert uniform.friction(0.25, 0.1) == 0.45 and uniform.lowest_friction == 0.45
    layer = np.full((3, 4), 0.8)
    layer[2, 3] = 0.3  # the cell centred at (0.3, 0.2)
    cells = HeightMap(heights, 0.1, friction_layer=layer)
    assert cells.friction(0.29, 0.19) == 0.3 and cells.friction(0.0, 0.0) == 0.8 and cells.lowest_friction == 0.3
    assert cells.shifted(1.0, 0.0).friction(1.3, 0.2) == 0.3
    assert cells.mirrored_y().friction(0.3, -0.2) == 0.3
    for bad in (0.0, -1.0, np.zeros((3, 4)), np.ones((2, 2))):
        with pytest.raises(ProblemError, match="friction_layer"):
            HeightMap(heights, 0.1, friction_layer=bad)


def test_unknown_cells_are_filled_from_the_nearest_known_and_reported_where_queried():
    heights = np.zeros((12, 14))
    heights[:, 8:] = 0.10  # a 10 cm step at x = 0.15 m (between columns 7 and 8)
    heights[4:7, 3:6] = np.nan  # a hole on the low side
    m = HeightMap(heights, 0.02)
    assert np.array_equal(m.known_cells, ~np.isnan(heights)) and not m.known_cells.flags.writeable
    assert np.all(np.isfinite(m.filled_heights_m)) and np.array_equal(m.filled_heights_m[4:7, 3:6], np.zeros((3, 3)))
    x, y = np.meshgrid(np.linspace(0.0, 0.26, 27), np.linspace(0.0, 0.22, 23))
    for query in (m.height(x, y), m.normal(x, y), m.slope_rad(x, y), m.edge_distance(x, y)):
        assert np.all(np.isfinite(query))  # no NaN spreads
    assert np.all(np.isfinite(m.roughness_m(x, y, 0.02))) and np.all(np.isfinite(m.height_range_m(x, y, 0.02)))
    assert m.roughness_m(0.08, 0.10, 0.02) == pytest.approx(0.0)  # the filled hole is as flat as around it
    assert not m.edge_cells[4:7, 2:7].any()  # filling adds no edge at the hole's border; the step's remain
    assert m.edge_cells[:, 7].all() and m.edge_cells[:, 8].all()
    centre_of_hole, beside, far = (0.08, 0.10), (0.02, 0.10), (0.02, 0.20)
    known = m.known_within(*np.transpose([centre_of_hole, beside, far]), 0.03)
    assert known.tolist() == [False, False, True]  # 0.02 + 0.03 reaches column 3 (x = 0.06 m)
    assert m.known_within(0.02, 0.10, 0.01).item()  # a smaller footprint stays clear of it
    assert HeightMap(np.zeros((3, 3)), 0.02).known_within(0.02, 0.02, 1.0).item()  # nothing unknown
    assert "9 unknown cells" in repr(m) and m == HeightMap(heights, 0.02)  # NaN equals NaN here
