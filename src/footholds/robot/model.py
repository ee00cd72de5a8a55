"""The robot: mass, composite inertia and four HyQ-type legs, from a URDF or from parameters.

The base frame is the frame of the URDF root link (the free-flyer joint); for HyQ that is
``base_link``, which coincides with ``trunk``. "Standing" quantities are taken with the base at
the identity orientation and the joints at the standing configuration.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import RobotModelError
from .collision import (
    DEFAULT_RADII_M,
    LINKS,
    Capsule,
    box_points,
    capsule_axes,
    clear_of_foot,
    cylinder_points,
    fit_capsule,
    shape_capsule,
)
from .kinematics import (
    LEG_NAMES,
    LegModel,
    _make_leg,
    _per_leg,
    _positive,
    _vector,
    hyq_leg_defaults,
    leg_forward_kinematics,
    leg_inverse_kinematics,
    leg_knee_position,
)

#: HyQ's foot frames (its URDF's names): one way to pass ``foot_frames``.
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
        foot_frames: The URDF's foot frame of each leg (read-only mapping), if read from one.
        joint_names: The URDF's (HAA, HFE, KFE) joint names of each leg, if read from one.
        base_link: The URDF's root link (the free-flyer body), if read from one.
        base_collision_box_m: ``(centre, half sizes)`` [m] of the box, axis-aligned in the base
            frame, that bounds every collision shape the URDF fixes to the base (box corners,
            cylinder and capsule rims sampled at 64 points, sphere extremes, mesh vertices);
            None without such shapes or when the meshes cannot be loaded.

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
    foot_frames: Mapping[str, str] | None = None
    joint_names: Mapping[str, tuple[str, str, str]] | None = None
    base_link: str | None = None
    base_collision_box_m: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None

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
        if self.foot_frames is not None:
            put("foot_frames", MappingProxyType(_per_leg(self.foot_frames, "RobotModel.foot_frames")))
        if self.joint_names is not None:
            names = _per_leg(self.joint_names, "RobotModel.joint_names")
            put("joint_names", MappingProxyType({leg: tuple(str(n) for n in names[leg]) for leg in LEG_NAMES}))

    def __reduce__(self):
        # MappingProxyType does not pickle; rebuild through __init__ (re-validated, read-only).
        values = {f: getattr(self, f) for f in self.__dataclass_fields__}
        values["legs"] = dict(self.legs)
        values["foot_frames"] = None if self.foot_frames is None else dict(self.foot_frames)
        values["joint_names"] = None if self.joint_names is None else dict(self.joint_names)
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
    def actuated_joints(self) -> tuple[str, ...]:
        """The 12 actuated joints as the URDF names them, legs in ``LEG_NAMES`` order, each (HAA,
        HFE, KFE): the order of every 12-vector of the simulator and the controller.

        Raises:
            RobotModelError: the model was not read from a URDF (no ``joint_names``).
        """
        if self.joint_names is None:
            raise RobotModelError(
                f"robot {self.name!r} has no URDF joint names; build it with footholds.robot.load(name) "
                "(e.g. hyq()) or from_urdf(path)"
            )
        return tuple(name for leg in LEG_NAMES for name in self.joint_names[leg])

    @property
    def leg_length_m(self) -> float:
        """Mean thigh plus shank of the four legs [m] (HyQ 0.696): the robot's scale."""
        return float(np.mean([leg.leg_length_m for leg in self.legs.values()]))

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
    radius = _positive(foot_radius_m, "foot_radius_m", "[m]", allow_zero=True)
    legs = {}
    for n in LEG_NAMES:
        leg = _make_leg(
            n,
            LegModel.from_geometry,
            **{**hyq_leg_defaults(n), **{field: v[n] for field, v in given.items()}, **common},
        )
        legs[n] = dataclasses.replace(leg, capsules=_capsules(leg, radius, DEFAULT_RADII_M))
    base_height_m = radius - min(leg.foot_in_base_standing[2] for leg in legs.values())
    return RobotModel(name, mass_kg, inertia_body, com_in_base, legs, radius, base_height_m)


def _capsules(leg: LegModel, foot_radius_m: float, radii_m: Mapping[str, float]) -> tuple[Capsule, ...]:
    """The thigh and shank capsules of ``leg`` with the given radii (axes by the collision module's rule)."""
    axes = capsule_axes(leg.joint_positions_in_base, leg.foot_in_base_zero, foot_radius_m, radii_m)
    return tuple(Capsule(link, tuple(a), tuple(b), radii_m[link]) for link, (a, b) in zip(LINKS, axes))


