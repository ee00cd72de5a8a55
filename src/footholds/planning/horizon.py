"""Horizon problem generation: a gait, a terrain and a velocity command -> a TransitionProblem.

Paper Sec. III-A and Sec. V: the horizon (``cycles`` gait periods) is described by its contact
switches and partitioned into sub-horizons chained at way-points; the footholds are the
nominal ones of the foothold reference generator (FRG) and the way-points are user-defined
desired states x_d. Here:

* the base moves at the commanded velocity, b_xy(t) = b_xy(t_start) + v (t - t_start), yaw 0;
  with a yaw rate ω the heading turns, ψ(t) = ψ_start + ω (t - t_start), the velocity turns with
  it and the base follows an arc (:class:`~footholds.planning.path.BasePath`); a
  :class:`~footholds.planning.path.CommandSchedule` steps the velocity and the yaw rate;
* the footholds at t_start are the standing ones under the base; each leg's foothold changes
  at its touch-down to :func:`footholds.planning.nominal.reference_foothold` (base at touch-down,
  stance duration duty_factor * period, the heading's turn over the stance; a pace's feet
  nearer the body, :func:`~footholds.planning.pendulum.pace_half_width_m`);
* a desired state at time t (the ends and every junction) has
  - CoM xy: b_xy(t) + the standing CoM offset (turned by ψ), swayed ``sway`` of the way towards the mean of
    the support centroids of the swing before and the swing after t (a triangle in a crawl,
    a diagonal pair's midpoint in a trot), as :mod:`footholds.examples` does;
  - CoM z: mean ground height under the four current footholds + the standing CoM height;
  - CoM velocity (v(t), vz) with vz the finite-difference slope of the neighbouring states' CoM
    heights; acceleration and jerk 0; a pace adds the sideways velocity and jerk of the
    periodic pendulum over the coming support line (:mod:`~footholds.planning.pendulum`);
  - orientation (0, pitch, ψ(t)), pitch = -atan2(front - hind mean foot height, their distance
    along the heading) (ZYX: climbing gives a negative pitch), its rate by finite differences,
    the yaw rate ω.

Everything is computed once in gait time (absolute, from ``t_start_s``); the problem's own
time starts at 0 with its first phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..feasibility.model.dynamics import inscribed_pyramid_friction
from ..feasibility.problem import BoundaryState, Phase, TransitionProblem
from ..gait import Gait, SubHorizon
from ..legs import LEGS
from ..robot import RobotModel, robot_defaults
from ..terrain import Terrain
from ..validation import MAX_ABS_COORDINATE_M, array, number
from .nominal import planar, reference_foothold, stance_feet_in_base
from .path import BasePath, CommandSchedule, rotate
from .pendulum import lateral_sway

FRONT, HIND = ("LF", "RF"), ("LH", "RH")
MAX_CYCLES = 100
ROBOT_F_MAX = "robot"
"""``max_normal_force_n`` value meaning the robot's derived f_max (:func:`footholds.robot.robot_defaults`)."""
_TIME_TOL_S = 1e-9  # a foothold placed at a touch-down counts from that instant on


class FootholdEvent(NamedTuple):
    """``leg`` stands on ``foothold_w`` [m] from ``touch_down_time_s`` [s] (gait time) on.

    The footholds the horizon starts from are listed with ``touch_down_time_s = t_start_s``.
    """

    leg: str
    touch_down_time_s: float
    foothold_w: np.ndarray


