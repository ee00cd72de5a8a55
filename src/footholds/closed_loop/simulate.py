"""The closed loop (paper Fig. 4): planner → references → whole-body controller → the robot in MuJoCo.

Time is gait time from 0 (the robot standing). Every sub-horizon boundary the
:class:`~footholds.closed_loop.planner.StepPlanner` re-plans from where the feet are; a gait
with a lead-in (a trot, a pace) first plans its four-foot lead-in, which brings the CoM from
rest to the gait's first desired state (a pace's sway) before gait time 0
(:meth:`~footholds.closed_loop.planner.StepPlanner.lead_in`). Between boundaries the controller
runs every ``control_period_s`` with

* the stance legs of the gait schedule, their forces from the WBC's QP tracking the plan's CoM
  and orientation references (feedback + feed-forward);
* the swing legs (one in a crawl, a pair in a trot or a pace), each following a swing
  trajectory from where it lifted off to the foothold the plan chose for it (clearance over the
  terrain under the way), through inverse kinematics and joint impedance.

The log holds the references and the measured state at every control step; the metrics are
computed from it (:mod:`footholds.closed_loop.metrics`).

Any robot of :func:`footholds.robot.load` walks: what the caller leaves out comes from the robot
(:func:`footholds.robot.robot_defaults`, HyQ's being the paper's numbers): the gait (its crawl,
period ``4 s × √s`` with ``s = L / 0.696`` its leg length over HyQ's), the planner's speed, patch
and f_max (:meth:`PlannerSettings.for_robot`), the controller's gains
(:meth:`~footholds.control.WbcSettings.for_robot`), the swing clearance and the fall height
(``× s``: :func:`swing_clearance_m`, :func:`fall_height_m`) and, on the stairs, where the walk
starts (``robot_defaults(robot).stairs_start_x_m``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..control import (
    BaseReference,
    WbcSettings,
    WholeBodyController,
    swing_trajectory,
)
from ..errors import OffMapError
from ..feasibility.model.dynamics import inscribed_pyramid_friction
from ..feasibility.problem import BoundaryState
from ..gait import Gait
from ..legs import LEGS
from ..planning import ground_pyramid_friction
from ..planning.nominal import stance_feet_in_base
from ..robot import RobotModel, robot_defaults
from ..robot.defaults import round_to
from ..robot.kinematics import leg_inverse_kinematics
from ..sim.simulator import QuadrupedSim
from ..terrain import StairsTerrain, Terrain
from .planner import PlannerSettings, StepPlan, StepPlanner

FRAMES_PER_S = 25
SIM_FRICTION = 0.8
"""The simulated ground's friction coefficient where the terrain has no friction layer."""
MIN_BASE_HEIGHT_M = 0.3
"""HyQ's fall height [m]: below it above the ground under it the base counts as fallen (HyQ
stands at 0.6 m). Other robots: :func:`fall_height_m`."""

SWING_CLEARANCE_M = 0.08
"""HyQ's swing apex above the higher end and the terrain under the path [m] (its stairs' 8 cm
steps). Other robots: :func:`swing_clearance_m`."""


def fall_height_m(robot: RobotModel) -> float:
    """The base height [m] below which ``robot`` has fallen: HyQ's 0.3 m × its leg length over
    HyQ's (``robot_defaults(robot).length_scale``), about half of every robot's standing height."""
    return round_to(MIN_BASE_HEIGHT_M * robot_defaults(robot).length_scale)


def swing_clearance_m(robot: RobotModel) -> float:
    """``robot``'s swing clearance [m]: HyQ's 8 cm × its leg length over HyQ's (its stairs' step
    height, :func:`footholds.robot.robot_defaults`)."""
    return round_to(SWING_CLEARANCE_M * robot_defaults(robot).length_scale)


@dataclass(frozen=True)
class Disturbances:
    """What a randomized trial does to the robot (all optional).

    Attributes:
        push_force_w: A push on the trunk [N], world frame, at ``push_time_s`` for ``push_duration_s``.
        state_noise: Standard deviations of the Gaussian noise on the base state the controller
            sees: position [m], orientation [rad] (about the world axes), linear [m/s] and
            angular velocity [rad/s]; drawn every control step from ``seed``.
        controller_friction: The friction coefficient the controller assumes (default its own).
    """

    push_force_w: tuple[float, float, float] | None = None
    push_time_s: float = 0.0
    push_duration_s: float = 0.1
    state_noise: tuple[float, float, float, float] | None = None
    seed: int = 0
    controller_friction: float | None = None