def _shape_capsule(geometry_object) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The capsule of one collision shape in its parent joint's frame, or None for other kinds."""
    shape = geometry_object.geometry
    kind = type(shape).__name__
    if kind == "Box":
        local = shape_capsule("box", tuple(np.asarray(shape.halfSide, dtype=float)))
    elif kind in ("Cylinder", "Capsule"):
        local = shape_capsule(kind.lower(), (float(shape.radius), float(shape.halfLength)))
    elif kind == "Sphere":
        local = shape_capsule("sphere", (float(shape.radius),))
    elif hasattr(shape, "vertices"):
        local = fit_capsule(np.asarray(shape.vertices(), dtype=float))
    else:
        return None
    if local is None:
        return None
    placement = geometry_object.placement
    start, end, radius = local
    return placement.act(np.asarray(start)), placement.act(np.asarray(end)), radius


def _leg_capsules(
    pin, model, data, geometry, chain, foot_in_base_zero, foot_radius_m, foot_sphere
) -> tuple[Capsule, ...]:
    """One capsule per collision shape on the leg's thigh and shank (``data`` at q = 0)."""
    positions = np.array([data.oMi[j].translation for j in chain])
    fallback = capsule_axes(positions, foot_in_base_zero, foot_radius_m, DEFAULT_RADII_M)
    capsules = []
    for link, joint, axis in zip(LINKS, chain[1:], fallback):
        shapes = [] if geometry is None else [g for g in geometry.geometryObjects if g.parentJoint == joint]
        found = []
        for shape in shapes:
            if shape.name == foot_sphere:
                continue
            local = _shape_capsule(shape)
            if local is None:
                continue
            start, end = data.oMi[joint].act(local[0]), data.oMi[joint].act(local[1])
            kept = clear_of_foot(start, end, local[2], foot_in_base_zero, foot_radius_m)
            if kept is not None:
                found.append(Capsule(link, tuple(kept[0]), tuple(kept[1]), local[2]))
        capsules += found or [Capsule(link, tuple(axis[0]), tuple(axis[1]), DEFAULT_RADII_M[link])]
    return tuple(capsules)


_RIM_POINTS = 64
"""Points on a cylinder's rim: their bounding box is within 0.12 % of the circle's."""


def _bounding_points(geometry_object) -> np.ndarray | None:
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


def _base_collision_box(geometry) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """``(centre, half sizes)`` [m] of the base's collision shapes (on the free flyer, joint 1)."""
    if geometry is None:
        return None
    points = [_bounding_points(g) for g in geometry.geometryObjects if g.parentJoint == 1]
    points = [p for p in points if p is not None]
    if not points:
        return None
    stacked = np.vstack(points)
    low, high = stacked.min(axis=0), stacked.max(axis=0)
    return tuple(float(v) for v in 0.5 * (low + high)), tuple(float(v) for v in 0.5 * (high - low))


def _root_link(pin, model) -> str:
    """The URDF's root link: the first body frame the free-flyer joint carries."""
    return next(f.name for f in model.frames if f.parentJoint == 1 and f.type == pin.FrameType.BODY)


def _import_pinocchio():
    try:
        import pinocchio as pin  # heavy: imported at the first robot model
    except ImportError as exc:
        raise RobotModelError(f"reading a URDF needs pinocchio: {_INSTALL}") from exc
    return pin


def _leg_joints(pin, model, leg: str, frame: str) -> list[int]:
    """Joint ids (HAA, HFE, KFE) from the free-flyer down to ``frame``; exactly 3 revolute."""
    if not model.existFrame(frame):
        raise RobotModelError(
            f"leg {leg}: foot frame {frame!r} not in the URDF; frames named like a foot: {_auto_foot_frames(pin, model)}"
        )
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
            f"and foot frame {frame!r}, found {found or 'none'}; footholds models quadrupeds with "
            "three-joint legs on a floating base"
        )
    return chain


def _standing_configuration(pin, model, chains, standing_joints, srdf_path) -> np.ndarray:
    """q at standing, base at the origin: explicit joints > SRDF "standing"; None: neither given."""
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
        return None
    q[:7] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    return q


def _package_dirs(path: str) -> list[str]:
    """The URDF's directory and its ancestors: ``package://`` URIs resolve against any of them."""
    dirs = [os.path.dirname(os.path.abspath(path))]
    while os.path.dirname(dirs[-1]) != dirs[-1]:
        dirs.append(os.path.dirname(dirs[-1]))
    return dirs


