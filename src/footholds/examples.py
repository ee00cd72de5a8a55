"""Built-in problems made from the robot model and a gait: what the quick start evaluates.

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
from .gait import Gait, crawl
from .legs import LEGS
from .planning import support_centre, swinging_legs
from .robot import hyq

EXAMPLES = ("crawl",)


def standing_footholds_w(robot) -> dict[str, np.ndarray]:
    """Ground contact points [m] of the standing robot, base above the world origin."""
    feet = robot.standing_feet_in_base()
    return {leg: np.array([p[0], p[1], 0.0]) for leg, p in feet.items()}


def standing_com_w(robot) -> np.ndarray:
    """CoM [m] of the standing robot, base above the world origin."""
    return np.array([robot.com_in_base[0], robot.com_in_base[1], robot.standing_com_height_m])


def crawl_transition(
    leg: str = "RF",
    step_m: float = 0.2,
    *,
    robot=None,
    gait: Gait | None = None,
    friction: float = 0.6,
    max_normal_force_n: float | None = 1500.0,
    landing_w=None,
    sway: float = 0.5,
    **problem_fields,
) -> TransitionProblem:
    """The sub-horizon of a crawl cycle in which ``leg`` swings, as a problem.

    Args:
        leg: The swinging leg (LF, RF, LH, RH).
        step_m: Forward step of the swing foot [m]; the base moves step_m per gait period.
        robot: A RobotModel (default: HyQ from its URDF).
        gait: A crawl-like gait (default :func:`footholds.gait.crawl`).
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
    gait = gait or crawl()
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


def example_problem(name: str) -> TransitionProblem:
    choice_names = ", ".join(EXAMPLES)
    if name != "crawl":
        raise ProblemError("example", f"unknown example {name!r}; available: {choice_names}")
    return crawl_transition()
