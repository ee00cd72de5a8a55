"""A quadruped as a MuJoCo model, built in code from the URDF the planner reads, on a terrain scenario.

The robot comes from ``robot.urdf_path`` (example-robot-data's for :func:`footholds.robot.load`),
so masses, inertias and kinematics are the ones pinocchio reads, and the names of its joints,
foot frames and root link are the robot model's (``robot.joint_names``, ``robot.foot_frames``,
``robot.base_link``), never assumed. MuJoCo's URDF import needs the file prepared in memory (see
:func:`prepare_urdf`): it cannot read .dae meshes, rejects unphysical inertias (HyQ's 1e-6 kg
dummy links, ANYmal C's cameras) and would fuse fixed links into their parents. The collision
geometry is then primitives (:mod:`footholds.sim.shapes`): a trunk box, the legs' capsules of
the robot model, foot spheres at the foot centres.

Conventions (see the sim section of the project notes):

* The free joint sits on the URDF root link ``robot.base_link``, the frame pinocchio's
  free-flyer moves. MuJoCo's free-joint ``qvel`` is [linear velocity in the world frame, angular
  velocity in the body frame]; quaternions are (w, x, y, z).
* Joints, actuators and every 12-vector are in :func:`joint_names` order (legs LF, RF, LH, RH as
  ``LEG_NAMES``; HAA, HFE, KFE). Pinocchio's own order differs (HyQ: lf, lh, rf, rh): map by name.
* Contacts: robot geoms collide with the terrain only (never with each other). The terrain
  geoms have contact priority, so their friction and ``CONTACT_SOLREF`` are what every contact
  uses. Implicit-fast integration, elliptic friction cones, ``IMPRATIO``.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from types import MappingProxyType

import numpy as np

from ..errors import ProblemError, RobotModelError, SimulatorError
from ..robot.model import LEG_NAMES, RobotModel
from ..validation import number
from .shapes import CollisionShapes, trunk_box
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
"""HyQ's 12 actuated joints, legs in ``LEG_NAMES`` order, each HAA, HFE, KFE: ``joint_names(hyq())``."""

FOOT_FRAMES = MappingProxyType({"LF": "lf_foot", "RF": "rf_foot", "LH": "lh_foot", "RH": "rh_foot"})
"""HyQ's foot links per leg (``hyq().foot_frames``); their origins are the foot sphere centres."""

FREE_JOINT = "base_free_joint"
TERRAIN_PREFIX = "terrain"
"""Names of the terrain geoms start with this."""

TRUNK_GEOM = "trunk_box"
"""Name of the trunk's collision box (on the base body)."""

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
_INSTALL = "pip install 'mujoco>=3.2'"


def joint_names(robot: RobotModel) -> tuple[str, ...]:
    """The robot's 12 actuated joints as its URDF names them (:attr:`RobotModel.actuated_joints`):
    the order of every 12-vector of the simulator (and of the controller)."""
    try:
        return robot.actuated_joints
    except RobotModelError as exc:
        raise SimulatorError(str(exc)) from None


def motor_name(joint: str) -> str:
    """The actuator of ``joint``: its name with a trailing "_joint" replaced by "_motor"."""
    return joint.removesuffix("_joint") + "_motor"


def foot_geom_name(leg: str) -> str:
    """The foot sphere geom of ``leg`` (one of ``LEG_NAMES``)."""
    return f"{leg}_foot_sphere"


def capsule_geom_name(leg: str, link: str, index: int) -> str:
    """The geom of capsule ``index`` of ``leg.capsules`` (on its ``link``, "thigh" or "shank")."""
    return f"{leg}_{link}_capsule_{index}"


def import_mujoco():
    """The ``mujoco`` module, or a :class:`SimulatorError` saying how to install it."""
    try:
        import mujoco  # MuJoCo, a heavy import: loaded when a simulator is built
    except ImportError as exc:
        raise SimulatorError(f"the simulator needs MuJoCo: {_INSTALL}") from exc
    return mujoco


def physical_inertia(ixx, iyy, izz, ixy, ixz, iyz) -> bool:
    """Whether an inertia tensor [kg m²] is one MuJoCo accepts: principal moments > 0 meeting
    the triangle inequality (each at most the sum of the other two)."""
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)
    moments = np.linalg.eigvalsh(tensor)
    scale = max(float(moments[-1]), 1e-300)
    return bool(moments[0] > 1e-12 * scale and moments[0] + moments[1] >= moments[2] * (1.0 - 1e-9))