def collision_geometry(pin, model, path: str):
    """The URDF's collision geometry (pinocchio/coal), meshes loaded; None if a mesh is missing."""
    try:
        return pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION, package_dirs=_package_dirs(path))
    except (RuntimeError, ValueError):
        return None


def _xml_foot_spheres(path: str, model, frames: dict[str, str]) -> dict[str, tuple[np.ndarray, float]]:
    """Foot spheres read from the URDF's XML (when meshes cannot be loaded): frame-relative centres."""
    links = {link.get("name"): link for link in ET.parse(path).getroot().iter("link")}
    spheres = {}
    for leg, frame in frames.items():
        for collision in links.get(frame, ET.Element("link")).findall("collision"):
            sphere, origin = collision.find("geometry/sphere"), collision.find("origin")
            if sphere is not None:
                xyz = origin.get("xyz", "0 0 0") if origin is not None else "0 0 0"
                placement = model.frames[model.getFrameId(frame)].placement
                centre = placement.act(np.array([float(v) for v in xyz.split()]))
                spheres[leg] = (centre, float(sphere.get("radius")), None)
                break
    return spheres


def _foot_spheres(pin, model, geometry, frames: dict[str, str]) -> dict[str, tuple[np.ndarray, float, str]]:
    """Per leg: the foot sphere's centre in its parent joint's frame [m], its radius [m] and
    the name of the collision shape it comes from.

    A sphere among the foot link's collision shapes is taken as it is. A foot given as a mesh
    gets the documented rule: radius half the mesh's extent along its link's x axis, centre
    that far above the mesh's lowest point (its link's z axis) at the mid-point of x and y.
    """
    spheres = {}
    for leg, frame in frames.items():
        fid = model.getFrameId(frame)
        shapes = [g for g in geometry.geometryObjects if g.parentFrame == fid]
        balls = [g for g in shapes if type(g.geometry).__name__ == "Sphere"]
        meshes = [g for g in shapes if hasattr(g.geometry, "vertices")]
        if balls:
            spheres[leg] = (balls[0].placement.translation.copy(), float(balls[0].geometry.radius), balls[0].name)
        elif meshes:
            vertices = np.array(meshes[0].geometry.vertices(), dtype=float)
            low, high = vertices.min(axis=0), vertices.max(axis=0)
            radius = 0.5 * (high[0] - low[0])
            centre = np.array([0.5 * (low[0] + high[0]), 0.5 * (low[1] + high[1]), low[2] + radius])
            spheres[leg] = (meshes[0].placement.act(centre), float(radius), meshes[0].name)
    return spheres


def _auto_foot_frames(pin, model) -> list[str]:
    """Body frames whose name ends in "foot" (any case): the foot links of most quadruped URDFs."""
    return [f.name for f in model.frames if f.type == pin.FrameType.BODY and f.name.lower().endswith("foot")]


