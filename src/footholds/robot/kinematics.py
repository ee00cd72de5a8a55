"""One leg of three revolute joints (HAA, HFE, KFE): its data (:class:`LegModel`) and kinematics.

A leg is a serial chain base → HAA → HFE → KFE → foot. :class:`LegModel` stores it as the
URDF gives it at the zero configuration, in the base frame: the three joint positions, the three
unit joint axes and the foot centre. The forward kinematics is the product of exponentials of
those three screws, so any joint axes, offsets, zero pose and knee direction are represented.

Where the layout is the usual one of quadrupeds (HAA about ±x, HFE and KFE about ±y at the
zero configuration: HyQ, the Unitree robots, ANYmal, Solo), the inverse kinematics is in closed
form; for any other layout it is a damped Gauss–Newton solve within the joint limits.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from ..errors import RobotModelError
from ..legs import LEGS
from .collision import Capsule

LEG_NAMES = LEGS
"""The legs, named as in the paper (:data:`footholds.legs.LEGS`): left/right front, left/right hind."""

#: Tolerance [m] between a stored standing foot position and the forward kinematics.
FK_CONSISTENCY_TOL_M = 1e-6

#: Largest angle [rad] between a joint axis and the base axis of the closed-form layout.
_LAYOUT_TOL_RAD = 1e-6

# HyQ's leg numbers (example-robot-data URDF).
_HYQ_FRONT = {
    "joint_lower_rad": (-1.2217304764, -0.872664625997, -2.44346095279),
    "joint_upper_rad": (0.436332312999, 1.2217304764, -0.349065850399),
    "standing_joints_rad": (-0.2, 0.75, -1.5),
}
_HYQ_HIND = {
    "joint_lower_rad": (-1.2217304764, -1.2217304764, 0.349065850399),
    "joint_upper_rad": (0.436332312999, 0.872664625997, 2.44346095279),
    "standing_joints_rad": (-0.2, -0.75, 1.5),
}


def hyq_leg_defaults(leg: str) -> dict:
    """HyQ's per-leg numbers: limits and standing posture by front/hind, hip and HAA axis by side.

    The lengths (0.08, 0.35, 0.346 m) and actuator limits (150 N m, 12 rad/s) are the same for
    every leg and are defaults of :func:`footholds.robot.from_parameters`.
    """
    if leg not in LEG_NAMES:
        raise RobotModelError(f"leg must be one of {LEG_NAMES}, got {leg!r}")
    sign_x, sign_y = (1.0 if leg[1] == "F" else -1.0), (1.0 if leg[0] == "L" else -1.0)
    return {
        **(_HYQ_FRONT if sign_x > 0 else _HYQ_HIND),
        "hip_in_base": (sign_x * 0.3735, sign_y * 0.207, 0.0),
        "joint_axis_signs": (-sign_y, 1.0, 1.0),
    }


def _per_leg(value, field: str) -> dict:
    """``value`` as a dict over LEG_NAMES: a mapping with exactly those keys, or one value for all."""
    if isinstance(value, Mapping):
        missing = [n for n in LEG_NAMES if n not in value]
        if missing or len(value) != len(LEG_NAMES):
            raise RobotModelError(
                f"{field} must map exactly the legs {LEG_NAMES}, missing {missing}, got {list(value)}"
            )
        return {n: value[n] for n in LEG_NAMES}
    return {n: value for n in LEG_NAMES}


def _make_leg(name: str, build, **kwargs) -> LegModel:
    """``build(**kwargs)`` (a LegModel constructor) with the leg's name prefixed to any validation message."""
    try:
        return build(**kwargs)
    except RobotModelError as exc:
        raise RobotModelError(f"leg {name}: {exc}") from exc


def _vector(value, field: str, unit: str, shape: tuple[int, ...] = (3,)) -> np.ndarray:
    """Return a read-only float copy of ``value`` with the given shape, all entries finite."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise RobotModelError(f"{field} must be a numeric array of shape {shape} {unit}, got {value!r}") from exc
    if arr.shape != shape:
        raise RobotModelError(f"{field} must have shape {shape} {unit}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise RobotModelError(f"{field} must be finite {unit}, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


def _positive(value, field: str, unit: str, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float that is finite and > 0 (or >= 0 with ``allow_zero``)."""
    try:
        if isinstance(value, bool | np.bool_):
            raise TypeError("a bool is not a number here")
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise RobotModelError(f"{field} must be a number {unit}, got {value!r}") from exc
    if not np.isfinite(x) or x < 0.0 or (x == 0.0 and not allow_zero):
        allowed = "finite and >= 0" if allow_zero else "finite and > 0"
        raise RobotModelError(f"{field} must be {allowed} {unit}, got {x!r}")
    return x