@dataclass(frozen=True, eq=False)
class PlanSetup:
    """Everything :func:`plan_setup` decided, for printing and plotting.

    Attributes:
        problem: The TransitionProblem (its time starts at 0 at ``state_times_s[0]``).
        footholds: Every foothold, time ordered: the initial ones, then one per touch-down.
        state_times_s: Gait times [s] of the desired states: t_start, the junctions, the end.
        states: The desired states at ``state_times_s``: initial, the way-points, final.
        base_velocity_w: Commanded base velocity, world xy [m/s], at ``state_times_s[0]``.
        start_base_xy: Base position, world xy [m], at ``state_times_s[0]``.
        base_path: The commanded base motion (position, heading) from then on.
    """

    problem: TransitionProblem
    footholds: tuple[FootholdEvent, ...]
    state_times_s: tuple[float, ...]
    states: tuple[BoundaryState, ...]
    base_velocity_w: np.ndarray
    start_base_xy: np.ndarray
    base_path: BasePath | CommandSchedule

    def base_xy_at(self, t_s: float) -> np.ndarray:
        """The planned base position, world xy [m], at gait time ``t_s`` [s]."""
        return self.base_path.xy_at(t_s)

    def base_yaw_at(self, t_s: npt.ArrayLike) -> np.ndarray | float:
        """The planned heading [rad] at gait time(s) ``t_s`` [s]."""
        return self.base_path.yaw_at(t_s)

    @property
    def junction_times_s(self) -> tuple[float, ...]:
        """Gait times [s] of the way-points (interior junctions of the sub-horizons)."""
        return self.state_times_s[1:-1]

    def footholds_of(self, leg: str) -> tuple[FootholdEvent, ...]:
        """The footholds of one leg in time order."""
        return tuple(e for e in self.footholds if e.leg == leg)

    def foothold_at(self, leg: str, t_s: float) -> np.ndarray:
        """Where ``leg`` stands (or last stood) at gait time ``t_s`` [s]."""
        current = self.footholds_of(leg)[0]
        for event in self.footholds_of(leg):
            if event.touch_down_time_s <= t_s + _TIME_TOL_S:
                current = event
        return current.foothold_w


