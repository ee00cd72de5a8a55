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
  frame, that bounds every collision shape the URDF attaches to the base (measured once, by
  :func:`~footholds.robot.from_urdf`: ``RobotModel.base_collision_box_m``), i.e. to its root link
  and to the links welded to it by fixed joints (box corners, cylinder and capsule rims sampled
  at 64 points, sphere extremes, mesh vertices; HyQ's trunk mesh gives half sizes 0.645 × 0.298
  × 0.187 m). A URDF without such shapes, or whose meshes cannot be loaded, gets the box of the
  fallback rule: spanning the HAA joints in x and y, half as high as the HAA joints' half
  spacing in y, centred on the base origin.

The hip links (turning with HAA) have no geometry, as in the geometric check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError
from ..robot.model import RobotModel
from ..validation import number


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
    """The box bounding the URDF's collision shapes on the base (the module's rule), from
    :attr:`RobotModel.base_collision_box_m`; the fallback box without one."""
    if robot.base_collision_box_m is not None:
        centre, half = robot.base_collision_box_m
        return CollisionShapes(tuple(centre), tuple(np.maximum(half, 1e-3)))
    hips = np.array([leg.hip_in_base for leg in robot.legs.values()])
    half_x, half_y = float(np.max(np.abs(hips[:, 0]))), float(np.max(np.abs(hips[:, 1])))
    return CollisionShapes((0.0, 0.0, 0.0), (half_x, half_y, 0.5 * half_y))
