"""Geometric foothold checks (VFA) over a patch: roughness, reach, shin and swing collisions."""

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from footholds import ProblemError
from footholds.robot import LEG_NAMES, from_parameters
from footholds.selection import (
    CRITERIA,
    GeometricSettings,
    PatchGrid,
    closest_safe_cell,
    evaluate_geometry,
    reference_foothold,
    swing_trajectory,
)
from footholds.terrain import FlatTerrain, HeightMap, StairsTerrain, Terrain

ROBOT = from_parameters()  # HyQ's numbers


STAIRS = StairsTerrain()  # risers at x = 0.8, 1.1 (up), 1.7, 2.0 (down); 8 cm each


FLAT = FlatTerrain()


CRAWL = {"velocity_w": (0.05, 0.0), "stance_duration_s": 3.0}  # 4 s period, duty 0.75: 0.2 m steps


STEP_M = 0.2


FEET = ROBOT.standing_feet_in_base()


def evaluate_at(leg, cell_x, *, terrain=STAIRS, lift_off_x=None, cells=1, resolution_m=0.02, **kwargs):
    """The patch around ``cell_x`` on ``leg``'s standing y, the base placed as the FRG would place it.

    The base at touch-down is where the reference generator puts this cell's foothold (standing
    offset + half a stance of motion); the swing starts one step behind unless told.
    """
    y = float(FEET[leg][1])
    lift_off_x = cell_x - STEP_M if lift_off_x is None else lift_off_x
    options = {**CRAWL, **kwargs}
    base_x = cell_x - FEET[leg][0] - 0.5 * options["stance_duration_s"] * options["velocity_w"][0]
    grid = PatchGrid((cell_x, y, 0.0), cells=cells, resolution_m=resolution_m)
    lift_off = (lift_off_x, y, float(terrain.height(lift_off_x, y)))
    return evaluate_geometry(
        ROBOT, terrain, leg, grid, lift_off_w=lift_off, base_xy_at_touchdown=(base_x, 0.0), **options
    )


def verdict(maps, criterion, index=(0, 0)) -> bool:
    return bool(maps.masks[criterion][index])


# --- roughness -------------------------------------------------------------------------------


def test_a_cell_on_a_stair_edge_is_rough_and_one_mid_tread_is_not():
    assert not verdict(evaluate_at("RF", 0.80), "roughness")
    assert verdict(evaluate_at("RF", 0.95), "roughness")


def test_cells_closer_to_a_riser_than_the_edge_margin_are_rough():
    maps = evaluate_at("RF", 0.81, cells=15)  # cell x = 0.67 .. 0.95: distances in odd cm
    x = maps.grid.xy_w[:, 0, 0]
    expected = np.abs(x - 0.8) >= GeometricSettings().edge_margin_m
    assert 0 < expected.sum() < expected.size
    np.testing.assert_array_equal(maps.masks["roughness"], np.repeat(expected[:, None], 15, axis=1))


def test_a_rasterized_stair_gives_the_same_roughness_verdicts():
    heightmap = HeightMap.from_terrain(STAIRS, (-0.5, 3.0), (-0.8, 0.8), 0.02)
    assert not verdict(evaluate_at("RF", 0.80, terrain=heightmap), "roughness")
    assert verdict(evaluate_at("RF", 0.95, terrain=heightmap), "roughness")


@dataclass(frozen=True)
class Ramp(Terrain):
    """A plane rising along +x at ``angle_rad``."""

    name: ClassVar[str] = "ramp"
    angle_rad: float = 0.0

    def height(self, x, y):
        x, _ = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return math.tan(self.angle_rad) * x

    def normal(self, x, y):
        x, _ = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return np.broadcast_to([-math.sin(self.angle_rad), 0.0, math.cos(self.angle_rad)], x.shape + (3,)).copy()


@dataclass(frozen=True)
class UnmarkedStep(Terrain):
    """An 8 cm step at x = 0.8 that the terrain does not report as an edge."""

    name: ClassVar[str] = "unmarked step"

    def height(self, x, y):
        x, _ = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return np.where(x >= 0.8, 0.08, 0.0)


def test_ground_steeper_than_the_slope_limit_is_rough():
    assert verdict(evaluate_at("RF", 0.4, terrain=Ramp(math.radians(20.0))), "roughness")
    assert not verdict(evaluate_at("RF", 0.4, terrain=Ramp(math.radians(40.0))), "roughness")


