"""The legs' collision capsules, one per collision shape of the URDF.

Every collision shape the URDF attaches to a leg's thigh (the link the HFE joint turns) or
shank (the KFE joint's, with the links fixed to it, e.g. a foot link carrying a shank tube)
becomes one capsule that contains it: a cylinder or capsule along its own axis and radius, a
box along its longest side with the half-diagonal of its cross-section, a sphere as a capsule of
zero length; a mesh gets :func:`fit_capsule`. The foot sphere is the foot, not a capsule. Where
a capsule comes closer than ``foot radius + its radius`` to the foot centre, its axis is cut
back to that distance: there the foot sphere takes over, and with the foot down on flat ground
the leg is clear of the ground. A link without shapes gets the joint-to-joint axis of
:func:`capsule_axes` and HyQ's radius. The geometric check and the MuJoCo model use these same
capsules.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import RobotModelError

LINKS = ("thigh", "shank")
"""The capsules of a leg, in chain order: thigh (moves with HFE), shank (moves with KFE)."""

#: Radii [m] when a link has no collision shape: HyQ's (thigh 0.03, shank cylinder 0.02).
DEFAULT_RADII_M = {"thigh": 0.03, "shank": 0.02}


@dataclass(frozen=True)
class Capsule:
    """A capsule fixed to one link of a leg, given at the zero configuration in the base frame.

    Attributes:
        link: "thigh" (moves with the HFE joint) or "shank" (with the KFE joint).
        start_in_base_zero, end_in_base_zero: End points of the axis [m] at q = 0.
        radius_m: Radius [m], > 0.
    """

    link: str
    start_in_base_zero: tuple[float, float, float]
    end_in_base_zero: tuple[float, float, float]
    radius_m: float

    def __post_init__(self) -> None:
        if self.link not in LINKS:
            raise RobotModelError(f"Capsule.link must be one of {LINKS}, got {self.link!r}")
        for name in ("start_in_base_zero", "end_in_base_zero"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise RobotModelError(f"Capsule.{name} must be 3 finite numbers [m], got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(v) for v in value))
        radius = float(self.radius_m)
        if not (np.isfinite(radius) and radius > 0.0):
            raise RobotModelError(f"Capsule.radius_m must be > 0 [m], got {self.radius_m!r}")
        object.__setattr__(self, "radius_m", radius)

    @property
    def joint_index(self) -> int:
        """Index of the joint (0 HAA, 1 HFE, 2 KFE) the capsule's link turns with."""
        return 1 + LINKS.index(self.link)


def fit_capsule(points: np.ndarray, stop_at: np.ndarray | None = None, gap_m: float = 0.0):
    """Capsule (start, end, radius) [m] fitted to a link's shape points, or None for too few.

    The axis is the points' principal direction through their centroid, spanning their extent
    along it less the radius at each end. The radius is the median, over 8 equal slices of the
    middle 80 % of that extent, of each slice's 90th-percentile distance from the axis: a motor
    housing or a knee cap in one or two slices does not widen the whole segment. With
    ``stop_at`` (the foot centre) the axis ends ``gap_m`` before its projection there.
    """
    if len(points) < 4:
        return None
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    direction = vt[0]
    t = (points - centre) @ direction
    low, high = float(t.min()), float(t.max())
    if stop_at is not None:
        t_foot = float((stop_at - centre) @ direction)
        if t_foot < 0.0:  # point the axis towards the foot
            direction, t, low, high, t_foot = -direction, -t, -high, -low, -t_foot
        high = min(high, t_foot - gap_m)
    distance = np.linalg.norm(points - centre - t[:, None] * direction, axis=1)
    edges = np.linspace(low + 0.1 * (high - low), high - 0.1 * (high - low), 9)
    slices = [distance[(t >= a) & (t < b)] for a, b in zip(edges[:-1], edges[1:])]
    widths = [float(np.percentile(d, 90.0)) for d in slices if len(d)]
    if not widths or high - low <= 0.0:
        return None
    radius = float(np.median(widths))
    if radius <= 1e-4:
        return None
    inset = min(radius, 0.25 * (high - low))
    return centre + (low + inset) * direction, centre + (high - inset) * direction, radius