@dataclass(frozen=True, eq=False)
class LegModel:
    """Kinematic data and actuator limits of one leg; joints ordered (HAA, HFE, KFE).

    Attributes:
        joint_positions_in_base: Positions of the HAA, HFE and KFE joints at the zero
            configuration, base frame [m], shape (3, 3) (one row per joint).
        joint_axes_in_base: Unit axes of the three joints at the zero configuration, base
            frame, shape (3, 3): a positive angle turns about its row by the right-hand rule.
        foot_in_base_zero: Foot centre at the zero configuration, base frame [m].
        joint_lower_rad: Lower position limits [rad].
        joint_upper_rad: Upper position limits [rad], each > the lower one.
        torque_limit_nm: Joint torque limits [N m], > 0.
        velocity_limit_rad_s: Joint velocity limits [rad/s], > 0.
        standing_joints_rad: Standing configuration [rad], inside the limits.
        foot_in_base_standing: Foot centre in the base frame at the standing configuration [m];
            must equal ``leg_forward_kinematics(leg, standing_joints_rad)``.
        capsules: The leg's collision capsules (:mod:`footholds.robot.collision`): thigh and
            shank, or none for a leg built without them.

    Build one from a URDF with :func:`footholds.robot.from_urdf`, or from HyQ-type segment
    lengths with :meth:`from_geometry`. Equality is identity (``eq=False``).
    """

    joint_positions_in_base: np.ndarray
    joint_axes_in_base: np.ndarray
    foot_in_base_zero: np.ndarray
    joint_lower_rad: np.ndarray
    joint_upper_rad: np.ndarray
    torque_limit_nm: np.ndarray
    velocity_limit_rad_s: np.ndarray
    standing_joints_rad: np.ndarray
    foot_in_base_standing: np.ndarray
    capsules: tuple[Capsule, ...] = ()

    def __post_init__(self) -> None:
        def put(name: str, value) -> None:
            object.__setattr__(self, name, value)

        put(
            "joint_positions_in_base",
            _vector(self.joint_positions_in_base, "LegModel.joint_positions_in_base", "[m]", shape=(3, 3)),
        )
        axes = _vector(self.joint_axes_in_base, "LegModel.joint_axes_in_base", "[-]", shape=(3, 3))
        norms = np.linalg.norm(axes, axis=1)
        if np.any(np.abs(norms - 1.0) > 1e-6):
            raise RobotModelError(f"LegModel.joint_axes_in_base rows must be unit vectors, got norms {norms.tolist()}")
        axes = axes / norms[:, None]
        axes.setflags(write=False)
        put("joint_axes_in_base", axes)
        put("foot_in_base_zero", _vector(self.foot_in_base_zero, "LegModel.foot_in_base_zero", "[m]"))
        for name, unit in (
            ("joint_lower_rad", "[rad]"),
            ("joint_upper_rad", "[rad]"),
            ("torque_limit_nm", "[N m]"),
            ("velocity_limit_rad_s", "[rad/s]"),
            ("standing_joints_rad", "[rad]"),
            ("foot_in_base_standing", "[m]"),
        ):
            put(name, _vector(getattr(self, name), f"LegModel.{name}", unit))
        for name in ("upper_leg_m", "lower_leg_m"):
            if getattr(self, name) <= 0.0:
                raise RobotModelError(f"LegModel.{name} (a segment of the chain) must be > 0 [m], got 0")
        if not np.all(self.joint_lower_rad < self.joint_upper_rad):
            raise RobotModelError(
                "LegModel.joint_lower_rad must be < joint_upper_rad for (HAA, HFE, KFE), got "
                f"lower={self.joint_lower_rad.tolist()} upper={self.joint_upper_rad.tolist()}"
            )
        for name in ("torque_limit_nm", "velocity_limit_rad_s"):
            if not np.all(getattr(self, name) > 0.0):
                raise RobotModelError(f"LegModel.{name} must be > 0, got {getattr(self, name).tolist()}")
        capsules = tuple(self.capsules)
        if not all(isinstance(c, Capsule) for c in capsules):
            raise RobotModelError(
                f"LegModel.capsules must be Capsule objects, got {[type(c).__name__ for c in capsules]}"
            )
        put("capsules", capsules)
        tol = 1e-9
        q = self.standing_joints_rad
        if np.any(q < self.joint_lower_rad - tol) or np.any(q > self.joint_upper_rad + tol):
            raise RobotModelError(
                f"LegModel.standing_joints_rad must lie within the joint limits, got {q.tolist()} "
                f"outside [{self.joint_lower_rad.tolist()}, {self.joint_upper_rad.tolist()}]"
            )
        error_m = float(np.max(np.abs(leg_forward_kinematics(self, q) - self.foot_in_base_standing)))
        if error_m > FK_CONSISTENCY_TOL_M:
            raise RobotModelError(
                "LegModel.foot_in_base_standing must equal leg_forward_kinematics(leg, "
                f"standing_joints_rad) = {leg_forward_kinematics(self, q).tolist()} [m]; "
                f"it is off by {error_m:.3g} m"
            )

    @classmethod
    def from_chain(cls, *, standing_joints_rad, **fields) -> LegModel:
        """Leg whose ``foot_in_base_standing`` is computed by :func:`leg_forward_kinematics`.

        Takes every other field of :class:`LegModel` as a keyword.
        """
        chain = {
            "joint_positions_in_base": _vector(
                fields.get("joint_positions_in_base"), "LegModel.joint_positions_in_base", "[m]", shape=(3, 3)
            ),
            "joint_axes_in_base": _vector(
                fields.get("joint_axes_in_base"), "LegModel.joint_axes_in_base", "[-]", shape=(3, 3)
            ),
            "foot_in_base_zero": _vector(fields.get("foot_in_base_zero"), "LegModel.foot_in_base_zero", "[m]"),
        }
        q = _vector(standing_joints_rad, "LegModel.standing_joints_rad", "[rad]")
        foot = _chain_points(
            chain["joint_positions_in_base"], chain["joint_axes_in_base"], chain["foot_in_base_zero"], q
        )[-1]
        return cls(standing_joints_rad=q, foot_in_base_standing=foot, **{**fields, **chain})

    @classmethod
    def from_geometry(
        cls,
        *,
        hip_in_base,
        haa_to_hfe_m: float,
        upper_leg_m: float,
        lower_leg_m: float,
        joint_axis_signs=(1.0, 1.0, 1.0),
        **fields,
    ) -> LegModel:
        """A HyQ-type leg from its segment lengths [m]: at q = 0 the HAA axis is ``s0·x``, the
        HFE and KFE axes ``s1·y`` and ``s2·y`` (``s = joint_axis_signs``, each ±1) and the three
        segments hang straight down (−z) from ``hip_in_base``. Takes the limits and the standing
        joints as keywords, as :meth:`from_chain`.
        """
        hip = _vector(hip_in_base, "LegModel.hip_in_base", "[m]")
        lengths = [
            _positive(v, f"LegModel.{n}", "[m]")
            for n, v in (("haa_to_hfe_m", haa_to_hfe_m), ("upper_leg_m", upper_leg_m), ("lower_leg_m", lower_leg_m))
        ]
        signs = _vector(joint_axis_signs, "LegModel.joint_axis_signs", "[-]")
        if not np.all(np.abs(signs) == 1.0):
            raise RobotModelError(f"LegModel.joint_axis_signs must be ±1, got {signs.tolist()}")
        depth = np.cumsum(lengths)
        return cls.from_chain(
            joint_positions_in_base=[hip, hip - (0.0, 0.0, depth[0]), hip - (0.0, 0.0, depth[1])],
            joint_axes_in_base=[(signs[0], 0.0, 0.0), (0.0, signs[1], 0.0), (0.0, signs[2], 0.0)],
            foot_in_base_zero=hip - (0.0, 0.0, depth[2]),
            **fields,
        )

    def __reduce__(self):
        # Rebuild through __init__ so unpickled arrays are validated and read-only again.
        return (LegModel, tuple(getattr(self, f) for f in self.__dataclass_fields__))

    @property
    def hip_in_base(self) -> np.ndarray:
        """Position of the HAA joint in the base frame [m] (it does not move with the joints)."""
        return self.joint_positions_in_base[0]

    @property
    def haa_to_hfe_m(self) -> float:
        """HAA→HFE distance [m] (HyQ 0.08)."""
        return float(np.linalg.norm(self.joint_positions_in_base[1] - self.joint_positions_in_base[0]))

    @property
    def upper_leg_m(self) -> float:
        """HFE→KFE distance [m], the thigh (HyQ 0.35)."""
        return float(np.linalg.norm(self.joint_positions_in_base[2] - self.joint_positions_in_base[1]))

    @property
    def lower_leg_m(self) -> float:
        """KFE→foot-centre distance [m], the shank (HyQ 0.346)."""
        return float(np.linalg.norm(self.foot_in_base_zero - self.joint_positions_in_base[2]))

    @property
    def leg_length_m(self) -> float:
        """Thigh plus shank [m] (HyQ 0.696): the length every robot-derived default scales with."""
        return self.upper_leg_m + self.lower_leg_m

    @property
    def joint_axis_signs(self) -> np.ndarray:
        """Signs ``s`` of the axes along (x, y, y) at q = 0: HAA about ``s0·x``, HFE and KFE about
        ``s1·y``, ``s2·y`` (HyQ left legs (−1, 1, 1), right legs (1, 1, 1)); 0 where an axis has
        no component along its base axis."""
        axes = self.joint_axes_in_base
        return np.sign(np.array([axes[0, 0], axes[1, 1], axes[2, 1]]))

    @property
    def closed_form(self) -> bool:
        """Whether the layout has the closed-form inverse kinematics: at q = 0 the HAA axis is ±x
        and the HFE and KFE axes are ±y of the base frame (HyQ, Unitree, ANYmal, Solo)."""
        return self._layout_signs is not None

    @cached_property
    def _layout_signs(self) -> np.ndarray | None:
        """:attr:`joint_axis_signs` when the layout is the closed form's, else None (computed once)."""
        return _axis_signs(self.joint_axes_in_base)

    @cached_property
    def _smallest_range_rad(self) -> float:
        """The narrowest joint range [rad] (computed once)."""
        return float(np.min(self.joint_upper_rad - self.joint_lower_rad))

    @cached_property
    def _closed_form_constants(self) -> _ClosedFormConstants:
        """The closed form's constants of this leg, as Python floats (computed once)."""
        return _closed_form_constants(self)


