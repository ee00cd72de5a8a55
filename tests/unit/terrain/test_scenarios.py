"""Analytic terrains: the paper's stairs (two 8 cm steps up, a landing, two down) and flat ground."""

import numpy as np
import pytest

from footholds.errors import ProblemError
from footholds.terrain import SCENARIOS, FlatTerrain, StairsTerrain, Terrain, scenario

STAIRS = StairsTerrain()
RISERS_X = (0.8, 1.1, 1.7, 2.0)  # start, + tread, + landing, + tread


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
    terrain = scenario("stairs", step_height_m=0.1, tread_m=0.25, steps_up=3, landing_m=0.5, steps_down=1,
                       start_x_m=0.0)
    np.testing.assert_allclose(terrain.risers_x_m, [0.0, 0.25, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(terrain.height(np.array([-0.1, 0.1, 0.3, 0.7, 1.2]), 0.0),
                               [0.0, 0.1, 0.2, 0.3, 0.2], atol=1e-12)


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
    [("tread_m", 0.0), ("tread_m", -0.3), ("tread_m", float("nan")), ("landing_m", float("inf")),
     ("step_height_m", 0.0), ("step_height_m", float("nan")), ("steps_up", 0), ("steps_up", 1.5),
     ("steps_down", -1), ("start_x_m", float("inf")), ("steps_up", True)],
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


def test_the_cli_offers_every_scenario():
    from footholds.cli import SCENARIO_NAMES

    assert sorted(SCENARIO_NAMES) == sorted(SCENARIOS)
