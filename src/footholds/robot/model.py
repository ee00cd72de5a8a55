"""The robot: mass, composite inertia and four HyQ-type legs, from a URDF or from parameters.

The base frame is the frame of the URDF root link (the free-flyer joint); for HyQ that is
``base_link``, which coincides with ``trunk``. "Standing" quantities are taken with the base at
the identity orientation and the joints at the standing configuration.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import RobotModelError
from .kinematics import (
    LEG_NAMES,
    LegModel,
    _make_leg,
    _per_leg,
    _positive,
    _vector,
    hyq_leg_defaults,
    leg_forward_kinematics,
)

DEFAULT_FOOT_FRAMES = MappingProxyType({"LF": "lf_foot", "RF": "rf_foot", "LH": "lh_foot", "RH": "rh_foot"})
_INSTALL = "pip install pin example-robot-data-loaders example-robot-data"
_GROUND_TOL_M = 1e-6


@dataclass(frozen=True, eq=False)
class RobotModel:
    """Rigid-body data the foothold evaluation needs, expressed in the base frame.

    Attributes:
        name: Robot name.
        mass_kg: Total mass [kg], > 0.
        inertia_body: Composite (centroidal) inertia about the CoM [kg m²], base-frame axes, at
            the standing configuration; symmetric positive definite, shape (3, 3).
        com_in_base: CoM in the base frame at the standing configuration [m].
        legs: The four legs keyed by ``LEG_NAMES`` (stored as a read-only mapping).
        foot_radius_m: Radius of the foot spheres [m], >= 0.
        standing_base_height_m: Height of the base origin above the ground when standing [m]:
            the lowest foot sphere touches z = 0.
        urdf_path: The URDF the model was read from, if any.

    Equality is identity (``eq=False``): compare fields with numpy tolerances instead.
    """

    name: str
    mass_kg: float
    inertia_body: np.ndarray
    com_in_base: np.ndarray
    legs: Mapping[str, LegModel]
    foot_radius_m: float
    standing_base_height_m: float
    urdf_path: str | None = None

    def __post_init__(self) -> None:
        def put(name: str, value) -> None:
            object.__setattr__(self, name, value)

        if not isinstance(self.name, str) or not self.name:
            raise RobotModelError(f"RobotModel.name must be a non-empty string, got {self.name!r}")
        put("mass_kg", _positive(self.mass_kg, "RobotModel.mass_kg", "[kg]"))
        inertia = _vector(self.inertia_body, "RobotModel.inertia_body", "[kg m^2]", shape=(3, 3))
        asymmetry = float(np.max(np.abs(inertia - inertia.T)))
        if asymmetry > 1e-9 * max(1.0, float(np.max(np.abs(inertia)))):
            raise RobotModelError(
                f"RobotModel.inertia_body must be symmetric [kg m^2], got max |I - I^T| = {asymmetry:.3g}"
            )
        inertia = 0.5 * (inertia + inertia.T)
        if np.min(np.linalg.eigvalsh(inertia)) <= 0.0:
            raise RobotModelError(
                "RobotModel.inertia_body must be positive definite [kg m^2], got eigenvalues "
                f"{np.linalg.eigvalsh(inertia).tolist()}"
            )
        inertia.setflags(write=False)
        put("inertia_body", inertia)
        put("com_in_base", _vector(self.com_in_base, "RobotModel.com_in_base", "[m]"))
        if not isinstance(self.legs, Mapping):
            raise RobotModelError(f"RobotModel.legs must map {LEG_NAMES} to LegModel, got {type(self.legs)}")
        missing = [n for n in LEG_NAMES if n not in self.legs]
        extra = [n for n in self.legs if n not in LEG_NAMES]
        if missing or extra:
            raise RobotModelError(
                f"RobotModel.legs must have exactly the legs {LEG_NAMES}; missing {missing}, unexpected {extra}"
            )
        for n in LEG_NAMES:
            if not isinstance(self.legs[n], LegModel):
                raise RobotModelError(f"RobotModel.legs[{n!r}] must be a LegModel, got {type(self.legs[n])}")
        put("legs", MappingProxyType({n: self.legs[n] for n in LEG_NAMES}))
        put("foot_radius_m", _positive(self.foot_radius_m, "RobotModel.foot_radius_m", "[m]", allow_zero=True))
        height_m = _positive(self.standing_base_height_m, "RobotModel.standing_base_height_m", "[m]")
        put("standing_base_height_m", height_m)
        expected_m = self.foot_radius_m - min(leg.foot_in_base_standing[2] for leg in self.legs.values())
        if abs(self.standing_base_height_m - expected_m) > _GROUND_TOL_M:
            raise RobotModelError(
                "RobotModel.standing_base_height_m must put the lowest foot sphere on the ground, "
                f"i.e. be foot_radius_m - min foot z = {expected_m:.6f} m, got {self.standing_base_height_m:.6f} m"
            )
        if self.urdf_path is not None:
            put("urdf_path", os.fspath(self.urdf_path))

    def __reduce__(self):
        # MappingProxyType does not pickle; rebuild through __init__ (re-validated, read-only).
        values = {f: getattr(self, f) for f in self.__dataclass_fields__}
        values["legs"] = dict(self.legs)
        return (RobotModel, tuple(values.values()))

    def with_overrides(self, mass_kg: float | None = None, inertia_body=None) -> RobotModel:
        """Copy with another mass [kg] and/or composite inertia [kg m²], re-validated.

        The two are independent: a new mass does not rescale the inertia (pass both to model
        e.g. a payload consistently). Everything else (legs, CoM, heights) is kept.
        """
        changes = {}
        if mass_kg is not None:
            changes["mass_kg"] = mass_kg
        if inertia_body is not None:
            changes["inertia_body"] = inertia_body
        return dataclasses.replace(self, **changes)

    def hip_positions_in_base(self) -> dict[str, np.ndarray]:
        """HAA joint positions in the base frame [m], keyed by leg (read-only arrays)."""
        return {n: leg.hip_in_base for n, leg in self.legs.items()}

    def standing_feet_in_base(self) -> dict[str, np.ndarray]:
        """Foot-centre positions in the base frame at the standing configuration [m]."""
        return {n: leg.foot_in_base_standing for n, leg in self.legs.items()}

    @property
    def standing_com_height_m(self) -> float:
        """Height of the CoM above the ground when standing [m]."""
        return self.standing_base_height_m + float(self.com_in_base[2])


def from_parameters(
    *,
    name: str = "custom",
    mass_kg: float = 86.774,
    inertia_body=((4.08, 0.0, 0.0), (0.0, 11.39, 0.0), (0.0, 0.0, 12.61)),
    com_in_base=(0.0, 0.0, 0.0),
    hip_in_base: Mapping | None = None,
    haa_to_hfe_m: float = 0.08,
    upper_leg_m: float = 0.35,
    lower_leg_m: float = 0.346,
    joint_lower_rad=None,
    joint_upper_rad=None,
    torque_limit_nm=150.0,
    velocity_limit_rad_s=12.0,
    standing_joints=None,
    joint_axis_signs=None,
    foot_radius_m: float = 0.02175,
) -> RobotModel:
    """Build a robot from explicit numbers; every default is HyQ's (mass, inertia, geometry, limits).

    Per-leg arguments (hips, limits, standing joints, axis signs) take a mapping keyed by
    ``LEG_NAMES`` or one value for every leg, and default to :func:`hyq_leg_defaults`; scalar
    torque/velocity limits apply to all joints. Standing feet come from
    :func:`leg_forward_kinematics`; the base height puts the lowest foot sphere on the ground.
    ``com_in_base`` defaults to the base origin. Errors name the ``LegModel`` field.
    """
    given = {
        "hip_in_base": hip_in_base,
        "joint_lower_rad": joint_lower_rad,
        "joint_upper_rad": joint_upper_rad,
        "standing_joints_rad": standing_joints,
        "joint_axis_signs": joint_axis_signs,
    }
    given = {field: _per_leg(value, field) for field, value in given.items() if value is not None}
    common = {
        "haa_to_hfe_m": haa_to_hfe_m,
        "upper_leg_m": upper_leg_m,
        "lower_leg_m": lower_leg_m,
        "torque_limit_nm": np.full(3, torque_limit_nm) if np.ndim(torque_limit_nm) == 0 else torque_limit_nm,
        "velocity_limit_rad_s": (
            np.full(3, velocity_limit_rad_s) if np.ndim(velocity_limit_rad_s) == 0 else velocity_limit_rad_s
        ),
    }
    legs = {
        n: _make_leg(n, **{**hyq_leg_defaults(n), **{field: v[n] for field, v in given.items()}, **common})
        for n in LEG_NAMES
    }
    radius = _positive(foot_radius_m, "foot_radius_m", "[m]", allow_zero=True)
    base_height_m = radius - min(leg.foot_in_base_standing[2] for leg in legs.values())
    return RobotModel(name, mass_kg, inertia_body, com_in_base, legs, radius, base_height_m)


def _import_pinocchio():
    try:
        import pinocchio as pin  # heavy: imported at the first robot model
    except ImportError as exc:
        raise RobotModelError(f"reading a URDF needs pinocchio: {_INSTALL}") from exc
    return pin


def _leg_joints(pin, model, leg: str, frame: str) -> list[int]:
    """Joint ids (HAA, HFE, KFE) from the free-flyer down to ``frame``; exactly 3 revolute."""
    if not model.existFrame(frame):
        feet = [f.name for f in model.frames if "foot" in f.name.lower()]
        raise RobotModelError(f"leg {leg}: foot frame {frame!r} not in the URDF; frames named like a foot: {feet}")
    chain, jid = [], model.frames[model.getFrameId(frame)].parentJoint
    while jid > 1:  # 0 is the universe, 1 the free-flyer root joint
        chain.append(jid)
        jid = model.parents[jid]
    chain.reverse()
    kinds = [model.joints[j].shortname() for j in chain]
    revolute = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
    if jid != 1 or len(chain) != 3 or not set(kinds) <= revolute:
        found = [f"{model.names[j]} ({k})" for j, k in zip(chain, kinds)]
        raise RobotModelError(
            f"leg {leg}: expected exactly 3 revolute joints (HAA, HFE, KFE) between the free-flyer base "
            f"and foot frame {frame!r}, found {found}"
        )
    return chain


def _standing_configuration(pin, model, chains, standing_joints, srdf_path) -> np.ndarray:
    """q at standing, base at the origin: explicit joints > SRDF "standing" > zero clipped to limits."""
    q = pin.neutral(model)
    if standing_joints is not None:
        joints = _per_leg(standing_joints, "standing_joints")
        for leg, chain in chains.items():
            values = _vector(joints[leg], f"standing_joints[{leg!r}]", "[rad]")
            for jid, value in zip(chain, values):
                q[model.joints[jid].idx_q] = value
    elif srdf_path is not None:
        try:
            pin.loadReferenceConfigurations(model, os.fspath(srdf_path))
        except (RuntimeError, ValueError, OSError) as exc:
            raise RobotModelError(f"srdf_path {srdf_path!r} cannot be read: {exc}") from exc
        if "standing" not in model.referenceConfigurations:
            raise RobotModelError(
                f"srdf_path {srdf_path!r} has no group_state 'standing'; it has "
                f"{[entry.key() for entry in model.referenceConfigurations]}; pass standing_joints instead"
            )
        q = np.array(model.referenceConfigurations["standing"], dtype=float)
    else:
        q = np.clip(q, model.lowerPositionLimit, model.upperPositionLimit)
    q[:7] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    return q


def _xml_sphere_at_link_origin(collision: ET.Element) -> float | None:
    """Radius [m] of a URDF ``<collision>`` sphere centred on its link's origin, else None."""
    sphere, origin = collision.find("geometry/sphere"), collision.find("origin")
    xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
    return float(sphere.get("radius")) if sphere is not None and np.allclose(xyz, 0.0) else None


