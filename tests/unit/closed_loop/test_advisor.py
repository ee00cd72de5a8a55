"""FootholdAdvisor: a controller's state and map in, each swing leg's foothold and patch out."""

import math

import numpy as np
import pytest

from footholds import ProblemError
from footholds.closed_loop.advisor import FootholdAdvisor, RobotState
from footholds.robot import hyq, robot_defaults
from footholds.terrain import HeightMap, scenario

ROBOT = hyq()


def standing(yaw_rad: float = 0.0, com_centred: bool = False) -> RobotState:
    """HyQ standing at the origin turned by ``yaw_rad``, its feet on flat ground at z = 0;
    ``com_centred``: the base moved (feet kept) so that its CoM stands over the feet's centre,
    where the diagonals of a trot cross (as the closed loop's lead-in puts it)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    base = np.array([0.0, 0.0, ROBOT.standing_base_height_m])
    feet = {leg: (base + turn @ np.asarray(p)) * [1.0, 1.0, 0.0] for leg, p in ROBOT.standing_feet_in_base().items()}
    if com_centred:
        base -= turn @ (np.asarray(ROBOT.com_in_base) * [1.0, 1.0, 0.0])
    quaternion = [math.cos(yaw_rad / 2), 0.0, 0.0, math.sin(yaw_rad / 2)]
    return RobotState(base, quaternion, feet_w=feet)


@pytest.fixture(scope="module")
def advisor():
    return FootholdAdvisor(ROBOT)


def test_the_advice_turns_with_the_base(advisor):
    flat = scenario("flat")
    straight = advisor.advise(flat, standing(0.0), 0.0, (0.05, 0.0))
    turned = advisor.advise(flat, standing(math.pi / 2), 0.0, (0.05, 0.0))
    assert list(straight.legs) == list(turned.legs) == ["LH"]  # the crawl's first swing
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    for leg, advice in straight.legs.items():
        np.testing.assert_allclose(turned.legs[leg].foothold_w, quarter @ advice.foothold_w, atol=1e-6)
        assert advice.verified and advice.patch.geometry.safe.all() and advice.patch.leg == leg
        assert advice.touch_down_s > 0.0 and advice.foothold_w[0] > standing(0.0).feet_w[leg][0]  # a step forward
    assert straight.reference is not None and not straight.fallback and straight.time_s > 0.0


def test_a_trot_pair_is_advised_together_where_the_com_lets_it_trot():
    trotting = FootholdAdvisor(ROBOT, robot_defaults(ROBOT).gait("trot"))
    advice = trotting.advise(scenario("flat"), standing(com_centred=True), 0.0, (0.2, 0.0))
    assert sorted(advice.legs) == ["LF", "RH"] and all(leg.verified for leg in advice.legs.values())
    assert not advice.fallback
    # Standing as built, HyQ's CoM is 4 cm ahead of the feet's centre, off both diagonals: from
    # there no trot step passes, and the advice says so instead of calling it verified.
    off = trotting.advise(scenario("flat"), standing(), 0.0, (0.2, 0.0))
    assert sorted(off.legs) == ["LF", "RH"] and not any(leg.verified for leg in off.legs.values()) and off.fallback


def test_a_hole_of_unknown_cells_under_the_nominal_foothold_is_avoided(advisor):
    flat = advisor.advise(scenario("flat"), standing(), 0.0, (0.05, 0.0))
    nominal = flat.legs["LH"].nominal_w
    x, y = np.meshgrid(np.arange(-1.0, 1.0 + 1e-9, 0.02), np.arange(-1.0, 1.0 + 1e-9, 0.02))
    heights = np.where((np.abs(x - nominal[0]) <= 0.05) & (np.abs(y - nominal[1]) <= 0.05), np.nan, 0.0)
    sensed = HeightMap(heights, 0.02, (-1.0, -1.0), "sensed")
    leg = advisor.advise(sensed, standing(), 0.0, (0.05, 0.0)).legs["LH"]
    assert not np.array_equal(leg.foothold_w, leg.nominal_w)
    assert bool(sensed.known_within(leg.foothold_w[0], leg.foothold_w[1], 0.03)) and leg.verified
    chosen = tuple(np.argwhere(np.all(leg.patch.cells_w == leg.foothold_w, axis=-1))[0])
    assert leg.patch.geometry.safe[chosen] and leg.patch.reasons[chosen[0]][chosen[1]] == []


@pytest.mark.parametrize(
    "change, field",
    [
        ({"base_quaternion_wxyz": [2.0, 0.0, 0.0, 0.0]}, "base_quaternion_wxyz"),
        ({"base_quaternion_wxyz": [1.0, 0.0, 0.0]}, "base_quaternion_wxyz"),
        ({"base_position_w": [0.0, float("nan"), 0.6]}, "base_position_w"),
        ({"feet_w": {"LF": [0.0, 0.0, 0.0]}}, "feet_w"),
        ({"base_angular_velocity_w": [0.0, 0.0]}, "base_angular_velocity_w"),
    ],
)
def test_a_bad_state_is_named(change, field):
    good = standing()
    fields = {
        "base_position_w": good.base_position_w,
        "base_quaternion_wxyz": good.base_quaternion_wxyz,
        "feet_w": good.feet_w,
    }
    with pytest.raises(ProblemError) as error:
        RobotState(**{**fields, **change})
    assert error.value.field == field


def test_bad_calls_are_named(advisor):
    with pytest.raises(ProblemError) as error:
        advisor.advise(np.zeros((3, 3)), standing(), 0.0)
    assert error.value.field == "terrain"
    with pytest.raises(ProblemError) as error:
        advisor.advise(scenario("flat"), standing(), -1.0)
    assert error.value.field == "gait_time_s"
    with pytest.raises(ProblemError) as error:
        FootholdAdvisor("hyq")
    assert error.value.field == "robot"


def test_a_time_budget_that_runs_out_keeps_geometrys_choice_unverified():
    from footholds.closed_loop import PlannerSettings

    rushed = FootholdAdvisor(ROBOT, settings=PlannerSettings(time_budget_s=0.0))
    leg = rushed.advise(scenario("flat"), standing(), 0.0, (0.05, 0.0)).legs["LH"]
    assert leg.patch.dynamics.out_of_time and not leg.patch.dynamics.evaluated.any() and not leg.verified
    np.testing.assert_array_equal(leg.foothold_w, leg.patch.geometric_w)
    unhurried = FootholdAdvisor(ROBOT, settings=PlannerSettings(time_budget_s=10.0))
    leg = unhurried.advise(scenario("flat"), standing(), 0.0, (0.05, 0.0)).legs["LH"]
    assert not leg.patch.dynamics.out_of_time and leg.verified


def test_a_call_in_mid_swing_advises_the_next_leg_to_lift_off(advisor):
    # HyQ's crawl swings LH over gait times 0.3-0.7 s; at 0.45 s it is in the air (its foot is
    # not stood on) and lands on its planned foothold, and LF, which lifts off next, is advised.
    gait, t = advisor.gait, 0.45
    assert not gait.in_stance("LH", t) and all(gait.in_stance(leg, t) for leg in ("LF", "RF", "RH"))
    state = standing()
    lifted = RobotState(
        state.base_position_w,
        state.base_quaternion_wxyz,
        base_linear_velocity_w=[0.05, 0.0, 0.0],
        feet_w={**state.feet_w, "LH": state.feet_w["LH"] + [0.05, 0.0, 0.08]},
    )
    advice = advisor.advise(scenario("flat"), lifted, t, (0.05, 0.0))
    assert list(advice.legs) == ["LF"] and advice.gait_time_s == t
    leg = advice.legs["LF"]
    assert leg.verified and leg.touch_down_s > 1.2 and leg.patch.touch_down_time_s == leg.touch_down_s
    assert leg.foothold_w[0] > state.feet_w["LF"][0] and advice.reference is not None and not advice.out_of_time


def test_the_time_budget_is_the_whole_steps(advisor):
    # A budget spent by the step's own planning leaves no time for the search: geometry's choice.
    from footholds.closed_loop import PlannerSettings

    planned = advisor.advise(scenario("flat"), standing(), 0.0, (0.05, 0.0))
    tight = FootholdAdvisor(ROBOT, settings=PlannerSettings(time_budget_s=1e-6))
    advice = tight.advise(scenario("flat"), standing(), 0.0, (0.05, 0.0))
    assert advice.out_of_time and not planned.out_of_time
    assert not advice.legs["LH"].patch.dynamics.evaluated.any()
