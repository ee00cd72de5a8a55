"""Foothold advice for your own controller: the planner's step from a controller's state and map.

A :class:`FootholdAdvisor` is built once per robot and gait and called at each planning instant
with what a controller has: a height map (NaN where unknown), the base's pose and velocity, the
feet and the gait time, and the velocity command. For each leg about to swing it returns the
chosen foothold and its whole evaluated patch (cell centres, every geometric mask, feasibility
and cost, each cell's reasons), with the time the call took. It runs one step of the closed
loop's planner (:class:`~footholds.closed_loop.planner.StepPlanner`): the reference generator's
footholds, the geometric checks, the dynamic check nearest first and the re-check, the swing
pair solved together. The solvers' structures are built at the first call and reused after
(:func:`footholds.cache_info`).

Frames and conventions: world frame, z up; the base orientation is a unit quaternion (w, x, y,
z), world from base, as MuJoCo's; the base's angular velocity is in the world frame; feet are
contact points (the ground under the foot sphere's centre); the velocity command is in the
heading frame (x along the base's yaw).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ProblemError
from ..feasibility.model.dynamics import euler_rate_matrix
from ..feasibility.problem import BoundaryState
from ..gait import Gait
from ..legs import LEGS
from ..planning.path import BasePath
from ..robot import RobotModel, robot_defaults
from ..selection.pipeline import FootholdPatch
from ..sim.simulator import matrix_from_quat_wxyz, rpy_from_matrix
from ..terrain import Terrain
from ..validation import MAX_ABS_COORDINATE_M, array, number
from .planner import PlannerSettings, StepPlanner
from .reference import PlanReference

QUATERNION_NORM_TOLERANCE = 1e-3
"""How far from 1 the norm of a given base quaternion may be (it is then normalized)."""


@dataclass(frozen=True)
class RobotState:
    """What a controller knows of the robot at one instant (module doc for the frames).

    Attributes:
        base_position_w: Base origin [m], (3,).
        base_quaternion_wxyz: Base orientation, world from base, (w, x, y, z), (4,).
        base_linear_velocity_w: Base origin's velocity [m/s], (3,).
        base_angular_velocity_w: Base angular velocity [rad/s], world frame, (3,).
        feet_w: Each leg's contact point [m] (LF, RF, LH, RH); the legs in stance at the call's
            gait time are the ones the plan stands on.
    """

    base_position_w: np.ndarray
    base_quaternion_wxyz: np.ndarray
    base_linear_velocity_w: np.ndarray = field(default_factory=lambda: np.zeros(3))
    base_angular_velocity_w: np.ndarray = field(default_factory=lambda: np.zeros(3))
    feet_w: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        put("base_position_w", array(self.base_position_w, "base_position_w", (3,), max_abs=MAX_ABS_COORDINATE_M))
        quaternion = array(self.base_quaternion_wxyz, "base_quaternion_wxyz", (4,), max_abs=2.0)
        norm = float(np.linalg.norm(quaternion))
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            raise ProblemError("base_quaternion_wxyz", f"must be a unit quaternion (w, x, y, z), got norm {norm:.6g}")
        put("base_quaternion_wxyz", quaternion / norm)
        for name in ("base_linear_velocity_w", "base_angular_velocity_w"):
            put(name, array(getattr(self, name), name, (3,), max_abs=100.0))
        if not isinstance(self.feet_w, Mapping) or set(self.feet_w) != set(LEGS):
            got = sorted(self.feet_w) if isinstance(self.feet_w, Mapping) else type(self.feet_w).__name__
            raise ProblemError("feet_w", f"must map each of {list(LEGS)} to its contact point [m], got {got}")
        feet = {leg: array(self.feet_w[leg], f"feet_w.{leg}", (3,), max_abs=MAX_ABS_COORDINATE_M) for leg in LEGS}
        put("feet_w", feet)

    @property
    def base_rpy(self) -> np.ndarray:
        """ZYX Euler angles (roll, pitch, yaw) [rad] of the base."""
        return rpy_from_matrix(matrix_from_quat_wxyz(self.base_quaternion_wxyz))


@dataclass(frozen=True, eq=False)
class LegAdvice:
    """One swing leg's advice.

    Attributes:
        leg: LF, RF, LH or RH.
        foothold_w: Where it should land [m] (contact point).
        nominal_w: The reference generator's foothold [m].
        touch_down_s: Gait time [s] of the touch-down.
        verified: The foothold passed the re-check (with the other swing leg's, for a pair).
        patch: The evaluated patch: ``cells_w``, ``geometry.masks``, ``geometry.safe``,
            ``dynamics.feasible``, ``dynamics.cost``, ``reasons``, ``to_dict()``.
    """

    leg: str
    foothold_w: np.ndarray
    nominal_w: np.ndarray
    touch_down_s: float
    verified: bool
    patch: FootholdPatch


@dataclass(frozen=True, eq=False)
class Advice:
    """What one call of :meth:`FootholdAdvisor.advise` found.

    Attributes:
        gait_time_s: The call's gait time [s].
        legs: Each leg about to swing (one in a crawl, a pair in a trot), in LF, RF, LH, RH order.
        reference: The CoM and orientation reference of the coming sub-horizons (None if no
            formulation found one feasible).
        fallback: The reference came from the convex formulation with L̇ tracked.
        time_s: Wall time of the call [s].
    """

    gait_time_s: float
    legs: Mapping[str, LegAdvice]
    reference: PlanReference | None
    fallback: bool
    time_s: float

    @property
    def out_of_time(self) -> bool:
        """A leg's dynamic search stopped at the settings' ``time_budget_s`` (its foothold is
        then the geometric checks' choice, unverified)."""
        return any(leg.patch.dynamics.out_of_time for leg in self.legs.values())


class FootholdAdvisor:
    """Foothold advice for ``robot`` walking ``gait`` (None: its crawl), with the planner
    ``settings`` (default :class:`~footholds.closed_loop.planner.PlannerSettings`, the robot's
    defaults; its velocity and yaw rate are each call's command). Module doc for the frames."""

    def __init__(self, robot: RobotModel, gait: Gait | None = None, settings: PlannerSettings | None = None) -> None:
        if not isinstance(robot, RobotModel):
            raise ProblemError("robot", f"must be a RobotModel (footholds.robot.load), got {type(robot).__name__}")
        self.robot = robot
        self.gait = robot_defaults(robot).gait("crawl") if gait is None else gait
        if not isinstance(self.gait, Gait):
            raise ProblemError("gait", f"must be a Gait (footholds.gait), got {type(self.gait).__name__}")
        if settings is not None and not isinstance(settings, PlannerSettings):
            raise ProblemError("settings", f"must be PlannerSettings, got {type(settings).__name__}")
        self.settings = settings or PlannerSettings()

    def advise(
        self,
        terrain: Terrain,
        state: RobotState,
        gait_time_s: float,
        velocity_command=(0.0, 0.0),
        yaw_rate_command_rad_s: float = 0.0,
    ) -> Advice:
        """The footholds of the legs that lift off next after ``gait_time_s`` [s] on ``terrain``
        (a :class:`~footholds.terrain.HeightMap` from a sensor, NaN where unknown, or any
        terrain), from ``state``, walking at ``velocity_command`` (vx, vy) [m/s] in the heading
        frame and turning at ``yaw_rate_command_rad_s``."""
        began = time.perf_counter()
        if not isinstance(terrain, Terrain):
            raise ProblemError(
                "terrain", f"must be a Terrain (e.g. footholds.terrain.HeightMap), got {type(terrain).__name__}"
            )
        if not isinstance(state, RobotState):
            raise ProblemError("state", f"must be a RobotState, got {type(state).__name__}")
        t0 = number(gait_time_s, "gait_time_s", low=0.0, high=1e6)
        command = array(velocity_command, "velocity_command", (2,), max_abs=100.0)
        yaw_rate = number(yaw_rate_command_rad_s, "yaw_rate_command_rad_s", low=-100.0, high=100.0)
        rotation = matrix_from_quat_wxyz(state.base_quaternion_wxyz)
        rpy = rpy_from_matrix(rotation)
        heading = np.array([[np.cos(rpy[2]), -np.sin(rpy[2])], [np.sin(rpy[2]), np.cos(rpy[2])]])
        base_xy = state.base_position_w[:2]
        path = BasePath(base_xy, heading @ command, yaw_rate, t0, float(rpy[2]))
        settings = replace(self.settings, velocity_w=tuple(command), yaw_rate_rad_s=yaw_rate, commands=None)
        planner = StepPlanner(self.robot, self.gait, terrain, settings, path)
        com_offset_w = rotation @ np.asarray(self.robot.com_in_base, dtype=float)
        omega = state.base_angular_velocity_w
        start = BoundaryState(
            com=state.base_position_w + com_offset_w,
            com_vel=state.base_linear_velocity_w + np.cross(omega, com_offset_w),
            orientation=rpy,
            orientation_rate=np.linalg.solve(euler_rate_matrix(rpy), omega),
        )
        stance = {leg: foot for leg, foot in state.feet_w.items() if self.gait.in_stance(leg, t0)}
        plan = planner.plan(t0, base_xy, stance, start)
        legs = {
            step.leg: LegAdvice(
                step.leg, step.foothold_w, step.nominal_w, step.touch_down_s, plan.verified, plan.patches[step.leg]
            )
            for step in plan.swings
            if step.leg in plan.patches
        }
        return Advice(t0, legs, plan.reference, plan.fallback, time.perf_counter() - began)
