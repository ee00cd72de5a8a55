"""The built-in terrain scenarios: flat ground, the paper's stairs, gaps, stepping stones, rough ground."""

import numpy as np
import pytest

from footholds import ProblemError
from footholds.terrain import (
    SCENARIOS,
    FlatTerrain,
    GapTerrain,
    HeightMap,
    NarrowStones,
    StairsTerrain,
    Terrain,
    TiltedStones,
    scenario,
    scenario_heightmap,
)
from helpers import random_points

RESOLUTION_M = 0.02


STAIRS = StairsTerrain()


RISERS_X = (0.8, 1.1, 1.7, 2.0)  # start, + tread, + landing, + tread


HYQ_FEET_XY = np.array([[0.37, 0.32], [0.37, -0.32], [-0.37, 0.32], [-0.37, -0.32]])


def test_scenarios_name_flat_and_stairs():
    assert SCENARIOS[:2] == ("flat", "stairs")
    assert isinstance(scenario("flat"), FlatTerrain) and scenario("flat").name == "flat"
    assert scenario("stairs") == STAIRS and STAIRS.name == "stairs"
    assert isinstance(STAIRS, Terrain)


def test_stairs_climb_two_steps_to_the_landing_and_come_back_down():
    x = np.array([-1.0, 0.79, 0.81, 1.09, 1.11, 1.4, 1.69, 1.71, 1.99, 2.01, 5.0])
    expected = [0.0, 0.0, 0.08, 0.08, 0.16, 0.16, 0.16, 0.08, 0.08, 0.0, 0.0]
    np.testing.assert_allclose(STAIRS.height(x, 0.0), expected, atol=1e-12)


def test_risers_sit_at_the_step_edges_and_each_changes_the_height_by_one_step():
    np.testing.assert_allclose(STAIRS.risers_x_m, RISERS_X, atol=1e-12)
    eps = 1e-6
    jumps = STAIRS.height(np.add(RISERS_X, eps), 0.0) - STAIRS.height(np.subtract(RISERS_X, eps), 0.0)
    np.testing.assert_allclose(jumps, [0.08, 0.08, -0.08, -0.08], atol=1e-12)


def test_height_on_a_riser_is_the_level_beyond_it():
    np.testing.assert_allclose(STAIRS.height(STAIRS.risers_x_m, 0.0), [0.08, 0.16, 0.08, 0.0], atol=1e-12)


def test_edge_distance_is_zero_at_a_riser_and_grows_away_from_it():
    np.testing.assert_allclose(STAIRS.edge_distance(np.array(RISERS_X), 0.3), 0.0, atol=1e-12)
    offsets = np.linspace(0.0, 0.14, 15)  # less than half of the shortest tread
    for riser in RISERS_X:
        for sign in (1.0, -1.0):
            d = STAIRS.edge_distance(riser + sign * offsets, 0.0)
            np.testing.assert_allclose(d, offsets, atol=1e-12)
    far = STAIRS.edge_distance(np.array([-10.0, 10.0]), 0.0)
    np.testing.assert_allclose(far, [10.8, 8.0], atol=1e-12)


def test_normals_are_unit_and_point_up():
    x, y = np.meshgrid(np.linspace(0.0, 2.5, 26), np.linspace(-1.0, 1.0, 5))
    for terrain in (STAIRS, FlatTerrain(0.2)):
        n = terrain.normal(x, y)
        assert n.shape == x.shape + (3,)
        np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0)
        np.testing.assert_allclose(n[..., 2], 1.0)


def test_queries_are_vectorized_and_broadcast_like_numpy():
    x = np.linspace(0.0, 2.5, 12).reshape(3, 4)
    y = np.linspace(-1.0, 1.0, 4)  # broadcasts against the rows
    for terrain in (STAIRS, FlatTerrain(0.1)):
        heights, distances = terrain.height(x, y), terrain.edge_distance(x, y)
        assert heights.shape == distances.shape == (3, 4)
        assert terrain.normal(x, y).shape == (3, 4, 3)
        for i in range(3):
            for j in range(4):
                assert heights[i, j] == terrain.height(x[i, j], y[j])
                assert distances[i, j] == terrain.edge_distance(x[i, j], y[j])
    assert np.ndim(STAIRS.height(1.0, 0.0)) == 0


