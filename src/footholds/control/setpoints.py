"""What the planner hands the whole-body controller at one instant: base and swing-foot references.

Both are frozen, validated at construction (shape (3,), finite) and store read-only copies, so a
controller running at 1 kHz can trust them without re-checking.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError
from ..validation import MAX_ABS_COORDINATE_M, array

_ZERO3 = (0.0, 0.0, 0.0)
_BASE_FIELDS = ("com_w", "com_vel_w", "com_acc_w", "rpy", "rpy_rate", "rpy_acc")
_SWING_FIELDS = ("foot_pos_w", "foot_vel_w", "foot_acc_w")


def _stacked_rows(rows, field: str, shapes: tuple[tuple[int, ...], ...]) -> np.ndarray:
    """``rows`` as a new float array of one of ``shapes``, else ProblemError(field)."""
    try:
        stacked = np.array(rows, dtype=float)
    except (TypeError, ValueError):
        stacked = None
    if stacked is None or stacked.shape not in shapes:
        wanted = " or ".join("x".join(map(str, shape)) for shape in shapes)
        raise ProblemError(field, f"must be a {wanted} array of numbers, got {rows!r}")
    return stacked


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
        for name in _BASE_FIELDS:
            value = array(getattr(self, name), f"BaseReference.{name}", (3,), max_abs=MAX_ABS_COORDINATE_M)
            object.__setattr__(self, name, value)

    @classmethod
    def from_rows(cls, rows) -> BaseReference:
        """The reference whose fields, in declaration order (``com_w`` … ``rpy_acc``), are the rows
        of the (6, 3) array ``rows``: one read-only copy, checked at once (the same errors as the
        constructor's), each field a row of it."""
        return _from_rows(cls, _stacked_rows(rows, "BaseReference rows", ((6, 3),)), _BASE_FIELDS)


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
        for name in _SWING_FIELDS:
            value = getattr(self, name)
            if value is not None or name != "foot_acc_w":
                object.__setattr__(self, name, array(value, f"SwingTarget.{name}", (3,), max_abs=MAX_ABS_COORDINATE_M))

    @classmethod
    def from_rows(cls, rows) -> SwingTarget:
        """The target whose position, velocity and (if there is a third row) acceleration are
        the rows of ``rows`` (2, 3) or (3, 3): as :meth:`BaseReference.from_rows`, one copy
        checked at once."""
        return _from_rows(cls, _stacked_rows(rows, "SwingTarget rows", ((2, 3), (3, 3))), _SWING_FIELDS)


def _from_rows(cls, stacked: np.ndarray, names):
    """An instance of the frozen ``cls`` whose fields ``names`` are the rows of ``stacked``, made
    read-only at once; a field without a row is None. Rows that are not finite or too large go
    through the constructor, whose field-by-field checks say what is wrong."""
    if not np.abs(stacked).max() <= MAX_ABS_COORDINATE_M:  # NaN fails too
        return cls(*stacked)
    stacked.setflags(write=False)
    instance = object.__new__(cls)
    for name, row in itertools.zip_longest(names, stacked):
        object.__setattr__(instance, name, row)
    return instance