def plan_setup(
    robot: RobotModel,
    gait: Gait,
    terrain: Terrain,
    *,
    velocity_w=None,
    cycles: int = 1,
    start_base_xy=(0.0, 0.0),
    t_start_s: float = 0.0,
    friction: float = 0.6,
    max_normal_force_n: float | str | None = ROBOT_F_MAX,
    sway: float | None = None,
    start_from_rest: bool = False,
    steady_state: bool = True,
    edge_margin_m: float | None = None,
    initial_footholds=None,
    initial_state: BoundaryState | None = None,
    yaw_rate_rad_s: float = 0.0,
    start_base_yaw_rad: float = 0.0,
    base_path: BasePath | CommandSchedule | None = None,
    **problem_fields,
) -> PlanSetup:
    """The horizon of ``cycles`` gait periods from ``t_start_s``, as a problem and its setup.

    Args:
        robot: The robot (mass, inertia, standing feet and CoM).
        gait: The periodic gait (:func:`footholds.gait.crawl`, :func:`footholds.gait.trot`).
        terrain: The ground (:func:`footholds.terrain.scenario`).
        velocity_w: Commanded base velocity, world xy [m/s]. Default: the robot's crawl speed
            along +x (:func:`footholds.robot.robot_defaults`; HyQ 0.05 m/s, the 0.2 m crawl step
            per 4 s period of :mod:`footholds.examples`).
        cycles: Number of gait periods in the horizon (integer >= 1).
        start_base_xy: Base position, world xy [m], at ``t_start_s``.
        t_start_s: Gait time [s] the horizon starts at.
        friction, max_normal_force_n: Contact limits (see TransitionProblem); the default
            ``"robot"`` is the robot's derived f_max (HyQ 1500 N), None no bound. A foot on
            ground with a friction layer gets the layer's own (:func:`ground_pyramid_friction`);
            ``friction`` holds where the terrain reports none.
        sway: Fraction in [0, 1] of the way the CoM leans towards the support polygons.
            Default: 0.5 for gaits that swing one leg at a time (crawl), 1.0 for gaits that
            swing pairs (trot): a trot's way-point CoM then sits where the two support
            diagonals cross, which is what makes its two-foot phases balanceable.
        start_from_rest: CoM velocity and orientation rate 0 at t_start (default: the robot is
            already walking at ``velocity_w``).
        steady_state: The feet at t_start stand where the FRG put them at their last
            touch-down before t_start, as if the robot had been walking at ``velocity_w``
            (default). Raibert-style footholds are then centred on each stance, so the CoM
            crosses a trot's support diagonal at mid-stance. False: the standing footholds.
        edge_margin_m: Clearance [m] of the FRG footholds from terrain edges. Default: the
            robot's (``EDGE_MARGIN_M`` = 8 cm for HyQ, scaled with the leg length).
        initial_footholds: Where legs stand at t_start (leg -> contact point, world [m]), e.g.
            where a robot's feet really landed; they replace the steady-state or standing
            footholds of those legs.
        initial_state: The CoM and orientation state at t_start (e.g. the previous plan's
            reference there), instead of the desired one.
        yaw_rate_rad_s: Commanded yaw rate [rad/s]: the heading turns from
            ``start_base_yaw_rad`` and ``velocity_w`` (its value at t_start) turns with it.
        start_base_yaw_rad: Heading [rad] at t_start.
        base_path: The commanded motion as a path (a :class:`~footholds.planning.path.BasePath`
            or a :class:`~footholds.planning.path.CommandSchedule` of velocity steps and turns),
            taken from t_start on at ``start_base_xy``; it replaces ``velocity_w``,
            ``yaw_rate_rad_s`` and ``start_base_yaw_rad``.
        **problem_fields: Any other TransitionProblem field (angular, boundary, name, ...).
    """
    _check_types(robot, gait, terrain)
    derived = robot_defaults(robot)
    if velocity_w is None:
        velocity_w = (derived.velocity_m_s, 0.0)
    if isinstance(max_normal_force_n, str):
        if max_normal_force_n != ROBOT_F_MAX:
            raise ProblemError(
                "max_normal_force_n", f'must be a force [N], None (no bound) or "robot", got {max_normal_force_n!r}'
            )
        max_normal_force_n = derived.max_normal_force_n
    if edge_margin_m is None:
        edge_margin_m = derived.frg_edge_margin_m
    velocity = planar(velocity_w, "velocity_w", max_abs=10.0)
    start_xy = planar(start_base_xy, "start_base_xy")
    cycles = number(cycles, "cycles", low=1, high=MAX_CYCLES, integer=True)
    t0 = number(t_start_s, "t_start_s", low=-1e6, high=1e6)
    if sway is None:
        sway = 1.0 if gait.swings_pairs else 0.5
    sway = number(sway, "sway", low=0.0, high=1.0)
    for flag, value in (("start_from_rest", start_from_rest), ("steady_state", steady_state)):
        if not isinstance(value, bool):
            raise ProblemError(flag, f"must be True or False, got {value!r}")

    if base_path is None:
        path = BasePath(start_xy, velocity, yaw_rate_rad_s, t0, start_base_yaw_rad)
    elif isinstance(base_path, (BasePath, CommandSchedule)):
        path = base_path.advanced(t0, start_xy)
        velocity = np.array(path.velocity_at(t0))
    else:
        raise ProblemError("base_path", f"must be a BasePath or a CommandSchedule, got {type(base_path).__name__}")

    subs = gait.subhorizons(t0, cycles * gait.period_s)
    if any(not phase.stance for sub in subs for phase in sub.phases):
        raise ProblemError(
            "gait",
            f"the {gait.name} gait (duty factor {gait.duty_factor:g}) has flight phases "
            "with no foot on the ground, which a TransitionProblem cannot hold; use a "
            "duty factor that keeps a foot down (>= 0.5 for a trot)",
        )
    given = _initial_footholds(initial_footholds)
    if initial_state is not None and not isinstance(initial_state, BoundaryState):
        raise ProblemError("initial_state", f"must be a BoundaryState, got {type(initial_state).__name__}")
    footholds = _plan_footholds(
        robot,
        gait,
        terrain,
        path,
        t0,
        cycles * gait.period_s,
        edge_margin_m,
        steady_state and not start_from_rest,
        given,
        _lateral_offset(robot, gait, friction),
    )
    timeline = _Footholds(footholds)
    phases, ground_at = [], {}  # a foot stands on one foothold for many phases: one query each
    for sub in subs:
        for phase in sub.phases:
            feet = timeline.at(0.5 * (phase.t_start_s + phase.t_end_s))
            legs = [leg for leg in LEGS if leg in phase.stance]
            normals, frictions = {}, {}
            for leg in legs:
                key = (float(feet[leg][0]), float(feet[leg][1]))
                if key not in ground_at:
                    ground_at[key] = _ground(terrain, *key)
                normals[leg], mu = ground_at[key]
                if mu is not None:
                    frictions[leg] = mu
            # Rounded to the nanosecond: t_end - t_start of absolute gait times carries round-off that
            # differs from one start time to the next, and the NLP's structure (and the convex
            # terms' cache) is keyed by the durations: a receding-horizon planner would rebuild it.
            duration = round(phase.t_end_s - phase.t_start_s, 9)
            phases.append(Phase(duration, {leg: feet[leg] for leg in legs}, normals, frictions))
    times = [t0] + [s.t_end_s for s in subs]
    states = _desired_states(robot, gait, subs, times, timeline, path, sway, start_from_rest)
    if initial_state is not None:
        states[0] = initial_state
    plural = "" if cycles == 1 else "s"
    data = dict(
        mass_kg=robot.mass_kg,
        inertia_body=robot.inertia_body,
        friction=friction,
        max_normal_force_n=max_normal_force_n,
        robot=robot.name,
        name=f"{gait.name} {terrain.name} {cycles} cycle{plural}",
    )
    data.update(problem_fields)
    problem = TransitionProblem(
        phases=tuple(phases),
        initial=states[0],
        final=states[-1],
        waypoints=tuple(states[1:-1]),
        subhorizon_phases=tuple(len(s.phases) for s in subs),
        **data,
    )
    velocity.setflags(write=False)
    start_xy.setflags(write=False)
    return PlanSetup(problem, tuple(footholds), tuple(float(t) for t in times), tuple(states), velocity, start_xy, path)