def test_a_step_the_terrain_does_not_report_is_caught_by_the_footprint_height_range():
    assert not verdict(evaluate_at("RF", 0.79, terrain=UnmarkedStep()), "roughness")
    assert verdict(evaluate_at("RF", 0.75, terrain=UnmarkedStep()), "roughness")


# --- kinematics ------------------------------------------------------------------------------


@pytest.mark.parametrize("leg", LEG_NAMES)
def test_cells_beyond_the_legs_reach_are_kinematically_unsafe_while_the_nominal_is_safe(leg):
    maps = evaluate_at(leg, FEET[leg][0] + 0.075, terrain=FLAT, cells=3, resolution_m=0.6)
    assert verdict(maps, "kinematics", (1, 1))
    assert not verdict(maps, "kinematics", (2, 1))  # 0.6 m ahead of the nominal, ~0.67 m of the hip
    assert not verdict(maps, "kinematics", (0, 1))  # 0.6 m behind


def test_kinematics_checks_the_whole_stance_not_only_the_touch_down():
    foot = FEET["LF"]
    grid = PatchGrid((foot[0], foot[1], 0.0), cells=1)  # under its standing place at touch-down

    def reachable(settings):
        maps = evaluate_geometry(
            ROBOT,
            FLAT,
            "LF",
            grid,
            lift_off_w=(foot[0] - 0.2, foot[1], 0.0),
            base_xy_at_touchdown=(0.0, 0.0),
            velocity_w=(0.5, 0.0),
            stance_duration_s=2.0,
            settings=settings,
        )  # the base runs 1 m away from the foot
        return verdict(maps, "kinematics")

    assert reachable(GeometricSettings(stance_samples=1))
    assert not reachable(GeometricSettings())


@pytest.mark.parametrize("terrain", [FLAT, HeightMap.from_terrain(FLAT, (-1.0, 0.5), (-0.6, 0.6), 0.02)])
def test_a_base_too_high_for_the_legs_makes_every_cell_unreachable(terrain):
    maps = evaluate_at("LH", -0.3, terrain=terrain, cells=5, base_height_m=0.9)
    assert not maps.masks["kinematics"].any()
    assert maps.masks["leg_collision"].all()  # nothing to collide: the kinematics mask says why
    per_sample = evaluate_at("LH", -0.3, terrain=terrain, cells=5, base_height_m=[0.6, 0.6, 0.6, 0.6, 0.9])
    assert not per_sample.masks["kinematics"].any()


# --- shin collision --------------------------------------------------------------------------


def test_a_front_shin_hits_the_riser_edge_stepping_down_5_cm_past_it_but_not_8_cm():
    # Shared notes: HyQ's shins hit stair edges with footholds 5 cm from them; 8 cm fixed it.
    assert not verdict(evaluate_at("LF", 1.75), "leg_collision")
    assert verdict(evaluate_at("LF", 1.78), "leg_collision")


def test_a_hind_shin_hits_the_riser_climbing_with_the_foot_5_cm_before_it_but_not_8_cm():
    assert not verdict(evaluate_at("RH", 0.75), "leg_collision")
    assert verdict(evaluate_at("RH", 0.72), "leg_collision")


# --- swing collision -------------------------------------------------------------------------


def _swing(cell_x, lift_off_x, step_height_m):
    settings = GeometricSettings(step_height_m=step_height_m)
    return verdict(evaluate_at("LF", cell_x, lift_off_x=lift_off_x, settings=settings), "swing_collision")


def test_a_swing_lifting_off_close_before_a_riser_collides_with_a_low_apex():
    # Lift-off on the lower level 5 cm before the riser at 0.8, foothold mid-tread above it.
    assert not _swing(0.95, 0.75, step_height_m=0.02)
    assert _swing(0.95, 0.75, step_height_m=0.10)


def test_the_same_low_swing_is_clear_far_from_risers():
    assert _swing(0.65, 0.45, step_height_m=0.02)  # lower level, no riser on the way
    assert _swing(0.95, 0.65, step_height_m=0.02)  # up the riser from 15 cm before it, to mid-tread


