"""Geometric foothold checks over a patch: the VFA (Villarreal et al., RA-L 2019; paper Sec. V).

Before the dynamic evaluation, the paper discards the cells around the nominal foothold that
"may lead to collisions or kinematically unreachable locations" with the Visual Foothold
Adaptation. Each cell of a :class:`~footholds.selection.grid.PatchGrid` gets one boolean
per criterion (True = safe), computed for all cells at once:

* ``roughness``: the ground under the foot is fit to stand on (slope, distance to edges, height
  variation within the footprint);
* ``kinematics``: the leg reaches the foot, within its joint limits, at touch-down and along
  the predicted stance (the base moving at the commanded velocity);
* ``leg_collision``: along the same stance, the leg's collision capsules (thigh and shank, fitted
  to the URDF's collision shapes, :mod:`footholds.robot.collision`) stay clear of the ground;
* ``swing_collision``: the swing foot, from the lift-off to the cell, stays clear of the ground
  (the frontal-collision check of the VFA follow-ups), and so do the swing leg's capsules.

``safe`` is their AND; :func:`closest_safe_cell` is the VFA selection rule. Conventions: world
frame z up; a foothold is the contact point (on the ground), the foot centre is ``foot_radius_m``
along the terrain normal from it; the base moves along the stance with the roll, pitch and yaw
given to :func:`evaluate_geometry` (level by default).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..feasibility.model.dynamics import rotation_zyx
from ..planning.nominal import planar
from ..robot import RobotModel, robot_defaults
from ..robot.defaults import round_to
from ..robot.kinematics import (
    capsule_segments,
    leg_inverse_kinematics,
    leg_joint_positions,
)
from ..terrain import Terrain, path_terrain_max_m
from ..validation import MAX_ABS_COORDINATE_M, array, number
from .grid import PatchGrid

CRITERIA = ("known", "roughness", "kinematics", "leg_collision", "swing_collision")
"""The geometric criteria, in the order of :attr:`GeometricMaps.masks`. ``known``: the ground
under the cell's footprint (``footprint_radius_m``) was measured (``Terrain.known_within``; a
map's unknown cells are NaN), so a foot never lands where the map has a hole."""