def _axis_signs(axes: np.ndarray) -> np.ndarray | None:
    """±1 per joint if the axes are (±x, ±y, ±y), else None."""
    signs = np.array([np.sign(axes[0, 0]), np.sign(axes[1, 1]), np.sign(axes[2, 1])])
    ideal = np.array([[signs[0], 0.0, 0.0], [0.0, signs[1], 0.0], [0.0, signs[2], 0.0]])
    if np.any(signs == 0.0) or np.max(np.linalg.norm(axes - ideal, axis=1)) > _LAYOUT_TOL_RAD:
        return None
    return signs


def _skew(axis: np.ndarray) -> np.ndarray:
    """The cross-product matrix [a]x of a 3-vector: [a]x v = a x v."""
    x, y, z = axis
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


# The chain's arrays are laid out component first, (3, ...) for vectors and (3, 3, ...) for
# matrices, so that every product below is a sum of contiguous element-wise products (einsum's
# "ij...,jk...") instead of a stack of 3 x 3 products: ~10x faster for thousands of postures.
_COMPOSE = "ij...,jk...->ik..."
_APPLY = "ij...,j->i..."


def _link_frames(positions, axes, joints_rad) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Where each link's joint is and how the link is turned, at ``joints_rad`` (shape ``(..., 3)``).

    Returns ``(origins, turns)``, one per joint i, component first: ``origins[i]`` is joint i's
    position in the base frame [m], shape ``(3, ...)``, and ``turns[i] = R_0 ... R_i`` the
    rotation of the link joint i turns, shape ``(3, 3, ...)``, with
    ``R_i = I + sin q_i [a_i]x + (1 − cos q_i) [a_i]x²`` (Rodrigues) about the zero-configuration
    axis ``a_i``. A point ``x`` fixed to that link, given at q = 0, is at
    ``origins[i] + turns[i] (x − p_i)``: the product of exponentials, each rotation built once
    for every point of the link.
    """
    q = np.moveaxis(np.asarray(joints_rad, dtype=float), -1, 0)  # (3 joints, ...)
    trailing = (1,) * (q.ndim - 1)
    cos, sin = np.cos(q), np.sin(q)
    turns = []
    for i, axis in enumerate(axes):
        skew = _skew(axis)
        rotation = (
            np.eye(3).reshape((3, 3) + trailing)
            + sin[i] * skew.reshape((3, 3) + trailing)
            + (1.0 - cos[i]) * (skew @ skew).reshape((3, 3) + trailing)
        )
        turns.append(rotation if i == 0 else np.einsum(_COMPOSE, turns[-1], rotation))
    origins = [np.broadcast_to(np.reshape(positions[0], (3,) + trailing), (3,) + q.shape[1:])]
    for i in (1, 2):
        origins.append(origins[-1] + np.einsum(_APPLY, turns[i - 1], positions[i] - positions[i - 1]))
    return origins, turns


def _component_last(vectors: np.ndarray) -> np.ndarray:
    """A component-first array ``(3, ...)`` as the usual ``(..., 3)``, contiguous."""
    return np.ascontiguousarray(np.moveaxis(vectors, 0, -1))


def _chain_points(positions, axes, foot, joints_rad):
    """Joint positions (HAA, HFE, KFE) and the foot centre at ``joints_rad``, base frame [m]:
    an array of shape ``(4, ..., 3)`` (HAA, HFE, KFE, foot)."""
    q = np.asarray(joints_rad, dtype=float)
    if q.shape[-1:] != (3,) or q.ndim > 2:
        raise ValueError(f"joints_rad must have shape (3,) or (N, 3), got {q.shape}")
    origins, turns = _link_frames(positions, axes, q)
    foot_w = origins[2] + np.einsum(_APPLY, turns[2], foot - positions[2])
    return _component_last(np.stack([*origins, foot_w], axis=1))


def leg_forward_kinematics(leg: LegModel, joints_rad) -> np.ndarray:
    """Foot-centre position in the base frame [m] at joint angles (HAA, HFE, KFE) [rad].

    The product of exponentials of the three joint screws (see :class:`LegModel`).

    Args:
        leg: The leg.
        joints_rad: Joint angles [rad], shape ``(3,)`` or ``(N, 3)``.

    Returns:
        Foot positions, shape ``(3,)`` or ``(N, 3)`` like the input.
    """
    return _chain_points(leg.joint_positions_in_base, leg.joint_axes_in_base, leg.foot_in_base_zero, joints_rad)[3]


def leg_knee_position(leg: LegModel, joints_rad) -> np.ndarray:
    """KFE (knee) joint position in the base frame [m], shape ``(3,)`` or ``(N, 3)`` like the input."""
    return _chain_points(leg.joint_positions_in_base, leg.joint_axes_in_base, leg.foot_in_base_zero, joints_rad)[2]


def leg_joint_positions(leg: LegModel, joints_rad) -> np.ndarray:
    """HAA, HFE, KFE and foot-centre positions in the base frame [m], shape ``(4, ..., 3)``."""
    return _chain_points(leg.joint_positions_in_base, leg.joint_axes_in_base, leg.foot_in_base_zero, joints_rad)


def _on_link(leg: LegModel, frames, joint_index: int, points_in_base_zero) -> np.ndarray:
    """Points fixed to link ``joint_index`` (given at q = 0, shape ``(M, 3)``) placed by the
    :func:`_link_frames` ``frames``: shape ``(..., M, 3)``."""
    origins, turns = frames
    offsets = np.asarray(points_in_base_zero, dtype=float) - leg.joint_positions_in_base[joint_index]
    turned = np.einsum("ij...,mj->...mi", turns[joint_index], offsets)
    return np.moveaxis(origins[joint_index], 0, -1)[..., None, :] + turned


def link_points(leg: LegModel, joint_index: int, points_in_base_zero, joints_rad) -> np.ndarray:
    """Points fixed to the link that joint ``joint_index`` (0 HAA, 1 HFE, 2 KFE) turns, given at
    q = 0 in the base frame [m], moved to ``joints_rad``: shape ``(..., M, 3)`` for M points."""
    frames = _link_frames(leg.joint_positions_in_base, leg.joint_axes_in_base, joints_rad)
    return _on_link(leg, frames, joint_index, points_in_base_zero)


def capsule_segments(leg: LegModel, joints_rad) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Each capsule's axis end points [m] at ``joints_rad`` (shape ``(..., 3)`` each) and radius [m]."""
    frames = _link_frames(leg.joint_positions_in_base, leg.joint_axes_in_base, joints_rad)
    out = []
    for capsule in leg.capsules:
        ends = _on_link(leg, frames, capsule.joint_index, [capsule.start_in_base_zero, capsule.end_in_base_zero])
        out.append((ends[..., 0, :], ends[..., 1, :], capsule.radius_m))
    return out


