"""Defaults derived from the robot: every HyQ number of the paper, scaled by a documented rule.

The geometric thresholds are scaled by :meth:`footholds.selection.GeometricSettings.for_robot`
with the same factors.

The paper's numbers are HyQ's (leg length 0.696 m, foot radius 0.02175 m, 86.8 kg): a 4 s crawl
of 0.2 m steps, f_max 1500 N, a 15 × 15 patch of 2 cm cells, 8 cm stairs. For another robot each
is scaled from HyQ's by the robot's own leg length ``L`` (thigh plus shank), foot radius ``r``,
mass ``m`` and torque limits — never by its name. With ``s = L / 0.696``:

* **gait timing** (Froude similarity, equal ``v² / (g L)``): periods ``× √s`` (crawl 4 s, trot
  and pace 0.6 s), duty factors unchanged, step length ``× s`` (0.2 m), so the speed is ``× √s``;
* **f_max**: the smaller of (a) the vertical force the legs' torque limits bear at the standing
  pose through the stance Jacobian (``min_j τ_max,j / |J_zj|``, the weakest leg), times the paper's
  HyQ ratio 1500 N / 648.94 N, and (b) the paper's HyQ multiple of the weight, 1500 N / (86.774 kg
  g) = 1.76 m g (URDF effort limits are sometimes placeholders, e.g. Solo-12's 1000 N m);
* **patch**: cells of ``2 cm × r / 0.02175`` (a foot covers about two), spanning ``±0.14 m × s``
  (the odd number of cells that covers it);
* **geometric thresholds**: those about the foot (edge margin 4 cm, footprint 3 cm, height range
  2 cm, swing clearance 3 cm) ``× r / 0.02175``; those about the leg (shin clearance 3 cm, shin
  foot exclusion 5 cm, swing apex 10 cm) ``× s``;
* **reference footholds**: their clearance from terrain edges, 8 cm, ``× s``;
* **stairs**: step height 8 cm, tread 30 cm, landing 60 cm, first riser at 0.8 m and the walk's
  start at 0.35 m, all ``× s``.

For HyQ every rule returns the paper's number, so HyQ's results do not change.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError
from ..gait import Gait, crawl, gait_by_name
from ..terrain import Terrain, scenario
from ..terrain.scenarios import STAIRS_START_X_M, HighSteps, StairsTerrain
from .kinematics import leg_jacobian
from .model import RobotModel

#: HyQ's reference numbers (example-robot-data URDF and the paper).
HYQ_LEG_LENGTH_M = 0.696
HYQ_FOOT_RADIUS_M = 0.02175
HYQ_MASS_KG = 86.774
HYQ_MAX_NORMAL_FORCE_N = 1500.0
HYQ_TORQUE_LIMITED_FORCE_N = 648.94
"""The vertical force [N] HyQ's 150 N m joints bear at its standing pose (its weakest joint)."""

_GRAVITY = 9.81
_HYQ_PATCH_HALF_WIDTH_M = 0.14
_HYQ_CELL_M = 0.02


def torque_limited_force_n(robot: RobotModel) -> float:
    """The largest vertical foot force [N] every leg bears at standing within its torque limits.

    ``τ = Jᵀ f``: a vertical force ``F`` asks ``F |J_zj|`` of joint j, so a leg bears
    ``min_j τ_max,j / |J_zj|``; the robot, the weakest of its legs.
    """
    forces = []
    for leg in robot.legs.values():
        vertical = np.abs(leg_jacobian(leg, leg.standing_joints_rad)[2])
        forces.append(float(np.min(leg.torque_limit_nm / np.maximum(vertical, 1e-9))))
    return min(forces)