def test_stepping_down_next_to_the_foot_of_a_riser_collides_with_a_low_apex():
    # Lift-off on the landing (0.16 m) 20 cm before its edge at 1.7, foothold 10 cm past it on
    # the 0.08 m tread: a 2 cm apex brings the foot down over the edge too soon.
    assert not _swing(1.80, 1.50, step_height_m=0.02)
    assert _swing(1.80, 1.50, step_height_m=0.10)
    assert _swing(1.85, 1.65, step_height_m=0.02)  # mid-tread


def test_a_front_shank_stepping_down_just_past_a_riser_edge_touches_it():
    # At 6 cm past the edge the shank, sloping back from the foot, passes within its radius of
    # the landing's edge (touch-down and the swing's last samples); at 8 cm it clears.
    assert not verdict(evaluate_at("LF", 1.76), "leg_collision")
    assert not _swing(1.76, 1.56, step_height_m=0.10)
    assert verdict(evaluate_at("LF", 1.78), "leg_collision")
    assert _swing(1.78, 1.58, step_height_m=0.10)


def _straight_base(leg, cell_x, terrain=STAIRS):
    """The base positions ``evaluate_at`` poses along the stance, as explicit rows."""
    base_x = cell_x - FEET[leg][0] - 0.5 * CRAWL["stance_duration_s"] * CRAWL["velocity_w"][0]
    times_s = np.linspace(0.0, CRAWL["stance_duration_s"], GeometricSettings().stance_samples)
    height_m = float(terrain.height(base_x, 0.0)) + ROBOT.standing_base_height_m
    return np.column_stack([base_x + CRAWL["velocity_w"][0] * times_s, 0.0 * times_s, height_m + 0.0 * times_s])


@pytest.mark.parametrize("leg, cell_x", [("LF", 1.78), ("RH", 0.72), ("LH", 0.9)])
def test_the_straight_path_given_as_base_positions_gives_the_same_masks(leg, cell_x):
    straight = _straight_base(leg, cell_x)
    default = evaluate_at(leg, cell_x, cells=5)
    given = evaluate_at(leg, cell_x, cells=5, base_positions_w=straight, base_roll=[0.0] * len(straight))
    for name in CRITERIA:
        assert np.array_equal(default.masks[name], given.masks[name]), name


def test_a_base_lagging_behind_the_straight_path_brings_the_front_shin_onto_the_edge_it_cleared():
    # Stepping down 8 cm past the edge clears it on the straight path; with the base 5 cm behind
    # (the CoM swaying back over the hind feet), the hip is behind and the shin slopes onto it.
    lagging = _straight_base("LF", 1.78) - [0.05, 0.0, 0.0]
    assert verdict(evaluate_at("LF", 1.78), "leg_collision")
    assert not verdict(evaluate_at("LF", 1.78, base_positions_w=lagging), "leg_collision")


def test_a_foot_landing_just_past_a_riser_edge_comes_down_from_above_and_clears_it():
    # The apex is above the higher end point, so the foot descends onto the upper tread.
    assert _swing(0.85, 0.65, step_height_m=0.02)


def test_the_swing_rises_to_the_step_height_above_the_higher_end_and_lands_vertically():
    start, end = np.array([0.0, 0.3, 0.02]), np.array([0.2, 0.3, 0.10])
    path = swing_trajectory(start, end, 0.05, 41)
    np.testing.assert_allclose(path[0], start, atol=1e-15)
    np.testing.assert_allclose(path[-1], end, atol=1e-15)
    np.testing.assert_allclose(path[20], (0.1, 0.3, 0.15), atol=1e-12)
    assert np.isclose(path[:, 2].max(), 0.15)
    assert np.all(np.diff(path[:, 0]) >= 0.0)
    first, last = path[1] - path[0], path[-1] - path[-2]
    assert abs(first[0]) < 0.1 * abs(first[2]) and abs(last[0]) < 0.1 * abs(last[2])