def _foot_sphere_radius(pin, model, path: str, frames: dict[str, str]) -> float:
    """Radius [m] of the collision spheres centred on the foot frames, or 0.0 if there are none."""
    dirs = [os.path.dirname(os.path.abspath(path))]  # package:// resolves against any ancestor
    while os.path.dirname(dirs[-1]) != dirs[-1]:
        dirs.append(os.path.dirname(dirs[-1]))
    try:
        geometry = pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION, package_dirs=dirs)
    except (RuntimeError, ValueError):  # meshes not found: read the foot links' spheres in the XML
        links = {link.get("name"): link for link in ET.parse(path).getroot().iter("link")}
        radii = [
            radius
            for name in frames.values()
            for collision in links.get(name, ET.Element("link")).findall("collision")
            if (radius := _xml_sphere_at_link_origin(collision)) is not None
        ]
    else:
        feet = [model.frames[model.getFrameId(f)] for f in frames.values()]
        radii = [
            float(g.geometry.radius)
            for foot in feet
            for g in geometry.geometryObjects
            if type(g.geometry).__name__ == "Sphere"
            and g.parentJoint == foot.parentJoint
            and np.allclose(g.placement.translation, foot.placement.translation, atol=1e-9)
        ]
    if not radii:
        warnings.warn(f"no collision sphere on the foot frames of {path}; using foot_radius_m = 0.0", stacklevel=3)
        return 0.0
    if max(radii) - min(radii) > 1e-9:
        raise RobotModelError(f"foot spheres of {path} differ in radius {sorted(set(radii))} [m]; pass foot_radius_m")
    return radii[0]


