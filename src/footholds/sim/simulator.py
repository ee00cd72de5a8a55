"""Stepping a quadruped in MuJoCo with joint torques, and reading its state in the planner's conventions.

:class:`QuadrupedSim` (alias :data:`HyqSim`) owns one ``MjModel``/``MjData`` pair from
:func:`~footholds.sim.model.build_model`. :meth:`QuadrupedSim.state` returns a :class:`SimState`
whose every quantity belongs to the same instant: after stepping, MuJoCo's derived quantities
(body poses, contacts, forces) still describe the start of the last step, so ``state()`` first
runs ``mj_forward`` at the current ``qpos, qvel`` (once per change of state). The contact forces
it reports are therefore those of the current configuration under the last commanded torques.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import ProblemError
from ..feasibility.model.dynamics import rotation_zyx
from ..robot.model import LEG_NAMES, RobotModel
from ..validation import array, number, read_only
from .model import (
    FREE_JOINT,
    SimulatorError,
    build_model,
    foot_geom_name,
    import_mujoco,
    joint_names,
    motor_name,
)
from .terrain_geometry import TerrainLike

# Geom roles besides a leg index 0..3 for the foot spheres: terrain, leg capsules, trunk.
_TERRAIN, _OTHER, _TRUNK = -1, len(LEG_NAMES), len(LEG_NAMES) + 1


@dataclass(frozen=True)
class SimState:
    """The robot at time ``t_s``, world frame unless stated (arrays read-only).

    Attributes:
        t_s: Simulated time [s].
        base_pos_w: Base origin (the URDF root link's frame, ``robot.base_link``) [m], (3,).
        base_quat_wxyz: Base orientation, unit quaternion (w, x, y, z), (4,).
        base_rpy: ZYX Euler angles (roll, pitch, yaw) [rad] with R = Rz Ry Rx, as
            :func:`footholds.feasibility.model.dynamics.rotation_zyx`; pitch in [-pi/2, pi/2].
        base_lin_vel_w: Velocity of the base origin [m/s], (3,).
        base_ang_vel_w: Angular velocity of the base [rad/s], world frame, (3,).
        joint_pos, joint_vel: (12,) in the simulator's ``joint_names`` order [rad], [rad/s].
        com_w, com_vel_w: Whole-body centre of mass [m] and its velocity [m/s].
        foot_pos_w: Foot sphere centre [m] per leg.
        foot_contact: Whether the leg's foot sphere touches the terrain.
        foot_force_w: Force of the terrain on the foot [N] (sum over its contacts; zero in swing).
        trunk_contact: The trunk touches the terrain: a fall.
        leg_contact: A leg capsule (upper leg, shin) touches the terrain: a shin or knee
            hitting an edge.
    """

    t_s: float
    base_pos_w: np.ndarray
    base_quat_wxyz: np.ndarray
    base_rpy: np.ndarray
    base_lin_vel_w: np.ndarray
    base_ang_vel_w: np.ndarray
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    com_w: np.ndarray
    com_vel_w: np.ndarray
    foot_pos_w: Mapping[str, np.ndarray]
    foot_contact: Mapping[str, bool]
    foot_force_w: Mapping[str, np.ndarray]
    trunk_contact: bool
    leg_contact: bool = False

    def __post_init__(self) -> None:
        for field, size in _VECTOR_SIZES.items():
            object.__setattr__(self, field, _read_only(getattr(self, field), field, (size,)))
        for field in ("foot_pos_w", "foot_force_w"):
            per_leg = getattr(self, field)
            per_leg = {leg: _read_only(per_leg[leg], f"{field}[{leg!r}]", (3,)) for leg in LEG_NAMES}
            object.__setattr__(self, field, MappingProxyType(per_leg))
        object.__setattr__(
            self, "foot_contact", MappingProxyType({leg: bool(self.foot_contact[leg]) for leg in LEG_NAMES})
        )
        object.__setattr__(self, "t_s", float(self.t_s))
        object.__setattr__(self, "trunk_contact", bool(self.trunk_contact))
        object.__setattr__(self, "leg_contact", bool(self.leg_contact))

    @classmethod
    def _trusted(cls, **fields) -> SimState:
        """A state from read-only arrays, per-leg read-only mappings and plain bools the
        simulator made itself: no checks, no copies (what :meth:`QuadrupedSim.state` builds at
        every control step)."""
        state = object.__new__(cls)
        for name, value in fields.items():
            object.__setattr__(state, name, value)
        return state

    @property
    def R_base_to_world(self) -> np.ndarray:
        """Rotation matrix of the base, (3, 3), from the quaternion (no gimbal lock)."""
        return matrix_from_quat_wxyz(self.base_quat_wxyz)


_VECTOR_SIZES = {
    "base_pos_w": 3,
    "base_quat_wxyz": 4,
    "base_rpy": 3,
    "base_lin_vel_w": 3,
    "base_ang_vel_w": 3,
    "joint_pos": 12,
    "joint_vel": 12,
    "com_w": 3,
    "com_vel_w": 3,
}


def _read_only(value, field: str, shape: tuple[int, ...]) -> np.ndarray:
    """A read-only float array of ``shape``: ``value`` itself if it already is one that owns its
    data (what :meth:`QuadrupedSim.state` passes, so the 1 kHz loop copies nothing twice), else a copy."""
    if not (
        isinstance(value, np.ndarray)
        and value.dtype == np.float64
        and value.flags.owndata
        and not value.flags.writeable
    ):
        value = np.array(value, dtype=float)
        value.setflags(write=False)
    if value.shape != shape:
        raise ProblemError(field, f"must have shape {shape}, got {value.shape}")
    return value


def matrix_from_quat_wxyz(quat_wxyz) -> np.ndarray:
    """The rotation matrix (3, 3) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = quat_wxyz
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rpy_from_matrix(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) [rad] with R = Rz(yaw) Ry(pitch) Rx(roll), the inverse of ``rotation_zyx``
    (pitch in [-pi/2, pi/2])."""
    return np.array(_rpy_from_rows(np.asarray(R, dtype=float).ravel().tolist()))


def _rpy_from_rows(R: list[float]) -> tuple[float, float, float]:
    """:func:`rpy_from_matrix` of the 9 entries of R, row by row."""
    r00, r10, r20, r21, r22 = R[0], R[3], R[6], R[7], R[8]
    pitch = math.asin(min(1.0, max(-1.0, -r20)))
    return math.atan2(r21, r22), pitch, math.atan2(r10, r00)


class QuadrupedSim:
    """A quadruped in MuJoCo on a terrain, driven by joint torques (see the module docstring).

    Attributes:
        robot: The robot model the simulator was built from.
        terrain: The terrain.
        model, data: The ``mujoco.MjModel`` and ``mujoco.MjData``.
        joint_names: The 12 actuated joints (:func:`~footholds.sim.model.joint_names`): the
            order of every 12-vector (torques, joint positions and velocities).
        torque_limit_nm: Per-joint torque bound [N m], (12,) in ``joint_names`` order.
        push_body: The body pushes act on: the heaviest of the bodies welded to the base (HyQ's
            trunk).
    """

    def __init__(
        self,
        robot: RobotModel,
        terrain: TerrainLike,
        *,
        timestep_s: float = 0.001,
        friction: float = 0.8,
        render: bool = False,
        friction_layer: bool = True,
    ):
        """Build the model (:func:`~footholds.sim.model.build_model`) and reset to standing at x = y = 0.

        ``render=True`` creates the offscreen renderer now (so a missing GL backend fails here
        rather than at the first :meth:`render_frame`; set ``MUJOCO_GL=egl`` headless).
        ``friction`` holds where the terrain has no friction layer, or everywhere with
        ``friction_layer=False`` (see :func:`~footholds.sim.model.build_model`).
        """
        self._mujoco = mujoco = import_mujoco()
        self.robot, self.terrain = robot, terrain
        self.model = build_model(
            robot, terrain, timestep_s=timestep_s, friction=friction, friction_layer=friction_layer
        )
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.joint_names = joint_names(robot)
        joint_ids = [m.joint(name).id for name in self.joint_names]
        self._qpos_index = np.array([m.jnt_qposadr[j] for j in joint_ids])
        self._qvel_index = np.array([m.jnt_dofadr[j] for j in joint_ids])
        free = m.joint(FREE_JOINT).id
        self._free_qpos, self._free_qvel = int(m.jnt_qposadr[free]), int(m.jnt_dofadr[free])
        actuators = [m.actuator(motor_name(name)).id for name in self.joint_names]
        if actuators != list(range(len(self.joint_names))):
            raise SimulatorError(f"actuators must be in joint_names order, found ids {actuators}")
        self.torque_limit_nm = np.concatenate([robot.legs[leg].torque_limit_nm for leg in LEG_NAMES])
        self.torque_limit_nm.setflags(write=False)
        self._lower_torque_nm = -self.torque_limit_nm
        self._base_id = m.body(robot.base_link).id
        welded = np.flatnonzero(m.body_weldid == self._base_id)  # the base and the links fixed to it
        self._push_id = int(welded[np.argmax(m.body_mass[welded])])
        self.push_body = m.body(self._push_id).name
        self._foot_geom = {leg: m.geom(foot_geom_name(leg)).id for leg in LEG_NAMES}
        self._foot_geom_ids = np.array([self._foot_geom[leg] for leg in LEG_NAMES])
        self._pin_layout: tuple[int, int, np.ndarray, np.ndarray] | None = None
        roles = np.where(m.geom_bodyid == 0, _TERRAIN, _OTHER)
        roles[np.isin(m.geom_bodyid, welded)] = _TRUNK
        for k, leg in enumerate(LEG_NAMES):
            roles[self._foot_geom[leg]] = k
        self._geom_role = roles
        self._geom_roles = roles.tolist()
        self._wrench = np.zeros(6)
        self._push_end_s = -np.inf
        self._fresh = False
        self._renderer = None
        if render:
            self._make_renderer(480, 640)
        self.reset((0.0, 0.0, robot.standing_base_height_m + float(np.asarray(terrain.height(0.0, 0.0)))))

    # ---- driving ----------------------------------------------------------------------------

    def reset(self, base_pos_w, base_rpy=(0.0, 0.0, 0.0), joint_pos=None) -> None:
        """Time 0, the base at ``base_pos_w`` [m] with ZYX angles ``base_rpy`` [rad], the joints
        at ``joint_pos`` [rad] (``joint_names`` order; default the robot's standing pose), all
        velocities, torques and pushes zero."""
        mujoco, m, d = self._mujoco, self.model, self.data
        base_pos_w = array(base_pos_w, "base_pos_w", (3,))
        base_rpy = array(base_rpy, "base_rpy", (3,))
        if joint_pos is None:
            joint_pos = np.concatenate([self.robot.legs[leg].standing_joints_rad for leg in LEG_NAMES])
        joint_pos = array(joint_pos, "joint_pos", (12,))
        mujoco.mj_resetData(m, d)
        quat_wxyz = np.zeros(4)
        mujoco.mju_mat2Quat(quat_wxyz, rotation_zyx(base_rpy).ravel())
        d.qpos[self._free_qpos : self._free_qpos + 7] = np.concatenate([base_pos_w, quat_wxyz])
        d.qpos[self._qpos_index] = joint_pos
        self._push_end_s = -np.inf
        mujoco.mj_forward(m, d)
        self._fresh = True

    def step(self, torques, n: int = 1) -> None:
        """Apply joint ``torques`` [N m] (``joint_names`` order, clipped to the robot's limits,
        +-150 N m for HyQ) and advance ``n`` physics steps with them held."""
        if not (
            isinstance(torques, np.ndarray)
            and torques.dtype == np.float64
            and torques.shape == (12,)
            and np.isfinite(torques).all()
        ):
            torques = array(torques, "torques", (12,))  # checks what it is given, names the error
        if type(n) is not int or n < 1:
            n = number(n, "n", low=1, integer=True)
        mujoco, m, d = self._mujoco, self.model, self.data
        np.clip(torques, self._lower_torque_nm, self.torque_limit_nm, out=d.ctrl)
        while n > 0:
            if math.isfinite(self._push_end_s):
                steps = max(1, int(np.ceil((self._push_end_s - d.time) / m.opt.timestep - 1e-6)))
                k = min(n, steps)
                mujoco.mj_step(m, d, k)
                if d.time >= self._push_end_s - 1e-6 * m.opt.timestep:
                    d.xfrc_applied[self._push_id, :] = 0.0
                    self._push_end_s = -np.inf
            else:
                k = n
                mujoco.mj_step(m, d, k)
            n -= k
        self._fresh = False

    def apply_push(self, force_w, duration_s: float) -> None:
        """Push :attr:`push_body` (at its centre of mass) with ``force_w`` [N], world frame, for the next
        ``duration_s`` [s] of stepping (rounded up to whole physics steps); replaces any push."""
        force_w = array(force_w, "force_w", (3,))
        duration_s = number(duration_s, "duration_s", low=0.0, low_open=True, high=1e6)
        self.data.xfrc_applied[self._push_id, :] = np.concatenate([force_w, np.zeros(3)])
        self._push_end_s = self.data.time + duration_s
        self._fresh = False

    def forward(self) -> None:
        """Recompute MuJoCo's derived quantities now: call after writing ``data`` (e.g. ``qvel``) directly."""
        self._mujoco.mj_forward(self.model, self.data)
        self._fresh = True

    # ---- reading ----------------------------------------------------------------------------

    def state(self) -> SimState:
        """The current :class:`SimState` (runs ``mj_forward`` first if the state has changed)."""
        mujoco, m, d = self._mujoco, self.model, self.data
        if not self._fresh:
            mujoco.mj_forward(m, d)
            self._fresh = True
        mujoco.mj_subtreeVel(m, d)
        # Few numpy calls (each costs microseconds at the control rate): one copy of qpos and of
        # qvel, the vectors read-only views of them; 3-vectors in Python floats.
        qpos, qvel = read_only(d.qpos.copy()), read_only(d.qvel.copy())
        base, fq, fv = self._base_id, self._free_qpos, self._free_qvel
        R = d.xmat[base].tolist()  # row-major 3 x 3
        wx, wy, wz = qvel[fv + 3 : fv + 6].tolist()  # base frame
        touching, forces, trunk_contact, leg_contact = self._contacts()
        quat = qpos[fq + 3 : fq + 7]
        feet = read_only(d.geom_xpos[self._foot_geom_ids])
        com = read_only(np.concatenate([d.subtree_com[base], d.subtree_linvel[base]]))
        return SimState._trusted(
            t_s=float(d.time),
            base_pos_w=qpos[fq : fq + 3],
            base_quat_wxyz=read_only(quat / math.sqrt(quat @ quat)),
            base_rpy=read_only(np.array(_rpy_from_rows(R))),
            base_lin_vel_w=qvel[fv : fv + 3],
            base_ang_vel_w=read_only(
                np.array(
                    [
                        R[0] * wx + R[1] * wy + R[2] * wz,
                        R[3] * wx + R[4] * wy + R[5] * wz,
                        R[6] * wx + R[7] * wy + R[8] * wz,
                    ]
                )
            ),
            joint_pos=read_only(qpos[self._qpos_index]),
            joint_vel=read_only(qvel[self._qvel_index]),
            com_w=com[:3],
            com_vel_w=com[3:],
            foot_pos_w=MappingProxyType(dict(zip(LEG_NAMES, feet))),
            foot_contact=MappingProxyType(dict(zip(LEG_NAMES, touching))),
            foot_force_w=MappingProxyType(dict(zip(LEG_NAMES, forces))),
            trunk_contact=trunk_contact,
            leg_contact=leg_contact,
        )

    def _contacts(self) -> tuple[list[bool], np.ndarray, bool, bool]:
        """(foot touching per leg, terrain force on each foot (4, 3) [N] world frame, read-only,
        trunk contact, leg contact) from MuJoCo's current contacts (a handful: Python floats)."""
        mujoco, m, d = self._mujoco, self.model, self.data
        touching = [False] * len(LEG_NAMES)
        forces = [[0.0, 0.0, 0.0] for _ in LEG_NAMES]
        trunk_contact = leg_contact = False
        if d.ncon:
            contact = d.contact  # one view: each attribute access of d.contact builds a new one
            roles, wrench = self._geom_roles, self._wrench
            frames = None
            for i, (geom1, geom2) in enumerate(contact.geom.tolist()):
                role1, role2 = roles[geom1], roles[geom2]
                if (role1 == _TERRAIN) == (role2 == _TERRAIN):
                    continue  # not between the terrain and the robot
                role = role2 if role1 == _TERRAIN else role1
                if role == _TRUNK:
                    trunk_contact = True
                elif role == _OTHER:
                    leg_contact = True
                else:
                    frames = contact.frame.tolist() if frames is None else frames
                    mujoco.mj_contactForce(m, d, i, wrench)
                    # The contact frame's first row is the normal, from geom1 to geom2; the force
                    # mj_contactForce returns is the one geom1 exerts on geom2, in that frame.
                    f0, f1, f2 = wrench[:3].tolist()
                    frame = frames[i]
                    sign = 1.0 if role1 == _TERRAIN else -1.0
                    total = forces[role]
                    for axis in range(3):
                        total[axis] += sign * (frame[axis] * f0 + frame[3 + axis] * f1 + frame[6 + axis] * f2)
                    touching[role] = True
        return touching, read_only(np.array(forces)), trunk_contact, leg_contact

    def pinocchio_state(self, state: SimState | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) of ``state`` (default: the current one) for the pinocchio model
        ``pin.buildModelFromUrdf(robot.urdf_path, pin.JointModelFreeFlyer())``.

        q = [base position [m], quaternion (x, y, z, w), joints in pinocchio's order], v =
        [base linear velocity [m/s] and angular velocity [rad/s], both in the BASE frame,
        joint velocities]: pinocchio's free-flyer convention. Joints are placed by name.
        """
        state = self.state() if state is None else state
        if self._pin_layout is None:
            self._pin_layout = _pinocchio_layout(self.robot.urdf_path, self.joint_names)
        nq, nv, q_index, v_index = self._pin_layout
        R_transposed = state.R_base_to_world.T
        quat = state.base_quat_wxyz
        q, v = np.empty(nq), np.empty(nv)
        q[:3], q[3:6], q[6] = state.base_pos_w, quat[1:], quat[0]
        q[q_index] = state.joint_pos
        v[:3], v[3:6] = R_transposed @ state.base_lin_vel_w, R_transposed @ state.base_ang_vel_w
        v[v_index] = state.joint_vel
        return q, v

    def render_frame(
        self,
        width: int = 640,
        height: int = 480,
        *,
        distance_m: float = 2.5,
        azimuth_deg: float = 135.0,
        elevation_deg: float = -20.0,
    ) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 from a camera looking at the base.

        Offscreen: set ``MUJOCO_GL=egl`` (or ``osmesa``) before importing mujoco when there is
        no display.
        """
        mujoco = self._mujoco
        if self._renderer is None or (self._renderer.height, self._renderer.width) != (height, width):
            self._make_renderer(height, width)
        if not self._fresh:
            self.forward()
        camera = mujoco.MjvCamera()
        camera.lookat[:] = self.data.xpos[self._base_id]
        camera.distance, camera.azimuth, camera.elevation = distance_m, azimuth_deg, elevation_deg
        self._renderer.update_scene(self.data, camera=camera)
        return self._renderer.render()

    def _make_renderer(self, height: int, width: int) -> None:
        if self._renderer is not None:
            self._renderer.close()
        self.model.vis.global_.offwidth = max(self.model.vis.global_.offwidth, width)
        self.model.vis.global_.offheight = max(self.model.vis.global_.offheight, height)
        try:
            self._renderer = self._mujoco.Renderer(self.model, height=height, width=width)
        except Exception as exc:  # GL backends raise many kinds of errors
            raise SimulatorError(
                f"cannot create MuJoCo's offscreen renderer ({exc}); headless, set MUJOCO_GL=egl "
                "before importing mujoco"
            ) from exc


@functools.lru_cache(maxsize=16)
def _pinocchio_layout(urdf_path: str, names: tuple[str, ...]) -> tuple[int, int, np.ndarray, np.ndarray]:
    """(nq, nv, q indices, v indices) of the joints ``names`` in pinocchio's free-flyer model."""
    import pinocchio as pin  # heavy: imported at the first robot model

    model = pin.buildModelFromUrdf(urdf_path, pin.JointModelFreeFlyer())
    if missing := [name for name in names if not model.existJointName(name)]:
        raise SimulatorError(f"pinocchio's model of {urdf_path!r} lacks the joints {missing}")
    joints = [model.joints[model.getJointId(name)] for name in names]
    q_index, v_index = np.array([j.idx_q for j in joints]), np.array([j.idx_v for j in joints])
    q_index.setflags(write=False)
    v_index.setflags(write=False)
    return model.nq, model.nv, q_index, v_index


HyqSim = QuadrupedSim
"""The simulator's former name, from when it knew HyQ only: the same class."""
