"""The slot's height map as a terrain, and the robot's state in the frame of that map.

Quadruped-PyMPC's slot passes an ``n × n`` grid of heights relative to the hip, centred on the
leg's nominal foothold and turned by the base yaw, with no world position
(docs/design/quadruped-pympc-slot.md). The footholds pipeline works in a world frame on a
:class:`~footholds.terrain.HeightMap`; here that world is the **map frame**:

* origin: the grid centre (the nominal foothold) horizontally, the hip's height vertically, so
  a height of the grid is a z of the map frame;
* axes: x along the base heading (the yaw the grid was turned by), y to the left, z up.

Cell ``(r, c)`` of the caller's grid (row 0 front, column 0 left) is at ``x = s · (h − r)``,
``y = s · (h − c)``, ``h = (n − 1) / 2``, spacing ``s``; the pipeline's patch cell ``(i, j)``
(row ↔ +x, column ↔ +y, :mod:`footholds.selection.grid`) is the caller's ``(n − 1 − i, n − 1 − j)``:
a map over the patch is the caller's reversed along both axes (:func:`to_caller`).

The plan in that frame: :func:`at_height` keeps the robot at the height it walks at, and
:func:`recentred` puts the leg's nominal foothold on the grid centre.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, replace

import numpy as np

from ..closed_loop.advisor import RobotState
from ..errors import ProblemError
from ..feasibility.model.dynamics import euler_rate_matrix, rotation_zyx
from ..feasibility.problem import BoundaryState
from ..gait import Gait
from ..legs import LEGS
from ..robot import RobotModel
from ..sim.simulator import matrix_from_quat_wxyz, rpy_from_matrix
from ..terrain import HeightMap

MAP_MARGIN_M = 0.2
"""Ground beyond the robot's reach that the map frame's height map also covers [m]."""


class BeyondPatch(enum.StrEnum):
    """What the ground beyond the measured grid is taken to be (the stance legs, the lift-off
    and the border cells' footprints need it).

    ``BORDER``: it continues at the nearest border cell's height and counts as known, so every
    cell of the grid is a candidate (a missed ray on the border stays unknown outwards).
    ``UNKNOWN``: it is unknown (NaN); the border cells' footprints reach it, so the criterion
    ``known`` leaves only the inner ``(n − 2)²`` cells as candidates.
    """

    BORDER = "border"
    UNKNOWN = "unknown"


def to_caller(patch_map: np.ndarray) -> np.ndarray:
    """A map over the pipeline's patch (row ↔ +x) in the caller's orientation (row 0 front,
    column 0 left): reversed along both axes, a copy."""
    return np.ascontiguousarray(np.asarray(patch_map)[::-1, ::-1])


def patch_cell(row: int, col: int, n: int) -> tuple[int, int]:
    """The pipeline's patch index of the caller's cell ``(row, col)`` (and back: the map is an involution)."""
    return n - 1 - row, n - 1 - col


def map_terrain(heights_rc: np.ndarray, spacing_m: float, reach_m: float, beyond: BeyondPatch) -> HeightMap:
    """The caller's heights (rows front to back, columns left to right; NaN unknown) as a
    height map of the map frame covering ``reach_m`` [m] around the grid centre, the ground
    beyond the grid as ``beyond`` says."""
    n = heights_rc.shape[0]
    on_axes = heights_rc[::-1, ::-1].T  # HeightMap cells [iy, ix]: rows along +y, columns along +x
    pad = max(int(math.ceil(reach_m / spacing_m)) - n // 2, 1)
    if BeyondPatch(beyond) is BeyondPatch.BORDER:
        padded = np.pad(on_axes, pad, mode="edge")
    else:
        padded = np.pad(on_axes, pad, mode="constant", constant_values=np.nan)
    corner_m = -spacing_m * (n // 2 + pad)
    return HeightMap(padded, spacing_m, (corner_m, corner_m), "quadruped_pympc_heightmap")


@dataclass(frozen=True, eq=False)
class MapFrameState:
    """The robot at the call, in the map frame (module doc).

    Attributes:
        base_xy: Base origin, xy [m]; None where it is to be placed so that the reference
            generator's nominal foothold is the grid centre (no state given).
        base_z: Base origin's height [m].
        rpy: Base ZYX angles (roll, pitch, yaw) [rad].
        base_velocity: Base velocity [m/s].
        angular_velocity: Base angular velocity [rad/s], map-frame axes.
        feet: The stance legs' contact points [m], or None: the reference generator's
            steady-state footholds.
    """

    base_xy: np.ndarray | None
    base_z: float
    rpy: np.ndarray
    base_velocity: np.ndarray
    angular_velocity: np.ndarray
    feet: dict[str, np.ndarray] | None

    def start(self, robot: RobotModel, base_xy, desired: BoundaryState) -> BoundaryState:
        """The CoM state at the call, the base's origin at ``base_xy`` [m] horizontally; where
        no state was observed, the CoM's xy is the plan's ``desired`` one (the base was placed
        for the plan, and a trot's CoM must start on its support diagonal)."""
        base = np.array([base_xy[0], base_xy[1], self.base_z])
        com_offset = rotation_zyx(self.rpy) @ np.asarray(robot.com_in_base, dtype=float)
        com = base + com_offset
        if self.feet is None:
            com[:2] = desired.com[:2]
        return BoundaryState(
            com=com,
            com_vel=self.base_velocity + np.cross(self.angular_velocity, com_offset),
            orientation=self.rpy,
            orientation_rate=np.linalg.solve(euler_rate_matrix(self.rpy), self.angular_velocity),
        )

    def reach_m(self, robot: RobotModel, stance_s: float) -> float:
        """How far from the grid centre [m] the robot's legs and base go over a stance and a
        swing: what the map frame's height map must cover."""
        body = max(float(np.linalg.norm(p[:2])) for p in robot.standing_feet_in_base().values())
        travel = float(np.linalg.norm(self.base_velocity[:2])) * 2.0 * stance_s
        points = [np.zeros(2)] if self.base_xy is None else [self.base_xy]
        points += [] if self.feet is None else [p[:2] for p in self.feet.values()]
        away = max(float(np.linalg.norm(p)) for p in points)
        return away + 2.0 * body + robot.leg_length_m + travel + MAP_MARGIN_M


def assumed_state(robot: RobotModel, leg: str, rpy, velocity_w, omega_b) -> MapFrameState:
    """The state when only the call is known: the base at the call's roll and pitch, its hip
    of ``leg`` at the map frame's z = 0 (the heights are relative to it), the call's velocities
    (world velocity and base-frame rate) turned into the map frame; xy left to be placed."""
    rpy_map = np.array([rpy[0], rpy[1], 0.0])
    R = rotation_zyx(rpy_map)
    heading = rotation_zyx(np.array([0.0, 0.0, -rpy[2]]))
    hip_z = float((R @ np.asarray(robot.hip_positions_in_base()[leg], dtype=float))[2])
    return MapFrameState(None, -hip_z, rpy_map, heading @ velocity_w, R @ omega_b, None)


def observed_state(
    robot: RobotModel, gait: Gait, leg: str, state: RobotState, grid_centre_w, yaw_rad: float, t0_s: float
) -> MapFrameState:
    """``state`` (world frame, :class:`~footholds.closed_loop.advisor.RobotState`) in the map
    frame of a grid centred on ``grid_centre_w`` [m] and turned by ``yaw_rad``: the origin's z is
    the hip of ``leg``; the feet of the legs in stance at gait time ``t0_s`` are kept."""
    R_world = matrix_from_quat_wxyz(state.base_quaternion_wxyz)
    hip_w = state.base_position_w + R_world @ np.asarray(robot.hip_positions_in_base()[leg], dtype=float)
    origin = np.array([grid_centre_w[0], grid_centre_w[1], hip_w[2]])
    to_map = rotation_zyx(np.array([0.0, 0.0, -yaw_rad]))
    feet = {k: to_map @ (state.feet_w[k] - origin) for k in LEGS if gait.in_stance(k, t0_s)}
    base = to_map @ (state.base_position_w - origin)
    return MapFrameState(
        base[:2],
        float(base[2]),
        rpy_from_matrix(to_map @ R_world),
        to_map @ state.base_linear_velocity_w,
        to_map @ state.base_angular_velocity_w,
        feet,
    )


def next_foothold(setup, leg: str, t0_s: float) -> tuple[int, np.ndarray]:
    """(index in ``setup.footholds``, foothold [m]) of ``leg``'s first touch-down after ``t0_s``."""
    for k, event in enumerate(setup.footholds):
        if event.leg == leg and event.touch_down_time_s > t0_s + 1e-9:
            return k, np.asarray(event.foothold_w, dtype=float)
    # pragma: no cover - every gait swings every leg once a period
    raise ProblemError("leg", f"{leg} does not touch down in the planned cycle")


def at_height(setup, start: BoundaryState):
    """``setup`` starting from ``start``, its desired states (way-points, end) raised by as much
    as ``start`` stands above the plan's own start: the robot keeps the height it walks at (the
    plan's is the robot model's standing height, Quadruped-PyMPC keeps its own)."""
    rise = np.array([0.0, 0.0, start.com[2] - setup.states[0].com[2]])
    states = (start, *(replace(s, com=s.com + rise) for s in setup.states[1:]))
    problem = setup.problem.replace(initial=states[0], waypoints=states[1:-1], final=states[-1])
    return replace(setup, problem=problem, states=states)


def recentred(setup, leg: str, t0_s: float, terrain):
    """``setup`` with ``leg``'s next foothold on the grid centre (the map frame's origin, on the
    ground), so that the patch is the caller's grid."""
    k, nominal = next_foothold(setup, leg, t0_s)
    centre = np.array([0.0, 0.0, float(terrain.height(0.0, 0.0))])
    if np.array_equal(nominal, centre):
        return setup
    normal = np.asarray(terrain.normal(0.0, 0.0), dtype=float)
    problem = setup.problem.with_foothold(leg, nominal, centre, normal)
    footholds = list(setup.footholds)
    footholds[k] = footholds[k]._replace(foothold_w=centre)
    return replace(setup, problem=problem, footholds=tuple(footholds))