@dataclass(frozen=True)
class LoopSettings:
    """The closed loop's timing and the swing.

    Attributes:
        duration_s: Simulated time [s].
        control_period_s: Controller period [s] (a multiple of the 1 ms physics step).
        swing_clearance_m: Apex of the swing above the higher end and the terrain under it [m];
            None: the robot's (:func:`swing_clearance_m`, HyQ 8 cm).
        start_xy_w: Where the base starts, world xy [m]; None: on a
            :class:`~footholds.terrain.StairsTerrain` the robot's stairs start
            (``robot_defaults(robot).stairs_start_x_m``, 0), elsewhere (0, 0).
        settle_s: Standing time before the gait starts [s] (and before its lead-in, if it has one:
            :attr:`~footholds.closed_loop.planner.PlannerSettings.lead_in_s`).
    """

    duration_s: float = 8.0
    control_period_s: float = 0.002
    swing_clearance_m: float | None = None
    start_xy_w: tuple[float, float] | None = None
    settle_s: float = 0.5


@dataclass(eq=False)
class Log:
    """Time series of the loop, one row per control step (world frame, SI units)."""

    t_s: list = field(default_factory=list)
    com_ref: list = field(default_factory=list)
    com: list = field(default_factory=list)
    com_vel_ref: list = field(default_factory=list)
    com_vel: list = field(default_factory=list)
    rpy_ref: list = field(default_factory=list)
    rpy: list = field(default_factory=list)
    ang_vel: list = field(default_factory=list)
    base_height: list = field(default_factory=list)
    feet_z: list = field(default_factory=list)
    stance: list = field(default_factory=list)
    contact: list = field(default_factory=list)
    feet_w: list = field(default_factory=list)  # the four foot centres (LF, RF, LH, RH), (4, 3)
    vel_cmd: list = field(default_factory=list)  # the commanded base velocity, world xy (0 before the gait)
    yaw_cmd: list = field(default_factory=list)  # the commanded heading [rad]
    base_pos_w: list = field(default_factory=list)  # the base origin (the URDF root link) [m]
    base_quat_wxyz: list = field(default_factory=list)  # the base orientation, unit quaternion (w, x, y, z)
    joint_pos: list = field(default_factory=list)  # the 12 joints [rad], RobotModel.actuated_joints order

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: np.asarray(values, dtype=float) for name, values in vars(self).items()}


@dataclass(frozen=True)
class LoopTiming:
    """Where a run's wall time went [s], each part timed with ``time.perf_counter`` around its
    calls in :func:`run_closed_loop`; the parts are disjoint, so their sum is at most the wall
    time (the rest is the loop's own bookkeeping).

    Attributes:
        physics_s: MuJoCo stepping (:meth:`QuadrupedSim.step`, pushes included).
        state_s: Reading the simulator's state and converting it to pinocchio's ``(q, v)``
            (:meth:`QuadrupedSim.state`, :meth:`QuadrupedSim.pinocchio_state`, state noise).
        planner_s: Re-planning at the sub-horizon boundaries (:class:`StepPlanner`).
        references_s: Evaluating the plan's CoM and orientation references (the stance flags of
            every step are tabulated before the loop).
        swing_s: The swing legs: their trajectories (lift-off to foothold) and, inside the
            whole-body controller, their joint impedance.
        controller_s: The rest of the whole-body controller: rigid-body terms, desired wrench,
            force QP, stance torques.
        logging_s: Recording the log row (terrain height under the base included), rendering
            frames and the progress callback.
        inverse_kinematics_s: The swing legs' inverse kinematics inside the whole-body
            controller (their joint references, :func:`~footholds.control.swing_leg.reachable_joints`).
    """

    physics_s: float = 0.0
    state_s: float = 0.0
    planner_s: float = 0.0
    references_s: float = 0.0
    swing_s: float = 0.0
    controller_s: float = 0.0
    logging_s: float = 0.0
    inverse_kinematics_s: float = 0.0

    @property
    def total_s(self) -> float:
        """The sum of the parts [s]."""
        return sum(self.as_dict().values())

    def as_dict(self) -> dict[str, float]:
        """The parts by name (``physics_s`` ...) [s]: the ``loop_time_split_s`` of metrics.json."""
        return {name: float(value) for name, value in vars(self).items()}