def leg_jacobian(leg: LegModel, joints_rad) -> np.ndarray:
    """Foot-velocity Jacobian in the base frame, ``ṗ_foot = J q̇``: shape ``(3, 3)`` or ``(N, 3, 3)``.

    Column i is ``ω_i(q) × (p_foot − p_i(q))``, with ``ω_i`` the current axis of joint i.
    """
    q = np.asarray(joints_rad, dtype=float)
    positions, axes = leg.joint_positions_in_base, leg.joint_axes_in_base
    origins, turns = _link_frames(positions, axes, q)
    foot = origins[2] + np.einsum(_APPLY, turns[2], leg.foot_in_base_zero - positions[2])
    # Joint i turns about a_i carried by the joints before it: ω_0 = a_0, ω_i = turns[i - 1] a_i.
    current = [np.reshape(axes[0], (3,) + (1,) * (q.ndim - 1))] + [
        np.einsum(_APPLY, turns[i - 1], axes[i]) for i in (1, 2)
    ]
    columns = [np.cross(w, foot - p, axis=0) for w, p in zip(current, origins)]  # each (3, ...)
    return np.moveaxis(np.stack(columns, axis=1), (0, 1), (-2, -1))


#: Below this distance [m] from the HAA axis a foot position has no defined HAA angle.
_IK_AXIS_TOL_M = 1e-12