def plan_problem(robot: RobotModel, gait: Gait, terrain: Terrain, **options) -> TransitionProblem:
    """The horizon problem of :func:`plan_setup` (same arguments), without the setup."""
    return plan_setup(robot, gait, terrain, **options).problem


def _initial_footholds(value) -> dict[str, np.ndarray]:
    if value is None:
        return {}
    if not hasattr(value, "items"):
        raise ProblemError("initial_footholds", f"must map legs {list(LEGS)} to points [m], got {type(value).__name__}")
    out = {}
    for leg, point in value.items():
        if leg not in LEGS:
            raise ProblemError(f"initial_footholds.{leg}", f"unknown leg {leg!r}; allowed legs are {list(LEGS)}")
        out[leg] = array(point, f"initial_footholds.{leg}", (3,), max_abs=MAX_ABS_COORDINATE_M)
        out[leg].setflags(write=False)
    return out


def _plan_footholds(
    robot, gait, terrain, path, t0, horizon_s, edge_margin_m, steady_state: bool, given: dict, lateral_m
) -> list[FootholdEvent]:
    """The footholds at ``t0``, then one FRG foothold per touch-down in the horizon.

    At ``t0`` a leg stands on its ``given`` foothold, else where the FRG put it at its last
    touch-down of the previous period (``steady_state``), else at its standing foothold.
    ``lateral_m``: the FRG's lateral foot offset per leg (None: the standing ones).
    """
    feet_in_base = robot.standing_feet_in_base()
    stance_s = gait.duty_factor * gait.period_s
    footholds = []
    previous = {leg: w.time_s for w in gait.switches(t0 - gait.period_s, gait.period_s + 1e-9) for leg in w.touch_down}
    for leg in LEGS:
        if leg in given:
            p = given[leg]
        elif steady_state and leg in previous and gait.in_stance(leg, t0):
            p = _frg(robot, leg, path, previous[leg], stance_s, terrain, edge_margin_m, lateral_m)
        else:
            p = _on_ground(terrain, path.xy_at(t0) + rotate(feet_in_base[leg][:2], float(path.yaw_at(t0))))
        p.setflags(write=False)
        footholds.append(FootholdEvent(leg, t0, p))
    for switch in gait.switches(t0, horizon_s):
        for leg in sorted(switch.touch_down, key=LEGS.index):
            p = _frg(robot, leg, path, switch.time_s, stance_s, terrain, edge_margin_m, lateral_m)
            p.setflags(write=False)
            footholds.append(FootholdEvent(leg, switch.time_s, p))
    return footholds