def from_urdf(
    path,
    *,
    foot_frames: Mapping[str, str] | None = None,
    name: str | None = None,
    standing_joints: Mapping | None = None,
    foot_radius_m: float | None = None,
    srdf_path=None,
) -> RobotModel:
    """Read a quadruped URDF with pinocchio (free-flyer base) into a :class:`RobotModel`.

    Args:
        path: URDF file.
        foot_frames: Foot frame per leg (default ``DEFAULT_FOOT_FRAMES``); the frame is the foot
            sphere centre.
        name: Robot name (default: the URDF's).
        standing_joints: (HAA, HFE, KFE) per leg [rad]. Takes precedence over ``srdf_path``.
        foot_radius_m: Foot radius [m] (default: the foot collision sphere, else 0.0).
        srdf_path: SRDF whose group_state "standing" gives the standing joints if
            ``standing_joints`` is None; with neither, zero clipped into the limits is used.

    Joints are matched to legs by name through the kinematic tree, never by position in q
    (pinocchio orders HyQ's joints lf, lh, rf, rh). Mass is ``pin.computeTotalMass``, the
    composite inertia ``pin.ccrba(...).Ig`` and the CoM ``pin.centerOfMass`` at standing.

    Raises:
        RobotModelError: unreadable file, a missing foot frame, a leg that is not 3 revolute
            joints, or a leg geometry that :func:`leg_forward_kinematics` cannot represent.
    """
    pin = _import_pinocchio()
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise RobotModelError(f"URDF {path!r} does not exist")
    try:
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        raise RobotModelError(f"URDF {path!r} cannot be parsed by pinocchio: {exc}") from exc
    if foot_frames is not None and not isinstance(foot_frames, Mapping):
        raise RobotModelError(f"foot_frames must map each of {LEG_NAMES} to a frame name, got {foot_frames!r}")
    frames = _per_leg(DEFAULT_FOOT_FRAMES if foot_frames is None else foot_frames, "foot_frames")
    if len(set(frames.values())) != len(LEG_NAMES):
        raise RobotModelError(f"foot_frames must name four different frames, got {frames}")
    chains = {leg: _leg_joints(pin, model, leg, frames[leg]) for leg in LEG_NAMES}
    foot_ids = {leg: model.getFrameId(frames[leg]) for leg in LEG_NAMES}
    data = model.createData()

    def feet_in_base(q) -> dict[str, np.ndarray]:
        pin.framesForwardKinematics(model, data, q)
        return {leg: data.oMf[fid].translation.copy() for leg, fid in foot_ids.items()}

    # Geometry at the zero configuration: hips and the joint axes in the base frame.
    q_zero = pin.neutral(model)
    pin.computeJointJacobians(model, data, q_zero)
    iq = {leg: [model.joints[j].idx_q for j in chain] for leg, chain in chains.items()}  # by name, not order
    iv = {leg: [model.joints[j].idx_v for j in chain] for leg, chain in chains.items()}
    q_stand = _standing_configuration(pin, model, chains, standing_joints, srdf_path)
    legs = {}
    for leg, (haa, hfe, kfe) in chains.items():
        axes = [
            pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)[3:, v] for j, v in zip(chains[leg], iv[leg])
        ]
        legs[leg] = _make_leg(
            leg,
            hip_in_base=data.oMi[haa].translation.copy(),
            haa_to_hfe_m=float(np.linalg.norm(model.jointPlacements[hfe].translation)),
            upper_leg_m=float(np.linalg.norm(model.jointPlacements[kfe].translation)),
            lower_leg_m=float(np.linalg.norm(model.frames[foot_ids[leg]].placement.translation)),
            # A wrong axis (e.g. HAA about y) gets some sign here and fails the FK check below.
            joint_axis_signs=[np.copysign(1.0, axes[0][0]), np.copysign(1.0, axes[1][1]), np.copysign(1.0, axes[2][1])],
            joint_lower_rad=model.lowerPositionLimit[iq[leg]],
            joint_upper_rad=model.upperPositionLimit[iq[leg]],
            torque_limit_nm=model.effortLimit[iv[leg]],
            velocity_limit_rad_s=model.velocityLimit[iv[leg]],
            standing_joints_rad=q_stand[iq[leg]],
        )
    # The analytic FK must reproduce the URDF, not only at standing: check two more postures.
    q_mid = 0.7 * model.lowerPositionLimit + 0.3 * model.upperPositionLimit
    q_mid[:7] = q_zero[:7]
    for q in (q_stand, q_zero, q_mid):
        for leg, p_pin in feet_in_base(q).items():
            error_m = float(np.max(np.abs(leg_forward_kinematics(legs[leg], q[iq[leg]]) - p_pin)))
            if error_m > 1e-6:
                raise RobotModelError(
                    f"leg {leg}: the URDF geometry is not a HyQ-type leg (HAA about base x, HFE/KFE about y, "
                    f"segments along -z at q = 0); leg_forward_kinematics is off by {error_m:.3g} m at q = {q[iq[leg]].tolist()}"
                )
    feet_standing = feet_in_base(q_stand)
    pin.ccrba(model, data, q_stand, np.zeros(model.nv))
    inertia_body = data.Ig.inertia.copy()
    com_in_base = pin.centerOfMass(model, data, q_stand).copy()
    if foot_radius_m is None:
        foot_radius_m = _foot_sphere_radius(pin, model, path, frames)
    radius = _positive(foot_radius_m, "foot_radius_m", "[m]", allow_zero=True)
    base_height_m = radius - min(p[2] for p in feet_standing.values())
    return RobotModel(
        name or model.name,
        pin.computeTotalMass(model),
        inertia_body,
        com_in_base,
        legs,
        radius,
        base_height_m,
        urdf_path=path,
    )


@functools.lru_cache(maxsize=1)
def hyq() -> RobotModel:
    """HyQ from example-robot-data (URDF + SRDF "standing" posture), built once and cached."""
    try:
        import example_robot_data  # heavy: imported at the first robot model
    except ImportError as exc:
        raise RobotModelError(f"the HyQ model needs example-robot-data: {_INSTALL}") from exc
    robot = example_robot_data.load("hyq")
    standing = {
        leg: [
            robot.q0[robot.model.joints[robot.model.getJointId(f"{leg.lower()}_{j}_joint")].idx_q]
            for j in ("haa", "hfe", "kfe")
        ]
        for leg in LEG_NAMES
    }
    return from_urdf(robot.urdf, name="hyq", standing_joints=standing)