def _wrap_into_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Each angle shifted by a multiple of 2π: of the shifts inside [lower, upper] the one nearest
    ``reference`` (a joint whose range is wider than a turn has several), else the one nearest
    the range."""
    if np.all(upper - lower < 2.0 * np.pi):  # at most one shift fits each range: found directly
        turns = np.ceil((lower - q) / (2.0 * np.pi))  # the first shift at or above the lower limit
        above = q + 2.0 * np.pi * turns  # in [lower, lower + 2π): inside unless above the upper limit
        below = q + 2.0 * np.pi * (turns - 1.0)  # below the lower limit (the shift's own rounding)
        # Outside the range, the nearer of the two; at a tie the lower shift, as the search below.
        nearer = np.where(above - upper < lower - below, above, below)
        wrapped = np.where(above <= upper, above, nearer)
        if np.all(np.isnan(q) | ((turns >= -2) & (turns <= 3))):  # (-3 to 3 turns, as below)
            return wrapped
    shifts = 2.0 * np.pi * np.arange(-3, 4).reshape((7,) + (1,) * q.ndim)
    options = q[None] + shifts  # (7, ...)
    violation = np.maximum(lower - options, 0.0) + np.maximum(options - upper, 0.0)
    score = np.where(violation > 0.0, 1e6 + violation, np.abs(options - reference))
    best = np.argmin(np.nan_to_num(score, nan=np.inf), axis=0)
    return np.take_along_axis(options, best[None], axis=0)[0]


def _closed_form_candidates(leg: LegModel, r: np.ndarray) -> np.ndarray:
    """The four (σ, knee) solutions of ``p_foot(q) − p_HAA = r`` for the (±x, ±y, ±y) layout.

    With ``u, v, w`` the HAA→HFE, HFE→KFE, KFE→foot vectors at q = 0 and ``(α, β, γ) = s ⊙ q``:
    ``r = Rx(α) [u + Ry(β)(v + Ry(γ) w)]``. The y components are invariant under Ry, so the
    vector inside has ``Y = u_y + v_y + w_y``; the HAA rotation keeps ``ρ = |(r_y, r_z)|``,
    hence ``Z = σ √(ρ² − Y²)`` and ``α = atan2(r_z, r_y) − atan2(Z, Y)``. In the sagittal plane
    (complex numbers ``x + i z``, where Ry(θ) multiplies by ``e^{−iθ}``) the target
    ``T = (r_x − u_x) + i (Z − u_z)`` equals ``e^{−iβ} (V + e^{−iγ} W)``; with
    ``φ = arg W − arg V``, ``cos(φ − γ) = (|T|² − |V|² − |W|²) / (2 |V| |W|)`` gives γ (two
    knee branches) and ``β = arg(V + e^{−iγ} W) − arg T``. NaN where a branch does not exist.

    ``r`` has shape ``(..., 3)``; the result is component first, ``(3 joints, 4 branches, ...)``,
    the branches ordered (σ, knee) = (−, −), (−, +), (+, −), (+, +).
    """
    c = leg._closed_form_constants
    y_in, phi, vx, vz, wx, wz = c.y_in, c.phi, c.v_x, c.v_z, c.w_x, c.w_z
    rx, ry, rz = np.moveaxis(r, -1, 0)
    rho2 = ry * ry + rz * rz
    sigma = np.array([-1.0, 1.0]).reshape((2,) + (1,) * rx.ndim)
    knee = np.array([-1.0, 1.0]).reshape((1, 2) + (1,) * rx.ndim)
    with np.errstate(invalid="ignore"):
        z_in = sigma * np.sqrt(rho2 - y_in * y_in)  # (2 σ, ...)
        # α = arg(r_y + i r_z) − arg(Y + i Z), one arctan2 of the product with the conjugate
        # (the same angle up to a turn, which the 2π shifts into the limits settle).
        alpha = np.arctan2(rz * y_in - ry * z_in, ry * y_in + rz * z_in)
        tx, tz = rx - c.u_x, z_in - c.u_z
        cos_k = (tx * tx + tz * tz - c.v_norm2 - c.w_norm2) / c.two_vw
        exists = (np.abs(cos_k) <= 1.0 + 1e-12) & (rho2 >= y_in * y_in) & (np.sqrt(rho2) > _IK_AXIS_TOL_M)
        # γ = φ − knee θ with cos θ = cos_k: cos γ and sin γ by the angle-difference formulas.
        cos_t = np.clip(cos_k, -1.0, 1.0)[:, None]
        sin_t = np.sqrt(1.0 - cos_t * cos_t)
        gamma = phi - knee * np.arccos(cos_t)  # (2 σ, 2 knees, ...)
        cos_g = c.cos_phi * cos_t + knee * (c.sin_phi * sin_t)
        sin_g = c.sin_phi * cos_t - knee * (c.cos_phi * sin_t)
        # β = arg(V + e^{−iγ} W) − arg T, again one arctan2 of the product with conj(T).
        bx, bz = vx + wx * cos_g + wz * sin_g, vz + wz * cos_g - wx * sin_g
        tx, tz = tx[None, None], tz[:, None]
        beta = np.arctan2(bz * tx - bx * tz, bx * tx + bz * tz)
    q = np.empty((3,) + gamma.shape)
    for i, angle in enumerate((alpha[:, None], beta, gamma)):
        np.multiply(angle, c.signs[i], out=q[i])
    q = np.where(exists[:, None], q, np.nan)  # exists: (2 σ, ...)
    return q.reshape((3, 4) + gamma.shape[2:])


class _ClosedFormConstants(NamedTuple):
    """A leg's constants of the closed-form inverse kinematics (:func:`_closed_form_candidates`,
    :func:`_closed_form_point`), as Python floats: the HAA joint, the x and z components of
    ``u, v, w``, ``Y``, ``φ``, |V|², |W|², 2 |V| |W|, cos φ, sin φ, the axis signs and the limits."""

    hip: tuple[float, float, float]
    u_x: float
    u_z: float
    y_in: float
    v_x: float
    v_z: float
    w_x: float
    w_z: float
    phi: float
    v_norm2: float
    w_norm2: float
    two_vw: float
    cos_phi: float
    sin_phi: float
    signs: tuple[float, float, float]
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    standing: tuple[float, float, float]


def _closed_form_constants(leg: LegModel) -> _ClosedFormConstants:
    p1, p2, p3 = leg.joint_positions_in_base.tolist()
    foot0 = leg.foot_in_base_zero.tolist()
    u = [p2[k] - p1[k] for k in range(3)]
    v = [p3[k] - p2[k] for k in range(3)]
    w = [foot0[k] - p3[k] for k in range(3)]
    phi = math.atan2(w[2], w[0]) - math.atan2(v[2], v[0])
    v_norm, w_norm = math.hypot(v[0], v[2]), math.hypot(w[0], w[2])
    return _ClosedFormConstants(
        tuple(leg.hip_in_base.tolist()),
        u[0],
        u[2],
        u[1] + v[1] + w[1],
        v[0],
        v[2],
        w[0],
        w[2],
        phi,
        v_norm**2,
        w_norm**2,
        2.0 * v_norm * w_norm,
        math.cos(phi),
        math.sin(phi),
        tuple(leg._layout_signs.tolist()),
        tuple(leg.joint_lower_rad.tolist()),
        tuple(leg.joint_upper_rad.tolist()),
        tuple(leg.standing_joints_rad.tolist()),
    )


def _closed_form_point(leg: LegModel, p: list[float], margin: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`leg_inverse_kinematics` of one finite point ``p`` (x, y, z) by the closed form, in
    Python floats: the same branches (:func:`_closed_form_candidates`), 2π shifts
    (:func:`_wrap_into_limits`) and choice, operation for operation (the same angles up to the
    last bits of NumPy's and the math module's trigonometry), without the array machinery that
    costs more than the arithmetic for a single point."""
    c = leg._closed_form_constants
    x, y, z = p
    rx, ry, rz = x - c.hip[0], y - c.hip[1], z - c.hip[2]
    rho2 = ry * ry + rz * rz
    y_in = c.y_in
    if rho2 < y_in * y_in or math.sqrt(rho2) <= _IK_AXIS_TOL_M:
        return np.full(3, np.nan), np.asarray(False)  # no branch exists (NaN for all four)
    (s0, s1, s2), (lo0, lo1, lo2), (hi0, hi1, hi2), (st0, st1, st2) = c.signs, c.lower, c.upper, c.standing
    cos_phi, sin_phi = c.cos_phi, c.sin_phi
    best = None  # (violation, distance, joints)
    for sigma in (-1.0, 1.0):
        z_in = sigma * math.sqrt(rho2 - y_in * y_in)
        alpha = math.atan2(rz * y_in - ry * z_in, ry * y_in + rz * z_in)
        tx, tz = rx - c.u_x, z_in - c.u_z
        cos_k = (tx * tx + tz * tz - c.v_norm2 - c.w_norm2) / c.two_vw
        if abs(cos_k) > 1.0 + 1e-12:
            continue
        cos_t = min(max(cos_k, -1.0), 1.0)
        sin_t = math.sqrt(1.0 - cos_t * cos_t)
        theta = math.acos(cos_t)
        q0 = _wrap_angle(alpha * s0, lo0, hi0, st0)
        for knee in (-1.0, 1.0):
            gamma = c.phi - knee * theta
            cos_g = cos_phi * cos_t + knee * (sin_phi * sin_t)
            sin_g = sin_phi * cos_t - knee * (cos_phi * sin_t)
            bx, bz = c.v_x + c.w_x * cos_g + c.w_z * sin_g, c.v_z + c.w_z * cos_g - c.w_x * sin_g
            beta = math.atan2(bz * tx - bx * tz, bx * tx + bz * tz)
            q1 = _wrap_angle(beta * s1, lo1, hi1, st1)
            q2 = _wrap_angle(gamma * s2, lo2, hi2, st2)
            violation = (
                (max(lo0 + margin - q0, 0.0) + max(q0 - hi0 + margin, 0.0))
                + (max(lo1 + margin - q1, 0.0) + max(q1 - hi1 + margin, 0.0))
                + (max(lo2 + margin - q2, 0.0) + max(q2 - hi2 + margin, 0.0))
            )
            distance = ((q0 - st0) ** 2 + (q1 - st1) ** 2) + (q2 - st2) ** 2
            if best is None or violation < best[0] - 1e-12 or (violation <= best[0] + 1e-12 and distance < best[1]):
                best = (violation, distance, (q0, q1, q2))
    if best is None:
        return np.full(3, np.nan), np.asarray(False)
    return np.array(best[2]), np.asarray(best[0] == 0.0)


