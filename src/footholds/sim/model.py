"""HyQ as a MuJoCo model, built in code from the URDF the planner reads, on a terrain scenario.

The robot comes from ``robot.urdf_path`` (example-robot-data's HyQ for :func:`footholds.robot.hyq`),
so masses, inertias and kinematics are the ones pinocchio reads. MuJoCo's URDF import needs the
file prepared in memory (see :func:`prepare_urdf`): it cannot read the .dae meshes, rejects the
singular inertia of the 1e-6 kg dummy links and would fuse the foot links into the shins. The
collision geometry is then primitives (:class:`CollisionShapes`): a trunk box, a capsule per
upper and lower leg, the URDF's foot spheres.

Conventions (see the sim section of the project notes):

* The free joint sits on the URDF root link ``base_link``, the frame pinocchio's free-flyer
  moves. MuJoCo's free-joint ``qvel`` is [linear velocity in the world frame, angular velocity
  in the body frame]; quaternions are (w, x, y, z).
* Joints, actuators and every 12-vector are in ``JOINT_NAMES`` order (legs LF, RF, LH, RH as
  ``LEG_NAMES``; HAA, HFE, KFE). Pinocchio orders HyQ's joints lf, lh, rf, rh: map by name.
* Contacts: robot geoms collide with the terrain only (never with each other). The terrain
  geoms have contact priority, so their friction and ``CONTACT_SOLREF`` are what every contact
  uses. Implicit-fast integration, elliptic friction cones, ``IMPRATIO``.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import ProblemError, SimulatorError
from ..robot.model import LEG_NAMES, RobotModel
from ..validation import number
from .terrain_geometry import (
    BASE_DEPTH_M,
    GroundBox,
    GroundHeightField,
    GroundPlane,
    TerrainLike,
    terrain_geometry,
)

JOINT_NAMES: tuple[str, ...] = tuple(
    f"{leg.lower()}_{joint}_joint" for leg in LEG_NAMES for joint in ("haa", "hfe", "kfe")
)
"""The 12 actuated joints, legs in ``LEG_NAMES`` order, each HAA, HFE, KFE."""

FOOT_FRAMES = MappingProxyType({"LF": "lf_foot", "RF": "rf_foot", "LH": "lh_foot", "RH": "rh_foot"})
"""Foot link (MuJoCo body, pinocchio frame) per leg; its origin is the foot sphere's centre."""

BASE_BODY = "base_link"
"""The body carrying the free joint: the URDF root, pinocchio's free-flyer frame."""

TRUNK_BODY = "trunk"
"""The trunk link (fixed to the base at the identity): the trunk box and pushes act on it."""

FREE_JOINT = "base_free_joint"
TERRAIN_PREFIX = "terrain"
"""Names of the terrain geoms start with this."""

CONTACT_SOLREF = (0.005, 1.0)
"""Contact (time constant [s], damping ratio): 5 ms keeps sinking below 1 mm at 1 kHz (notes)."""

IMPRATIO = 10.0
"""Frictional-to-normal impedance ratio: cuts the creep of stance feet from ~4 cm to ~7 mm (notes)."""

HEIGHT_FIELD_RESOLUTION_M = 0.02
"""Node spacing [m] of the terrain height fields (the planner's 2 cm cells)."""

ROBOT_GEOM_GROUP, TERRAIN_GEOM_GROUP = 1, 0
"""Geom groups (both shown by MuJoCo's viewers): e.g. ``mj_ray`` with geomgroup (1, 0, 0, 0, 0, 0)
sees the terrain only."""

_ROBOT_CONTYPE, _ROBOT_CONAFFINITY = 0, 1  # robot geoms: collide with terrain only
_TERRAIN_CONTYPE, _TERRAIN_CONAFFINITY = 1, 0  # terrain geoms: collide with robot only
_DUMMY_MASS_KG = 1e-3  # links lighter than this get their off-diagonal inertia zeroed
_INSTALL = "pip install 'mujoco>=3.2'"


