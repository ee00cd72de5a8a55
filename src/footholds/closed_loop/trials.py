"""Randomized walks: how robust is the closed loop? (``footholds simulate --trials N --randomize``)

A trial walks a gait (any: crawl, trot, pace) over the stairs, crossing them, or over flat
ground for as long as the stairs crossing takes. Trial ``i`` draws, from seed ``seed + i``,
HyQ's ranges scaled to the robot by its leg length over HyQ's, ``s``, and its mass ``m`` over
HyQ's 86.774 kg (:func:`footholds.robot.robot_defaults`; for HyQ these are the numbers below,
s = 1):

* the friction of the ground, uniform in [0.5, 1.0] (the planner and the controller assume
  0.5, the lowest: the robot does not know the true value);
* on the stairs: step height uniform in [6, 10] cm × s, tread depth 30 cm × s ±20 %, the
  landing and the first riser where the robot's stairs have them;
* a lateral push on the push body of up to 50 N × (m / 86.774 kg) × √s (either side) for 0.1 s,
  at a random time from 1 s × √s to 2 s × √s before the end: the same velocity change relative
  to the robot's Froude-scaled speed;
* Gaussian noise on the base state the controller sees: 2 mm × s, 0.005 rad, 0.01 m/s × √s,
  0.02 rad/s / √s.

A trial succeeds when the robot crosses the stairs (the CoM :func:`~footholds.closed_loop.metrics.stairs_clear_m`
past the last riser, HyQ 0.5 m), or on flat ground walks the whole time, without falling
(:func:`~footholds.closed_loop.metrics.metrics`). The time is the stairs crossing's at the gait's
speed (:func:`crossing_time_s`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..gait import Gait
from ..robot import RobotModel, robot_defaults
from ..robot.defaults import HYQ_MASS_KG
from ..terrain.scenarios import STAIRS_START_X_M, FlatTerrain, StairsTerrain
from ..validation import choice, number
from .metrics import metrics, stairs_goal_x_m
from .planner import PlannerSettings
from .simulate import Disturbances, LoopSettings, run_closed_loop

TRIAL_SCENARIOS = ("stairs", "flat")
ASSUMED_FRICTION = 0.5
STATE_NOISE = (0.002, 0.005, 0.01, 0.02)
"""HyQ's state-noise standard deviations: position [m], orientation [rad], linear [m/s] and
angular velocity [rad/s]."""

_HYQ_CRAWL_M_S, _HYQ_PERIOD_S = 0.05, 4.0


@dataclass(frozen=True)
class TrialSetup:
    """What trial ``seed`` drew."""

    seed: int
    friction: float
    step_height_m: float
    tread_m: float
    push_force_n: float
    push_time_s: float


def _scales(robot: RobotModel | None) -> tuple[float, float]:
    """(leg length over HyQ's, mass over HyQ's to 4 significant digits) of ``robot``; (1, 1) for
    None and for HyQ."""
    if robot is None:
        return 1.0, 1.0
    return robot_defaults(robot).length_scale, float(f"{robot.mass_kg / HYQ_MASS_KG:.4g}")


def draw(seed: int, duration_s: float, robot: RobotModel | None = None) -> TrialSetup:
    """The randomized setup of one trial of ``duration_s`` [s] for ``robot`` (module doc; None: HyQ)."""
    s, mass = _scales(robot)
    rng = np.random.default_rng(seed)
    return TrialSetup(
        seed=int(seed),
        friction=float(rng.uniform(0.5, 1.0)),
        step_height_m=float(rng.uniform(0.06, 0.10) * s),
        tread_m=float(0.30 * s * rng.uniform(0.8, 1.2)),
        push_force_n=float(rng.uniform(-50.0, 50.0) * mass * math.sqrt(s)),
        push_time_s=float(rng.uniform(math.sqrt(s), max(math.sqrt(s), duration_s - 2.0 * math.sqrt(s)))),
    )


def crossing_time_s(
    stairs: StairsTerrain,
    robot: RobotModel | None = None,
    gait: Gait | None = None,
    speed_m_s: float | None = None,
) -> float:
    """Simulated time [s] ``robot`` (None: HyQ) needs to get the CoM past the stairs from its
    stairs start at ``speed_m_s`` [m/s] with ``gait``, with 5 % margin, in whole gait periods.
    Defaults: the robot's crawl at its crawl speed."""
    if robot is None:
        start_m, speed, period_s = STAIRS_START_X_M, _HYQ_CRAWL_M_S, _HYQ_PERIOD_S
    else:
        defaults = robot_defaults(robot)
        start_m, speed, period_s = defaults.stairs_start_x_m, defaults.velocity_m_s, defaults.crawl_period_s
    if gait is not None:
        period_s = gait.period_s
    if speed_m_s is not None:
        speed = number(speed_m_s, "speed_m_s", low=0.0, low_open=True, high=100.0)
    distance = stairs_goal_x_m(stairs, robot=robot) - start_m
    return float(np.ceil(distance / speed * 1.05 / period_s) * period_s)