@dataclass(frozen=True, eq=False)
class LoopResult:
    """A closed-loop run: the log, the plans, whether the trunk touched the ground, the wall time,
    the simulated time, for how long [s] a leg (shin, knee) touched it, the base height [m]
    below which the robot counts as fallen (:func:`fall_height_m`), where the wall time went
    (:class:`LoopTiming`) and whether the run ended because the robot left the terrain's map
    (a foot or the base off a height map: it fell off it)."""

    log: dict[str, np.ndarray]
    plans: tuple[StepPlan, ...]
    trunk_contact: bool
    wall_time_s: float
    sim_time_s: float
    leg_contact_s: float = 0.0
    fall_height_m: float = MIN_BASE_HEIGHT_M
    timing: LoopTiming = field(default_factory=LoopTiming)
    left_map: bool = False


def run_closed_loop(
    robot: RobotModel,
    gait: Gait | None,
    terrain: Terrain,
    planner: PlannerSettings | None = None,
    loop: LoopSettings | None = None,
    *,
    friction: float | None = None,
    progress: Callable[[float, float], None] | None = None,
    frames: list | None = None,
    disturbances: Disturbances | None = None,
    controller: WbcSettings | None = None,
) -> LoopResult:
    """Walk ``robot`` with ``gait`` over ``terrain`` in MuJoCo for ``loop.duration_s``.

    ``gait`` None is the robot's crawl (``robot_defaults(robot).gait("crawl")``); ``planner``
    and ``loop`` fields left None are the robot's (module docstring). ``controller``: the
    whole-body controller's settings (default :meth:`WbcSettings.for_robot`, with
    ``disturbances.controller_friction`` if given). ``frames``: a list to append rendered RGB
    frames to, 25 per simulated second (offscreen rendering: set ``MUJOCO_GL=egl`` before
    mujoco is imported when there is no display).

    ``friction`` is the simulated ground's everywhere; None: the terrain's friction layer where
    it has one (MuJoCo's per-geom friction: one height field per coefficient), else
    :data:`SIM_FRICTION`. The planner and the controller then give each foot the pyramid
    inscribed in the layer's Coulomb cone under it (μ / √2), unless told otherwise. Stance feet
    push on the terrain's normal under them (the controller's friction pyramids stand on it).
    """

    defaults = robot_defaults(robot)
    gait = defaults.gait("crawl") if gait is None else gait
    loop = loop or LoopSettings()
    ground_friction = terrain.lowest_friction
    layered = friction is None and ground_friction is not None
    sim = QuadrupedSim(robot, terrain, friction=SIM_FRICTION if friction is None else friction, friction_layer=layered)
    steps = StepPlanner(robot, gait, terrain, planner)
    if loop.start_xy_w is not None:
        start_xy = np.asarray(loop.start_xy_w, float)
    else:
        start_xy = np.array([defaults.stairs_start_x_m if isinstance(terrain, StairsTerrain) else 0.0, 0.0])
    ground = float(terrain.height(start_xy[0], start_xy[1]))
    sim.reset(
        base_pos_w=[*start_xy, ground + robot.standing_base_height_m + 0.005],
        joint_pos=_stance_joints(robot, gait, steps.settings.friction),
    )
    disturb = disturbances or Disturbances()
    rng = np.random.default_rng(disturb.seed)
    if controller is None:
        assumed_friction = disturb.controller_friction
        if assumed_friction is None and ground_friction is not None:  # the layer's Coulomb cone: its inscribed pyramid
            assumed_friction = inscribed_pyramid_friction(ground_friction)
        assumed = {} if assumed_friction is None else {"friction": assumed_friction}
        controller = WbcSettings.for_robot(robot, **assumed)
    wbc = WholeBodyController(robot, controller)
    per_foot = layered and disturb.controller_friction is None  # the layer under each stance foot
    fall_m = fall_height_m(robot)
    clearance_m = swing_clearance_m(robot) if loop.swing_clearance_m is None else loop.swing_clearance_m
    pushed = disturb.push_force_w is None
    command = steps.base_path(start_xy)
    lead_in_s = steps.settings.lead_in_s
    physics_steps = max(1, int(round(loop.control_period_s / sim.model.opt.timestep)))
    dt = physics_steps * sim.model.opt.timestep
    radius = robot.foot_radius_m
    log, plans = Log(), []
    began = time.perf_counter()

    def contact_points(state) -> dict[str, np.ndarray]:
        return {leg: np.asarray(state.foot_pos_w[leg]) - [0.0, 0.0, radius] for leg in LEGS}

    state = sim.state()
    hold = BaseReference(np.asarray(state.com_w))  # standing still until the first plan
    boundaries = [s.t_start_s for s in gait.subhorizons(0.0, loop.duration_s + gait.period_s)]
    next_boundary, plan = 0, None
    swing_legs = _SwingLegs(gait, terrain, radius, clearance_m)
    trunk_contact, leg_contact_s = False, 0.0
    before_s = loop.settle_s + lead_in_s  # standing, then leading in
    ticks = _tick_times(before_s, loop.duration_s, dt)
    stances = _stance_table(gait, ticks)
    standing = MappingProxyType(dict.fromkeys(LEGS, True))
    normals_of, normals, frictions = None, None, None
    clock = time.perf_counter
    physics_s = state_s = planner_s = references_s = swing_s = controller_s = logging_s = ik_s = 0.0
    t_end = -before_s
    left_map = False
    for t_gait, walking_stance in zip(ticks, stances):
        try:
            tick = clock()
            state = sim.state()
            lap = clock()
            state_s += lap - tick
            if plan is None and not plans and -lead_in_s - 1e-9 <= t_gait < -1e-9:
                points = contact_points(state)
                plan = steps.lead_in(t_gait, command.xy_at(0.0), points, BoundaryState(com=np.asarray(state.com_w)))
                plans.append(plan)
                tick, lap = lap, clock()
                planner_s += lap - tick
            if t_gait >= 0.0 and next_boundary < len(boundaries) and t_gait >= boundaries[next_boundary] - 1e-9:
                new = _replan(steps, plan, boundaries[next_boundary], start_xy, contact_points(state), state.com_w)
                plans.append(new)
                plan = new if new.reference is not None else plan
                next_boundary += 1
                tick, lap = lap, clock()
                planner_s += lap - tick
            if plan is None or plan.reference is None:
                reference, stance = hold, standing
            else:  # (a lead-in's plan stands on four feet before gait time 0)
                reference, stance = plan.reference.at(t_gait), walking_stance if t_gait >= 0.0 else standing
            tick, lap = lap, clock()
            references_s += lap - tick
            targets = swing_legs.targets(t_gait, stance, state, plans)
            tick, lap = lap, clock()
            swing_s += lap - tick
            if not pushed and t_gait >= disturb.push_time_s:
                sim.apply_push(disturb.push_force_w, disturb.push_duration_s)
                pushed = True
            q, v = sim.pinocchio_state(state)
            if disturb.state_noise is not None:
                q, v = noisy_state(q, v, disturb.state_noise, rng)
            tick, lap = lap, clock()
            state_s += lap - tick
            if stance is not normals_of:  # a new contact phase: the ground under its stance feet
                normals_of, normals = stance, stance_normals(terrain, stance, state.foot_pos_w)
                frictions = stance_frictions(terrain, stance, state.foot_pos_w) if per_foot else None
            out = wbc.compute(q, v, stance, reference, targets, normals_w=normals, frictions=frictions)
            tick, lap = lap, clock()
            controller_s += lap - tick - out.swing_time_s
            swing_s += out.swing_time_s - out.inverse_kinematics_time_s
            ik_s += out.inverse_kinematics_time_s
            sim.step(out.torques, physics_steps)
            tick, lap = lap, clock()
            physics_s += lap - tick
            trunk_contact = trunk_contact or state.trunk_contact
            leg_contact_s += dt if state.leg_contact else 0.0
            _record(log, t_gait, reference, state, stance, terrain, command)
            if frames is not None and len(frames) <= (t_gait + before_s) * FRAMES_PER_S:
                frames.append(sim.render_frame(480, 360))
            t_end = t_gait + dt
            if progress is not None and t_end >= 0.0:
                progress(min(t_end, loop.duration_s), loop.duration_s)
            logging_s += clock() - lap
            if trunk_contact or log.base_height[-1] < fall_m:
                break  # fallen (as the metrics judge it): nothing more to learn
        except OffMapError:  # a foot or the base off the terrain's map: the robot has left it
            left_map = True
            break

    timing = LoopTiming(physics_s, state_s, planner_s, references_s, swing_s, controller_s, logging_s, ik_s)
    return LoopResult(
        log.arrays(),
        tuple(plans),
        trunk_contact,
        time.perf_counter() - began,
        max(t_end, 0.0),
        leg_contact_s,
        fall_m,
        timing,
        left_map,
    )