def _legs_by_position(pin, model, frames: list[str]) -> dict[str, str]:
    """Map four foot frames onto LF/RF/LH/RH by where their HAA joints sit in the base frame."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    named = {}
    for frame in frames:
        jid = model.frames[model.getFrameId(frame)].parentJoint
        while model.parents[jid] > 1:
            jid = model.parents[jid]
        x, y = data.oMi[jid].translation[:2]
        if abs(x) < 1e-6 or abs(y) < 1e-6:
            raise RobotModelError(
                f"foot frame {frame!r}: its first joint {model.names[jid]!r} sits at x = {x:.3g}, y = {y:.3g} m in "
                "the base frame; a quadruped leg must be front or hind (x ≠ 0) and left or right (y ≠ 0); "
                "pass foot_frames as a mapping {'LF': ..., 'RF': ..., 'LH': ..., 'RH': ...}"
            )
        leg = ("L" if y > 0 else "R") + ("F" if x > 0 else "H")
        if leg in named:
            raise RobotModelError(
                f"foot frames {named[leg]!r} and {frame!r} are both on the {leg} side of the base; "
                "pass foot_frames as a mapping {'LF': ..., 'RF': ..., 'LH': ..., 'RH': ...}"
            )
        named[leg] = frame
    return {leg: named[leg] for leg in LEG_NAMES}


def _foot_frames(pin, model, foot_frames, path: str) -> dict[str, str]:
    """The foot frame of each leg: a mapping as given, four names mapped by position, or found by name."""
    if isinstance(foot_frames, Mapping):
        frames = _per_leg(foot_frames, "foot_frames")
    else:
        if foot_frames is None:
            names = _auto_foot_frames(pin, model)
            if len(names) != len(LEG_NAMES):
                raise RobotModelError(
                    f"URDF {path!r}: expected four foot links (body frames ending in 'foot'), found {names}; "
                    "pass foot_frames"
                )
        elif isinstance(foot_frames, str) or len(foot_frames) != len(LEG_NAMES):
            raise RobotModelError(
                f"foot_frames must map each of {LEG_NAMES} to a frame name, or list four frame names, got {foot_frames!r}"
            )
        else:
            names = [str(f) for f in foot_frames]
        for frame in names:
            if not model.existFrame(frame):
                raise RobotModelError(
                    f"foot frame {frame!r} not in the URDF; frames named like a foot: {_auto_foot_frames(pin, model)}"
                )
        frames = _legs_by_position(pin, model, names)
    if len(set(frames.values())) != len(LEG_NAMES):
        raise RobotModelError(f"foot_frames must name four different frames, got {frames}")
    return frames


def _standing_rule(leg: LegModel) -> np.ndarray:
    """Joints [rad] of the documented standing rule: the foot under the HFE joint, 80 % of the leg down.

    The target is the HFE joint's x and the zero-configuration foot's y, at 0.8 × (thigh +
    shank) below the HFE joint; of the inverse kinematics' branches the one inside the limits
    wins, ties going to the knee that points rearwards.
    """
    hfe = leg.joint_positions_in_base[1]
    target = np.array([hfe[0], leg.foot_in_base_zero[1], hfe[2] - 0.8 * leg.leg_length_m])
    best, best_key = None, None
    for knee_sign in (-1.0, 1.0):  # seed the standing joints with each knee direction
        seed = np.clip(np.array([0.0, 0.0, knee_sign]), leg.joint_lower_rad, leg.joint_upper_rad)
        trial = dataclasses.replace(
            leg, standing_joints_rad=seed, foot_in_base_standing=leg_forward_kinematics(leg, seed)
        )
        q, ok = leg_inverse_kinematics(trial, target)
        if np.any(np.isnan(q)):
            continue
        knee_x = leg_knee_position(trial, q)[0] - target[0]
        key = (not bool(ok), knee_x > 0.0)
        if best_key is None or key < best_key:
            best, best_key = q, key
    if best is None:
        raise RobotModelError("no standing pose: the foot cannot reach 80 % of the leg length below the HFE joint")
    return np.clip(best, leg.joint_lower_rad, leg.joint_upper_rad)


def from_urdf(
    path,
    *,
    foot_frames=None,
    name: str | None = None,
    standing_joints: Mapping | None = None,
    foot_radius_m: float | None = None,
    srdf_path=None,
) -> RobotModel:
    """Read a quadruped URDF with pinocchio (free-flyer base) into a :class:`RobotModel`.

    Args:
        path: URDF file.
        foot_frames: The foot frame of each leg: a mapping ``{"LF": ..., "RF": ..., "LH": ...,
            "RH": ...}``; or four frame names, put on the legs by where their hips are (front:
            x > 0, left: y > 0 in the base frame); or None (default): the four body frames
            whose name ends in "foot". The frame is the foot sphere centre.
        name: Robot name (default: the URDF's).
        standing_joints: (HAA, HFE, KFE) per leg [rad]. Takes precedence over ``srdf_path``.
        foot_radius_m: Foot radius [m] (default: the foot collision sphere, else 0.0).
        srdf_path: SRDF whose group_state "standing" gives the standing joints if
            ``standing_joints`` is None. With neither, each foot stands under its HFE joint at
            80 % of thigh plus shank below it (the knee as the limits allow, else rearwards).

    Each leg must be three revolute joints from the base to its foot frame; their positions
    and axes at q = 0, the limits (position, effort, velocity) and the foot are read from the
    model. Joints are matched to legs through the kinematic tree, never by position in q.
    Mass is ``pin.computeTotalMass``, the composite inertia ``pin.ccrba(...).Ig`` and the CoM
    ``pin.centerOfMass`` at standing.

    Raises:
        RobotModelError: unreadable file, a missing foot frame, not four legs, or a leg that is
            not 3 revolute joints between the free-flyer base and its foot.
    """
    pin = _import_pinocchio()
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise RobotModelError(f"URDF {path!r} does not exist")
    try:
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        raise RobotModelError(f"URDF {path!r} cannot be parsed by pinocchio: {exc}") from exc
    frames = _foot_frames(pin, model, foot_frames, path)
    chains = {leg: _leg_joints(pin, model, leg, frames[leg]) for leg in LEG_NAMES}
    foot_ids = {leg: model.getFrameId(frames[leg]) for leg in LEG_NAMES}
    geometry = collision_geometry(pin, model, path)
    spheres = (
        _xml_foot_spheres(path, model, frames) if geometry is None else _foot_spheres(pin, model, geometry, frames)
    )
    if len(spheres) < len(LEG_NAMES):
        warnings.warn(
            f"no collision sphere or mesh on the foot links of {path}; the foot frames are the foot centres",
            stacklevel=2,
        )
        spheres = {leg: (model.frames[fid].placement.translation.copy(), 0.0, None) for leg, fid in foot_ids.items()}
    radii = sorted({round(radius, 9) for _, radius, _ in spheres.values()})
    if len(radii) > 1 and foot_radius_m is None:
        raise RobotModelError(f"foot spheres of {path} differ in radius {radii} [m]; pass foot_radius_m")
    kfe = {leg: chains[leg][-1] for leg in LEG_NAMES}
    data = model.createData()

    def foot_centres(q) -> dict[str, np.ndarray]:
        pin.forwardKinematics(model, data, q)
        return {leg: data.oMi[kfe[leg]].act(spheres[leg][0]) for leg in LEG_NAMES}

    # The chain at the zero configuration: joint positions and axes, the foot, in the base frame.
    q_zero = pin.neutral(model)
    zero_feet = foot_centres(q_zero)
    pin.computeJointJacobians(model, data, q_zero)
    iq = {leg: [model.joints[j].idx_q for j in chain] for leg, chain in chains.items()}  # by name, not order
    iv = {leg: [model.joints[j].idx_v for j in chain] for leg, chain in chains.items()}
    chain_fields = {
        leg: {
            "joint_positions_in_base": [data.oMi[j].translation.copy() for j in chains[leg]],
            "joint_axes_in_base": [
                pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)[3:, v].copy()
                for j, v in zip(chains[leg], iv[leg])
            ],
            "foot_in_base_zero": zero_feet[leg],
            "joint_lower_rad": model.lowerPositionLimit[iq[leg]],
            "joint_upper_rad": model.upperPositionLimit[iq[leg]],
            "torque_limit_nm": model.effortLimit[iv[leg]],
            "velocity_limit_rad_s": model.velocityLimit[iv[leg]],
        }
        for leg in LEG_NAMES
    }
    q_stand = _standing_configuration(pin, model, chains, standing_joints, srdf_path)
    if q_stand is None:  # the documented rule, leg by leg
        q_stand = q_zero.copy()
        for leg in LEG_NAMES:
            zero_leg = _make_leg(
                leg,
                LegModel.from_chain,
                standing_joints_rad=np.clip(
                    np.zeros(3), chain_fields[leg]["joint_lower_rad"], chain_fields[leg]["joint_upper_rad"]
                ),
                **chain_fields[leg],
            )
            q_stand[iq[leg]] = _standing_rule(zero_leg)
    radius = _positive(radii[0] if foot_radius_m is None else foot_radius_m, "foot_radius_m", "[m]", allow_zero=True)
    pin.forwardKinematics(model, data, q_zero)
    legs = {
        leg: _make_leg(
            leg,
            LegModel.from_chain,
            standing_joints_rad=q_stand[iq[leg]],
            capsules=_leg_capsules(pin, model, data, geometry, chains[leg], zero_feet[leg], radius, spheres[leg][2]),
            **chain_fields[leg],
        )
        for leg in LEG_NAMES
    }
    # The chain model must reproduce pinocchio's foot positions, not only at standing.
    q_mid = 0.7 * np.clip(model.lowerPositionLimit, -np.pi, np.pi) + 0.3 * np.clip(
        model.upperPositionLimit, -np.pi, np.pi
    )
    q_mid[:7] = q_zero[:7]
    for q in (q_stand, q_mid):
        for leg, centre in foot_centres(q).items():
            error_m = float(np.max(np.abs(leg_forward_kinematics(legs[leg], q[iq[leg]]) - centre)))
            if error_m > 1e-6:
                raise RobotModelError(
                    f"leg {leg}: the chain model is off pinocchio's foot by {error_m:.3g} m at q = {q[iq[leg]].tolist()}"
                )
    feet_standing = foot_centres(q_stand)
    pin.ccrba(model, data, q_stand, np.zeros(model.nv))
    inertia_body = data.Ig.inertia.copy()
    com_in_base = pin.centerOfMass(model, data, q_stand).copy()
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
        foot_frames=frames,
        joint_names={leg: tuple(model.names[j] for j in chains[leg]) for leg in LEG_NAMES},
        base_link=_root_link(pin, model),
        base_collision_box_m=_base_collision_box(geometry),
    )
