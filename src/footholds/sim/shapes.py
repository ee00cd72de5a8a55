"""The robot's primitive collision geometry in MuJoCo: a trunk box, the legs' capsules, foot spheres.

MuJoCo gets primitives, never the URDF's meshes (it cannot read .dae files, and primitives keep
the contacts cheap and the same as the planner's model):

* **Foot spheres**: radius ``robot.foot_radius_m`` (1 mm for a robot without foot spheres),
  centred on each leg's foot centre, where :func:`~footholds.robot.leg_forward_kinematics` puts
  it (for some robots offset from the URDF's foot frame, or fitted to a foot mesh:
  :func:`footholds.robot.from_urdf`), on the URDF's foot link (welded to the shank).
* **Leg capsules**: the thigh and shank :class:`~footholds.robot.collision.Capsule` of each leg
  (``LegModel.capsules``), the very ones the geometric foothold check keeps clear of the ground:
  a cell that check calls safe is one where no MuJoCo leg geom touches the ground.
* **Trunk box** (:class:`CollisionShapes`, :func:`trunk_box`): the box, axis-aligned in the base
  frame, that bounds every collision shape the URDF attaches to the base, i.e. to its root link
  and to the links welded to it by fixed joints (box corners, cylinder and capsule rims sampled
  at 64 points, sphere extremes, mesh vertices; HyQ's trunk mesh gives half sizes 0.645 × 0.298
  × 0.187 m). A URDF without such shapes, or whose meshes cannot be loaded, gets the box of the
  fallback rule: spanning the HAA joints in x and y, half as high as the HAA joints' half
  spacing in y, centred on the base origin.

The hip links (turning with HAA) have no geometry, as in the geometric check.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError
from ..robot.collision import box_points, cylinder_points
from ..robot.model import RobotModel, collision_geometry
from ..validation import number

_FREE_FLYER_JOINT = 1
"""Pinocchio's joint id of the free flyer: geometry on it is fixed to the base."""

_RIM_POINTS = 64
"""Points on a cylinder's rim: their bounding box is within 0.12 % of the circle's."""


@dataclass(frozen=True)
class CollisionShapes:
    """The trunk's collision box, in the base frame [m] (the legs and feet come from the robot).

    Attributes:
        trunk_center_in_base_m: Centre of the box.
        trunk_half_size_m: Half sizes along the base axes, each > 0.
    """

    trunk_center_in_base_m: tuple[float, float, float]
    trunk_half_size_m: tuple[float, float, float]

    def __post_init__(self) -> None:
        for field, low in (("trunk_center_in_base_m", None), ("trunk_half_size_m", 0.0)):
            values = tuple(getattr(self, field))
            if len(values) != 3:
                raise ProblemError(field, f"must be 3 numbers [m], got {getattr(self, field)!r}")
            checked = tuple(
                number(v, field, low=low, low_open=low is not None, high=10.0) if low is not None else number(v, field)
                for v in values
            )
            object.__setattr__(self, field, checked)

    @classmethod
    def for_robot(cls, robot: RobotModel) -> CollisionShapes:
        """The trunk box of ``robot`` by the module's rule."""
        return trunk_box(robot)


def trunk_box(robot: RobotModel) -> CollisionShapes:
    """The box bounding the URDF's collision shapes on the base (the module's rule)."""
    if robot.urdf_path is not None:
        points = _base_shape_points(robot.urdf_path)
        if points is not None:
            low, high = points.min(axis=0), points.max(axis=0)
            return CollisionShapes(tuple(0.5 * (low + high)), tuple(np.maximum(0.5 * (high - low), 1e-3)))
    hips = np.array([leg.hip_in_base for leg in robot.legs.values()])
    half_x, half_y = float(np.max(np.abs(hips[:, 0]))), float(np.max(np.abs(hips[:, 1])))
    return CollisionShapes((0.0, 0.0, 0.0), (half_x, half_y, 0.5 * half_y))


@functools.lru_cache(maxsize=16)
def _base_shape_points(urdf_path: str) -> np.ndarray | None:
    """Points on the collision shapes fixed to the base, base frame [m]; None without any."""
    import pinocchio as pin  # heavy: imported at the first simulator of a robot

    model = pin.buildModelFromUrdf(urdf_path, pin.JointModelFreeFlyer())
    geometry = collision_geometry(pin, model, urdf_path)
    if geometry is None:
        return None
    points = [_shape_points(g) for g in geometry.geometryObjects if g.parentJoint == _FREE_FLYER_JOINT]
    points = [p for p in points if p is not None]
    return np.vstack(points) if points else None


def _shape_points(geometry_object) -> np.ndarray | None:
    """Points bounding a box, cylinder, capsule, sphere or mesh, in its parent joint's frame."""
    shape = geometry_object.geometry
    kind = type(shape).__name__
    if kind == "Box":
        local = box_points(np.asarray(shape.halfSide, dtype=float), count=2)
    elif kind == "Cylinder":
        local = cylinder_points(float(shape.radius), 2.0 * float(shape.halfLength), count=_RIM_POINTS, levels=2)
    elif kind == "Capsule":  # the rims of its cylinder and the tips of its caps
        radius, half = float(shape.radius), float(shape.halfLength)
        tips = [[0.0, 0.0, half + radius], [0.0, 0.0, -half - radius]]
        local = np.vstack([cylinder_points(radius, 2.0 * half, count=_RIM_POINTS, levels=2), tips])
    elif kind == "Sphere":
        local = float(shape.radius) * np.vstack([np.eye(3), -np.eye(3)])
    elif hasattr(shape, "vertices"):
        local = np.asarray(shape.vertices(), dtype=float)
    else:
        return None
    placement = geometry_object.placement
    return local @ placement.rotation.T + placement.translation