@dataclass(frozen=True)
class GeometricSettings:
    """Thresholds of the geometric checks; every default is justified next to it.

    Roughness (the ground under the cell):
        max_slope_rad: Largest ground inclination [rad] (from the terrain normal). 30°: the
            patch threshold of ETH's plane decomposition (shared notes); the friction cone
            (μ = 0.6, 31°) gives about the same.
        edge_margin_m: Smallest horizontal distance [m] to a terrain edge. 0.04 = the foot
            sphere (0.022 m) resting wholly on the tread plus one 2 cm cell of landing error.
            The 8 cm that the reference generator keeps (shins hit at 5 cm, shared notes) is
            a shin clearance, which ``leg_collision`` models directly.
        footprint_radius_m: Radius [m] of the disc around the cell the foot may touch: foot
            sphere plus ~1 cm landing error (0.03).
        max_height_range_m: Largest max − min of the ground height within the footprint
            [m], about the tangent plane of the cell (an even slope is the slope test's
            business). 0.02: just under the foot radius, and ETH's 2 cm roughness figure.
            It catches steps that a terrain does not report as edges.
        max_roughness_m: Largest RMS plane-fit residual [m] if the terrain reports
            ``roughness_m`` (a height map); 0.02 as ETH's 3×3 plane fit.

    Kinematics and shin (the stance after touch-down):
        stance_samples: Base poses checked along the stance, evenly in time, touch-down and
            lift-off included (>= 1; 1 = touch-down only). 5 resolves the crawl's 15 cm of
            foot travel per stance (0.05 m/s for 3 s) in steps of < 4 cm.
        joint_margin_rad: Every joint this far [rad] inside its limits. 0.05 (3°) leaves room
            for tracking error; HyQ's standing pose is > 0.45 rad from every limit.
        shin_clearance_m: Height [m] of points of the shin axis above the ground directly
            under them: shin radius 0.02 + 0.01 margin. With the defaults HyQ's front shin
            stepping down the paper's stairs hits the edge with the foothold 5 cm past it and
            clears it from 6 cm on (simulation: 5 cm hit, 8 cm fine; shared notes).
        shin_foot_exclusion_m: Length [m] of the lower leg above the foot centre that is not
            checked: there the shin necessarily comes down to the ground the foot stands on.
            With 0.05 a shin on flat ground passes up to 80° from vertical (HyQ's stay within
            33–54° over a nominal stance).
        shin_samples: Points checked along the rest of the lower leg, knee included (>= 2);
            also the points along each collision capsule's axis.
        leg_clearance_margin_m: For legs with collision capsules (every leg read from a URDF):
            each capsule's axis must stay its radius plus this margin [m] from the ground (the
            ground points around the axis, a riser edge beside it included). 0.01 as HyQ's shin
            (0.02 radius + 0.01 = ``shin_clearance_m``). The
            shin-axis test with ``shin_clearance_m`` and ``shin_foot_exclusion_m`` is for legs
            without capsules.
        leg_swing_samples: Points of the swing, strictly between lift-off and touch-down (whose
            poses are the stances' business), at which the swing leg's capsules are checked
            (>= 2; inverse kinematics at the touch-down base pose).

    Swing (lift-off → cell), see :func:`swing_trajectory`:
        step_height_m: Apex of the swing above the higher of its two end points [m]. 0.10:
            an 8 cm riser plus 2 cm.
        swing_clearance_m: Height [m] of the foot centre above the highest ground under the
            foot's disc: foot radius 0.02175 + ~1 cm margin (0.03). Samples closer than
            ``max(foot radius, swing_clearance_m)`` horizontally to either end point are not
            checked: the foot is leaving or reaching its own footprint (roughness judges it).
        swing_samples: Points along the swing trajectory (>= 3); 48 puts them < 1 cm apart
            for a 20 cm step.
    """

    max_slope_rad: float = math.radians(30.0)
    edge_margin_m: float = 0.04
    footprint_radius_m: float = 0.03
    max_height_range_m: float = 0.02
    max_roughness_m: float = 0.02
    stance_samples: int = 5
    joint_margin_rad: float = 0.05
    shin_clearance_m: float = 0.03
    shin_foot_exclusion_m: float = 0.05
    shin_samples: int = 8
    leg_clearance_margin_m: float = 0.01
    leg_swing_samples: int = 12
    step_height_m: float = 0.10
    swing_clearance_m: float = 0.03
    swing_samples: int = 48

    def __post_init__(self) -> None:
        limits = {  # field: (low, low_open, high, integer)
            "max_slope_rad": (0.0, False, math.pi / 2, False),
            "edge_margin_m": (0.0, False, 1.0, False),
            "footprint_radius_m": (0.0, False, 1.0, False),
            "max_height_range_m": (0.0, False, 10.0, False),
            "max_roughness_m": (0.0, False, 10.0, False),
            "stance_samples": (1, False, 1000, True),
            "joint_margin_rad": (0.0, False, 0.5, False),
            "shin_clearance_m": (0.0, False, 1.0, False),
            "shin_foot_exclusion_m": (0.0, False, 1.0, False),
            "shin_samples": (2, False, 1000, True),
            "leg_clearance_margin_m": (0.0, False, 1.0, False),
            "leg_swing_samples": (2, False, 10000, True),
            "step_height_m": (0.0, False, 2.0, False),
            "swing_clearance_m": (0.0, False, 1.0, False),
            "swing_samples": (3, False, 10000, True),
        }
        for f in fields(self):
            low, low_open, high, integer = limits[f.name]
            value = number(
                getattr(self, f.name), f"settings.{f.name}", low=low, low_open=low_open, high=high, integer=integer
            )
            object.__setattr__(self, f.name, value)

    @classmethod
    def for_robot(cls, robot: RobotModel) -> GeometricSettings:
        """The defaults scaled to ``robot`` (:func:`footholds.robot.robot_defaults`): the foot's
        thresholds (edge margin, footprint, height range, swing clearance) by its foot radius over
        HyQ's, the leg's (shin clearance, shin foot exclusion, swing apex) by its leg length over
        HyQ's. HyQ gets the defaults."""
        scales = robot_defaults(robot)
        r, s = scales.foot_scale, scales.length_scale
        base = cls()
        return cls(
            **{
                **{f.name: getattr(base, f.name) for f in fields(cls)},
                **{name: round_to(getattr(base, name) * r) for name in _FOOT_SCALED},
                **{name: round_to(getattr(base, name) * s) for name in _LEG_SCALED},
            }
        )