def _stance_joints(robot: RobotModel, gait: Gait, friction: float) -> np.ndarray | None:
    """The joints [rad] the robot starts standing on: its standing pose (None), or for a pace
    the feet where the reference generator centres its stances
    (:func:`~footholds.planning.nominal.stance_feet_in_base`, nearer the body)."""
    if not gait.swings_sides:
        return None
    feet = stance_feet_in_base(robot, gait, friction)
    return np.concatenate([leg_inverse_kinematics(robot.legs[leg], feet[leg])[0] for leg in LEGS])


def stance_normals(terrain: Terrain, stance: Mapping[str, bool], feet_w) -> dict[str, np.ndarray] | None:
    """The terrain's normal under each stance foot, None where every one is +z (the
    controller's default)."""
    legs, xy = _stance_xy(stance, feet_w)
    if not legs:
        return None
    normals = np.asarray(terrain.normal(xy[:, 0], xy[:, 1]), dtype=float)
    if np.all(normals[:, 2] == 1.0):
        return None
    return dict(zip(legs, normals))


def stance_frictions(terrain: Terrain, stance: Mapping[str, bool], feet_w) -> dict[str, float] | None:
    """The pyramid coefficient of the terrain's friction layer under each stance foot
    (:func:`~footholds.planning.ground_pyramid_friction`), None where the terrain reports none
    (the controller's own then applies)."""
    legs, xy = _stance_xy(stance, feet_w)
    if not legs:
        return None
    mus = ground_pyramid_friction(terrain, xy[:, 0], xy[:, 1])
    known = {leg: float(mu) for leg, mu in zip(legs, mus) if np.isfinite(mu)}
    return known or None