# --- all criteria ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "gait",
    [
        {"velocity_w": (0.05, 0.0), "stance_duration_s": 3.0, "period_s": 4.0},
        {"velocity_w": (0.3, 0.1), "stance_duration_s": 0.25, "period_s": 0.5},
    ],
)
@pytest.mark.parametrize("leg", LEG_NAMES)
def test_on_flat_ground_the_nominal_foothold_is_safe_on_every_criterion(leg, gait):
    velocity, stance_s, period_s = np.array(gait["velocity_w"]), gait["stance_duration_s"], gait["period_s"]
    base_xy = np.array([1.0, 0.2])
    nominal = reference_foothold(ROBOT, leg, base_xy, velocity, stance_s, FLAT)
    lift_off = reference_foothold(ROBOT, leg, base_xy - velocity * period_s, velocity, stance_s, FLAT)
    grid = PatchGrid(nominal)
    maps = evaluate_geometry(
        ROBOT,
        FLAT,
        leg,
        grid,
        lift_off_w=lift_off,
        base_xy_at_touchdown=base_xy,
        velocity_w=velocity,
        stance_duration_s=stance_s,
    )
    assert {name: verdict(maps, name, grid.centre_index) for name in CRITERIA} == dict.fromkeys(CRITERIA, True)
    assert closest_safe_cell(maps, nominal) == grid.centre_index


def test_masks_have_the_patchs_shape_and_safe_is_their_and():
    maps = evaluate_at("RF", 1.74, cells=15)  # a stair edge and a shin-collision band
    assert tuple(maps.masks) == CRITERIA
    for mask in maps.masks.values():
        assert mask.shape == (15, 15) and mask.dtype == bool
        with pytest.raises(ValueError):
            mask[0, 0] = True  # read-only
    np.testing.assert_array_equal(maps.safe, np.logical_and.reduce([maps.masks[n] for n in CRITERIA]))
    assert maps.safe.any() and not maps.safe.all()
    assert maps.cells_w.shape == (15, 15, 3)


@dataclass(frozen=True)
class KerbAndBank(Terrain):
    """Asymmetric in y: a 10 cm kerb from y = 0.36 (0.36 − y if mirrored), then a 40° bank from 0.42.

    Also an 8 cm block across x in [0.36, 0.40] for y < 0.3, in the way of some front swings.
    """

    name: ClassVar[str] = "kerb and bank"
    mirrored: bool = False
    bank_rad: ClassVar[float] = math.radians(40.0)

    def _y(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return x, (-y if self.mirrored else y)

    def height(self, x, y):
        x, y = self._y(x, y)
        kerb = np.where(y >= 0.36, 0.10, 0.0) + math.tan(self.bank_rad) * np.maximum(y - 0.42, 0.0)
        block = np.where((x >= 0.36) & (x <= 0.40) & (y < 0.3), 0.08, 0.0)
        return kerb + block

    def normal(self, x, y):
        x, y = self._y(x, y)
        side = -1.0 if self.mirrored else 1.0
        bank = np.array([0.0, -side * math.sin(self.bank_rad), math.cos(self.bank_rad)])
        return np.where((y > 0.42)[..., None], bank, np.array([0.0, 0.0, 1.0]))

    def edge_distance(self, x, y):
        x, y = self._y(x, y)
        return np.minimum(np.abs(y - 0.36), np.abs(y - 0.42))


@pytest.mark.parametrize("left, right", [("LF", "RF"), ("LH", "RH")])
def test_a_right_leg_on_the_mirrored_terrain_gets_the_left_legs_masks_mirrored(left, right):
    def maps(leg, terrain, side):  # side = +1: as given, -1: every y (and the yaw) mirrored
        flip = np.array([1.0, side])
        nominal = np.array([FEET[left][0] + 0.1, 0.34 * side, 0.0])
        lift_off_xy = np.array([nominal[0] - 0.2, 0.31 * side])
        return evaluate_geometry(
            ROBOT,
            terrain,
            leg,
            PatchGrid(nominal, cells=15),
            lift_off_w=(*lift_off_xy, float(terrain.height(*lift_off_xy))),
            base_xy_at_touchdown=np.array([0.05, 0.01]) * flip,
            base_yaw=0.1 * side,
            velocity_w=np.array([0.05, 0.02]) * flip,
            stance_duration_s=3.0,
            settings=GeometricSettings(step_height_m=0.05),
        )

    left_maps, right_maps = maps(left, KerbAndBank(), 1.0), maps(right, KerbAndBank(mirrored=True), -1.0)
    for name in CRITERIA:  # column j <-> y: mirroring y reverses the columns
        np.testing.assert_array_equal(right_maps.masks[name], left_maps.masks[name][:, ::-1], err_msg=name)
    mixed = [name for name, mask in left_maps.masks.items() if mask.any() and not mask.all()]
    assert {"roughness", "kinematics"} <= set(mixed)  # not a trivial map
    assert left != "LF" or mixed == [name for name in CRITERIA if name != "known"]  # an analytic terrain: all known


def test_the_closest_safe_cell_is_safe_and_no_safe_cell_is_closer():
    maps = evaluate_at("RF", 0.80, cells=15)  # the nominal on the riser: unsafe
    nominal = maps.grid.xy_w[maps.grid.centre_index]
    assert not maps.safe[maps.grid.centre_index]
    chosen = closest_safe_cell(maps, nominal)
    assert chosen is not None and maps.safe[chosen]
    distance = np.linalg.norm(maps.grid.xy_w - nominal, axis=-1)
    assert distance[chosen] == distance[maps.safe].min()


def test_the_closest_safe_cell_is_none_when_nothing_is_safe():
    maps = evaluate_at("LH", -0.3, terrain=FLAT, cells=5, base_height_m=0.9)
    assert closest_safe_cell(maps, maps.grid.centre_w) is None


# --- validation ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "change, field",
    [
        ({"leg": "XX"}, "leg"),
        ({"lift_off_w": (np.nan, 0.3, 0.0)}, "lift_off_w"),
        ({"base_xy_at_touchdown": (0.0, np.nan)}, "base_xy_at_touchdown"),
        ({"velocity_w": (np.inf, 0.0)}, "velocity_w"),
        ({"base_yaw": np.nan}, "base_yaw"),
        ({"base_height_m": [0.6, 0.6]}, "base_height_m"),
        ({"base_height_m": np.nan}, "base_height_m"),
        ({"base_positions_w": np.zeros((4, 3))}, "base_positions_w"),
        ({"base_positions_w": np.full((5, 3), np.nan)}, "base_positions_w"),
        ({"base_roll": [0.0, 0.1]}, "base_roll"),
        ({"base_roll": 2.0}, "base_roll"),
        ({"base_pitch": np.inf}, "base_pitch"),
        ({"base_yaw": [0.0] * 4}, "base_yaw"),
        ({"stance_duration_s": 0.0}, "stance_duration_s"),
        ({"terrain": "flat"}, "terrain"),
        ({"grid": (0.4, 0.3, 0.0)}, "grid"),
    ],
)
def test_malformed_arguments_are_rejected_naming_them(change, field):
    arguments = {
        "robot": ROBOT,
        "terrain": FLAT,
        "leg": "LF",
        "grid": PatchGrid((0.45, 0.32, 0.0)),
        "lift_off_w": (0.25, 0.32, 0.0),
        "base_xy_at_touchdown": (0.0, 0.0),
        "stance_duration_s": 3.0,
    }
    arguments.update(change)
    with pytest.raises(ProblemError) as error:
        evaluate_geometry(**arguments)
    assert error.value.field == field