@dataclass(frozen=True)
class CollisionShapes:
    """Primitive collision geometry standing in for the URDF's meshes [m].

    Attributes:
        trunk_half_size_m: Half sizes of the trunk box (centred on the trunk frame).
        upper_leg_radius_m: Radius of the capsule from the HFE to the KFE joint.
        lower_leg_radius_m: Radius of the shin capsule (the URDF's shin cylinder is 0.02 m).
        lower_leg_gap_m: The shin capsule's axis stops this far before the foot centre, so
            on flat ground with the foot down the shin is clear of the ground (it would be
            only ~2 mm above it if the axis ended at the foot centre) while the capsule's
            end still meets the foot sphere (gap <= lower_leg_radius + foot radius).
    """

    trunk_half_size_m: tuple[float, float, float] = (0.50, 0.20, 0.09)
    upper_leg_radius_m: float = 0.03
    lower_leg_radius_m: float = 0.02
    lower_leg_gap_m: float = 0.04

    def __post_init__(self) -> None:
        half = tuple(number(v, "trunk_half_size_m", low=0.0, low_open=True, high=10.0) for v in self.trunk_half_size_m)
        if len(half) != 3:
            raise ProblemError("trunk_half_size_m", f"must be 3 half sizes [m], got {self.trunk_half_size_m!r}")
        object.__setattr__(self, "trunk_half_size_m", half)
        for field in ("upper_leg_radius_m", "lower_leg_radius_m", "lower_leg_gap_m"):
            object.__setattr__(self, field, number(getattr(self, field), field, low=0.0, low_open=True, high=1.0))


def import_mujoco():
    """The ``mujoco`` module, or a :class:`SimulatorError` saying how to install it."""
    try:
        import mujoco  # MuJoCo, a heavy import: loaded when a simulator is built
    except ImportError as exc:
        raise SimulatorError(f"the simulator needs MuJoCo: {_INSTALL}") from exc
    return mujoco


def prepare_urdf(urdf_path: str) -> str:
    """The URDF's XML, edited so that MuJoCo compiles it into the same rigid bodies.

    * Every ``<visual>`` and every non-sphere ``<collision>`` is removed (meshes MuJoCo cannot
      read, the shin cylinder and the base marker); the foot spheres stay.
    * Links lighter than 1 g (HyQ's 1e-6 kg base_link and feet, whose URDF inertia is the
      singular all-1e-6 matrix) keep their mass and diagonal inertia, off-diagonals zeroed.
    * A ``<mujoco><compiler fusestatic="false"/></mujoco>`` extension (replacing any the file
      has) keeps fixed-joint links (feet, trunk) as their own bodies, so their frames are there
      to read.

    Masses, centres of mass and joint placements are untouched.
    """
    if urdf_path is None or not os.path.isfile(urdf_path):
        raise SimulatorError(
            f"URDF {urdf_path!r} does not exist; build the robot with footholds.robot.hyq() or "
            "from_urdf(path) so that robot.urdf_path is set"
        )
    try:
        root = ET.parse(urdf_path).getroot()
    except ET.ParseError as exc:
        raise SimulatorError(f"URDF {urdf_path!r} is not valid XML: {exc}") from exc
    for link in root.iter("link"):
        for element in link.findall("visual"):
            link.remove(element)
        for element in link.findall("collision"):
            if element.find("geometry/sphere") is None:
                link.remove(element)
        mass, inertia = link.find("inertial/mass"), link.find("inertial/inertia")
        if mass is not None and inertia is not None and float(mass.get("value", "0")) < _DUMMY_MASS_KG:
            for key in ("ixy", "ixz", "iyz"):
                inertia.set(key, "0")
    for old in root.findall("mujoco"):
        root.remove(old)
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", fusestatic="false")
    return ET.tostring(root, encoding="unicode")


