"""What the planner hands the whole-body controller at one instant: base and swing-foot references.

Both are frozen, validated at construction (shape (3,), finite) and store read-only copies, so a
controller running at 1 kHz can trust them without re-checking.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import MAX_ABS_COORDINATE_M, array

_ZERO3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class BaseReference:
    """The CoM and base-orientation reference with its feed-forward terms.

    Attributes:
        com_w: Whole-body CoM position, world frame [m].
        com_vel_w: CoM velocity, world frame [m/s] (default 0).
        com_acc_w: CoM acceleration, world frame [m/s²] (default 0): the feed-forward of the
            linear part of the desired wrench.
        rpy: Base orientation as ZYX Euler angles (roll, pitch, yaw) [rad],
            ``R_base_to_world = Rz(yaw) Ry(pitch) Rx(roll)`` (default 0).
        rpy_rate: Their time derivatives [rad/s] (default 0); ``ω_world = T(rpy) rpy_rate``.
        rpy_acc: Second derivatives [rad/s²] (default 0): the angular feed-forward.

    Equality is identity (``eq=False``): numpy fields make field-wise ``==`` ambiguous.
    """

    com_w: np.ndarray
    com_vel_w: np.ndarray = _ZERO3  # type: ignore[assignment]
    com_acc_w: np.ndarray = _ZERO3  # type: ignore[assignment]
    rpy: np.ndarray = _ZERO3  # type: ignore[assignment]
    rpy_rate: np.ndarray = _ZERO3  # type: ignore[assignment]
    rpy_acc: np.ndarray = _ZERO3  # type: ignore[assignment]

    def __post_init__(self) -> None:
        for name in ("com_w", "com_vel_w", "com_acc_w", "rpy", "rpy_rate", "rpy_acc"):
            value = array(getattr(self, name), f"BaseReference.{name}", (3,), max_abs=MAX_ABS_COORDINATE_M)
            object.__setattr__(self, name, value)


@dataclass(frozen=True, eq=False)
class SwingTarget:
    """Where a swing foot (foot-sphere centre) should be now, world frame.

    Attributes:
        foot_pos_w: Position [m].
        foot_vel_w: Velocity [m/s] (default 0); mapped to joint velocities through the leg Jacobian.
        foot_acc_w: Acceleration [m/s²] or None (default): when given, the swing torque gets the
            leg-inertia feed-forward ``M_leg q̈_des``.
    """

    foot_pos_w: np.ndarray
    foot_vel_w: np.ndarray = _ZERO3  # type: ignore[assignment]
    foot_acc_w: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("foot_pos_w", "foot_vel_w", "foot_acc_w"):
            value = getattr(self, name)
            if value is not None or name != "foot_acc_w":
                object.__setattr__(self, name, array(value, f"SwingTarget.{name}", (3,), max_abs=MAX_ABS_COORDINATE_M))