@pytest.mark.parametrize(
    "name, value",
    [
        ("stance_samples", 0),
        ("max_slope_rad", -0.1),
        ("swing_samples", 2.5),
        ("edge_margin_m", np.nan),
        ("shin_samples", True),
    ],
)
def test_invalid_settings_are_rejected_naming_the_field(name, value):
    with pytest.raises(ProblemError) as error:
        GeometricSettings(**{name: value})
    assert error.value.field == f"settings.{name}"


def test_the_swing_check_raises_its_apex_over_the_ground_between_as_the_controller_does():
    from footholds.selection.geometric import swing_trajectory
    from footholds.terrain import HeightMap, path_terrain_max_m

    x = np.arange(0.0, 1.0 + 1e-9, 0.01)
    heights = np.zeros((11, x.size))
    heights[:, 45:56] = 0.12  # a 12 cm block between the two footholds
    block = HeightMap(heights, 0.01, (0.0, -0.05))
    start, ends = np.array([0.2, 0.0, 0.02]), np.array([[0.8, 0.0, 0.02], [0.3, 0.0, 0.02]])
    top = path_terrain_max_m(block, start, ends)
    assert top == pytest.approx([0.12, 0.0])
    assert path_terrain_max_m(block, start, ends[0]) == pytest.approx(0.12)  # one end: a float, as the swing asks
    over = swing_trajectory(start, ends, 0.1, 41, top + 0.02)
    blind = swing_trajectory(start, ends, 0.1, 41)
    assert over[0, :, 2].max() == pytest.approx(0.12 + 0.02 + 0.1) and blind[0, :, 2].max() == pytest.approx(0.12)
    np.testing.assert_allclose(over[1], blind[1])  # nothing in the way: the same path