def shape_capsule(kind: str, size: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray, float]:
    """The capsule containing a primitive, in the shape's frame: (start, end, radius) [m].

    ``kind`` "box" (``size`` = half sizes), "cylinder" or "capsule" (radius, half length; axis z),
    "sphere" (radius).
    """
    if kind == "box":
        half = np.asarray(size, dtype=float)
        axis = int(np.argmax(half))
        others = [i for i in range(3) if i != axis]
        end = np.zeros(3)
        end[axis] = half[axis]
        return -end, end, float(np.hypot(half[others[0]], half[others[1]]))
    if kind in ("cylinder", "capsule"):
        radius, half_length = (float(v) for v in size)
        return np.array([0.0, 0.0, -half_length]), np.array([0.0, 0.0, half_length]), radius
    if kind == "sphere":
        return np.zeros(3), np.zeros(3), float(size[0])
    raise RobotModelError(f"no capsule for a shape of kind {kind!r}")


def clear_of_foot(start: np.ndarray, end: np.ndarray, radius: float, foot: np.ndarray, foot_radius: float):
    """The axis (start, end) cut back where it comes within ``foot_radius + radius`` of ``foot``;
    None if nothing of it is that far from the foot."""
    gap = foot_radius + radius
    along = end - start
    length = float(np.linalg.norm(along))
    if length < 1e-12:
        return (start, end) if np.linalg.norm(start - foot) >= gap else None
    t = np.linspace(0.0, 1.0, 201)
    far = np.linalg.norm(start + t[:, None] * along - foot, axis=1) >= gap
    if not far.any():
        return None
    # keep the longest run of the axis that stays clear of the foot
    best, run_start, best_span = None, None, -1
    for i, ok in enumerate(np.append(far, False)):
        if ok and run_start is None:
            run_start = i
        elif not ok and run_start is not None:
            if i - 1 - run_start > best_span:
                best, best_span = (run_start, i - 1), i - 1 - run_start
            run_start = None
    return start + t[best[0]] * along, start + t[best[1]] * along


def capsule_axes(
    joint_positions_in_base: np.ndarray, foot_in_base_zero: np.ndarray, foot_radius_m: float, radii_m: dict
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """The thigh and shank axes (start, end) at q = 0 without collision shapes: joint to joint,
    the shank stopping ``foot radius + shank radius`` before the foot centre [m]."""
    hfe, kfe = joint_positions_in_base[1], joint_positions_in_base[2]
    along = foot_in_base_zero - kfe
    length = float(np.linalg.norm(along))
    gap = min(foot_radius_m + radii_m["shank"], 0.5 * length)
    return (hfe, kfe), (kfe, foot_in_base_zero - gap * along / length)


def box_points(half_size: np.ndarray, count: int = 9) -> np.ndarray:
    """Points along the 12 edges of a box of half sizes ``half_size``, in its frame."""
    s = np.linspace(-1.0, 1.0, count)
    out = []
    for axis in range(3):
        others = [i for i in range(3) if i != axis]
        for a in (-1.0, 1.0):
            for b in (-1.0, 1.0):
                edge = np.zeros((count, 3))
                edge[:, axis] = s
                edge[:, others[0]], edge[:, others[1]] = a, b
                out.append(edge)
    return np.vstack(out) * half_size


def cylinder_points(radius: float, length: float, count: int = 16, levels: int = 9) -> np.ndarray:
    """Points on rings along a cylinder's z axis (both rims included), in its frame."""
    angle = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    ring = np.c_[radius * np.cos(angle), radius * np.sin(angle)]
    return np.vstack([np.c_[ring, np.full(count, z)] for z in np.linspace(-0.5 * length, 0.5 * length, levels)])