_FOOT_SCALED = ("edge_margin_m", "footprint_radius_m", "max_height_range_m", "swing_clearance_m")
_LEG_SCALED = ("shin_clearance_m", "shin_foot_exclusion_m", "leg_clearance_margin_m", "step_height_m")


@dataclass(frozen=True, eq=False)
class GeometricMaps:
    """The geometric labels of a patch (True = safe), each of shape ``grid.shape``.

    Attributes:
        grid: The patch (index convention in :mod:`footholds.selection.grid`).
        cells_w: Cell centres on the ground, world frame [m], shape ``grid.shape + (3,)``.
        masks: One read-only boolean map per criterion, keyed by ``CRITERIA``.
        safe: The AND of the masks.
        settings: The thresholds used.
    """

    grid: PatchGrid
    cells_w: np.ndarray
    masks: Mapping[str, np.ndarray]
    safe: np.ndarray
    settings: GeometricSettings

    def __post_init__(self) -> None:
        if set(self.masks) != set(CRITERIA):
            raise ProblemError("masks", f"must have exactly the keys {list(CRITERIA)}, got {list(self.masks)}")
        masks = {}
        for name in CRITERIA:
            mask = np.array(self.masks[name], dtype=bool)
            if mask.shape != self.grid.shape:
                raise ProblemError(f"masks.{name}", f"must have the patch's shape {self.grid.shape}, got {mask.shape}")
            mask.setflags(write=False)
            masks[name] = mask
        safe = np.logical_and.reduce([masks[n] for n in CRITERIA])
        if not np.array_equal(np.asarray(self.safe, dtype=bool), safe):
            raise ProblemError("safe", "must be the AND of the criteria masks")
        safe.setflags(write=False)
        cells = array(self.cells_w, "cells_w", self.grid.shape + (3,))
        for name, value in (("masks", MappingProxyType(masks)), ("safe", safe), ("cells_w", cells)):
            object.__setattr__(self, name, value)