def prepare_urdf(urdf_path: str) -> str:
    """The URDF's XML, edited so that MuJoCo compiles it into the same rigid bodies.

    * Every ``<visual>`` and ``<collision>`` is removed (meshes MuJoCo cannot read, and the
      collision geometry is added as primitives, :mod:`footholds.sim.shapes`).
    * A link whose inertia tensor is not physical (:func:`physical_inertia`: HyQ's 1e-6 kg
      base_link and feet, whose URDF inertia is the singular all-1e-6 matrix; ANYmal C's
      cameras and hatch) keeps its mass and diagonal inertia, off-diagonals zeroed.
    * A ``<mujoco><compiler fusestatic="false"/></mujoco>`` extension (replacing any the file
      has) keeps fixed-joint links (feet, trunk) as their own bodies, so their frames are there
      to read.

    Masses, centres of mass and joint placements are untouched.
    """
    if urdf_path is None or not os.path.isfile(urdf_path):
        raise SimulatorError(
            f"URDF {urdf_path!r} does not exist; build the robot with footholds.robot.load(name) (e.g. "
            "hyq()) or from_urdf(path) so that robot.urdf_path is set"
        )
    try:
        root = ET.parse(urdf_path).getroot()
    except ET.ParseError as exc:
        raise SimulatorError(f"URDF {urdf_path!r} is not valid XML: {exc}") from exc
    for link in root.iter("link"):
        for element in link.findall("visual") + link.findall("collision"):
            link.remove(element)
        inertia = link.find("inertial/inertia")
        if inertia is not None:
            values = {key: float(inertia.get(key, "0")) for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
            if not physical_inertia(**values):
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
    shapes: CollisionShapes | None = None,
    friction_layer: bool = True,
):
    """The ``mujoco.MjSpec`` of :func:`build_model`, before compiling (to edit it further)."""
    mujoco = import_mujoco()
    if not isinstance(robot, RobotModel):
        raise ProblemError("robot", f"must be a RobotModel (footholds.robot.load(name)), got {type(robot).__name__}")
    timestep_s = number(timestep_s, "timestep_s", low=0.0, low_open=True, high=0.1)
    friction = number(friction, "friction", low=0.0, low_open=True, high=10.0)
    if not isinstance(friction_layer, bool):
        raise ProblemError("friction_layer", f"must be True or False, got {friction_layer!r}")
    if shapes is not None and not isinstance(shapes, CollisionShapes):
        raise ProblemError("shapes", f"must be a CollisionShapes or None, got {type(shapes).__name__}")
    pieces = terrain_geometry(terrain, x_range_m, y_range_m, resolution_m=HEIGHT_FIELD_RESOLUTION_M)
    xml = prepare_urdf(robot.urdf_path)
    names = joint_names(robot)
    if robot.base_link is None:
        raise SimulatorError(f"robot {robot.name!r} has no URDF root link; build it with footholds.robot.load(name)")
    try:
        spec = mujoco.MjSpec.from_string(xml)
    except ValueError as exc:
        raise SimulatorError(f"MuJoCo cannot read the prepared URDF {robot.urdf_path!r}: {exc}") from exc
    joints = {joint.name for joint in spec.joints}
    if missing := [name for name in names if name not in joints]:
        raise SimulatorError(f"URDF {robot.urdf_path!r} lacks the joints {missing} of robot {robot.name!r}")
    if robot.base_link not in {body.name for body in spec.bodies}:
        raise SimulatorError(f"URDF {robot.urdf_path!r} lacks the root link {robot.base_link!r}")

    spec.modelname = f"{robot.name}_on_{getattr(terrain, 'name', type(terrain).__name__)}"
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE  # the URDF's inertials only
    spec.option.timestep = timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = IMPRATIO
    spec.body(robot.base_link).add_freejoint(name=FREE_JOINT)
    for k, joint in enumerate(names):
        limit_nm = float(robot.legs[LEG_NAMES[k // 3]].torque_limit_nm[k % 3])
        spec.add_actuator(
            name=motor_name(joint),
            target=joint,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrlrange=[-limit_nm, limit_nm],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
    _add_robot_geoms(mujoco, spec, robot, trunk_box(robot) if shapes is None else shapes)
    _add_terrain(mujoco, spec, pieces, friction, friction_layer)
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
    shapes: CollisionShapes | None = None,
    friction_layer: bool = True,
):
    """The robot with a free base and 12 torque motors on ``terrain``, as a compiled ``mujoco.MjModel``.

    Args:
        robot: A robot read from a URDF (:func:`footholds.robot.load` or
            :func:`~footholds.robot.from_urdf`: ``urdf_path``, ``joint_names``, ``foot_frames``
            and ``base_link`` set); its torque limits become the motors' control ranges [N m].
        terrain: A footholds terrain; see :mod:`footholds.sim.terrain_geometry` for the
            geometry it becomes over ``x_range_m`` x ``y_range_m`` [m].
        timestep_s: Physics step [s] (1 kHz by default).
        friction: Coulomb friction coefficient of every contact, but where the terrain has a
            friction layer and ``friction_layer`` is True: there each ground geom has the
            layer's coefficient (a HeightMap's varying layer becomes one height field per
            coefficient, :func:`~footholds.sim.terrain_geometry.friction_height_fields`).
        shapes: The trunk's collision box; default :func:`~footholds.sim.shapes.trunk_box`.

    Raises:
        SimulatorError: MuJoCo missing, no URDF, or a URDF without the robot's names.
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
        friction_layer=friction_layer,
    )
    try:
        return spec.compile()
    except ValueError as exc:
        raise SimulatorError(f"MuJoCo cannot compile {robot.name} from {robot.urdf_path!r}: {exc}") from exc


def _robot_contacts(geom) -> None:
    geom.contype, geom.conaffinity = _ROBOT_CONTYPE, _ROBOT_CONAFFINITY
    geom.group = ROBOT_GEOM_GROUP
    geom.solref = CONTACT_SOLREF


def _add_robot_geoms(mujoco, spec, robot: RobotModel, shapes: CollisionShapes) -> None:
    """Foot spheres on the foot links, leg capsules on the links their joints turn, the trunk box on the base.

    The robot model gives them at q = 0 in the base frame; the bodies' frames at q = 0 come from
    compiling the spec as it is (no geoms yet) and running its kinematics at ``qpos0``.
    """
    try:
        bare = spec.compile()
    except ValueError as exc:
        raise SimulatorError(f"MuJoCo cannot compile {robot.name} from {robot.urdf_path!r}: {exc}") from exc
    data = mujoco.MjData(bare)
    mujoco.mj_kinematics(bare, data)
    base = bare.body(robot.base_link).id
    R_base, p_base = data.xmat[base].reshape(3, 3), data.xpos[base]

    def frame_of(body: int):
        """Body ``body`` of the spec and the map of q = 0 base-frame points into its frame."""
        R = R_base.T @ data.xmat[body].reshape(3, 3)  # body axes in the base frame
        origin = R_base.T @ (data.xpos[body] - p_base)
        return spec.body(bare.body(body).name), lambda p: R.T @ (np.asarray(p, dtype=float) - origin)

    def body_of(joint: str):
        """The body the joint moves, and the map of points into its frame."""
        return frame_of(int(bare.jnt_bodyid[bare.joint(joint).id]))

    capsule = mujoco.mjtGeom.mjGEOM_CAPSULE
    bodies = {bare.body(b).name: b for b in range(bare.nbody)}
    for leg_name in LEG_NAMES:
        leg = robot.legs[leg_name]
        hfe, kfe = robot.joint_names[leg_name][1:]
        foot_link = robot.foot_frames.get(leg_name) if robot.foot_frames is not None else None
        # The URDF's foot link (welded to the shank) carries the sphere where it has one, as the
        # URDF's own foot spheres were; the same point either way.
        foot_body, to_foot_body = frame_of(bodies[foot_link]) if foot_link in bodies else body_of(kfe)
        sphere = foot_body.add_geom(
            name=foot_geom_name(leg_name),
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[max(robot.foot_radius_m, 1e-3), 0.0, 0.0],
            pos=to_foot_body(leg.foot_in_base_zero).tolist(),
            rgba=[0.2, 0.2, 0.2, 1.0],
        )
        _robot_contacts(sphere)
        for index, piece in enumerate(leg.capsules):
            body, to_body = body_of(hfe if piece.link == "thigh" else kfe)
            geom = body.add_geom(
                name=capsule_geom_name(leg_name, piece.link, index),
                type=capsule,
                size=[piece.radius_m, 0.0, 0.0],
                fromto=[*to_body(piece.start_in_base_zero), *to_body(piece.end_in_base_zero)],
                rgba=[0.7, 0.7, 0.7, 1.0],
            )
            _robot_contacts(geom)
    trunk = spec.body(robot.base_link).add_geom(
        name=TRUNK_GEOM,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=list(shapes.trunk_center_in_base_m),
        size=list(shapes.trunk_half_size_m),
        rgba=[0.3, 0.3, 0.35, 1.0],
    )
    _robot_contacts(trunk)


def _add_terrain(mujoco, spec, pieces, friction: float, friction_layer: bool) -> None:
    world = spec.worldbody
    for k, piece in enumerate(pieces):
        name = f"{TERRAIN_PREFIX}_{k}"
        shade = 0.55 if k % 2 == 0 else 0.45  # neighbouring treads and stones told apart in renders
        own = getattr(piece, "friction", None) if friction_layer else None
        common = {
            "contype": _TERRAIN_CONTYPE,
            "conaffinity": _TERRAIN_CONAFFINITY,
            "priority": 1,
            "group": TERRAIN_GEOM_GROUP,
            "friction": [friction if own is None else own, 0.005, 0.0001],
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