def _wrap_angle(q: float, lower: float, upper: float, reference: float) -> float:
    """One angle of :func:`_wrap_into_limits`, as it computes it: of the 2π shifts (-3 to 3
    turns) inside the range the one nearest ``reference``, else the one nearest the range."""
    turn = 2.0 * math.pi
    if upper - lower < turn:  # at most one shift fits the range
        turns = math.ceil((lower - q) / turn)
        if -2 <= turns <= 3:
            above, below = q + turn * turns, q + turn * (turns - 1)
            if above <= upper:
                return above
            return above if above - upper < lower - below else below
    best, best_score = q, math.inf
    for k in range(-3, 4):
        option = q + turn * k
        violation = max(lower - option, 0.0) + max(option - upper, 0.0)
        score = 1e6 + violation if violation > 0.0 else abs(option - reference)
        if score < best_score:
            best, best_score = option, score
    return best


def _numeric_candidates(leg: LegModel, p: np.ndarray, iterations: int = 60) -> np.ndarray:
    """Damped Gauss–Newton from the standing pose and two others, clipped to the limits each step."""
    lower, upper = leg.joint_lower_rad, leg.joint_upper_rad
    starts = [leg.standing_joints_rad, 0.75 * lower + 0.25 * upper, 0.25 * lower + 0.75 * upper]
    out = []
    for start in starts:
        q = np.broadcast_to(np.clip(start, lower, upper), p.shape).copy()
        for _ in range(iterations):
            error = p - leg_forward_kinematics(leg, q)
            jac = leg_jacobian(leg, q)
            jt = np.swapaxes(jac, -1, -2)
            step = np.linalg.solve(jt @ jac + 1e-6 * np.eye(3), (jt @ error[..., None]))[..., 0]
            q = np.clip(q + step, lower, upper)
        residual = np.linalg.norm(leg_forward_kinematics(leg, q) - p, axis=-1)
        out.append(np.where((residual < 1e-9)[..., None], q, np.nan))
    return np.stack(out)