def _stance_xy(stance: Mapping[str, bool], feet_w) -> tuple[list[str], np.ndarray | None]:
    """The stance legs and their feet's world xy [m] (k, 2); None without a stance foot."""
    legs = [leg for leg in LEGS if stance[leg]]
    return legs, np.array([feet_w[leg][:2] for leg in legs]) if legs else None


def _tick_times(before_s: float, duration_s: float, dt: float) -> list[float]:
    """The gait times [s] of the control steps: from ``−before_s`` by ``dt`` (accumulated, one
    addition a step) while below ``duration_s`` (less 1 ns)."""
    ticks, t_s = [], -before_s
    while t_s < duration_s - 1e-9:
        ticks.append(t_s)
        t_s += dt
    return ticks


def _stance_table(gait: Gait, ticks: list[float]) -> list[Mapping[str, bool]]:
    """The gait's stance flags at every control step (one vectorized ``in_stance`` per leg, the
    same flags as one call a step); steps with the same flags share one read-only mapping."""
    times = np.asarray(ticks, dtype=float)
    flags = np.array([np.atleast_1d(gait.in_stance(leg, times)) for leg in LEGS]).T.tolist() if ticks else []
    shared: dict[tuple[bool, ...], Mapping[str, bool]] = {}
    return [shared.setdefault(tuple(row), MappingProxyType(dict(zip(LEGS, row)))) for row in flags]


def _replan(
    steps: StepPlanner, plan: StepPlan | None, t0_s: float, start_xy_w: np.ndarray, feet_w: dict, com_w
) -> StepPlan:
    """The plan from sub-horizon boundary ``t0_s``: from the previous reference (or the measured
    CoM at rest), the feet in stance where they are, the base on its planned path."""
    start = (
        plan.reference.boundary_state(t0_s, 4)
        if plan is not None and plan.reference is not None
        else BoundaryState(com=np.asarray(com_w))
    )
    # The base path of the commands (start + v t without a yaw rate). (The measured base sways
    # with the CoM; re-planning from it would walk the footholds sideways step after step.)
    base_xy = steps.base_path(start_xy_w).xy_at(t0_s)
    stance = {leg: p for leg, p in feet_w.items() if steps.gait.in_stance(leg, t0_s)}
    return steps.plan(t0_s, base_xy, stance, start)


