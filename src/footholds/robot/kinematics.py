"""One HyQ-type leg: its kinematic data (:class:`LegModel`), analytic forward and inverse kinematics.

A HyQ-type leg is a serial chain base → HAA → HFE → KFE → foot. At the zero configuration, and
in the base frame, the HAA axis is ``±x``, the HFE and KFE axes are ``±y`` and the three segments
hang straight down (``−z``). This matches the HyQ URDF of example-robot-data, where every joint is
a local ``z`` axis and the segments are local ``x`` offsets of rotated joint frames; the formula
of :func:`leg_forward_kinematics` is what those rotations amount to (checked against pinocchio).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import RobotModelError
from ..legs import LEGS

LEG_NAMES = LEGS
"""The legs by the paper's names (:data:`footholds.legs.LEGS`)."""
"""The legs, named as in the paper: left/right front, left/right hind."""

#: Tolerance [m] between a stored standing foot position and the forward kinematics.
FK_CONSISTENCY_TOL_M = 1e-6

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


def _make_leg(name: str, **kwargs) -> LegModel:
    """``LegModel.from_geometry`` with the leg's name prefixed to any validation message."""
    try:
        return LegModel.from_geometry(**kwargs)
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
    """Kinematic data and actuator limits of one HyQ-type leg; joints ordered (HAA, HFE, KFE).

    Attributes:
        hip_in_base: Position of the HAA joint in the base frame [m].
        haa_to_hfe_m: HAA→HFE distance [m] (HyQ 0.08).
        upper_leg_m: HFE→KFE distance [m] (HyQ 0.35).
        lower_leg_m: KFE→foot-centre distance [m] (HyQ 0.346).
        joint_lower_rad: Lower position limits [rad].
        joint_upper_rad: Upper position limits [rad], each > the lower one.
        torque_limit_nm: Joint torque limits [N m], > 0.
        velocity_limit_rad_s: Joint velocity limits [rad/s], > 0.
        standing_joints_rad: Standing configuration [rad], inside the limits.
        foot_in_base_standing: Foot centre in the base frame at the standing configuration [m];
            must equal ``leg_forward_kinematics(leg, standing_joints_rad)``.
        joint_axis_signs: ``s`` such that, at the zero configuration, HAA turns about ``s[0]·x``
            and HFE/KFE about ``s[1]·y`` / ``s[2]·y`` of the base frame. HyQ: left legs
            ``(−1, 1, 1)``, right legs ``(1, 1, 1)``, so a negative HAA angle abducts every leg.

    Equality is identity (``eq=False``): numpy fields make field-wise ``==`` ambiguous.
    """

    hip_in_base: np.ndarray
    haa_to_hfe_m: float
    upper_leg_m: float
    lower_leg_m: float
    joint_lower_rad: np.ndarray
    joint_upper_rad: np.ndarray
    torque_limit_nm: np.ndarray
    velocity_limit_rad_s: np.ndarray
    standing_joints_rad: np.ndarray
    foot_in_base_standing: np.ndarray
    joint_axis_signs: np.ndarray = (1.0, 1.0, 1.0)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        def put(name: str, value) -> None:
            object.__setattr__(self, name, value)

        put("hip_in_base", _vector(self.hip_in_base, "LegModel.hip_in_base", "[m]"))
        for name in ("haa_to_hfe_m", "upper_leg_m", "lower_leg_m"):
            put(name, _positive(getattr(self, name), f"LegModel.{name}", "[m]"))
        for name, unit in (
            ("joint_lower_rad", "[rad]"),
            ("joint_upper_rad", "[rad]"),
            ("torque_limit_nm", "[N m]"),
            ("velocity_limit_rad_s", "[rad/s]"),
            ("standing_joints_rad", "[rad]"),
            ("foot_in_base_standing", "[m]"),
            ("joint_axis_signs", "[-]"),
        ):
            put(name, _vector(getattr(self, name), f"LegModel.{name}", unit))
        if not np.all(self.joint_lower_rad < self.joint_upper_rad):
            raise RobotModelError(
                "LegModel.joint_lower_rad must be < joint_upper_rad for (HAA, HFE, KFE), got "
                f"lower={self.joint_lower_rad.tolist()} upper={self.joint_upper_rad.tolist()}"
            )
        for name in ("torque_limit_nm", "velocity_limit_rad_s"):
            if not np.all(getattr(self, name) > 0.0):
                raise RobotModelError(f"LegModel.{name} must be > 0, got {getattr(self, name).tolist()}")
        if not np.all(np.abs(self.joint_axis_signs) == 1.0):
            raise RobotModelError(f"LegModel.joint_axis_signs must be ±1, got {self.joint_axis_signs.tolist()}")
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
    def from_geometry(cls, *, standing_joints_rad, joint_axis_signs=(1.0, 1.0, 1.0), **fields) -> LegModel:
        """Leg whose ``foot_in_base_standing`` is computed by :func:`leg_forward_kinematics`.

        Takes every other field of :class:`LegModel` as a keyword.
        """
        foot_in_base = _foot_position(
            _vector(fields.get("hip_in_base"), "LegModel.hip_in_base", "[m]"),
            *(_positive(fields.get(n), f"LegModel.{n}", "[m]") for n in ("haa_to_hfe_m", "upper_leg_m", "lower_leg_m")),
            _vector(joint_axis_signs, "LegModel.joint_axis_signs", "[-]"),
            _vector(standing_joints_rad, "LegModel.standing_joints_rad", "[rad]"),
        )
        return cls(
            standing_joints_rad=standing_joints_rad,
            joint_axis_signs=joint_axis_signs,
            foot_in_base_standing=foot_in_base,
            **fields,
        )

    def __reduce__(self):
        # Rebuild through __init__ so unpickled arrays are validated and read-only again.
        return (LegModel, tuple(getattr(self, f) for f in self.__dataclass_fields__))