def leg_inverse_kinematics(
    leg: LegModel, foot_in_base, *, joint_margin_rad: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles (HAA, HFE, KFE) [rad] that put the foot centre at ``foot_in_base`` [m].

    Closed form (:attr:`LegModel.closed_form` layouts): of the four branches (foot below or
    above the HAA axis, two knee directions), each shifted by multiples of 2π into the limits
    where it fits (nearest the standing joints, for joints whose range is wider than a turn), the
    one with the smallest limit violation is returned, ties going to the branch nearest the
    standing joints. Other layouts: a damped Gauss–Newton solve within the limits from
    three starts, the same rule choosing among them.

    Args:
        leg: The leg.
        foot_in_base: Foot-centre positions in the base frame [m], shape ``(3,)`` or ``(N, 3)``.
        joint_margin_rad: ``reachable`` requires every joint at least this far [rad] inside
            its limits (>= 0).

    Returns:
        ``(joints_rad, reachable)``: angles of shape ``(3,)``/``(N, 3)`` and booleans of shape
        ``()``/``(N,)``. ``reachable`` is False where the point is outside the workspace (the
        angles are then NaN) or where the solution violates the (margin-shrunk) joint limits
        (the angles are then the solution found).
    """
    p = np.asarray(foot_in_base, dtype=float)
    if p.shape[-1:] != (3,) or p.ndim > 2:
        raise ValueError(f"foot_in_base must have shape (3,) or (N, 3) [m], got {p.shape}")
    margin = float(joint_margin_rad)
    if not (math.isfinite(margin) and margin >= 0.0) or 2 * margin >= leg._smallest_range_rad:
        raise ValueError(
            f"joint_margin_rad must be >= 0 and < half of every joint range [rad], got {joint_margin_rad!r}"
        )
    signs = leg._layout_signs
    if signs is not None and p.ndim == 1:  # one point, as a swing leg asks every tick
        point = p.tolist()
        if all(map(math.isfinite, point)):
            return _closed_form_point(leg, point, margin)
    lower, upper = leg.joint_lower_rad, leg.joint_upper_rad
    finite = np.isfinite(p).all(axis=-1)
    p_safe = np.where(finite[..., None], p, leg.foot_in_base_standing)
    # Candidates component first, (3 joints, branches, ...): sums over the joints add contiguous rows.
    per_joint = (3, 1) + (1,) * (p.ndim - 1)
    low, high = lower.reshape(per_joint), upper.reshape(per_joint)
    if signs is not None:
        q_all = _closed_form_candidates(leg, p_safe - leg.hip_in_base)
        q_all = _wrap_into_limits(q_all, low, high, leg.standing_joints_rad.reshape(per_joint))
    else:
        q_all = np.moveaxis(_numeric_candidates(leg, p_safe), -1, 0)
    q_all = np.where(finite, q_all, np.nan)
    violation = np.sum(np.maximum(low + margin - q_all, 0.0) + np.maximum(q_all - high + margin, 0.0), axis=0)
    violation = np.where(np.isnan(violation), np.inf, violation)
    distance = np.sum((q_all - leg.standing_joints_rad.reshape(per_joint)) ** 2, axis=0)
    eligible = violation <= np.min(violation, axis=0) + 1e-12
    best = np.argmin(np.where(eligible, np.nan_to_num(distance, nan=np.inf), np.inf), axis=0)[None]
    joints = np.moveaxis(np.take_along_axis(q_all, best[None], axis=1)[:, 0], 0, -1)
    reachable = np.take_along_axis(violation, best, axis=0)[0] == 0.0
    return joints, np.asarray(reachable)