def _frg(robot, leg, path, t_s, stance_s, terrain, edge_margin_m, lateral_m=None) -> np.ndarray:
    """The FRG foothold of ``leg`` touching down at gait time ``t_s`` on ``path``."""
    return reference_foothold(
        robot,
        leg,
        path.xy_at(t_s),
        path.velocity_at(t_s),
        stance_s,
        terrain,
        edge_margin_m=edge_margin_m,
        base_yaw_rad=float(path.yaw_at(t_s)),
        yaw_rate_rad_s=path.yaw_rate_at(t_s),
        lateral_offset_m=None if lateral_m is None else lateral_m[leg],
    )


def stance_phase(terrain: Terrain, duration_s: float, feet_w) -> Phase:
    """A phase of ``duration_s`` [s] on the contact points ``feet_w`` (leg -> world [m]), each
    foot with the terrain's normal and friction layer (:func:`ground_pyramid_friction`) under it."""
    ground = {leg: _ground(terrain, float(p[0]), float(p[1])) for leg, p in feet_w.items()}
    frictions = {leg: mu for leg, (_, mu) in ground.items() if mu is not None}
    return Phase(duration_s, dict(feet_w), {leg: normal for leg, (normal, _) in ground.items()}, frictions)


def _ground(terrain: Terrain, x: float, y: float) -> tuple[np.ndarray, float | None]:
    """The terrain's normal at ``(x, y)`` and its layer's pyramid coefficient (None: no layer there)."""
    mu = float(ground_pyramid_friction(terrain, x, y))
    return np.asarray(terrain.normal(x, y), dtype=float), mu if np.isfinite(mu) else None


def ground_pyramid_friction(terrain: Terrain, x, y) -> np.ndarray:
    """The pyramid coefficient a contact at world ``(x, y)`` [m] gets from the terrain's friction
    layer: the pyramid inscribed in its Coulomb cone, μ / √2
    (:func:`~footholds.feasibility.model.dynamics.inscribed_pyramid_friction`); NaN where the
    terrain reports no friction."""
    return inscribed_pyramid_friction(np.asarray(terrain.friction(x, y), dtype=float))


def _lateral_offset(robot, gait, friction) -> dict[str, float] | None:
    """A pace's lateral foot offsets per leg [m] (:func:`~.nominal.stance_feet_in_base`); None
    for other gaits (the standing ones)."""
    if not gait.swings_sides:
        return None
    return {leg: abs(float(p[1])) for leg, p in stance_feet_in_base(robot, gait, friction).items()}


def _desired_states(robot, gait, subs, times, timeline, path, sway, start_from_rest) -> list[BoundaryState]:
    """The user-defined states x_d at ``times`` (t_start, the junctions, the end); module doc."""
    swings = [swinging_legs(s) for s in subs]
    # The horizon is whole periods: the swing before t_start is the last one, shifted.
    around = [swings[-1], *swings, swings[0]]
    com_offset = np.asarray(robot.com_in_base[:2], dtype=float)
    com, pitch, side_vel, side_jerk = [], [], [], []
    for i, t in enumerate(times):
        feet = timeline.at(t)
        heading = float(path.yaw_at(t))
        com_xy = path.xy_at(t) + rotate(com_offset, heading)
        targets = [support_centre(feet, legs) for legs in (around[i], around[i + 1]) if legs]
        if targets:
            com_xy = com_xy + sway * (np.mean(targets, axis=0) - com_xy)
        com.append([*com_xy, np.mean([feet[k][2] for k in LEGS]) + robot.standing_com_height_m])
        pitch.append(_pitch(feet, heading))
        velocity, jerk = _side_sway(robot, gait, feet, around[i + 1], com_xy, heading)
        side_vel.append(velocity)
        side_jerk.append(jerk)
    com, pitch = np.array(com), np.array(pitch)
    com_vz, pitch_rate = _slopes(times, com[:, 2]), _slopes(times, pitch)
    states = []
    for i, t in enumerate(times):
        still = start_from_rest and i == 0
        velocity = path.velocity_at(t) + side_vel[i]
        states.append(
            BoundaryState(
                com=com[i],
                com_vel=np.zeros(3) if still else [velocity[0], velocity[1], com_vz[i]],
                com_jerk=np.zeros(3) if still else [*side_jerk[i], 0.0],
                orientation=[0.0, pitch[i], float(path.yaw_at(t))],
                orientation_rate=[0.0, 0.0 if still else pitch_rate[i], 0.0 if still else path.yaw_rate_at(t)],
            )
        )
    return states