class _SwingLegs:
    """The swing trajectories in progress: each from where its foot lifted off to the foothold
    the latest plan chose for it (or back down where it was, if none did)."""

    def __init__(self, gait: Gait, terrain: Terrain, foot_radius_m: float, clearance_m: float) -> None:
        self.gait, self.terrain, self.radius, self.clearance = gait, terrain, foot_radius_m, clearance_m
        self.curves: dict = {}

    def targets(self, t_s: float, stance: Mapping[str, bool], state, plans: list) -> dict:
        """The swing legs' targets at gait time ``t_s`` [s] (``state``: the simulator's, for
        where a foot lifts off)."""
        out = {}
        for leg in LEGS:
            if stance[leg]:
                self.curves.pop(leg, None)
                continue
            if leg not in self.curves:  # lift-off
                lift = np.array([0.0, 0.0, self.radius])  # contact point -> foot centre
                contact_w = np.asarray(state.foot_pos_w[leg], dtype=float) - lift
                landing = next((p.footholds_w[leg] for p in reversed(plans) if leg in p.footholds_w), None)
                goal = contact_w if landing is None else np.asarray(landing)
                duration = _swing_end(self.gait, leg, t_s) - t_s
                self.curves[leg] = (
                    t_s,
                    swing_trajectory(
                        contact_w + lift,
                        goal + lift,
                        duration,
                        self.clearance,
                        self.terrain,
                        foot_radius_m=self.radius,
                    ),
                )
            t_lift, curve = self.curves[leg]
            out[leg] = curve.target(t_s - t_lift, acceleration=False)
        return out


def noisy_state(q: np.ndarray, v: np.ndarray, sigma, rng) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (q, v) with Gaussian noise on the base pose and twist (sigma: position [m],
    orientation [rad], linear and angular velocity); the quaternion stays unit.

    The orientation noise is a rotation vector about the world axes, applied on the left of
    the base's quaternion (Python floats: this runs at every control step of a noisy trial)."""
    position, orientation, linear, angular = sigma
    q, v = q.copy(), v.copy()
    q[:3] += rng.normal(0.0, position, 3)
    q[3:7] = _turned_quat_xyzw(rng.normal(0.0, orientation, 3).tolist(), q[3:7].tolist())
    v[:3] += rng.normal(0.0, linear, 3)
    v[3:6] += rng.normal(0.0, angular, 3)
    return q, v


def _turned_quat_xyzw(rotation_vector, quat_xyzw) -> list[float]:
    """The unit quaternion (x, y, z, w) of exp(rotation_vector) ∘ quat_xyzw."""
    rx, ry, rz = rotation_vector
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    # sin(θ/2) / θ, by its series where θ is small
    scale = 0.5 - angle**2 / 48.0 + angle**4 / 3840.0 if angle <= 1e-3 else math.sin(0.5 * angle) / angle
    tx, ty, tz, tw = scale * rx, scale * ry, scale * rz, math.cos(0.5 * angle)
    x, y, z, w = quat_xyzw
    product = [
        tw * x + tx * w + ty * z - tz * y,
        tw * y - tx * z + ty * w + tz * x,
        tw * z + tx * y - ty * x + tz * w,
        tw * w - tx * x - ty * y - tz * z,
    ]
    norm = math.sqrt(sum(c * c for c in product))
    return [c / norm for c in product]


def _swing_end(gait: Gait, leg: str, t_s: float) -> float:
    """The gait time [s] of ``leg``'s next touch-down after ``t_s``."""
    for switch in gait.switches(t_s - gait.period_s, 2 * gait.period_s):
        if leg in switch.touch_down and switch.time_s > t_s:
            return switch.time_s
    return t_s + gait.swing_duration_s


def _record(log: Log, t_s: float, reference, state, stance, terrain, command) -> None:
    x, y, z = state.base_pos_w.tolist()
    height = z - float(terrain.height(x, y))  # first: off a height map it raises before any append
    feet = state.foot_pos_w
    log.feet_w.append([feet[leg] for leg in LEGS])
    log.vel_cmd.append(command.velocity_at(t_s) if t_s >= 0.0 else (0.0, 0.0))
    log.yaw_cmd.append(float(command.yaw_at(max(t_s, 0.0))))
    log.t_s.append(t_s)
    log.com_ref.append(reference.com_w)
    log.com.append(state.com_w)
    log.com_vel_ref.append(reference.com_vel_w)
    log.com_vel.append(state.com_vel_w)
    log.rpy_ref.append(reference.rpy)
    log.rpy.append(state.base_rpy)
    log.ang_vel.append(state.base_ang_vel_w)
    log.base_height.append(height)
    log.feet_z.append([float(feet[leg][2]) for leg in LEGS])
    log.stance.append([stance[leg] for leg in LEGS])
    log.contact.append([state.foot_contact[leg] for leg in LEGS])
    log.base_pos_w.append(state.base_pos_w)
    log.base_quat_wxyz.append(state.base_quat_wxyz)
    log.joint_pos.append(state.joint_pos)