def build_spec(
    robot: RobotModel,
    terrain: TerrainLike,
    *,
    timestep_s: float = 0.001,
    x_range_m=(-1.0, 4.0),
    y_range_m=(-1.5, 1.5),
    friction: float = 0.8,
    shapes: CollisionShapes = CollisionShapes(),
):
    """The ``mujoco.MjSpec`` of :func:`build_model`, before compiling (to edit it further)."""
    mujoco = import_mujoco()
    if not isinstance(robot, RobotModel):
        raise ProblemError("robot", f"must be a RobotModel (footholds.robot.hyq()), got {type(robot).__name__}")
    timestep_s = number(timestep_s, "timestep_s", low=0.0, low_open=True, high=0.1)
    friction = number(friction, "friction", low=0.0, low_open=True, high=10.0)
    pieces = terrain_geometry(terrain, x_range_m, y_range_m, resolution_m=HEIGHT_FIELD_RESOLUTION_M)
    try:
        spec = mujoco.MjSpec.from_string(prepare_urdf(robot.urdf_path))
    except ValueError as exc:
        raise SimulatorError(f"MuJoCo cannot read the prepared URDF {robot.urdf_path!r}: {exc}") from exc
    joints = {joint.name for joint in spec.joints}
    if missing := [name for name in JOINT_NAMES if name not in joints]:
        raise SimulatorError(
            f"URDF {robot.urdf_path!r} lacks the joints {missing}; the simulator expects HyQ's "
            f"joint names {JOINT_NAMES}"
        )
    bodies = {body.name for body in spec.bodies}
    if missing := [name for name in (BASE_BODY, TRUNK_BODY, *FOOT_FRAMES.values()) if name not in bodies]:
        raise SimulatorError(f"URDF {robot.urdf_path!r} lacks the links {missing}")

    spec.modelname = f"{robot.name}_on_{getattr(terrain, 'name', type(terrain).__name__)}"
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE  # the URDF's inertials only
    spec.option.timestep = timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = IMPRATIO
    spec.body(BASE_BODY).add_freejoint(name=FREE_JOINT)
    _add_robot_geoms(mujoco, spec, shapes)
    for leg, joint in zip(np.repeat(LEG_NAMES, 3), JOINT_NAMES):
        limit_nm = float(robot.legs[leg].torque_limit_nm[JOINT_NAMES.index(joint) % 3])
        spec.add_actuator(
            name=joint.replace("_joint", "_motor"),
            target=joint,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrlrange=[-limit_nm, limit_nm],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
    _add_terrain(mujoco, spec, pieces, friction)
    spec.worldbody.add_light(
        name="sun", pos=[0.0, 0.0, 5.0], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )
    return spec


def build_model(
    robot: RobotModel,
    terrain: TerrainLike,
    *,
    timestep_s: float = 0.001,
    x_range_m=(-1.0, 4.0),
    y_range_m=(-1.5, 1.5),
    friction: float = 0.8,
    shapes: CollisionShapes = CollisionShapes(),
):
    """HyQ with a free base and 12 torque motors on ``terrain``, as a compiled ``mujoco.MjModel``.

    Args:
        robot: A robot read from a URDF (``robot.urdf_path`` set) with HyQ's joint and link
            names; its torque limits become the motors' control ranges [N m].
        terrain: A footholds terrain; see :mod:`footholds.sim.terrain_geometry` for the
            geometry it becomes over ``x_range_m`` x ``y_range_m`` [m].
        timestep_s: Physics step [s] (1 kHz by default).
        friction: Coulomb friction coefficient of every contact.
        shapes: The primitive collision geometry of the robot.

    Raises:
        SimulatorError: MuJoCo missing, no URDF, or a URDF without HyQ's names.
        ProblemError: a bad argument (field = its name).
    """
    spec = build_spec(
        robot,
        terrain,
        timestep_s=timestep_s,
        x_range_m=x_range_m,
        y_range_m=y_range_m,
        friction=friction,
        shapes=shapes,
    )
    try:
        return spec.compile()
    except ValueError as exc:
        raise SimulatorError(f"MuJoCo cannot compile HyQ from {robot.urdf_path!r}: {exc}") from exc


def _robot_contacts(geom) -> None:
    geom.contype, geom.conaffinity = _ROBOT_CONTYPE, _ROBOT_CONAFFINITY
    geom.group = ROBOT_GEOM_GROUP
    geom.solref = CONTACT_SOLREF


def _add_robot_geoms(mujoco, spec, shapes: CollisionShapes) -> None:
    """Foot spheres named ``<foot>_geom``; trunk box; upper- and lower-leg capsules along link x."""
    capsule = mujoco.mjtGeom.mjGEOM_CAPSULE
    for leg, foot in FOOT_FRAMES.items():
        spheres = [g for g in spec.body(foot).geoms if g.type == mujoco.mjtGeom.mjGEOM_SPHERE]
        if len(spheres) != 1:
            raise SimulatorError(f"foot link {foot!r} must have exactly one collision sphere, has {len(spheres)}")
        spheres[0].name = f"{foot}_geom"
        _robot_contacts(spheres[0])
        prefix = leg.lower()
        upper_to_knee_m = _child_offset_m(spec, f"{prefix}_upperleg", f"{prefix}_lowerleg")
        knee_to_foot_m = _child_offset_m(spec, f"{prefix}_lowerleg", foot)
        shin_end_m = knee_to_foot_m - shapes.lower_leg_gap_m
        for body, length_m, radius_m in (
            (f"{prefix}_upperleg", upper_to_knee_m, shapes.upper_leg_radius_m),
            (f"{prefix}_lowerleg", shin_end_m, shapes.lower_leg_radius_m),
        ):
            geom = spec.body(body).add_geom(
                name=f"{body}_geom",
                type=capsule,
                size=[radius_m, 0.0, 0.0],
                fromto=[0.0, 0.0, 0.0, length_m, 0.0, 0.0],
                rgba=[0.7, 0.7, 0.7, 1.0],
            )
            _robot_contacts(geom)
    trunk = spec.body(TRUNK_BODY).add_geom(
        name="trunk_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(shapes.trunk_half_size_m),
        rgba=[0.3, 0.3, 0.35, 1.0],
    )
    _robot_contacts(trunk)


def _child_offset_m(spec, parent: str, child: str) -> float:
    """Distance [m] along the parent link's x axis to the child link's origin (HyQ's legs)."""
    pos = np.asarray(spec.body(child).pos, dtype=float)
    if spec.body(child).parent.name != parent or abs(pos[1]) > 1e-9 or abs(pos[2]) > 1e-9 or pos[0] <= 0.0:
        raise SimulatorError(
            f"link {child!r} must hang from {parent!r} along its +x axis (a HyQ-type leg), "
            f"is at {pos.tolist()} in {spec.body(child).parent.name!r}"
        )
    return float(pos[0])


def _add_terrain(mujoco, spec, pieces, friction: float) -> None:
    world = spec.worldbody
    for k, piece in enumerate(pieces):
        name = f"{TERRAIN_PREFIX}_{k}"
        shade = 0.55 if k % 2 == 0 else 0.45  # neighbouring treads and stones told apart in renders
        common = {
            "contype": _TERRAIN_CONTYPE,
            "conaffinity": _TERRAIN_CONAFFINITY,
            "priority": 1,
            "group": TERRAIN_GEOM_GROUP,
            "friction": [friction, 0.005, 0.0001],
            "solref": CONTACT_SOLREF,
            "rgba": [shade, shade + 0.05, shade - 0.05, 1.0],
        }
        if isinstance(piece, GroundPlane):
            world.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_PLANE,
                pos=[0.0, 0.0, piece.height_m],
                size=[0.0, 0.0, 0.05],
                **common,
            )
        elif isinstance(piece, GroundBox):
            world.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                pos=piece.center_w.tolist(),
                size=piece.half_size_m.tolist(),
                **common,
            )
        elif isinstance(piece, GroundHeightField):
            _add_height_field(mujoco, spec, name, piece, common)
        else:  # pragma: no cover - terrain_geometry returns only the three kinds
            raise SimulatorError(f"unknown ground piece {type(piece).__name__}")


def _add_height_field(mujoco, spec, name: str, field: GroundHeightField, common: dict) -> None:
    """MuJoCo stores elevations in [0, 1] scaled by size[2] above the geom; row 0 is the lowest y."""
    low_m, high_m = float(field.heights_m.min()), float(field.heights_m.max())
    rise_m = max(high_m - low_m, 1e-6)  # a flat field still needs a positive elevation scale
    half_x_m = 0.5 * (field.x_m[-1] - field.x_m[0])
    half_y_m = 0.5 * (field.y_m[-1] - field.y_m[0])
    ny, nx = field.heights_m.shape
    spec.add_hfield(
        name=name,
        size=[half_x_m, half_y_m, rise_m, BASE_DEPTH_M],
        nrow=ny,
        ncol=nx,
        userdata=((field.heights_m - low_m) / rise_m).ravel().tolist(),
    )
    centre = [field.x_m[0] + half_x_m, field.y_m[0] + half_y_m, low_m]
    spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=name, pos=centre, **common)
