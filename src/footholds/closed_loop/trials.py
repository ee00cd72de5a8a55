"""Randomized stairs crossings: how robust is the closed loop? (``footholds simulate --trials N --randomize``)

Trial ``i`` draws, from seed ``seed + i``:

* the friction of the ground, uniform in [0.5, 1.0] (the planner and the controller assume
  0.5, the lowest: the robot does not know the true value);
* the stairs: step height uniform in [6, 10] cm, tread depth the default 30 cm ±20 %;
* a lateral push on the trunk of up to 50 N (either side) for 0.1 s, at a random time;
* Gaussian noise on the base state the controller sees: 2 mm, 0.005 rad, 0.01 m/s, 0.02 rad/s.

A trial succeeds when the robot crosses the stairs (the CoM 0.5 m past the last riser) without
falling (:func:`~footholds.closed_loop.metrics.metrics`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from ..gait import Gait
from ..robot import RobotModel
from ..terrain.scenarios import StairsTerrain
from .metrics import STAIRS_START_X_M, metrics, stairs_goal_x_m
from .planner import PlannerSettings
from .simulate import Disturbances, LoopSettings, run_closed_loop

ASSUMED_FRICTION = 0.5
STATE_NOISE = (0.002, 0.005, 0.01, 0.02)
SPEED_M_S = 0.05


@dataclass(frozen=True)
class TrialSetup:
    """What trial ``seed`` drew."""

    seed: int
    friction: float
    step_height_m: float
    tread_m: float
    push_force_n: float
    push_time_s: float


def draw(seed: int, duration_s: float) -> TrialSetup:
    """The randomized setup of one trial (module doc)."""
    rng = np.random.default_rng(seed)
    return TrialSetup(
        seed=int(seed),
        friction=float(rng.uniform(0.5, 1.0)),
        step_height_m=float(rng.uniform(0.06, 0.10)),
        tread_m=float(0.30 * rng.uniform(0.8, 1.2)),
        push_force_n=float(rng.uniform(-50.0, 50.0)),
        push_time_s=float(rng.uniform(1.0, max(1.0, duration_s - 2.0))),
    )


def crossing_time_s(stairs: StairsTerrain) -> float:
    """Simulated time [s] the crawl needs to get the CoM past the stairs, with some margin."""
    distance = stairs_goal_x_m(stairs) - STAIRS_START_X_M
    return float(np.ceil(distance / SPEED_M_S * 1.05 / 4.0) * 4.0)  # whole gait cycles


def run_trial(robot: RobotModel, gait: Gait, setup: TrialSetup, planner: PlannerSettings) -> dict:
    """One randomized crossing: its setup and metrics."""
    stairs = StairsTerrain(step_height_m=setup.step_height_m, tread_m=setup.tread_m)
    duration = crossing_time_s(stairs)
    settings = replace(planner, friction=ASSUMED_FRICTION)
    disturbances = Disturbances(
        push_force_w=(0.0, setup.push_force_n, 0.0),
        push_time_s=setup.push_time_s,
        push_duration_s=0.1,
        state_noise=STATE_NOISE,
        seed=setup.seed,
        controller_friction=ASSUMED_FRICTION,
    )
    result = run_closed_loop(
        robot,
        gait,
        stairs,
        settings,
        LoopSettings(duration_s=duration, start_xy_w=(STAIRS_START_X_M, 0.0)),
        friction=setup.friction,
        disturbances=disturbances,
    )
    figures = metrics(result, goal_x_m=stairs_goal_x_m(stairs), duration_s=duration)
    return {"setup": asdict(setup), **figures}


def run_trials(
    robot: RobotModel, gait: Gait, planner: PlannerSettings, count: int, seed: int = 0, progress=None
) -> dict:
    """``count`` randomized crossings from seeds ``seed .. seed + count - 1``: the success rate,
    the failures' seeds and every trial's setup and metrics."""
    trials = []
    for i in range(count):
        setup = draw(seed + i, crossing_time_s(StairsTerrain()))
        trials.append(run_trial(robot, gait, setup, planner))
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