def _side_sway(robot, gait, feet, swinging_next, com_xy, heading) -> tuple[np.ndarray, np.ndarray]:
    """A pace's sideways CoM velocity [m/s] and jerk [m/s^3] (world xy) at a way-point whose
    next swing is ``swinging_next``: the periodic pendulum over the coming support line
    (:func:`~.pendulum.lateral_sway`); zeros for other gaits."""
    if not gait.swings_sides or not swinging_next:
        return np.zeros(2), np.zeros(2)
    left = rotate(np.array([0.0, 1.0]), heading)
    offset = float(np.dot(support_centre(feet, swinging_next) - com_xy, left))  # + : support on the left
    four_stance_s = max(gait.duty_factor - 0.5, 0.0) * gait.period_s
    sway = lateral_sway(abs(offset), robot.standing_com_height_m, 0.5 * gait.period_s, four_stance_s)
    towards = math.copysign(1.0, offset) * left
    return sway.speed_m_s * towards, -sway.jerk_m_s3 * towards


class _Footholds:
    """Per-leg foothold timelines: which foothold each leg is on at a gait time."""

    def __init__(self, events: list[FootholdEvent]) -> None:
        self.events = sorted(events, key=lambda e: e.touch_down_time_s)

    def at(self, t_s: float) -> dict[str, np.ndarray]:
        return {e.leg: e.foothold_w for e in self.events if e.touch_down_time_s <= t_s + _TIME_TOL_S}


def _check_types(robot, gait, terrain) -> None:
    for name, value, kind, hint in (
        ("robot", robot, RobotModel, "footholds.robot.hyq() or from_parameters()"),
        ("gait", gait, Gait, "footholds.gait.crawl() or trot()"),
        ("terrain", terrain, Terrain, 'footholds.terrain.scenario("flat")'),
    ):
        if not isinstance(value, kind):
            raise ProblemError(name, f"must be a {kind.__name__}, e.g. {hint}; got {type(value).__name__}")


def _on_ground(terrain: Terrain, xy: np.ndarray) -> np.ndarray:
    p = np.array([xy[0], xy[1], float(terrain.height(xy[0], xy[1]))])
    p.setflags(write=False)
    return p


def swinging_legs(sub: SubHorizon) -> frozenset[str]:
    """The legs that are off the ground at some time in the sub-horizon."""
    return frozenset(leg for phase in sub.phases for leg in LEGS if leg not in phase.stance)


def support_centre(feet: dict[str, np.ndarray], swinging: frozenset[str]) -> np.ndarray:
    """Mean xy of the feet in stance during a swing: triangle centroid, or diagonal midpoint."""
    return np.mean([feet[leg][:2] for leg in LEGS if leg not in swinging], axis=0)


def _pitch(feet: dict[str, np.ndarray], heading_rad: float = 0.0) -> float:
    """Base pitch [rad] aligning the body with the front and hind feet (ZYX, + = nose down),
    their distance measured along the heading."""
    front, hind = (np.mean([feet[k] for k in legs], axis=0) for legs in (FRONT, HIND))
    along = rotate(front[:2] - hind[:2], -heading_rad)[0]
    return -math.atan2(front[2] - hind[2], along)


def _slopes(times_s, values) -> np.ndarray:
    """d(value)/dt at each time: central differences inside, one-sided at the two ends."""
    t, v = np.asarray(times_s, dtype=float), np.asarray(values, dtype=float)
    if len(t) < 2:
        return np.zeros_like(v)
    before, after = np.r_[0, np.arange(len(t) - 1)], np.r_[np.arange(1, len(t)), len(t) - 1]
    return (v[after] - v[before]) / (t[after] - t[before])