def run_trial(
    robot: RobotModel, gait: Gait | None, setup: TrialSetup, planner: PlannerSettings, scenario: str = "stairs"
) -> dict:
    """One randomized walk (``scenario`` "stairs" or "flat"): its setup and metrics (``gait``
    None: the robot's crawl)."""
    choice(scenario, "scenario", TRIAL_SCENARIOS)
    defaults = robot_defaults(robot)
    s = defaults.length_scale
    gait = defaults.gait("crawl") if gait is None else gait
    stairs = defaults.stairs(step_height_m=setup.step_height_m, tread_m=setup.tread_m)
    duration = crossing_time_s(stairs, robot, gait, _speed(planner, robot))
    terrain = stairs if scenario == "stairs" else FlatTerrain()
    position, orientation, linear, angular = STATE_NOISE
    disturbances = Disturbances(
        push_force_w=(0.0, setup.push_force_n, 0.0),
        push_time_s=setup.push_time_s,
        push_duration_s=0.1,
        state_noise=(position * s, orientation, linear * math.sqrt(s), angular / math.sqrt(s)),
        seed=setup.seed,
        controller_friction=ASSUMED_FRICTION,
    )
    result = run_closed_loop(
        robot,
        gait,
        terrain,
        replace(planner, friction=ASSUMED_FRICTION),
        LoopSettings(duration_s=duration, start_xy_w=(defaults.stairs_start_x_m, 0.0)),
        friction=setup.friction,
        disturbances=disturbances,
    )
    goal_x_m = stairs_goal_x_m(stairs, robot=robot) if scenario == "stairs" else None
    figures = metrics(result, goal_x_m=goal_x_m, duration_s=duration)
    return {"setup": asdict(setup), **figures}


def _speed(planner: PlannerSettings, robot: RobotModel) -> float:
    """The top commanded speed [m/s] of ``planner`` for ``robot`` (its crawl speed when not given)."""
    return planner.for_robot(robot).top_speed_m_s


def run_trials(
    robot: RobotModel,
    gait: Gait | None,
    planner: PlannerSettings,
    count: int,
    seed: int = 0,
    progress=None,
    scenario: str = "stairs",
) -> dict:
    """``count`` randomized walks (``scenario`` "stairs" or "flat", module doc) from seeds
    ``seed .. seed + count - 1``: the success rate, the failures' seeds and every trial's setup
    and metrics."""
    choice(scenario, "scenario", TRIAL_SCENARIOS)
    defaults = robot_defaults(robot)
    gait = defaults.gait("crawl") if gait is None else gait
    duration = crossing_time_s(defaults.stairs(), robot, gait, _speed(planner, robot))
    trials = []
    for i in range(count):
        setup = draw(seed + i, duration, robot)
        trials.append(run_trial(robot, gait, setup, planner, scenario))
        if progress is not None:
            progress(i + 1, count, trials[-1]["success"])
    failed = [t["setup"]["seed"] for t in trials if not t["success"]]
    return {
        "trials": count,
        "successes": count - len(failed),
        "success_rate": (count - len(failed)) / count,
        "failed_seeds": failed,
        "per_trial": trials,
    }
