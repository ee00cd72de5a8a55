"""The simple foothold reference generator (FRG, paper Fig. 4 and Sec. V "Implementation details").

The FRG places the next foothold of a leg from the commanded velocity, Raibert style (the rule
of the IIT-DLS code the paper builds on):

    p_xy = b_xy(t_td) + f_xy + (T_stance / 2) v + sqrt(h / g) (v_actual - v),

with b_xy(t_td) the base position at touch-down, f_xy the leg's standing foot offset in the
base frame, T_stance the stance duration, v the commanded velocity and h the CoM height. The
foot then sits under its standing position at mid-stance. With a heading ψ and a yaw rate ω,
f_xy is turned to the mid-stance heading ψ + ω T_stance / 2 and (T_stance / 2) v becomes the
arc the base travels to mid-stance (:mod:`footholds.planning.path`). The foothold is projected on the
terrain: z is the ground height at p_xy, the point where the foot sphere touches the ground.

The standing foot offset is used rather than the hip (HAA joint) position: HyQ stands with its
legs abducted (feet at y = +-0.324 m, hips at +-0.207 m), so a hip-centred rule would pull every
foot inwards at its first step.

A pace puts its feet nearer the body (:func:`stance_feet_in_base`): its CoM swings over each
side's support line, and the sideways force that takes grows with the line's distance
(:mod:`footholds.planning.pendulum`).

The nominal foothold keeps a margin from terrain edges: one closer than ``edge_margin_m`` to an
edge is moved along x to the nearest point at least the margin away from every edge, on the
same level if possible (8 cm removed the shin collisions of HyQ stepping down stairs in
simulation). The geometric checks around it (:mod:`footholds.selection.geometric`) then judge
every cell of its patch.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..legs import LEGS
from ..terrain import Terrain
from ..validation import MAX_ABS_COORDINATE_M, array, number
from .path import MAX_YAW_RATE_RAD_S, BasePath, rotate
from .pendulum import pace_half_width_m

GRAVITY_M_S2 = 9.81
EDGE_MARGIN_M = 0.08
"""Default clearance [m] between a foothold and a terrain edge."""
EDGE_SEARCH_RANGE_M = 1.0
"""How far along +-x [m] the edge rule looks for a clear point."""
EDGE_DETOUR_MAX_M = 0.3
"""The edge rule moves a foothold at most this far [m] (a foot patch's width): where the nearest
clear point is farther (stones narrower than twice the margin, whose only clear ground is a
platform), the point stays and the geometric checks choose among its patch's cells."""
EDGE_SEARCH_STEP_M = 1e-3
"""Grid step [m] of the edge rule's search, refined afterwards by bisection."""
SAME_LEVEL_TOL_M = 1e-3
"""Two ground heights closer than this [m] are the same tread."""
SAME_LEVEL_DETOUR_M = 0.05
"""How much farther [m] a clear point on the foothold's own level may lie than the nearest clear
point on any level and still be preferred (stairs: a tread's clear band is nearer anyway)."""


def planar(value: npt.ArrayLike, field: str, *, max_abs: float = MAX_ABS_COORDINATE_M) -> np.ndarray:
    """A world-frame xy vector: 2 finite numbers (a third, z, is accepted and dropped)."""
    size = np.size(value) if not isinstance(value, (str, bytes)) else 0
    out = array(value, field, (size,) if size in (2, 3) else (2,), max_abs=max_abs)
    return out[:2].copy()


def reference_foothold(
    robot,
    leg: str,
    base_xy_at_touchdown: npt.ArrayLike,
    velocity_w: npt.ArrayLike,
    stance_duration_s: float,
    terrain: Terrain,
    *,
    com_height_m: float | None = None,
    velocity_error_w: npt.ArrayLike = (0.0, 0.0),
    edge_margin_m: float = EDGE_MARGIN_M,
    base_yaw_rad: float = 0.0,
    yaw_rate_rad_s: float = 0.0,
    lateral_offset_m: float | None = None,
) -> np.ndarray:
    """Nominal foothold [m] of ``leg`` touching down with the base at ``base_xy_at_touchdown``.

    Args:
        robot: A :class:`footholds.robot.RobotModel` (standing foot offsets, CoM height).
        leg: LF, RF, LH or RH.
        base_xy_at_touchdown: World xy of the base origin at touch-down [m].
        velocity_w: Commanded base velocity at touch-down, world xy [m/s].
        stance_duration_s: Stance duration T_stance of the coming stance [s], > 0.
        terrain: The ground; gives the foothold's z and the edges to keep away from.
        com_height_m: h of the capture-point term [m] (default: the robot's standing height).
        velocity_error_w: Actual minus commanded velocity, world xy [m/s] (default 0).
        edge_margin_m: Minimum horizontal distance to a terrain edge [m] (0 disables the rule).
        base_yaw_rad: Heading ψ [rad] at touch-down.
        yaw_rate_rad_s: Commanded yaw rate ω [rad/s]: the foot goes under its standing place
            at mid-stance on the turning path, ``b(T/2) + R(ψ + ω T/2) f``
            (:class:`~footholds.planning.path.BasePath`); ω = ψ = 0 is the rule above.
        lateral_offset_m: Distance [m] of the foot from the base's x axis instead of the
            standing foot's, on the leg's side (a pace's narrower stance,
            :func:`~footholds.planning.pendulum.pace_half_width_m`); None: the standing one.

    Returns:
        The contact point in the world frame [m], shape (3,).

    Raises:
        ProblemError: a malformed argument (named), or no point within +-EDGE_SEARCH_RANGE_M
            along x is ``edge_margin_m`` away from every edge.
    """
    if leg not in LEGS:
        raise ProblemError("leg", f"unknown leg {leg!r}; allowed legs are {list(LEGS)}")
    if not isinstance(terrain, Terrain):
        raise ProblemError("terrain", f"must be a Terrain (see footholds.terrain), got {type(terrain).__name__}")
    base_xy = planar(base_xy_at_touchdown, "base_xy_at_touchdown")
    velocity = planar(velocity_w, "velocity_w", max_abs=100.0)
    error = planar(velocity_error_w, "velocity_error_w", max_abs=100.0)
    stance_s = number(stance_duration_s, "stance_duration_s", low=0.0, low_open=True, high=100.0)
    height_m = robot.standing_com_height_m if com_height_m is None else com_height_m
    height_m = number(height_m, "com_height_m", low=0.0, low_open=True, high=100.0)
    margin_m = number(edge_margin_m, "edge_margin_m", low=0.0, high=EDGE_SEARCH_RANGE_M / 2)
    yaw = number(base_yaw_rad, "base_yaw_rad", low=-1e3, high=1e3)
    rate = number(yaw_rate_rad_s, "yaw_rate_rad_s", low=-MAX_YAW_RATE_RAD_S, high=MAX_YAW_RATE_RAD_S)
    offset = np.array(robot.standing_feet_in_base()[leg][:2], dtype=float)
    if lateral_offset_m is not None:
        offset[1] = math.copysign(number(lateral_offset_m, "lateral_offset_m", low=0.0, high=10.0), offset[1])
    offset = rotate(offset, yaw + 0.5 * stance_s * rate)
    travel = BasePath(np.zeros(2), velocity, rate).xy_at(0.5 * stance_s)  # (T/2) v on a straight path
    xy = base_xy + offset + travel + math.sqrt(height_m / GRAVITY_M_S2) * error
    if margin_m > 0.0:
        xy = away_from_edges(terrain, xy, margin_m)
    return np.array([xy[0], xy[1], float(terrain.height(xy[0], xy[1]))])


def stance_feet_in_base(robot, gait, friction: float) -> dict[str, np.ndarray]:
    """The foot offsets [m] in the base frame the FRG centres ``gait``'s stances on: the
    standing feet, for a gait that swings a side's legs together (a pace) brought to
    :func:`~footholds.planning.pendulum.pace_half_width_m` from the base's x axis (HyQ at μ =
    0.6: 0.166 m instead of 0.324 m), where the loop also starts it standing."""
    feet = {leg: np.array(p, dtype=float) for leg, p in robot.standing_feet_in_base().items()}
    if gait.swings_sides:
        mu = number(friction, "friction", low=0.0, low_open=True, high=10.0)
        for p in feet.values():
            p[1] = math.copysign(pace_half_width_m(abs(p[1]), robot.standing_com_height_m, mu), p[1])
    for p in feet.values():
        p.setflags(write=False)
    return feet


def away_from_edges(terrain: Terrain, xy_w: np.ndarray, margin_m: float) -> np.ndarray:
    """``xy_w`` moved along x to the closest point at least ``margin_m`` from every edge.

    Both directions are searched, up to :data:`EDGE_DETOUR_MAX_M` (farther, the point stays);
    a point on the same level (ground height within
    ``SAME_LEVEL_TOL_M``) is preferred to a closer one on another level, unless it lies more
    than ``SAME_LEVEL_DETOUR_M`` farther (stones, whose tilted or uneven tops are each a level
    of their own). The grid search
    (``EDGE_SEARCH_STEP_M``) is refined by bisection, so for the analytic stairs the result
    lies within 1e-9 m of riser +- margin, on the clear side.
    """
    x0, y0 = float(xy_w[0]), float(xy_w[1])
    if float(terrain.edge_distance(x0, y0)) >= margin_m:
        return np.array([x0, y0])
    level = float(terrain.height(x0, y0))

    def clear(x: np.ndarray, same_level: bool) -> np.ndarray:
        ok = terrain.edge_distance(x, y0) >= margin_m
        return ok & (np.abs(terrain.height(x, y0) - level) <= SAME_LEVEL_TOL_M) if same_level else ok

    count = int(round(EDGE_SEARCH_RANGE_M / EDGE_SEARCH_STEP_M))
    k = np.arange(1, count + 1)
    shifts = np.stack([k, -k], axis=1).ravel() * EDGE_SEARCH_STEP_M  # by |shift|, + first
    nearest = {}
    for same_level in (True, False):
        found = np.flatnonzero(clear(x0 + shifts, same_level))
        if found.size:
            nearest[same_level] = shifts[found[0]]
    if nearest:
        # The same level unless it is a detour (a tilted stone has no "same level" nearby).
        same_level = True in nearest and abs(nearest[True]) <= abs(nearest[False]) + SAME_LEVEL_DETOUR_M
        shift = nearest[same_level]
        if abs(nearest[False]) > EDGE_DETOUR_MAX_M:  # no clear ground near: the patch's cells decide
            return np.array([x0, y0])
    else:
        raise ProblemError(
            "edge_margin_m",
            f"no point within +-{EDGE_SEARCH_RANGE_M} m along x of ({x0:.3f}, {y0:.3f}) is {margin_m} m "
            "away from every terrain edge; use a smaller margin",
        )
    # Bisect between the last blocked point (one grid step closer) and the first clear one.
    blocked, free = shift - math.copysign(EDGE_SEARCH_STEP_M, shift), shift
    free = bisect(lambda middles: clear(x0 + middles, same_level), blocked, free, BISECTION_STEPS)
    return np.array([x0 + free, y0])


BISECTION_STEPS = 40
"""Halvings of :func:`away_from_edges`'s last grid step (5 mm to ~5e-15 m)."""


def bisect(test, blocked: float, free: float, steps: int, stage: int = 5) -> float:
    """The ``free`` end after ``steps`` halvings of [blocked, free]: each midpoint becomes ``free``
    where ``test`` passes there, else ``blocked``. ``test`` maps an array of midpoints to booleans;
    it is called once per ``stage`` halvings, on every midpoint those halvings could visit (the
    2^stage - 1 of a binary tree, each computed as the sequential halving computes it), so the
    answer is the sequential one, to the bit, in a fraction of the calls. (5: the least time on
    the stairs, against ~60 µs a call of the terrain's test and ~1 µs a tree node.)"""
    while steps > 0:
        depth = min(stage, steps)
        # The tree of midpoints, level by level: node i's children are 2i + 1, the half left
        # where the test fails at its midpoint (which becomes blocked), and 2i + 2, where it
        # passes (the midpoint becomes free).
        ends = [(blocked, free)]
        middles = []
        for node in range(2**depth - 1):
            low, high = ends[node]
            middle = 0.5 * (low + high)
            middles.append(middle)
            ends += [(middle, high), (low, middle)]
        passed = test(np.array(middles))
        node = 0
        for _ in range(depth):
            if passed[node]:
                free = middles[node]
                node = 2 * node + 2
            else:
                blocked = middles[node]
                node = 2 * node + 1
        steps -= depth
    return free