def evaluate_geometry(
    robot: RobotModel,
    terrain: Terrain,
    leg: str,
    grid: PatchGrid,
    *,
    lift_off_w: npt.ArrayLike,
    base_xy_at_touchdown: npt.ArrayLike,
    base_yaw: float | npt.ArrayLike = 0.0,
    base_pitch: float | npt.ArrayLike = 0.0,
    base_height_m: float | npt.ArrayLike | None = None,
    velocity_w: npt.ArrayLike = (0.0, 0.0),
    stance_duration_s: float,
    settings: GeometricSettings = GeometricSettings(),
    base_positions_w: npt.ArrayLike | None = None,
    base_roll: float | npt.ArrayLike = 0.0,
) -> GeometricMaps:
    """Label every cell of ``grid`` with the geometric criteria (:data:`CRITERIA`) for ``leg`` landing there.

    Args:
        robot: The robot (legs, foot radius, standing base height).
        terrain: The ground.
        leg: LF, RF, LH or RH.
        grid: The candidate cells.
        lift_off_w: Where the swing starts: the current foothold, world frame [m], (3,).
        base_xy_at_touchdown: Base origin at touch-down, world xy [m].
        base_yaw: Base yaw [rad] along the stance: one number, or one per stance sample.
        base_pitch: Base pitch [rad] (ZYX, climbing < 0) along the stance: one number, or one
            per stance sample, as the planner pitches the base with the stairs (roll = 0).
        base_height_m: Base-origin height [m] along the stance: one number, or one per stance
            sample (``settings.stance_samples``) for a base that follows the terrain. Default:
            ground height under the base at touch-down + ``robot.standing_base_height_m``.
        velocity_w: Commanded base velocity, world xy [m/s]; the base moves at it during the
            stance, keeping its yaw.
        stance_duration_s: Duration of the stance after touch-down [s], > 0.
        settings: Thresholds (:class:`GeometricSettings`).
        base_positions_w: The base origin along the stance, world frame [m], one row per stance
            sample, shape ``(stance_samples, 3)``, e.g. from a solved CoM trajectory that sways
            over the support polygons; it replaces the straight path (``base_xy_at_touchdown``,
            ``velocity_w``, ``base_height_m``). Default: the straight path.
        base_roll: Base roll [rad] along the stance: one number or one per stance sample.

    The base at stance sample ``k`` (time ``t_k``, evenly in ``[0, stance_duration_s]``) is
    at ``b_k = (base_xy + v t_k, h_k)`` (or row ``k`` of ``base_positions_w``) with yaw ``ψ_k``,
    pitch ``θ_k`` and roll ``φ_k``; the foot centre of a cell ``p`` (contact point + foot radius
    along the normal) is fixed in the world, so the leg must reach ``R_kᵀ (p − b_k)`` in the
    base frame for every ``k``, R_k = R_z(ψ_k) R_y(θ_k) R_x(φ_k).

    Raises:
        ProblemError: an unknown leg or a malformed argument, named.
    """
    if not isinstance(robot, RobotModel):
        raise ProblemError("robot", f"must be a RobotModel (see footholds.robot), got {type(robot).__name__}")
    if not isinstance(leg, str) or leg not in robot.legs:
        raise ProblemError("leg", f"unknown leg {leg!r}; allowed legs are {list(robot.legs)}")
    if not isinstance(grid, PatchGrid):
        raise ProblemError("grid", f"must be a PatchGrid, got {type(grid).__name__}")
    if not isinstance(settings, GeometricSettings):
        raise ProblemError("settings", f"must be GeometricSettings, got {type(settings).__name__}")
    cells_w = grid.cells_w(terrain)  # also checks the terrain
    lift_off = array(lift_off_w, "lift_off_w", (3,), max_abs=MAX_ABS_COORDINATE_M)
    base_xy = planar(base_xy_at_touchdown, "base_xy_at_touchdown")
    velocity = planar(velocity_w, "velocity_w", max_abs=100.0)
    stance_s = number(stance_duration_s, "stance_duration_s", low=0.0, low_open=True, high=100.0)
    samples = settings.stance_samples
    if base_height_m is None:
        heights = np.full(samples, float(terrain.height(base_xy[0], base_xy[1])) + robot.standing_base_height_m)
    elif np.ndim(base_height_m) == 0:
        heights = np.full(
            samples, number(base_height_m, "base_height_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M)
        )
    else:
        heights = array(base_height_m, "base_height_m", (samples,), max_abs=MAX_ABS_COORDINATE_M)

    model, radius_m = robot.legs[leg], robot.foot_radius_m
    flat = cells_w.reshape(-1, 3)
    centres_w = flat + radius_m * terrain.normal(flat[:, 0], flat[:, 1])  # foot centres, (C, 3)
    times_s = np.linspace(0.0, stance_s, samples)
    if base_positions_w is None:
        base_w = np.column_stack([base_xy + times_s[:, None] * velocity, heights])  # (K, 3)
    else:
        base_w = array(base_positions_w, "base_positions_w", (samples, 3), max_abs=MAX_ABS_COORDINATE_M)
    angles = [
        _per_sample(value, name, samples, limit)
        for value, name, limit in (
            (base_roll, "base_roll", math.pi / 2),
            (base_pitch, "base_pitch", math.pi / 2),
            (base_yaw, "base_yaw", 100.0),
        )
    ]
    base_to_world = rotation_zyx(np.column_stack(angles))  # (K, 3, 3)
    feet_in_base = np.einsum("ckj,kji->cki", centres_w[:, None, :] - base_w[None], base_to_world)  # R_k^T (p - b_k)
    joints, reachable = leg_inverse_kinematics(
        model, feet_in_base.reshape(-1, 3), joint_margin_rad=settings.joint_margin_rad
    )
    shin = _leg_clear(model, terrain, joints, base_w, base_to_world, settings)

    lift_off_centre = lift_off + radius_m * terrain.normal(lift_off[0], lift_off[1])
    top = path_terrain_max_m(terrain, lift_off_centre, centres_w) + radius_m  # what the controller's swing clears
    swing = _swing_clear(terrain, lift_off_centre, centres_w, radius_m, settings, top)
    if model.capsules:  # the swing leg's capsules, at the touch-down base pose
        path = swing_trajectory(lift_off_centre, centres_w, settings.step_height_m, settings.leg_swing_samples + 2, top)
        path = path[:, 1:-1]  # the end poses are the stances' (leg_collision)
        path_in_base = (path - base_w[0]) @ base_to_world[0]  # R_0^T (p - b_0), (C, S, 3)
        swing_joints, _ = leg_inverse_kinematics(model, path_in_base.reshape(-1, 3))
        swing &= (
            _leg_clear(model, terrain, swing_joints, base_w[:1], base_to_world[:1], settings)
            .reshape(len(flat), -1)
            .all(axis=1)
        )
    masks = {
        "known": terrain.known_within(flat[:, 0], flat[:, 1], settings.footprint_radius_m),
        "roughness": _roughness_ok(terrain, flat, settings),
        "kinematics": reachable.reshape(-1, samples).all(axis=1),
        "leg_collision": shin.reshape(-1, samples).all(axis=1),
        "swing_collision": swing,
    }
    masks = {name: mask.reshape(grid.shape) for name, mask in masks.items()}
    safe = np.logical_and.reduce([masks[n] for n in CRITERIA])
    return GeometricMaps(grid, cells_w, masks, safe, settings)


def _per_sample(value, name: str, samples: int, limit: float) -> np.ndarray:
    """An angle [rad] given once or per stance sample, as ``samples`` values within ±``limit``."""
    if np.ndim(value) == 0:
        return np.full(samples, number(value, name, low=-limit, high=limit))
    return array(value, name, (samples,), max_abs=limit)


def closest_safe_cell(maps: GeometricMaps, nominal_w: npt.ArrayLike) -> tuple[int, int] | None:
    """The VFA rule: index of the safe cell closest (in xy) to ``nominal_w`` [m], None if none is safe.

    Ties (cells at the same distance) go to the first in row-major order (smaller x, then y).
    """
    nominal = planar(nominal_w, "nominal_w")
    distance = np.linalg.norm(maps.grid.xy_w - nominal, axis=-1)
    if not maps.safe.any():
        return None
    flat = int(np.argmin(np.where(maps.safe, distance, np.inf)))
    i, j = np.unravel_index(flat, maps.grid.shape)
    return (int(i), int(j))


def swing_trajectory(
    start_w: npt.ArrayLike, end_w: npt.ArrayLike, step_height_m: float, samples: int, ground_top_m=None
) -> np.ndarray:
    """Foot-centre swing path [m] from ``start_w`` to ``end_w``: rise, move, descend.

    With ``s`` evenly in [0, 1] (``samples`` points, ends included):

        xy(s) = xy_0 + (xy_1 − xy_0) (s − sin(2πs) / 2π)        (cycloid: zero speed at both ends)
        z(s)  = z_k + (z_apex − z_k) (1 − cos 2πs) / 2,   k = 0 for s <= 1/2, 1 after,

    with ``z_apex = max(z_0, z_1, ground_top_m) + step_height_m``, reached at mid-swing:
    ``ground_top_m`` (broadcast like the ends' leading shape; None: not used) is the highest
    foot-centre height the ground under the way asks, as the controller's swing raises its apex
    over the terrain under the path (:func:`~footholds.control.swing.swing_trajectory`). The foot
    thus leaves and lands almost vertically. ``start_w`` and ``end_w`` broadcast, shape
    ``(..., 3)``; the result has shape ``broadcast(...) + (samples, 3)``.
    """
    step_height_m = number(step_height_m, "step_height_m", low=0.0, high=2.0)
    samples = number(samples, "samples", low=2, high=100_000, integer=True)
    start, end = np.broadcast_arrays(np.asarray(start_w, dtype=float), np.asarray(end_w, dtype=float))
    s = np.linspace(0.0, 1.0, samples)
    start, end = start[..., None, :], end[..., None, :]
    xy = start[..., :2] + (end[..., :2] - start[..., :2]) * (s - np.sin(2 * np.pi * s) / (2 * np.pi))[:, None]
    apex = np.maximum(start[..., 2], end[..., 2])
    if ground_top_m is not None:
        apex = np.maximum(apex, np.asarray(ground_top_m, dtype=float)[..., None])
    apex = apex + step_height_m
    bump = (1.0 - np.cos(2 * np.pi * s)) / 2.0
    z = np.where(s <= 0.5, start[..., 2] + (apex - start[..., 2]) * bump, end[..., 2] + (apex - end[..., 2]) * bump)
    return np.concatenate([xy, z[..., None]], axis=-1)


def _disc_offsets(radius_m: float, rings: int = 2, per_ring: int = 8) -> np.ndarray:
    """xy offsets [m] covering a disc: its centre and ``rings`` circles of ``per_ring`` points."""
    angles = 2 * np.pi * np.arange(per_ring) / per_ring
    circle = np.column_stack([np.cos(angles), np.sin(angles)])
    rings_m = radius_m * np.arange(1, rings + 1) / rings
    return np.vstack([np.zeros((1, 2))] + [r * circle for r in rings_m])


def _roughness_ok(terrain: Terrain, cells_w: np.ndarray, settings: GeometricSettings) -> np.ndarray:
    """Slope, edge distance and footprint height variation within the thresholds, per cell (C,).

    The height variation is sampled with ``terrain.height`` on the footprint disc, about the
    cell's tangent plane (from ``terrain.normal``), so it works on every terrain and an even
    slope is left to the slope test. (A height map's own ``height_range_m`` is a raw max − min
    over its cell window, which counts a 30° slope as 2–3 cm of variation.) A terrain that
    reports ``roughness_m(x, y, radius_m)`` (the plane-fit RMS of a HeightMap) is also held to
    ``max_roughness_m``, over a window of at least one of its cells around the cell.
    """
    x, y = cells_w[:, 0], cells_w[:, 1]
    normal = terrain.normal(x, y)
    ok = np.arccos(np.clip(normal[:, 2], -1.0, 1.0)) <= settings.max_slope_rad + 1e-12
    ok &= terrain.edge_distance(x, y) >= settings.edge_margin_m
    offsets = _disc_offsets(settings.footprint_radius_m)
    with np.errstate(divide="ignore", invalid="ignore"):
        gradient = -normal[:, :2] / normal[:, 2:3]  # (dz/dx, dz/dy) of the tangent plane
    residual = terrain.height(x[:, None] + offsets[:, 0], y[:, None] + offsets[:, 1]) - (
        cells_w[:, 2:3] + gradient @ offsets.T
    )
    ok &= np.max(residual, axis=1) - np.min(residual, axis=1) <= settings.max_height_range_m
    roughness = getattr(terrain, "roughness_m", None)
    if callable(roughness):
        radius_m = max(settings.footprint_radius_m, float(getattr(terrain, "resolution_m", 0.0)))
        ok &= np.asarray(roughness(x, y, radius_m), dtype=float) <= settings.max_roughness_m
    return ok


def _leg_clear(model, terrain, joints, base_w, base_to_world, settings) -> np.ndarray:
    """Per (cell, base sample) pair, flattened: the leg is clear of the ground.

    With collision capsules: each capsule's axis, sampled at most a radius apart (and at least
    ``shin_samples`` points), stays its radius plus ``leg_clearance_margin_m`` (``reach``) from
    the ground: every ground point within ``reach`` horizontally of an axis point is below it and
    at least ``reach`` away from it (so a riser edge beside a sloped shank counts, and so does a
    riser wall the axis passes beside).
    Without: the shin-axis test (``shin_clearance_m``, ``shin_foot_exclusion_m``). Pairs
    without an IK solution (outside the workspace) count as clear: ``kinematics`` rejects them
    already, and the masks stay separate criteria.
    """
    solved = ~np.isnan(joints).any(axis=-1)  # (C K,), pairs ordered cell-major
    samples = base_w.shape[0]
    sample = np.tile(np.arange(samples), joints.shape[0] // samples)[solved]  # each solved pair's base sample

    def to_world(points_in_base: np.ndarray) -> np.ndarray:  # (solved pairs, 3), each in its pair's base frame
        if samples == 1:
            return points_in_base @ base_to_world[0].T + base_w[0]
        out = np.empty_like(points_in_base)
        for k in range(samples):
            rows = sample == k
            out[rows] = points_in_base[rows] @ base_to_world[k].T + base_w[k]
        return out

    clear = np.ones(joints.shape[0], dtype=bool)
    if model.capsules:
        ok = np.ones(int(solved.sum()), dtype=bool)
        for start, end, radius_m in capsule_segments(model, joints[solved]):
            reach_m = radius_m + settings.leg_clearance_margin_m
            length_m = float(np.max(np.linalg.norm(end - start, axis=-1), initial=0.0))
            u = np.linspace(0.0, 1.0, max(settings.shin_samples, math.ceil(length_m / radius_m) + 1))[:, None]
            start_w, end_w = to_world(start), to_world(end)
            # A capsule whose lower end is ``reach`` above every ground height within ``reach``
            # of its axis (within ``reach`` + half the longest axis of its midpoint) is clear as
            # a whole: only the rest is sampled along its axis (the same verdicts, fewer points).
            middle_w = 0.5 * (start_w + end_w)
            lowest_m = np.minimum(start_w[:, 2], end_w[:, 2])
            high = lowest_m - terrain.height_bound(middle_w[:, 0], middle_w[:, 1], reach_m + length_m / 2) >= reach_m
            low = np.flatnonzero(~high)
            start_w, end_w = start_w[low], end_w[low]
            points = start_w[:, None, :] + u * (end_w - start_w)[:, None, :]  # (low pairs, n, 3), <= r apart
            # A point ``reach`` above every ground height within ``reach`` passes: only the rest
            # samples the ground around it (the same verdicts, a fraction of the queries).
            near = points[..., 2] - terrain.height_bound(points[..., 0], points[..., 1], reach_m) < reach_m
            close = points[near]  # (m, 3)
            offsets = _disc_offsets(reach_m, rings=2, per_ring=12)
            ground = terrain.height(close[:, 0:1] + offsets[:, 0], close[:, 1:2] + offsets[:, 1])  # (m, samples)
            gap = np.sqrt(offsets[:, 0] ** 2 + offsets[:, 1] ** 2 + (close[:, 2:3] - ground) ** 2)
            point_ok = np.ones(near.shape, dtype=bool)
            point_ok[near] = np.all((close[:, 2:3] > ground) & (gap >= reach_m), axis=-1)
            ok[low] &= point_ok.all(axis=-1)
        clear[solved] = ok
        return clear
    chain = leg_joint_positions(model, joints[solved])
    knee_w, foot_w = to_world(chain[2]), to_world(chain[3])
    top = 1.0 - min(settings.shin_foot_exclusion_m / model.lower_leg_m, 1.0)
    u = np.linspace(0.0, top, settings.shin_samples)[:, None]
    points = knee_w[:, None, :] + u * (foot_w - knee_w)[:, None, :]  # (solved pairs, n, 3)
    clearance_m = points[..., 2] - terrain.height(points[..., 0], points[..., 1])
    clear[solved] = np.all(clearance_m >= settings.shin_clearance_m, axis=-1)
    return clear


def _swing_clear(terrain, start_w, ends_w, foot_radius_m, settings, ground_top_m=None) -> np.ndarray:
    """Per cell (C,): the swing foot's centre is ``swing_clearance_m`` above the ground under it.

    "Under it" is the highest ground within the foot's disc (``foot_radius_m``). Samples within
    ``max(foot_radius_m, swing_clearance_m)`` horizontally of the lift-off or touch-down point
    are not checked: there the foot is leaving or reaching its own footprint, which the
    roughness check judges.
    """
    path = swing_trajectory(start_w, ends_w, settings.step_height_m, settings.swing_samples, ground_top_m)  # (C, S, 3)
    window_m = max(foot_radius_m, settings.swing_clearance_m)
    x, y = path[..., 0], path[..., 1]
    near_end = (np.hypot(x - start_w[0], y - start_w[1]) <= window_m) | (
        np.hypot(x - ends_w[:, None, 0], y - ends_w[:, None, 1]) <= window_m
    )
    # A sample clear of the terrain's upper bound over the disc is clear of the disc's samples:
    # only the rest samples the ground (the same verdicts, a fraction of the queries).
    bound = terrain.height_bound(path[..., 0], path[..., 1], foot_radius_m)
    ok = near_end | (path[..., 2] - bound >= settings.swing_clearance_m)
    rest = path[~ok]  # (m, 3)
    offsets = _disc_offsets(foot_radius_m)
    ground = np.max(terrain.height(rest[:, 0:1] + offsets[:, 0], rest[:, 1:2] + offsets[:, 1]), axis=-1)  # (m,)
    ok[~ok] = rest[:, 2] - ground >= settings.swing_clearance_m
    return ok.all(axis=-1)