def leg_forward_kinematics(leg: LegModel, joints_rad) -> np.ndarray:
    """Foot-centre position in the base frame [m] for HyQ-type joint angles (HAA, HFE, KFE).

    With ``a = s0·q_HAA``, ``b = s1·q_HFE``, ``c = s2·q_KFE`` (``s = leg.joint_axis_signs``), the
    sagittal-plane position below the HAA joint is::

        x = −l1 sin b − l2 sin(b + c)
        z = −d − l1 cos b − l2 cos(b + c)

    (``d`` HAA→HFE, ``l1`` upper, ``l2`` lower leg), and the HAA rotation about ``x`` gives
    ``p_foot_in_base = hip_in_base + (x, −z sin a, z cos a)``.

    Args:
        leg: The leg.
        joints_rad: Joint angles [rad], shape ``(3,)`` or ``(N, 3)``.

    Returns:
        Foot positions, shape ``(3,)`` or ``(N, 3)`` like the input.
    """
    return _foot_position(
        leg.hip_in_base, leg.haa_to_hfe_m, leg.upper_leg_m, leg.lower_leg_m, leg.joint_axis_signs, joints_rad
    )


def _foot_position(hip_in_base, haa_to_hfe_m, upper_leg_m, lower_leg_m, joint_axis_signs, joints_rad):
    q = np.asarray(joints_rad, dtype=float)
    if q.shape[-1:] != (3,) or q.ndim > 2:
        raise ValueError(f"joints_rad must have shape (3,) or (N, 3), got {q.shape}")
    a, b, c = (q[..., i] * joint_axis_signs[i] for i in range(3))
    x = -upper_leg_m * np.sin(b) - lower_leg_m * np.sin(b + c)
    z = -haa_to_hfe_m - upper_leg_m * np.cos(b) - lower_leg_m * np.cos(b + c)
    return hip_in_base + np.stack([x, -z * np.sin(a), z * np.cos(a)], axis=-1)


def leg_knee_position(leg: LegModel, joints_rad) -> np.ndarray:
    """KFE (knee) joint position in the base frame [m], shape ``(3,)`` or ``(N, 3)`` like the input.

    The same chain as :func:`leg_forward_kinematics` without the lower leg: with ``a``, ``b`` as
    there, ``x = −l1 sin b``, ``z = −d − l1 cos b`` and ``p_knee = hip_in_base + (x, −z sin a, z cos a)``.
    """
    return _foot_position(leg.hip_in_base, leg.haa_to_hfe_m, leg.upper_leg_m, 0.0, leg.joint_axis_signs, joints_rad)


#: Below this distance [m] from the HAA axis a foot position has no defined HAA angle.
_IK_AXIS_TOL_M = 1e-12


