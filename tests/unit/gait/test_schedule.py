"""Properties of the gait schedule: CSH counts, sub-horizon partition (Sec. III-A), tiling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from footholds import LEGS, ProblemError
from footholds.gait import GAITS, ContactSwitch, Gait, SubHorizon, crawl, gait_by_name, pace, trot

FAST = settings(max_examples=60, derandomize=True, deadline=None)


ALL = frozenset(LEGS)


t_starts = st.floats(-20.0, 20.0, allow_nan=False)


horizons = st.floats(0.05, 8.0, allow_nan=False)


crawl_duties = st.floats(0.76, 0.98)


trot_duties = st.floats(0.3, 0.9)


@st.composite
def gaits(draw) -> Gait:
    kind = draw(st.sampled_from(["crawl", "trot", "custom"]))
    period_s = draw(st.floats(0.3, 3.0))
    if kind == "crawl":
        return crawl(period_s, draw(crawl_duties))
    if kind == "trot":
        return trot(period_s, draw(trot_duties))
    phases = {leg: draw(st.floats(0.0, 0.999)) for leg in LEGS}
    return Gait("custom", period_s, draw(st.floats(0.2, 0.95)), phases)


def merged(subhorizons: tuple[SubHorizon, ...]) -> list[tuple[float, frozenset, frozenset]]:
    """Switches of all sub-horizons, re-joining the parts split at a cut."""
    out: list[list] = []
    for switch in (s for sh in subhorizons for s in sh.switches):
        if out and math.isclose(out[-1][0], switch.time_s, abs_tol=1e-12):
            out[-1][1] |= switch.lift_off
            out[-1][2] |= switch.touch_down
        else:
            out.append([switch.time_s, set(switch.lift_off), set(switch.touch_down)])
    return [(t, frozenset(lo), frozenset(td)) for t, lo, td in out]


# --- contact-switch horizon -----------------------------------------------------------------


def test_one_crawl_cycle_has_csh_8():
    assert crawl().csh(0.0, crawl().period_s) == 8


def test_one_trot_cycle_has_csh_4():
    gait = trot(duty_factor=0.6)
    assert gait.csh(0.0, gait.period_s) == 4


@pytest.mark.parametrize("cycles", [1, 2, 5])
def test_trot_with_duty_half_counts_simultaneous_switches_once(cycles):
    gait = trot(duty_factor=0.5)
    # Start off the switch instants: switches exactly on the horizon bounds are not inside it.
    t_start_s = 0.1 * gait.period_s
    assert gait.csh(t_start_s, cycles * gait.period_s) == 2 * cycles
    for switch in gait.switches(t_start_s, cycles * gait.period_s):
        assert len(switch.lift_off) == 2 and len(switch.touch_down) == 2


def test_switches_on_the_horizon_bounds_are_excluded():
    gait = trot(duty_factor=0.5)  # switches at multiples of period / 2
    assert gait.csh(0.0, gait.period_s) == 1
    assert gait.switches(0.0, gait.period_s)[0].time_s == pytest.approx(0.5 * gait.period_s)


# --- sub-horizons ---------------------------------------------------------------------------


def test_crawl_cycle_splits_into_four_single_leg_subhorizons_at_quarter_periods():
    gait = crawl()
    subhorizons = gait.cycle_subhorizons(0.0)
    assert len(subhorizons) == 4
    for i, (sh, leg) in enumerate(zip(subhorizons, ["LH", "LF", "RH", "RF"])):
        assert sh.t_start_s == pytest.approx(i * gait.period_s / 4, abs=1e-12)
        assert sh.t_end_s == pytest.approx((i + 1) * gait.period_s / 4, abs=1e-12)
        lift_off, touch_down = sh.switches
        assert lift_off.lift_off == {leg} and not lift_off.touch_down
        assert touch_down.touch_down == {leg} and not touch_down.lift_off
        assert lift_off.time_s < touch_down.time_s
        assert sh.phases[0].stance == ALL and sh.phases[-1].stance == ALL


def test_trot_cycle_splits_into_two_diagonal_pair_subhorizons():
    gait = trot(duty_factor=0.6)
    subhorizons = gait.cycle_subhorizons(0.0)
    assert [len(sh.switches) for sh in subhorizons] == [2, 2]
    for sh, pair in zip(subhorizons, [{"LF", "RH"}, {"RF", "LH"}]):
        lift_off, touch_down = sh.switches
        assert lift_off.lift_off == pair and not lift_off.touch_down
        assert touch_down.touch_down == pair and not touch_down.lift_off
        assert sh.phases[0].stance == ALL and sh.phases[-1].stance == ALL
    assert subhorizons[0].t_end_s == pytest.approx(0.5 * gait.period_s)


def test_a_pace_swings_the_lateral_pairs_left_then_right():
    gait = pace(duty_factor=0.6)
    subhorizons = gait.cycle_subhorizons(0.0)
    for sh, pair in zip(subhorizons, [{"LF", "LH"}, {"RF", "RH"}]):
        lift_off, touch_down = sh.switches
        assert lift_off.lift_off == pair and touch_down.touch_down == pair
        assert sh.phases[0].stance == ALL and sh.phases[1].stance == ALL - pair
    assert [len(sh.switches) for sh in subhorizons] == [2, 2] and gait.csh(0.0, gait.period_s) == 4
    assert gait.swings_pairs and trot().swings_pairs and not crawl().swings_pairs
    assert gait.swings_sides and not trot().swings_sides and not crawl().swings_sides


def test_trot_with_duty_half_cuts_at_the_simultaneous_switch():
    gait = trot(duty_factor=0.5)
    t_start_s = 0.1 * gait.period_s
    first, second, tail = gait.subhorizons(t_start_s, gait.period_s)
    # Horizon starts mid-swing of LF+RH: the first partial sub-horizon ends at their touch-down.
    assert [s.touch_down for s in first.switches] == [{"LF", "RH"}]
    assert first.t_end_s == pytest.approx(0.5 * gait.period_s)
    assert second.t_start_s == first.t_end_s
    assert [(s.lift_off, s.touch_down) for s in second.switches] == [
        ({"RF", "LH"}, frozenset()),
        (frozenset(), {"RF", "LH"}),
    ]
    assert [s.lift_off for s in tail.switches] == [{"LF", "RH"}]


@FAST
@given(st.one_of(crawl_duties.map(crawl), st.floats(0.5, 0.9).map(lambda d: trot(duty_factor=d))), t_starts, horizons)
def test_non_overlapping_gaits_have_at_most_one_lift_off_then_touch_down_per_subhorizon(gait, t_start_s, horizon_s):
    for sh in gait.subhorizons(t_start_s, horizon_s):
        assert len(sh.switches) <= 2
        if len(sh.switches) == 2:
            lift_off, touch_down = sh.switches
            assert lift_off.lift_off == touch_down.touch_down
            assert not lift_off.touch_down and not touch_down.lift_off


@FAST
@given(gaits(), t_starts, horizons)
def test_subhorizons_tile_the_horizon_and_keep_every_switch(gait, t_start_s, horizon_s):
    subhorizons = gait.subhorizons(t_start_s, horizon_s)
    assert subhorizons[0].t_start_s == t_start_s
    assert subhorizons[-1].t_end_s == t_start_s + horizon_s
    for a, b in zip(subhorizons, subhorizons[1:]):
        assert a.t_end_s == b.t_start_s
    assert all(p.duration_s > 0 for sh in subhorizons for p in sh.phases)
    expected = [(s.time_s, s.lift_off, s.touch_down) for s in gait.switches(t_start_s, horizon_s)]
    assert merged(subhorizons) == expected


# --- phases ---------------------------------------------------------------------------------


@FAST
@given(gaits(), t_starts, horizons)
def test_phases_tile_the_horizon_and_match_in_stance_at_midpoints(gait, t_start_s, horizon_s):
    phases = gait.phases(t_start_s, horizon_s)
    assert phases[0].t_start_s == t_start_s
    assert phases[-1].t_end_s == t_start_s + horizon_s
    assert sum(p.duration_s for p in phases) == pytest.approx(horizon_s, abs=1e-9)
    assert all(p.duration_s > 0 for p in phases)
    for a, b in zip(phases, phases[1:]):
        assert a.t_end_s == b.t_start_s and a.stance != b.stance
    midpoints = np.array([0.5 * (p.t_start_s + p.t_end_s) for p in phases])
    for leg in LEGS:
        expected = gait.in_stance(leg, midpoints)
        assert expected.dtype == bool and expected.shape == midpoints.shape
        assert list(expected) == [leg in p.stance for p in phases]


@FAST
@given(crawl_duties, trot_duties, t_starts, horizons)
def test_crawl_keeps_three_or_four_legs_and_trot_two_or_four(crawl_duty, trot_duty, t0, h):
    assert {len(p.stance) for p in crawl(duty_factor=crawl_duty).phases(t0, h)} <= {3, 4}
    trot_counts = {len(p.stance) for p in trot(duty_factor=trot_duty).phases(t0, h)}
    assert trot_counts <= ({2, 4} if trot_duty >= 0.5 else {0, 2})


@FAST
@given(gaits(), t_starts, horizons)
def test_phases_are_periodic(gait, t_start_s, horizon_s):
    base = gait.phases(t_start_s, horizon_s)
    shifted = gait.phases(t_start_s + gait.period_s, horizon_s)
    assert [p.stance for p in base] == [p.stance for p in shifted]
    for p, q in zip(base, shifted):
        assert q.t_start_s - gait.period_s == pytest.approx(p.t_start_s, abs=1e-9)
        assert q.duration_s == pytest.approx(p.duration_s, abs=1e-9)


def test_swing_is_half_open_from_lift_off_to_touch_down():
    gait = crawl()
    t_lift_off_s = gait.lift_off_phase["LH"] * gait.period_s
    t_touch_down_s = t_lift_off_s + gait.swing_duration_s
    assert gait.in_stance("LH", t_lift_off_s) is False
    assert gait.in_stance("LH", t_touch_down_s) is True
    assert gait.stance_legs(t_lift_off_s) == ALL - {"LH"}


# --- validation -----------------------------------------------------------------------------

GOOD = {"LF": 0.0, "RF": 0.5, "LH": 0.5, "RH": 0.0}


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(period_s=0.0), "period_s"),
        (dict(period_s=-1.0), "period_s"),
        (dict(period_s=math.inf), "period_s"),
        (dict(duty_factor=0.0), "duty_factor"),
        (dict(duty_factor=1.0), "duty_factor"),
        (dict(duty_factor=math.nan), "duty_factor"),
        (dict(lift_off_phase={"LF": 0.0, "RF": 0.5, "LH": 0.5}), "lift_off_phase.RH"),
        (dict(lift_off_phase={**GOOD, "RF": 1.0}), "lift_off_phase.RF"),
        (dict(lift_off_phase={**GOOD, "XX": 0.1}), "lift_off_phase"),
        (dict(name=""), "name"),
    ],
)
def test_invalid_gait_parameters_raise_problem_error_naming_the_field(kwargs, field):
    args = dict(name="g", period_s=1.0, duty_factor=0.6, lift_off_phase=GOOD) | kwargs
    with pytest.raises(ProblemError) as error:
        Gait(**args)
    assert error.value.field == field


def test_crawl_with_duty_below_three_quarters_is_rejected():
    with pytest.raises(ProblemError, match=r"0.75") as error:
        crawl(duty_factor=0.7)
    assert error.value.field == "duty_factor"


def test_unknown_gait_name_lists_the_allowed_names():
    with pytest.raises(ProblemError, match=r"crawl.*pace.*trot") as error:
        gait_by_name("gallop")
    assert error.value.field == "name"
    assert gait_by_name("trot", period_s=0.5).period_s == 0.5
    assert set(GAITS) == {"crawl", "trot", "pace"}


def test_gait_and_events_are_read_only():
    gait = crawl()
    with pytest.raises(TypeError):
        gait.lift_off_phase["LF"] = 0.0  # type: ignore[index]
    with pytest.raises(ProblemError):
        ContactSwitch(0.0, frozenset({"LF"}), frozenset({"LF"}))
    with pytest.raises(ProblemError):
        gait.phases(0.0, -1.0)
    assert hash(gait) == hash(crawl()) and gait == crawl()