def test_stairs_height_does_not_depend_on_y():
    x = np.linspace(0.0, 2.5, 101)
    for y in (-3.0, 0.0, 0.5):
        np.testing.assert_array_equal(STAIRS.height(x, y), STAIRS.height(x, 0.0))


def test_moving_the_stairs_moves_the_height_profile():
    shift = 0.37
    moved = StairsTerrain(start_x_m=STAIRS.start_x_m + shift)
    x = np.linspace(-1.0, 3.0, 401) + 1e-4  # off the risers
    np.testing.assert_allclose(moved.height(x + shift, 0.0), STAIRS.height(x, 0.0), atol=1e-12)
    np.testing.assert_allclose(moved.edge_distance(x + shift, 0.0), STAIRS.edge_distance(x, 0.0), atol=1e-9)


def test_steps_and_treads_follow_their_parameters():
    terrain = scenario(
        "stairs", step_height_m=0.1, tread_m=0.25, steps_up=3, landing_m=0.5, steps_down=1, start_x_m=0.0
    )
    np.testing.assert_allclose(terrain.risers_x_m, [0.0, 0.25, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(
        terrain.height(np.array([-0.1, 0.1, 0.3, 0.7, 1.2]), 0.0), [0.0, 0.1, 0.2, 0.3, 0.2], atol=1e-12
    )


def test_flat_terrain_is_flat_everywhere():
    x, y = np.meshgrid(np.linspace(-5, 5, 11), np.linspace(-5, 5, 11))
    for height in (0.0, -0.3, 1.2):
        terrain = scenario("flat", height_m=height)
        np.testing.assert_array_equal(terrain.height(x, y), height)
        assert np.all(np.isinf(terrain.edge_distance(x, y)))


@pytest.mark.parametrize("name", ["stair", "", "FLAT", 3, None])
def test_unknown_scenario_names_are_rejected_listing_the_allowed_ones(name):
    with pytest.raises(ProblemError) as error:
        scenario(name)
    assert error.value.field == "scenario"
    assert "flat" in error.value.reason and "stairs" in error.value.reason


def test_unknown_scenario_parameters_are_rejected_listing_the_allowed_ones():
    with pytest.raises(ProblemError) as error:
        scenario("stairs", step_height=0.1)
    assert error.value.field == "scenario" and "step_height_m" in error.value.reason


@pytest.mark.parametrize(
    "field, value",
    [
        ("tread_m", 0.0),
        ("tread_m", -0.3),
        ("tread_m", float("nan")),
        ("landing_m", float("inf")),
        ("step_height_m", 0.0),
        ("step_height_m", float("nan")),
        ("steps_up", 0),
        ("steps_up", 1.5),
        ("steps_down", -1),
        ("start_x_m", float("inf")),
        ("steps_up", True),
    ],
)
def test_invalid_stairs_parameters_are_rejected_by_name(field, value):
    with pytest.raises(ProblemError) as error:
        scenario("stairs", **{field: value})
    assert error.value.field == field


def test_invalid_flat_height_is_rejected_by_name():
    with pytest.raises(ProblemError) as error:
        FlatTerrain(float("nan"))
    assert error.value.field == "height_m"


def test_terrains_are_frozen():
    with pytest.raises(AttributeError):
        STAIRS.tread_m = 1.0  # type: ignore[misc]


# ---- scenarios rasterized and the heightmap scenarios --------------------------------------


def test_scenarios_name_every_built_in_terrain():
    assert SCENARIOS == (
        "flat",
        "stairs",
        "gap",
        "stepping_stones",
        "rough",
        "tilted_stones",
        "narrow_stones",
        "high_steps",
    )
    assert isinstance(scenario("gap"), GapTerrain) and isinstance(scenario("high_steps"), StairsTerrain)
    for name in ("stepping_stones", "rough", "tilted_stones", "narrow_stones"):
        assert isinstance(scenario(name), HeightMap) and scenario(name).name == name


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_rasterizes_to_the_default_grid(name):
    m = scenario_heightmap(name)
    assert m.shape == (101, 201) and m.resolution_m == RESOLUTION_M and m.name == name
    np.testing.assert_allclose(m.bounds, [[-1.0, 3.0], [-1.0, 1.0]], atol=1e-12)
    coarse = scenario_heightmap(name, resolution_m=0.05, x_range_m=(0.0, 2.0), y_range_m=(-0.5, 0.5))
    assert coarse.shape == (21, 41)


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_lets_hyq_stand_on_flat_ground_with_its_base_at_the_origin(name):
    terrain = scenario(name)
    x, y = HYQ_FEET_XY.T
    np.testing.assert_array_equal(terrain.height(x, y), 0.0)
    np.testing.assert_allclose(terrain.normal(x, y), np.broadcast_to([0.0, 0.0, 1.0], (4, 3)))
    assert np.all(terrain.edge_distance(x, y) >= 0.2)


def test_rough_is_the_same_map_for_one_seed_and_another_for_another_seed():
    assert scenario("rough", seed=7) == scenario("rough", seed=7)
    assert not np.array_equal(scenario("rough", seed=7).heights_m, scenario("rough", seed=8).heights_m)


def test_rough_bumps_stay_within_the_amplitude_and_do_not_depend_on_the_resolution():
    fine = scenario("rough", amplitude_m=0.05, resolution_m=0.01)
    coarse = scenario("rough", amplitude_m=0.05, resolution_m=0.04)
    assert np.max(np.abs(fine.heights_m)) <= 0.05 and np.ptp(fine.heights_m) > 0.05
    np.testing.assert_allclose(coarse.heights_m, fine.heights_m[::4, ::4], atol=1e-12)
    points = random_points(fine)
    longer_waves = scenario("rough", amplitude_m=0.05, wavelength_m=0.6, resolution_m=0.01)
    assert np.max(longer_waves.slope_rad(*points)) < np.max(fine.slope_rad(*points))


def test_stepping_stones_stand_between_gaps_of_the_given_depth():
    m = scenario("stepping_stones", stone_m=0.2, pitch_m=0.3, gap_depth_m=0.25, stones_x=4, start_x_m=0.5)
    gap_m = 0.1
    stone_centres_x = 0.5 + gap_m + 0.1 + 0.3 * np.arange(4)
    gap_centres_x = 0.5 + 0.5 * gap_m + 0.3 * np.arange(5)
    for y_row in (0.0, 0.3, -0.3):
        np.testing.assert_array_equal(m.height(stone_centres_x, y_row), 0.0)
        np.testing.assert_allclose(m.height(gap_centres_x, y_row), -0.25)
        np.testing.assert_allclose(m.edge_distance(stone_centres_x, y_row), 0.08, atol=RESOLUTION_M + 1e-9)
    np.testing.assert_allclose(m.height(stone_centres_x, 0.15), -0.25)  # between stone rows
    np.testing.assert_array_equal(m.height([0.3, 1.8, 2.5], 0.0), 0.0)  # start and end platforms
    assert m.mirrored_y() == m  # rows centred on y = 0, map symmetric about it


def test_gap_is_a_trench_of_the_given_width_and_depth_analytic_or_rasterized():
    gap = scenario("gap", width_m=0.2, depth_m=0.25, start_x_m=1.0)
    x = np.array([0.9, 1.01, 1.1, 1.19, 1.21, 2.0])
    np.testing.assert_array_equal(gap.height(x, 0.3), [0.0, -0.25, -0.25, -0.25, 0.0, 0.0])
    np.testing.assert_allclose(gap.edge_distance(x, 0.3), [0.1, 0.01, 0.1, 0.01, 0.01, 0.8], atol=1e-12)
    m = scenario_heightmap("gap", width_m=0.2, depth_m=0.25, start_x_m=1.0)
    np.testing.assert_array_equal(m.height([1.1, 2.0], 0.3), [-0.25, 0.0])
    assert np.all(np.abs(m.edge_distance(x, 0.3) - gap.edge_distance(x, 0.3)) <= RESOLUTION_M + 1e-9)


@pytest.mark.parametrize(
    "name, field, value",
    [
        ("gap", "width_m", 0.0),
        ("gap", "depth_m", -0.1),
        ("gap", "start_x_m", float("nan")),
        ("stepping_stones", "stone_m", 0.0),
        ("stepping_stones", "pitch_m", 0.2),
        ("stepping_stones", "gap_depth_m", 0.0),
        ("stepping_stones", "stones_x", 0),
        ("stepping_stones", "stones_x", 2.5),
        ("rough", "amplitude_m", -0.01),
        ("rough", "wavelength_m", 0.0),
        ("rough", "seed", -1),
        ("rough", "seed", 1.5),
        ("rough", "resolution_m", 0.0),
        ("rough", "x_range_m", (2.0, 1.0)),
    ],
)
def test_invalid_scenario_parameters_are_rejected_by_name(name, field, value):
    with pytest.raises(ProblemError) as error:
        scenario(name, **{field: value})
    assert error.value.field == field


def test_grid_parameters_belong_to_heightmap_scenarios_only():
    with pytest.raises(ProblemError) as error:
        scenario("stairs", resolution_m=0.02)
    assert error.value.field == "scenario" and "tread_m" in error.value.reason
    with pytest.raises(ProblemError) as error:
        scenario_heightmap("rough", wavelength=0.3)
    assert error.value.field == "scenario" and "wavelength_m" in error.value.reason


def _disc_max(terrain, x, y, radius_m, rings=40, per_ring=64):
    """The highest of many samples of ``terrain`` within ``radius_m`` of each point (x, y)."""
    r = radius_m * np.sqrt(np.linspace(0.0, 1.0, rings))[:, None]
    angle = 2 * np.pi * np.arange(per_ring) / per_ring
    dx, dy = (r * np.cos(angle)).ravel(), (r * np.sin(angle)).ravel()
    return np.max(terrain.height(x[:, None] + dx, y[:, None] + dy), axis=-1)


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("radius_m", [0.0, 0.01, 0.05, 0.2])
def test_the_height_bound_is_at_or_above_the_ground_anywhere_within_the_radius(name, radius_m):
    terrain = scenario(name)
    x = np.random.default_rng(3).uniform(-0.7, 2.7, 400)
    y = np.random.default_rng(4).uniform(-0.7, 0.7, 400)
    bound = terrain.height_bound(x, y, radius_m)
    assert bound.shape == x.shape and np.all(np.isfinite(bound))
    assert np.all(bound >= _disc_max(terrain, x, y, radius_m) - 1e-12)


def test_the_stairs_height_bound_is_the_highest_level_within_the_radius():
    x = np.linspace(0.5, 2.3, 361)
    bound = STAIRS.height_bound(x, 0.0 * x, 0.05)
    np.testing.assert_array_equal(bound, _disc_max(STAIRS, x, 0.0 * x, 0.05, rings=2, per_ring=4))
    assert STAIRS.height_bound(1.4, 0.0, 0.05) == 0.16 and STAIRS.height_bound(0.74, 0.0, 0.05) == 0.0


def test_a_height_map_knows_no_bound_where_the_disc_leaves_the_map_and_a_terrain_by_default_none():
    m = scenario_heightmap("stairs")  # x in [-1, 3]
    assert m.height_bound(2.99, 0.0, 0.05) == np.inf and np.isfinite(m.height_bound(2.9, 0.0, 0.05))

    class Ramp(Terrain):
        name = "ramp"

        def height(self, x, y):
            return 0.1 * np.asarray(x, dtype=float)

    assert Ramp().height_bound(0.3, 0.0, 0.1) == np.inf


def stone_centres(stones):
    """The centres (x, y) [m] of the tilted stones of every column in the four rows about y = 0."""
    gap = stones.pitch_m - stones.stone_m
    return [
        (stones.start_x_m + gap + k * stones.pitch_m + 0.5 * stones.stone_m, (m + 0.5) * stones.pitch_m)
        for k in range(stones.stones_x)
        for m in (-2, -1, 0, 1)
    ]


def stone_tilts_deg(stones):
    """The tilt [deg] of each stone of :func:`stone_centres`, from its top's slope."""
    tilts = []
    for x, y in stone_centres(stones):
        d = 0.3 * stones.stone_m
        gx = (stones.height(x + d, y) - stones.height(x - d, y)) / (2 * d)
        gy = (stones.height(x, y + d) - stones.height(x, y - d)) / (2 * d)
        tilts.append(float(np.degrees(np.arctan(np.hypot(gx, gy)))))
    return tilts


def test_tilted_stones_tilt_within_the_slope_limit_on_ground_of_their_friction():
    stones = TiltedStones(seed=4, friction=0.35, friction_range=None)
    terrain = scenario("tilted_stones", seed=4, friction=0.35, friction_range=None)
    assert terrain.lowest_friction == 0.35 and np.all(terrain.friction([0.0, 1.5], [0.0, 0.3]) == 0.35)
    for x, y in stone_centres(stones):
        assert abs(stones.height(x, y)) < 1e-12  # the top's plane goes through the centre at z = 0
        assert stones.height(x + 0.5 * stones.pitch_m, y) == -stones.gap_depth_m  # the gap after it
    tilts = stone_tilts_deg(stones)
    assert max(tilts) <= stones.max_tilt_deg + 1e-9 and max(tilts) > 0.5 * stones.max_tilt_deg
    assert len({round(t, 6) for t in tilts}) == len(tilts)  # each stone its own tilt
    assert TiltedStones(seed=5).height(1.0, 0.1) != stones.height(1.0, 0.1)  # another seed, other stones
    assert stones.height(0.0, 0.3) == 0.0 and stones.height(5.0, 0.3) == 0.0  # the platforms


def test_a_least_tilt_keeps_every_stone_between_it_and_the_greatest():
    steep = TiltedStones(seed=4, min_tilt_deg=15.0)
    tilts = stone_tilts_deg(steep)
    assert min(tilts) >= 15.0 - 1e-6 and max(tilts) <= steep.max_tilt_deg + 1e-6
    assert min(stone_tilts_deg(TiltedStones(seed=4))) < 15.0  # without it, some stones are flatter
    with pytest.raises(ProblemError, match="min_tilt_deg"):
        TiltedStones(min_tilt_deg=30.0)  # above max_tilt_deg


def test_tilted_stones_with_a_friction_range_give_each_stone_its_own_coefficient():
    stones = TiltedStones(seed=4, friction=0.7, friction_range=(0.3, 0.5))
    terrain = scenario("tilted_stones", seed=4, friction=0.7, friction_range=(0.3, 0.5))
    own = []
    for x, y in stone_centres(stones):
        d = 0.45 * stones.stone_m  # the whole top has the stone's coefficient
        values = stones.friction_at([x - d, x + d, x, x], [y, y, y - d, y + d])
        assert np.all(values == values[0]) and 0.3 <= values[0] <= 0.5
        assert terrain.friction(x, y) == values[0]  # the map's layer samples it
        own.append(float(values[0]))
        assert stones.friction_at(x + 0.5 * stones.pitch_m, y) == 0.7  # the gap: the ground's
    assert len(set(own)) == len(own)
    assert terrain.friction(0.0, 0.3) == 0.7 and terrain.lowest_friction == pytest.approx(min(own), abs=0.02)
    points = np.meshgrid([0.7, 1.1], [0.1, 0.3])  # the coefficients leave the stones' tops as they were
    assert np.array_equal(stones.height(*points), TiltedStones(seed=4, friction_range=None).height(*points))
    for bad in ((0.5, 0.3), (0.0, 0.4), (0.3,)):
        with pytest.raises(ProblemError, match="friction_range"):
            TiltedStones(friction_range=bad)


def test_narrow_stones_are_flat_topped_jittered_squares_that_never_touch():
    stones = NarrowStones(seed=3)
    centres = []
    for k in range(stones.stones_x):
        for m in (-2, -1, 0, 1):
            cx = stones.start_x_m + (k + 0.5) * stones.pitch_m
            cy = (m + 0.5) * stones.pitch_m
            x, y = np.meshgrid(cx + np.linspace(-0.095, 0.095, 191), cy + np.linspace(-0.095, 0.095, 191))  # its cell
            top = stones.height(x, y) == 0.0
            assert set(np.unique(stones.height(x, y))) <= {0.0, -stones.gap_depth_m}
            width_x, width_y = np.ptp(x[top]), np.ptp(y[top])  # the stone, sampled every 1 mm
            assert width_x == pytest.approx(stones.stone_m, abs=1.1e-3) and width_y == pytest.approx(
                stones.stone_m, abs=1.1e-3
            )
            centre = np.array([x[top].mean(), y[top].mean()])
            assert np.all(np.abs(centre - [cx, cy]) <= stones.jitter_m + 1e-3)  # off its place by the jitter at most
            centres.append(centre)
    assert len({tuple(np.round(c, 4)) for c in centres}) == len(centres)
    assert stones.height(0.0, 0.1) == 0.0 and stones.height(5.0, 0.1) == 0.0  # the platforms
    with pytest.raises(ProblemError, match="jitter_m"):
        NarrowStones(jitter_m=0.06)  # more than half the 10 cm gap: stones could touch


def test_high_steps_are_the_stairs_with_steps_near_the_kinematic_limit():
    steps = scenario("high_steps")
    assert steps.step_height_m == 0.18 and steps.levels_m.max() == pytest.approx(0.36)
    assert isinstance(steps, StairsTerrain) and steps.name == "high_steps"