def leg_inverse_kinematics(
    leg: LegModel, foot_in_base, *, joint_margin_rad: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles (HAA, HFE, KFE) [rad] that put the foot centre at ``foot_in_base`` [m].

    Inverts :func:`leg_forward_kinematics` in closed form. With ``r = foot_in_base − hip_in_base``
    and ``ρ = |(r_y, r_z)|``, the HAA rotation about x gives ``z = σρ`` (``σ = −1``: foot below
    the HAA axis in the leg plane, ``a = atan2(r_y, −r_z)``; ``σ = +1``: above it,
    ``a = atan2(−r_y, r_z)``). In the sagittal plane of the HFE joint the target is
    ``(x, w) = (r_x, z + d)``, a two-link problem:

        cos c = (x² + w² − l1² − l2²) / (2 l1 l2),   c = ±acos(·),
        b = atan2(−x, −w) − atan2(l2 sin c, l1 + l2 cos c),

    and ``q = s ⊙ (a, b, c)`` (``s = leg.joint_axis_signs``). Of the four branches (σ, sign of c)
    the one inside the joint limits is returned; HyQ-type limits (HAA range < π, KFE range of
    one sign: front knees ``c < 0``, hind ``c > 0``) make it unique. If none is inside, the
    branch with the smallest limit violation is returned (ties: foot below the axis, the knee
    bent like the standing posture).

    Args:
        leg: The leg.
        foot_in_base: Foot-centre positions in the base frame [m], shape ``(3,)`` or ``(N, 3)``.
        joint_margin_rad: ``reachable`` requires every joint at least this far [rad] inside
            its limits (>= 0).

    Returns:
        ``(joints_rad, reachable)``: angles of shape ``(3,)``/``(N, 3)`` and booleans of shape
        ``()``/``(N,)``. ``reachable`` is False where the point is outside the workspace
        (farther than ``l1 + l2`` from the HFE joint, closer than ``|l1 − l2|``, on the HAA
        axis, or not finite) — there the angles are NaN — or where the solution violates the
        (margin-shrunk) joint limits; the angles are then the solution found.
    """
    p = np.asarray(foot_in_base, dtype=float)
    if p.shape[-1:] != (3,) or p.ndim > 2:
        raise ValueError(f"foot_in_base must have shape (3,) or (N, 3) [m], got {p.shape}")
    margin = float(joint_margin_rad)
    if not (np.isfinite(margin) and margin >= 0.0) or np.any(2 * margin >= leg.joint_upper_rad - leg.joint_lower_rad):
        raise ValueError(
            f"joint_margin_rad must be >= 0 and < half of every joint range [rad], got {joint_margin_rad!r}"
        )
    r = p - leg.hip_in_base
    d, l1, l2, s = leg.haa_to_hfe_m, leg.upper_leg_m, leg.lower_leg_m, leg.joint_axis_signs
    rho = np.hypot(r[..., 1], r[..., 2])
    with np.errstate(invalid="ignore"):
        candidates, workspace = [], np.isfinite(r).all(axis=-1) & (rho > _IK_AXIS_TOL_M)
        for sigma in (-1.0, 1.0):
            a = np.arctan2(-sigma * r[..., 1], sigma * r[..., 2])
            x, w = r[..., 0], sigma * rho + d
            cos_c = (x * x + w * w - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
            inside = workspace & (np.abs(cos_c) <= 1.0 + 1e-12)
            for knee in (-1.0, 1.0):
                c = knee * np.arccos(np.clip(cos_c, -1.0, 1.0))
                b = np.arctan2(-x, -w) - np.arctan2(l2 * np.sin(c), l1 + l2 * np.cos(c))
                b = np.mod(b + np.pi, 2.0 * np.pi) - np.pi
                q = np.stack([a, b, c], axis=-1) * s
                candidates.append(np.where(inside[..., None], q, np.nan))
    q_all = np.stack(candidates)  # (4, ..., 3): (σ, knee) = (−,−), (−,+), (+,−), (+,+)
    violation = np.sum(
        np.maximum(leg.joint_lower_rad + margin - q_all, 0.0) + np.maximum(q_all - leg.joint_upper_rad + margin, 0.0),
        axis=-1,
    )
    # Smallest violation first, then the preferred branch: foot below the axis, standing knee.
    knee_first = -1.0 if leg.standing_joints_rad[2] * s[2] <= 0.0 else 1.0
    preference = np.array([0.0, 1.0, 2.0, 3.0]) if knee_first < 0 else np.array([1.0, 0.0, 3.0, 2.0])
    violation = np.where(np.isnan(violation), np.inf, violation)
    eligible = violation <= np.min(violation, axis=0) + 1e-12
    best = np.argmin(np.where(eligible, preference.reshape((4,) + (1,) * (violation.ndim - 1)), np.inf), axis=0)
    joints = np.take_along_axis(q_all, np.repeat(best[None, ..., None], 3, axis=-1), axis=0)[0]
    reachable = np.take_along_axis(violation, best[None], axis=0)[0] == 0.0
    return joints, np.asarray(reachable)
