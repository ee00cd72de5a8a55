"""Built-in problems made from the robot model and a gait (what the quick start evaluates), and
the commanded speed of each built-in gait for a robot.

Every default is the robot's own (:func:`footholds.robot.robot_defaults`): for HyQ the paper's
numbers, for another robot those numbers scaled to its legs, foot and weight.

The crawl transition is one sub-horizon of a crawl cycle (paper Sec. III-A): four feet down,
one leg swings, four feet down again with the swing foot ``step_m`` ahead. The other feet stay
at the robot's standing footholds and the base moves forward at the gait's mean speed. As in a
static crawl the CoM sways towards the support triangles: at each end (a way-point in the
middle of a four-stance phase) it sits ``sway`` of the way from the standing CoM to the mean
of the centroids of the support triangles of the swing before and the swing after it.
"""

from __future__ import annotations

import numpy as np

from .errors import ProblemError
from .feasibility.problem import BoundaryState, Phase, TransitionProblem
from .gait import GAITS, Gait
from .legs import LEGS
from .planning import support_centre, swinging_legs
from .planning.horizon import ROBOT_F_MAX
from .robot import RobotModel, hyq, robot_defaults
from .robot.defaults import round_to
from .validation import choice

EXAMPLES = ("crawl",)
TROT_SPEED_RATIO = 4.0
"""A trot's commanded speed over the crawl's: HyQ's 0.2 m/s over 0.05 m/s (both scale as √L)."""
PLAN_STAIRS_START_X_M = 0.3
"""HyQ's base x [m] at the start of a plan on the stairs: its first cycle climbs the first step."""


def gait_speed_m_s(robot: RobotModel, gait: str = "crawl") -> float:
    """The commanded forward speed [m/s] of built-in ``gait`` for ``robot``: the crawl's one step
    per period (HyQ 0.05), a trot or a pace :data:`TROT_SPEED_RATIO` times that (HyQ 0.2)."""
    crawl_speed = robot_defaults(robot).velocity_m_s
    paired = choice(gait, "gait", tuple(GAITS)) in ("trot", "pace")
    return crawl_speed * TROT_SPEED_RATIO if paired else crawl_speed


def plan_stairs_start_x_m(robot: RobotModel) -> float:
    """:data:`PLAN_STAIRS_START_X_M` scaled to ``robot`` by leg length [m] (HyQ 0.3)."""
    return round_to(PLAN_STAIRS_START_X_M * robot_defaults(robot).length_scale)


def standing_footholds_w(robot) -> dict[str, np.ndarray]:
    """Ground contact points [m] of the standing robot, base above the world origin."""
    feet = robot.standing_feet_in_base()
    return {leg: np.array([p[0], p[1], 0.0]) for leg, p in feet.items()}


def standing_com_w(robot) -> np.ndarray:
    """CoM [m] of the standing robot, base above the world origin."""
    return np.array([robot.com_in_base[0], robot.com_in_base[1], robot.standing_com_height_m])


def crawl_transition(
    leg: str = "RF",
    step_m: float | None = None,
    *,
    robot=None,
    gait: Gait | None = None,
    friction: float = 0.6,
    max_normal_force_n: float | str | None = ROBOT_F_MAX,
    landing_w=None,
    sway: float = 0.5,
    **problem_fields,
) -> TransitionProblem:
    """The sub-horizon of a crawl cycle in which ``leg`` swings, as a problem.

    Args:
        leg: The swinging leg (LF, RF, LH, RH).
        step_m: Forward step of the swing foot [m]; the base moves step_m per gait period
            (default: the robot's step, HyQ 0.2).
        robot: A RobotModel (default: HyQ from its URDF).
        gait: A crawl-like gait (default: the robot's crawl, HyQ :func:`footholds.gait.crawl`).
        max_normal_force_n: f_max [N], None for unbounded; "robot" (the default): the robot's
            (HyQ 1500).
        landing_w: Explicit landing point [m] of the swing foot (overrides step_m for the
            foot, not for the base motion, which follows the nominal landing) — used to sweep
            landing candidates.
        sway: Fraction of the way the CoM leans towards the coming support triangle.
        **problem_fields: Any other TransitionProblem field (angular, constraints, ...).
    """
    if leg not in LEGS:
        raise ProblemError("leg", f"unknown leg {leg!r}; allowed legs are {list(LEGS)}")
    if robot is None:
        robot = hyq()
    defaults = robot_defaults(robot)
    gait = gait or defaults.gait("crawl")
    step_m = defaults.step_length_m if step_m is None else step_m
    if max_normal_force_n == ROBOT_F_MAX:
        max_normal_force_n = defaults.max_normal_force_n
    subs = gait.cycle_subhorizons()
    index = next((i for i, s in enumerate(subs) if any(leg in w.lift_off for w in s.switches)), None)
    if index is None:
        raise ProblemError("leg", f"{leg} does not swing in one cycle of the {gait.name} gait")
    sub = subs[index]
    before, after = (swinging_legs(subs[(index + k) % len(subs)]) for k in (-1, 1))
    start = standing_footholds_w(robot)
    nominal = dict(start)
    nominal[leg] = start[leg] + [step_m, 0.0, 0.0]
    landed = dict(nominal)
    if landing_w is not None:
        landed[leg] = np.asarray(landing_w, dtype=float)
    phases, lifted = [], False
    for phase in sub.phases:
        lifted = lifted or leg not in phase.stance
        feet = landed if lifted else start
        phases.append(Phase(phase.duration_s, {k: feet[k] for k in LEGS if k in phase.stance}))
    speed = step_m / gait.period_s
    duration = sum(p.duration_s for p in phases)
    com = standing_com_w(robot)
    velocity = np.array([speed, 0.0, 0.0])
    start_com = _sway(com, start, (before, frozenset({leg})), sway)
    end_com = _sway(com, nominal, (frozenset({leg}), after), sway) + velocity * duration  # not the candidate's
    fields = dict(
        mass_kg=robot.mass_kg,
        inertia_body=robot.inertia_body,
        friction=friction,
        max_normal_force_n=max_normal_force_n,
        robot=robot.name,
        name=f"{gait.name} {leg} step {step_m:g} m",
    )
    fields.update(problem_fields)
    return TransitionProblem(
        phases=tuple(phases),
        initial=BoundaryState(com=start_com, com_vel=velocity),
        final=BoundaryState(com=end_com, com_vel=velocity),
        **fields,
    )


def _sway(com_w: np.ndarray, feet_w: dict, swings: tuple[frozenset, frozenset], fraction: float) -> np.ndarray:
    """The CoM moved horizontally ``fraction`` of the way to the mean support centre of two swings."""
    centres = [support_centre(feet_w, legs) for legs in swings]
    out = com_w.copy()
    out[:2] += fraction * (np.mean(centres, axis=0) - com_w[:2])
    return out


def example_problem(name: str, robot: RobotModel | None = None) -> TransitionProblem:
    """Built-in problem ``name`` (one of :data:`EXAMPLES`) for ``robot`` (default HyQ)."""
    choice_names = ", ".join(EXAMPLES)
    if name != "crawl":
        raise ProblemError("example", f"unknown example {name!r}; available: {choice_names}")
    return crawl_transition(robot=robot)
