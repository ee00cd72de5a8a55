"""The sideways sway of a pace: the periodic linear inverted pendulum over a side's support line.

In a pace the two feet of one side carry the robot alone, so the support line runs along the
body, a half width ``d`` beside the CoM. About that line only gravity has a moment, ``m g d``
(HyQ: 276 N m), and a base that may roll a few degrees per step can take up a small part of it
(:func:`~footholds.robot.defaults.angular_bound_nm`, HyQ 73 N m). The rest must come from the
CoM itself: it swings sideways like a linear inverted pendulum of height ``h`` pivoting on the
support line, ÿ = ω² (y − z), ω² = g / h, where ``z`` is the pivot (the zero-moment point's
lateral position). A periodic pace starts every half cycle with the CoM over the body's centre
line moving towards the coming support side; the pendulum slows it, turns it round and sends it
to the other side.

A way-point sits in the middle of a four-foot phase of ``2 a`` (``a = (duty − 1/2) T / 2`` for
a period ``T``, two half cycles of ``T/2`` from way-point to way-point): there the pivot crosses from one side's
line to the other at constant speed, ``ż = ∓ d / a``, and it rests on the support line between.
The half cycle is symmetric about its middle, where the CoM stops sideways, so with
``e = y − z`` the two pieces ``e'' = ω² e`` give in closed form the way-point's lateral speed,
acceleration and jerk:

    v = (d / a) (1 − cosh(ω (T/4 − a)) / cosh(ω T/4))   (towards the coming support side),
    ÿ = 0,   y''' = ω² (v + d / a) (away from it);

without a four-foot phase (a → 0) the speed tends to ``d ω tanh(ω T/4)`` and the acceleration
jumps at the switch, so the way-point keeps acceleration and jerk 0.

The pendulum's ground force points from the support line to the CoM, at ``d / h`` of its
weight sideways: a pace needs ``d / h`` below the friction coefficient. Standing feet are wide
for that (HyQ: d / h = 0.58 at μ = 0.6, where the nonlinear formulation finds no pace), so the
reference generator narrows a pace's footholds to :func:`pace_half_width_m`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

GRAVITY_M_S2 = 9.81

PACE_FRICTION_SHARE = 0.5
"""Share of the friction coefficient the pendulum's sideways force may use in a pace: footholds
at most ``PACE_FRICTION_SHARE μ h`` beside the CoM leave the rest of the friction cone to the
CoM's forward motion, the turn between the sides and what the controller adds."""


class LateralSway(NamedTuple):
    """The CoM's sideways motion at a pace's way-point, towards the coming support side.

    Attributes:
        speed_m_s: Lateral speed [m/s], towards the support side of the coming half cycle.
        jerk_m_s3: Lateral jerk [m/s^3], away from it (the acceleration is 0 there).
    """

    speed_m_s: float
    jerk_m_s3: float


def lateral_sway(half_width_m: float, com_height_m: float, half_cycle_s: float, four_stance_s: float) -> LateralSway:
    """The periodic pendulum's lateral speed and jerk at a way-point (module doc).

    Args:
        half_width_m: Lateral distance ``d`` [m] from the CoM's centre line to each side's
            support line (>= 0).
        com_height_m: CoM height ``h`` above the support line [m] (> 0).
        half_cycle_s: Duration ``T/2`` [s] from one way-point to the next (> 0).
        four_stance_s: Duration ``2 a`` [s] of the four-foot phase centred on the way-point, in
            [0, T/2).
    """
    if not half_width_m >= 0.0 or not com_height_m > 0.0 or not half_cycle_s > 0.0:
        raise ValueError(f"need d >= 0, h > 0, T/2 > 0; got {half_width_m}, {com_height_m}, {half_cycle_s}")
    if not 0.0 <= four_stance_s < half_cycle_s:
        raise ValueError(f"four_stance_s must be in [0, {half_cycle_s}), got {four_stance_s}")
    omega = math.sqrt(GRAVITY_M_S2 / com_height_m)
    a = 0.5 * four_stance_s
    if a * omega < 1e-6:
        return LateralSway(half_width_m * omega * math.tanh(0.5 * omega * half_cycle_s), 0.0)
    ratio = math.cosh(omega * (0.5 * half_cycle_s - a)) / math.cosh(0.5 * omega * half_cycle_s)
    speed = (half_width_m / a) * (1.0 - ratio)
    return LateralSway(speed, omega**2 * (half_width_m / a - speed))


def pace_half_width_m(standing_half_width_m: float, com_height_m: float, friction: float) -> float:
    """The lateral distance [m] of a pace's footholds from the base's x axis: the standing one,
    at most ``PACE_FRICTION_SHARE`` × friction × ``com_height_m`` (module doc)."""
    return min(standing_half_width_m, PACE_FRICTION_SHARE * friction * com_height_m)
