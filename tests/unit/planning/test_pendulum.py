"""The pace's periodic pendulum: the way-point state it gives really repeats, mirrored."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from footholds.planning.pendulum import GRAVITY_M_S2, PACE_FRICTION_SHARE, lateral_sway, pace_half_width_m


def lateral_state(v0, half_width_m, height_m, until_s, half_cycle_s=0.3, four_stance_s=0.06):
    """(y, ẏ, ÿ) of the lateral LIP at ``until_s`` [s] after a way-point where the CoM is on the
    centre line moving at ``v0``, integrated numerically. Next support on the right: the pivot
    ramps from the centre line to the right support line (-d) over the second half of the
    four-foot phase, rests there and ramps back over the first half of the next one."""
    a = 0.5 * four_stance_s
    omega2 = GRAVITY_M_S2 / height_m

    def pivot(t):
        return -half_width_m * min(t / a, 1.0, (half_cycle_s - t) / a)

    out = solve_ivp(
        lambda t, x: [x[1], omega2 * (x[0] - pivot(t))], (0.0, until_s), [0.0, v0], max_step=1e-4, rtol=1e-10
    )
    y, v = out.y[:, -1]
    return y, v, omega2 * (y - pivot(until_s))


@pytest.mark.parametrize("half_width_m, height_m", [(0.166, 0.554), (0.324, 0.554), (0.096, 0.319)])
def test_the_way_point_sway_comes_back_mirrored_after_half_a_cycle(half_width_m, height_m):
    sway = lateral_sway(half_width_m, height_m, 0.3, 0.06)
    # Next support on the right (-y): the CoM leaves the centre line moving right.
    y, v, _ = lateral_state(-sway.speed_m_s, half_width_m, height_m, 0.3)
    assert y == pytest.approx(0.0, abs=1e-6)
    assert v == pytest.approx(sway.speed_m_s, rel=1e-5)  # moving left, towards the next support
    # The acceleration starts at 0 (pivot on the centre line) and grows at the way-point's
    # jerk, away from the coming support side (+y).
    _, _, acceleration = lateral_state(-sway.speed_m_s, half_width_m, height_m, 1e-4)
    assert acceleration / 1e-4 == pytest.approx(sway.jerk_m_s3, rel=1e-3)


def test_a_wrong_speed_does_not_come_back():
    sway = lateral_sway(0.166, 0.554, 0.3, 0.06)
    y, _, _ = lateral_state(-0.9 * sway.speed_m_s, 0.166, 0.554, 0.3)
    assert abs(y) > 5e-3


def test_without_a_four_foot_phase_the_speed_is_the_limit_of_a_short_one():
    limit = lateral_sway(0.2, 0.554, 0.3, 0.0)
    omega = math.sqrt(GRAVITY_M_S2 / 0.554)
    assert limit.speed_m_s == pytest.approx(0.2 * omega * math.tanh(0.15 * omega), rel=1e-12)
    assert lateral_sway(0.2, 0.554, 0.3, 1e-5).speed_m_s == pytest.approx(limit.speed_m_s, rel=1e-4)
    assert limit.jerk_m_s3 == 0.0


def test_the_speed_grows_with_the_width_and_vanishes_without_one():
    speeds = [lateral_sway(d, 0.5, 0.3, 0.06).speed_m_s for d in (0.0, 0.1, 0.2, 0.3)]
    assert speeds[0] == 0.0 and np.all(np.diff(speeds) > 0.0)


def test_a_pace_stance_keeps_the_pendulum_force_within_its_share_of_friction():
    assert pace_half_width_m(0.324, 0.554, 0.6) == pytest.approx(PACE_FRICTION_SHARE * 0.6 * 0.554)
    assert pace_half_width_m(0.1, 0.554, 0.6) == 0.1  # already narrow: kept


@pytest.mark.parametrize(
    "args", [(-0.1, 0.5, 0.3, 0.06), (0.1, 0.0, 0.3, 0.06), (0.1, 0.5, 0.3, 0.3), (0.1, 0.5, 0.0, 0.0)]
)
def test_bad_arguments_are_refused(args):
    with pytest.raises(ValueError):
        lateral_sway(*args)