@dataclass(frozen=True)
class RobotDefaults:
    """The defaults of one robot (see the module for the rule behind each).

    Attributes:
        robot_name: The robot they were derived for.
        length_scale: ``L / 0.696`` (leg length over HyQ's).
        foot_scale: ``r / 0.02175`` (foot radius over HyQ's).
        max_normal_force_n: f_max of the transition-feasibility problems [N].
        crawl_period_s, trot_period_s: Gait periods [s] (duty factors are HyQ's: 0.9, 0.6).
        step_length_m: Crawl step per period [m]; ``velocity_m_s`` = step / crawl period.
        patch_cells, patch_resolution_m: The foothold patch (odd cells per side, cell size [m]).
        stairs_step_height_m, stairs_tread_m: The built-in stairs scaled to the robot [m].
        stairs_start_x_m: Where a walk over those stairs starts (base x [m]).
        frg_edge_margin_m: Clearance of the reference footholds from terrain edges [m].
    """

    robot_name: str
    length_scale: float
    foot_scale: float
    max_normal_force_n: float
    crawl_period_s: float
    trot_period_s: float
    step_length_m: float
    patch_cells: int
    patch_resolution_m: float
    stairs_step_height_m: float
    stairs_tread_m: float
    stairs_start_x_m: float
    frg_edge_margin_m: float

    @property
    def velocity_m_s(self) -> float:
        """Crawl speed [m/s]: one step per period (HyQ 0.05)."""
        return self.step_length_m / self.crawl_period_s

    def gait(self, name: str = "crawl") -> Gait:
        """The built-in gait ``name`` ("crawl", "trot" or "pace") with this robot's period (a
        pace's is the trot's)."""
        if name == "crawl":
            return crawl(period_s=self.crawl_period_s)
        if name in ("trot", "pace"):
            return gait_by_name(name, period_s=self.trot_period_s)
        raise ProblemError("gait", f"unknown gait {name!r}; allowed: ['crawl', 'pace', 'trot']")

    def stairs(self, step_height_m: float | None = None, tread_m: float | None = None) -> StairsTerrain:
        """The paper's stairs scaled to the robot; ``step_height_m`` / ``tread_m`` [m] override."""
        return self.scenario("stairs", step_height_m=step_height_m, tread_m=tread_m)

    def scenario(self, name: str, **params) -> Terrain:
        """Built-in terrain ``name``; the stairs (and the high steps: HyQ's × s) scaled to the
        robot unless ``params`` say otherwise (a None value keeps the robot's)."""
        s = self.length_scale
        if name == "stairs":
            scaled = {
                "step_height_m": self.stairs_step_height_m,
                "tread_m": self.stairs_tread_m,
                "landing_m": 0.60 * s,
                "start_x_m": 0.8 * s,
            }
        elif name == "high_steps":
            high = HighSteps()
            scaled = {key: getattr(high, key) * s for key in ("step_height_m", "tread_m", "landing_m", "start_x_m")}
        else:
            return scenario(name, **params)
        return scenario(name, **{**scaled, **{k: v for k, v in params.items() if v is not None}})


def robot_defaults(robot: RobotModel) -> RobotDefaults:
    """The defaults derived from ``robot`` by the rules of this module (HyQ: the paper's)."""
    if not isinstance(robot, RobotModel):
        raise ProblemError("robot", f"must be a RobotModel (footholds.robot.load), got {type(robot).__name__}")
    return _derived(robot)


@functools.lru_cache(maxsize=32)
def _derived(robot: RobotModel) -> RobotDefaults:
    s = robot.leg_length_m / HYQ_LEG_LENGTH_M
    r = (robot.foot_radius_m if robot.foot_radius_m > 0.0 else HYQ_FOOT_RADIUS_M * s) / HYQ_FOOT_RADIUS_M
    by_torque = HYQ_MAX_NORMAL_FORCE_N * torque_limited_force_n(robot) / HYQ_TORQUE_LIMITED_FORCE_N
    by_weight = HYQ_MAX_NORMAL_FORCE_N * robot.mass_kg / HYQ_MASS_KG
    resolution = round_to(_HYQ_CELL_M * r)
    half_cells = math.ceil(_HYQ_PATCH_HALF_WIDTH_M * s / resolution - 1e-9)
    return RobotDefaults(
        robot_name=robot.name,
        length_scale=s,
        foot_scale=r,
        max_normal_force_n=round_to(min(by_torque, by_weight), 1e-1),
        crawl_period_s=round_to(4.0 * math.sqrt(s), 1e-2),
        trot_period_s=round_to(0.6 * math.sqrt(s), 1e-2),
        step_length_m=round_to(0.2 * s),
        patch_cells=2 * half_cells + 1,
        patch_resolution_m=resolution,
        stairs_step_height_m=round_to(0.08 * s),
        stairs_tread_m=round_to(0.30 * s),
        stairs_start_x_m=round_to(STAIRS_START_X_M * s),
        frg_edge_margin_m=round_to(0.08 * s),
    )


TOLERATED_TILT_RAD = math.radians(3.0)
"""The base tilt [rad] a swing may ask of the controller in :func:`angular_bound_nm`: the largest
of the measured tilts with no convex verdict the nonlinear formulation refutes, on HyQ's and
Go2's trots (docs/formulations.md, "Trots and paces")."""


def angular_bound_nm(robot: RobotModel, gait: Gait, tilt_rad: float = TOLERATED_TILT_RAD) -> float:
    """The L̇ bound [N m] of ``robot`` for ``gait``: the peak rate of angular momentum of the
    smoothest rotation out by ``tilt_rad`` and back within one swing ``T = (1 − duty) · period``
    about the axis of least inertia, ``b = 2π² I_min θ / T²`` (HyQ's trot at 3°: 73.0 N m)."""
    inertia_min = float(np.min(np.linalg.eigvalsh(robot.inertia_body)))
    swing_s = (1.0 - gait.duty_factor) * gait.period_s
    return round_to(2.0 * math.pi**2 * inertia_min * tilt_rad / swing_s**2, 0.01)


def round_to(value: float, step: float = 1e-3) -> float:
    """``value`` to a multiple of ``step`` (mm by default): defaults that read well in files."""
    return round(round(value / step) * step, 10)
