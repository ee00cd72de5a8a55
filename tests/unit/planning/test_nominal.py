"""The foothold reference generator (paper Sec. V, Fig. 4): where each leg's next foothold is planned."""

import math

import numpy as np
import pytest

from footholds import LEGS, ProblemError
from footholds.selection import EDGE_MARGIN_M, GRAVITY_M_S2, reference_foothold
from footholds.terrain import FlatTerrain, StairsTerrain
from helpers import PLANNING_ROBOT as ROBOT

FLAT, STAIRS = FlatTerrain(), StairsTerrain()
FEET_IN_BASE = ROBOT.standing_feet_in_base()


STANCE_S = 3.6


def frg(leg, base_xy, velocity=(0.0, 0.0), terrain=FLAT, **options):
    return reference_foothold(ROBOT, leg, base_xy, velocity, STANCE_S, terrain, **options)


@pytest.mark.parametrize("base_xy", [(0.0, 0.0), (1.3, -0.4)])
def test_reference_foothold_at_rest_on_flat_ground_is_the_standing_foothold(base_xy):
    for leg in LEGS:
        expected = [base_xy[0] + FEET_IN_BASE[leg][0], base_xy[1] + FEET_IN_BASE[leg][1], 0.0]
        np.testing.assert_allclose(frg(leg, base_xy), expected, atol=1e-12)


def test_reference_foothold_moves_half_a_stance_of_commanded_velocity_ahead():
    velocity = np.array([0.3, -0.1])
    for leg in LEGS:
        moved = frg(leg, (0.2, 0.1), velocity) - frg(leg, (0.2, 0.1))
        np.testing.assert_allclose(moved, [*(0.5 * STANCE_S * velocity), 0.0], atol=1e-12)


def test_velocity_error_moves_the_foothold_by_the_capture_point_gain():
    error = np.array([0.2, 0.05])
    moved = frg("LF", (0.0, 0.0), velocity_error_w=error, com_height_m=0.6) - frg("LF", (0.0, 0.0))
    np.testing.assert_allclose(moved[:2], math.sqrt(0.6 / GRAVITY_M_S2) * error, atol=1e-12)


@pytest.mark.parametrize("terrain", [FlatTerrain(0.25), STAIRS])
def test_reference_foothold_lies_on_the_ground(terrain):
    for base_x in np.linspace(-0.5, 2.5, 61):
        for leg in LEGS:
            p = frg(leg, (base_x, 0.1), (0.05, 0.0), terrain)
            assert p[2] == terrain.height(p[0], p[1])


def test_no_reference_foothold_on_the_stairs_lands_within_the_edge_margin_of_a_riser():
    moved = 0
    for base_x in np.linspace(-0.5, 2.5, 301):
        for leg in LEGS:
            nominal = frg(leg, (base_x, 0.0), (0.05, 0.0), edge_margin_m=0.0)
            p = frg(leg, (base_x, 0.0), (0.05, 0.0), STAIRS)
            assert STAIRS.edge_distance(p[0], p[1]) >= EDGE_MARGIN_M
            assert p[1] == nominal[1]  # only x is adjusted
            shift = abs(p[0] - nominal[0])
            assert shift <= EDGE_MARGIN_M + 1e-9  # the closest clear point: treads > 2 margins
            moved += shift > 0
    assert moved > 0


def test_clear_reference_footholds_are_not_moved_and_a_zero_margin_disables_the_rule():
    mid_landing = np.array([1.4, 0.0]) - FEET_IN_BASE["LF"][:2]
    np.testing.assert_allclose(frg("LF", mid_landing, terrain=STAIRS)[:2], [1.4, 0.0], atol=1e-12)
    on_riser = np.array([STAIRS.risers_x_m[0], 0.0]) - FEET_IN_BASE["LF"][:2]
    assert frg("LF", on_riser, terrain=STAIRS, edge_margin_m=0.0)[0] == STAIRS.risers_x_m[0]


def test_a_foothold_near_a_riser_moves_to_the_closest_clear_point_on_its_own_tread():
    riser = STAIRS.risers_x_m[0]
    for dx, expected in ((0.01, riser + EDGE_MARGIN_M), (-0.01, riser - EDGE_MARGIN_M)):
        base = np.array([riser + dx, 0.0]) - FEET_IN_BASE["LF"][:2]
        p = frg("LF", base, terrain=STAIRS)
        assert p[0] == pytest.approx(expected, abs=1e-8)
        assert p[2] == STAIRS.height(riser + dx, 0.0)


@pytest.mark.parametrize(
    "change, field",
    [
        (dict(leg="XX"), "leg"),
        (dict(stance_duration_s=0.0), "stance_duration_s"),
        (dict(velocity_w=(np.nan, 0.0)), "velocity_w"),
        (dict(base_xy_at_touchdown=(1.0,)), "base_xy_at_touchdown"),
        (dict(terrain="flat"), "terrain"),
        (dict(edge_margin_m=-0.1), "edge_margin_m"),
    ],
)
def test_reference_foothold_rejects_bad_arguments_by_name(change, field):
    args = dict(
        robot=ROBOT, leg="LF", base_xy_at_touchdown=(0, 0), velocity_w=(0, 0), stance_duration_s=1.0, terrain=FLAT
    )
    with pytest.raises(ProblemError) as error:
        reference_foothold(**{**args, **change})
    assert error.value.field == field


def test_a_foothold_with_no_clear_ground_near_stays_for_the_geometric_checks():
    from footholds.planning.nominal import EDGE_DETOUR_MAX_M
    from footholds.terrain import NarrowStones

    stones = NarrowStones(jitter_m=0.0)  # 10 cm stones: no point of them is 8 cm from an edge
    middle = stones.start_x_m + 2.5 * stones.pitch_m  # the middle column: platforms 0.5 m away
    base = np.array([middle, 0.3]) - FEET_IN_BASE["LF"][:2]
    assert (
        min(middle - stones.start_x_m, stones.start_x_m + stones.stones_x * stones.pitch_m - middle) > EDGE_DETOUR_MAX_M
    )
    p = frg("LF", base, terrain=scenario_of(stones))
    np.testing.assert_allclose(p[:2], [middle, 0.3], atol=1e-12)  # not walked to a platform
    near = stones.start_x_m + 0.5 * stones.pitch_m  # the first column: the start platform 0.1 m away
    p = frg("LF", np.array([near, 0.3]) - FEET_IN_BASE["LF"][:2], terrain=scenario_of(stones))
    assert p[0] <= stones.start_x_m - EDGE_MARGIN_M + 1e-8  # clear ground within reach: taken


def scenario_of(field):
    from footholds.terrain import HeightMap

    return HeightMap.from_function(field.height, (-1.0, 3.0), (-1.0, 1.0), 0.02)


def test_bisection_in_stages_is_the_sequential_one_to_the_bit():
    from footholds.planning.nominal import bisect

    def sequential(test, blocked, free, steps):
        for _ in range(steps):
            middle = 0.5 * (blocked + free)
            blocked, free = (blocked, middle) if test(np.array([middle]))[0] else (middle, free)
        return free

    calls = []

    def wavy(x):  # not monotone: the staged search must follow the sequential path, not a root
        calls.append(len(x))
        return np.sin(37.0 * x) > 0.0

    rng = np.random.default_rng(3)
    for blocked, free in rng.uniform(-1.0, 1.0, (50, 2)):
        for steps in (1, 5, 6, 40):
            calls.clear()
            staged = bisect(wavy, blocked, free, steps)
            assert len(calls) == -(-steps // 5)  # one call per stage of 5 halvings
            assert staged == sequential(wavy, blocked, free, steps)
