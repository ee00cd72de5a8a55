"""Randomized walks: how robust is the closed loop? (``footholds simulate --trials N --randomize``)

A trial walks a gait (any: crawl, trot, pace) over the stairs, crossing them, over flat ground
for as long as the stairs crossing takes, or across a field of tilted stones (``tilted_stones``:
:class:`~footholds.terrain.scenarios.TiltedStones`, its stones drawn from the trial's seed).
Trial ``i`` draws, from seed ``seed + i``, HyQ's ranges scaled to the robot by its leg length
over HyQ's, ``s``, and its mass ``m`` over HyQ's 86.774 kg
(:func:`footholds.robot.robot_defaults`; for HyQ these are the numbers below, s = 1):

* the friction of the ground, uniform in [0.5, 1.0] (the planner and the controller assume
  0.5, the lowest: the robot does not know the true value); on the tilted stones the
  platforms' and the gaps' uniform in [0.3, 0.5] and every stone's its own, also uniform in
  [0.3, 0.5]: the map's friction layer, which the planner, the dynamic check, the controller
  (per foot) and MuJoCo (per geom) read; the stones' tilts are drawn from the seed between
  :data:`STONES_MIN_TILT_DEG` and 28°;
* on the stairs: step height uniform in [6, 10] cm × s, tread depth 30 cm × s ±20 %, the
  landing and the first riser where the robot's stairs have them;
* a lateral push on the push body of up to 50 N × (m / 86.774 kg) × √s (either side) for 0.1 s,
  at a random time from 1 s × √s to 2 s × √s before the end: the same velocity change relative
  to the robot's Froude-scaled speed;
* Gaussian noise on the base state the controller sees: 2 mm × s, 0.005 rad, 0.01 m/s × √s,
  0.02 rad/s / √s.

A trial succeeds when the robot crosses the stairs (the CoM :func:`~footholds.closed_loop.metrics.stairs_clear_m`
past the last riser, HyQ 0.5 m), on flat ground walks the whole time, or gets its base past the
stones with its hind feet on the end platform (:func:`stones_course`), without falling
(:func:`~footholds.closed_loop.metrics.metrics`). The time is the stairs crossing's at the gait's
speed (:func:`crossing_time_s`), or the stones crossing's (stones scaled by ``s``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..gait import Gait
from ..robot import RobotModel, robot_defaults
from ..robot.defaults import HYQ_MASS_KG, round_to
from ..terrain import Terrain
from ..terrain.scenarios import STAIRS_START_X_M, FlatTerrain, StairsTerrain, TiltedStones, scenario_heightmap
from ..validation import choice, number
from .metrics import metrics, stairs_goal_x_m
from .planner import PlannerSettings
from .simulate import Disturbances, LoopSettings, run_closed_loop

TRIAL_SCENARIOS = ("stairs", "flat", "tilted_stones")
ASSUMED_FRICTION = 0.5
STONES_EDGE_MARGIN_M = 0.03
"""The reference generator's edge clearance [m] on the tilted stones (× s): HyQ's 8 cm would
push every nominal foothold off the 16 cm stones."""
STONES_MIN_TILT_DEG = 14.0
"""The least tilt [deg] of a trial's stones: half the greatest (28°), so that on every stone the
coefficient matters (tan 14° = 0.25 lies among the stones' pyramid coefficients, 0.21-0.35) and
geometry alone cannot tell the stones a foot can stand on; from 0°, most stones are flat enough
for any of them."""
FRICTION_RANGES = {"stairs": (0.5, 1.0), "flat": (0.5, 1.0), "tilted_stones": (0.3, 0.5)}
"""The ground friction a trial draws from, by scenario (module doc)."""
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


def draw(seed: int, duration_s: float, robot: RobotModel | None = None, scenario: str = "stairs") -> TrialSetup:
    """The randomized setup of one trial of ``duration_s`` [s] for ``robot`` (module doc; None:
    HyQ) on ``scenario`` (which sets the friction's range; the other draws do not depend on it)."""
    choice(scenario, "scenario", TRIAL_SCENARIOS)
    s, mass = _scales(robot)
    rng = np.random.default_rng(seed)
    return TrialSetup(
        seed=int(seed),
        friction=float(rng.uniform(*FRICTION_RANGES[scenario])),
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


@dataclass(frozen=True, eq=False)
class Course:
    """Where a trial walks: the terrain, the base's start, the CoM x that counts as arriving
    (None: walking the whole time counts) and the walk's duration [s]."""

    terrain: Terrain
    start_x_m: float
    goal_x_m: float | None
    duration_s: float


def stones_course(
    robot: RobotModel,
    gait: Gait,
    speed_m_s: float,
    seed: int = 0,
    friction: float = 0.4,
    stone_friction_range: tuple[float, float] | None = FRICTION_RANGES["tilted_stones"],
    min_tilt_deg: float = STONES_MIN_TILT_DEG,
) -> Course:
    """The tilted-stones course of ``robot``: :class:`~footholds.terrain.scenarios.TiltedStones`
    of ``seed``, ``friction`` on the platforms and each stone's drawn from
    ``stone_friction_range`` (None: ``friction`` too), tilts from ``min_tilt_deg`` to the
    stones' greatest, with its sizes × ``s`` (HyQ: 16 cm stones
    at a 20 cm pitch, 4 columns from x = 0.6 m); the base starts with its front feet 5 cm × s before the first gap
    and arrives when its hind feet are 10 cm × s onto the end platform; the duration is the
    distance at ``speed_m_s`` with 5 % margin, in whole gait periods."""
    s = robot_defaults(robot).length_scale
    base = TiltedStones()
    sizes = {name: getattr(base, name) * s for name in ("stone_m", "pitch_m", "gap_depth_m", "start_x_m")}
    stones = TiltedStones(
        **sizes, seed=seed, friction=friction, friction_range=stone_friction_range, min_tilt_deg=min_tilt_deg
    )
    feet_x = [float(p[0]) for p in robot.standing_feet_in_base().values()]
    start_x = stones.start_x_m - max(feet_x) - 0.05 * s
    field_end = stones.start_x_m + stones.stones_x * stones.pitch_m + (stones.pitch_m - stones.stone_m)
    goal_x = field_end - min(feet_x) + 0.10 * s
    speed = number(speed_m_s, "speed_m_s", low=0.0, low_open=True, high=100.0)
    duration = float(np.ceil((goal_x - start_x) / speed * 1.05 / gait.period_s) * gait.period_s)
    raster = {"x_range_m": (start_x - 1.0 * s, goal_x + 1.0 * s), "y_range_m": (-1.0 * s, 1.0 * s)}
    terrain = scenario_heightmap("tilted_stones", resolution_m=0.02 * s, **raster, **asdict(stones))
    return Course(terrain, start_x, goal_x, duration)


def course(robot: RobotModel, gait: Gait, setup: TrialSetup, planner: PlannerSettings, scenario: str) -> Course:
    """The course of trial ``setup`` on ``scenario`` (module doc)."""
    choice(scenario, "scenario", TRIAL_SCENARIOS)
    defaults = robot_defaults(robot)
    speed = _speed(planner, robot)
    if scenario == "tilted_stones":
        return stones_course(robot, gait, speed, setup.seed, setup.friction)
    stairs = defaults.stairs(step_height_m=setup.step_height_m, tread_m=setup.tread_m)
    duration = crossing_time_s(stairs, robot, gait, speed)
    if scenario == "flat":
        return Course(FlatTerrain(), defaults.stairs_start_x_m, None, duration)
    return Course(stairs, defaults.stairs_start_x_m, stairs_goal_x_m(stairs, robot=robot), duration)


def run_trial(
    robot: RobotModel, gait: Gait | None, setup: TrialSetup, planner: PlannerSettings, scenario: str = "stairs"
) -> dict:
    """One randomized walk (``scenario`` one of :data:`TRIAL_SCENARIOS`): its setup and metrics
    (``gait`` None: the robot's crawl). On a terrain with a friction layer (the tilted stones)
    the planner and the controller read it; elsewhere they assume :data:`ASSUMED_FRICTION`."""
    defaults = robot_defaults(robot)
    s = defaults.length_scale
    gait = defaults.gait("crawl") if gait is None else gait
    walk = course(robot, gait, setup, planner, scenario)
    layered = walk.terrain.lowest_friction is not None
    position, orientation, linear, angular = STATE_NOISE
    disturbances = Disturbances(
        push_force_w=(0.0, setup.push_force_n, 0.0),
        push_time_s=setup.push_time_s,
        push_duration_s=0.1,
        state_noise=(position * s, orientation, linear * math.sqrt(s), angular / math.sqrt(s)),
        seed=setup.seed,
        controller_friction=None if layered else ASSUMED_FRICTION,
    )
    if scenario == "tilted_stones" and planner.edge_margin_m is None:  # stones narrower than twice the robot's margin
        planner = replace(planner, edge_margin_m=round_to(STONES_EDGE_MARGIN_M * s))
    result = run_closed_loop(
        robot,
        gait,
        walk.terrain,
        planner if layered else replace(planner, friction=ASSUMED_FRICTION),
        LoopSettings(duration_s=walk.duration_s, start_xy_w=(walk.start_x_m, 0.0)),
        friction=None if layered else setup.friction,
        disturbances=disturbances,
    )
    figures = metrics(result, goal_x_m=walk.goal_x_m, duration_s=walk.duration_s)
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
    duration = course(robot, gait, draw(seed, 1.0, robot, scenario), planner, scenario).duration_s
    trials = []
    for i in range(count):
        setup = draw(seed + i, duration, robot, scenario)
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
