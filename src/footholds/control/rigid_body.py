"""The robot's rigid-body model (pinocchio, free-flyer base) and the quantities the WBC reads from it.

The state is a pinocchio pair ``(q, v)`` for ``pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())``:
``q = [base position (world), base quaternion (x, y, z, w), joints in pinocchio's order]`` and
``v = [base linear velocity (base frame), base angular velocity (base frame), joint velocities]``.
The controller's 12-vectors are in :func:`joint_names` order (legs LF, RF, LH, RH, each HAA,
HFE, KFE, by the URDF's names: HyQ's are :data:`JOINT_NAMES`); pinocchio orders HyQ's joints
lf, lh, rf, rh. The two are mapped by joint name, never by position.

The feet are the foot-sphere centres of the robot model (``LegModel.foot_in_base_zero``), which
for some robots are offset from the URDF's foot frames (ANYmal's spheres sit above their frames;
Go2's and Solo-12's feet are meshes): each gets an operational frame of its own on the KFE joint.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import ProblemError, RobotModelError
from ..robot.model import LEG_NAMES, RobotModel

JOINT_NAMES: tuple[str, ...] = tuple(
    f"{leg.lower()}_{joint}_joint" for leg in LEG_NAMES for joint in ("haa", "hfe", "kfe")
)
"""HyQ's 12 actuated joints in the controller's order: ``joint_names(hyq())``."""

FOOT_CENTRE_FRAME = "footholds_{leg}_foot_centre"
"""Name pattern of the frames added at the foot centres."""


def joint_names(robot: RobotModel) -> tuple[str, ...]:
    """Order of every 12-vector of joint positions, velocities and torques:
    :attr:`RobotModel.actuated_joints` (the simulator's order too)."""
    return robot.actuated_joints


@dataclass(frozen=True, eq=False)
class RobotState:
    """What the WBC needs at one instant, computed from ``(q, v)``; world axes unless stated.

    Attributes:
        base_pos_w: Base origin [m].
        R_base_to_world: Base orientation (3, 3).
        base_lin_vel_w: Base-origin velocity [m/s].
        base_ang_vel_w: Base angular velocity ω [rad/s].
        com_w: Whole-body CoM [m].
        com_vel_w: Whole-body CoM velocity [m/s].
        inertia_com_w: Composite rigid-body inertia about the CoM, world axes [kg m²] (pinocchio ``Ig``).
        nonlinear_effects: h(q, v) = Coriolis, centrifugal and gravity terms (18,), pinocchio's
            v order (base rows are a spatial force in the base frame).
        mass_matrix: M(q) (18, 18), symmetric.
        feet_w: Foot-sphere centre positions [m] per leg (rows of ``feet_stacked_w``).
        foot_jacobians_w: Linear foot Jacobians (3, 18), LOCAL_WORLD_ALIGNED: ``ṗ_foot_w = J v``
            (blocks of ``foot_jacobians_stacked_w``).
        joint_pos_rad: Joint positions (12,), :func:`joint_names` order.
        joint_vel_rad_s: Joint velocities (12,), :func:`joint_names` order.
        q: The configuration the state was computed at (19,), quaternion normalized.
        v: The generalized velocity the state was computed at (18,).
        feet_stacked_w: The foot positions (4, 3) [m], rows in ``LEG_NAMES`` order.
        foot_jacobians_stacked_w: The foot Jacobians (4, 3, 18), ``LEG_NAMES`` order.
    """

    base_pos_w: np.ndarray
    R_base_to_world: np.ndarray
    base_lin_vel_w: np.ndarray
    base_ang_vel_w: np.ndarray
    com_w: np.ndarray
    com_vel_w: np.ndarray
    inertia_com_w: np.ndarray
    nonlinear_effects: np.ndarray
    mass_matrix: np.ndarray
    feet_w: Mapping[str, np.ndarray]
    foot_jacobians_w: Mapping[str, np.ndarray]
    joint_pos_rad: np.ndarray
    joint_vel_rad_s: np.ndarray
    q: np.ndarray
    v: np.ndarray
    feet_stacked_w: np.ndarray
    foot_jacobians_stacked_w: np.ndarray


class RigidBodyModel:
    """Pinocchio model of a quadruped read from ``robot.urdf_path``, with the name-based index maps.

    Attributes:
        robot: The :class:`RobotModel` (analytic legs, limits).
        model, data: Pinocchio model and its work data (the data is overwritten by every call).
        mass_kg: Total mass [kg] (``pin.computeTotalMass``).
        gravity_w: Gravity [m/s²] of the pinocchio model.
        joint_names: The 12 joints (:func:`joint_names`), the order of every 12-vector.
        joint_idx_q, joint_idx_v: For each name of ``joint_names``, its index in q and in v.
        leg_idx_v: Per leg, the v indices of its (HAA, HFE, KFE) joints.
        leg_slice: Per leg, its slice of a ``joint_names``-ordered 12-vector.
        foot_frame_ids: Per leg, the pinocchio frame id of its foot: by default a frame added at
            the foot-sphere centre (named :data:`FOOT_CENTRE_FRAME`); with ``foot_frames``, the
            URDF frames named there.
    """

    def __init__(self, robot: RobotModel, foot_frames: Mapping[str, str] | None = None):
        if robot.urdf_path is None:
            raise RobotModelError(
                f"robot {robot.name!r} has no urdf_path; the whole-body controller needs the URDF "
                "(use footholds.robot.load(name) or from_urdf)"
            )
        try:
            import pinocchio as pin  # heavy: imported at the first robot model
        except ImportError as exc:
            raise RobotModelError(
                "the whole-body controller needs pinocchio: pip install pin example-robot-data-loaders"
            ) from exc
        self._pin = pin
        self.robot = robot
        self.model = model = pin.buildModelFromUrdf(robot.urdf_path, pin.JointModelFreeFlyer())
        self.mass_kg = float(pin.computeTotalMass(model))
        self.gravity_w = np.array(model.gravity.linear, dtype=float)
        self.joint_names = names = joint_names(robot)
        missing = [n for n in names if not model.existJointName(n)]
        if missing:
            raise RobotModelError(f"URDF {robot.urdf_path!r} lacks joints {missing}; it has {list(model.names)[1:]}")
        joints = [model.joints[model.getJointId(n)] for n in names]
        if any(j.nq != 1 or j.nv != 1 for j in joints):
            raise RobotModelError(f"every joint of {names} must be 1-dof (revolute)")
        self.joint_idx_q = np.array([j.idx_q for j in joints])
        self.joint_idx_v = np.array([j.idx_v for j in joints])
        self.leg_slice = {leg: slice(3 * k, 3 * k + 3) for k, leg in enumerate(LEG_NAMES)}
        self.leg_idx_v = {leg: self.joint_idx_v[self.leg_slice[leg]] for leg in LEG_NAMES}
        if foot_frames is None:
            frames = self._add_foot_centre_frames(pin)
        else:
            frames = dict(foot_frames)
            for leg in LEG_NAMES:
                if leg not in frames or not model.existFrame(frames[leg]):
                    raise RobotModelError(f"foot frame of leg {leg} ({frames.get(leg)!r}) is not in the URDF")
        self.foot_frame_ids = {leg: model.getFrameId(frames[leg]) for leg in LEG_NAMES}
        self._foot_frames = tuple(self.foot_frame_ids[leg] for leg in LEG_NAMES)
        self.data = model.createData()

    def _add_foot_centre_frames(self, pin) -> dict[str, str]:
        """An operational frame per leg at its foot-sphere centre, fixed to the KFE joint (the
        robot model's ``foot_in_base_zero`` expressed in that joint's frame at q = 0)."""
        model = self.model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        frames = {}
        for leg in LEG_NAMES:
            kfe = model.getJointId(self.robot.joint_names[leg][2])
            offset = data.oMi[kfe].actInv(np.asarray(self.robot.legs[leg].foot_in_base_zero, dtype=float))
            frames[leg] = FOOT_CENTRE_FRAME.format(leg=leg)
            model.addFrame(pin.Frame(frames[leg], kfe, pin.SE3(np.eye(3), offset), pin.FrameType.OP_FRAME))
        return frames

    def configuration(self, base_pos_w, quat_xyzw, joint_pos_rad) -> np.ndarray:
        """q from a base pose and joints in ``joint_names`` order."""
        q = np.zeros(self.model.nq)
        q[:3], q[3:7] = base_pos_w, quat_xyzw
        q[self.joint_idx_q] = joint_pos_rad
        return q

    def velocity(self, base_lin_vel_b, base_ang_vel_b, joint_vel_rad_s) -> np.ndarray:
        """v from base velocities in the base frame and joint velocities in ``joint_names`` order."""
        v = np.zeros(self.model.nv)
        v[:3], v[3:6] = base_lin_vel_b, base_ang_vel_b
        v[self.joint_idx_v] = joint_vel_rad_s
        return v

    def standing_configuration(self) -> np.ndarray:
        """q with the robot's standing joints, base level at ``standing_base_height_m``, at x = y = 0."""
        joints = np.concatenate([self.robot.legs[leg].standing_joints_rad for leg in LEG_NAMES])
        return self.configuration((0.0, 0.0, self.robot.standing_base_height_m), (0.0, 0.0, 0.0, 1.0), joints)

    def standing_joint_inertias_kg_m2(self) -> np.ndarray:
        """The legs' joint-space inertias (HAA, HFE, KFE) [kg m²] at the standing configuration:
        the diagonal of the mass matrix M(q) on each leg's joints, averaged over the four legs.
        Entry j is the inertia the joint's motor accelerates with the base held (its distal
        links about its axis)."""
        pin = self._pin
        mass_matrix = pin.crba(self.model, self.model.createData(), self.standing_configuration())
        return np.mean([np.diag(mass_matrix[np.ix_(cols, cols)]) for cols in self.leg_idx_v.values()], axis=0)

    def check_state(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """``(q, v)`` as float arrays of the model's sizes, finite, quaternion normalized (q a copy)."""
        q = np.array(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if q.shape != (self.model.nq,) or v.shape != (self.model.nv,):
            raise ProblemError(
                "state", f"q must have shape ({self.model.nq},) and v ({self.model.nv},), got {q.shape} and {v.shape}"
            )
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            raise ProblemError("state", "q and v must be finite")
        quat = q[3:7]
        norm = math.sqrt(float(quat @ quat))
        if not 0.5 < norm < 2.0:
            raise ProblemError("state", f"q[3:7] must be a unit quaternion (x, y, z, w), got norm {norm:.3g}")
        quat /= norm
        return q, v

    def evaluate(self, q, v) -> RobotState:
        """Every quantity of :class:`RobotState` at ``(q, v)`` (one ``computeAllTerms`` pass)."""
        pin, model, data = self._pin, self.model, self.data
        q, v = self.check_state(q, v)
        pin.computeAllTerms(model, data, q, v)  # FK, joint Jacobians, M, h, CoM, vcom, Ig
        pin.updateFramePlacements(model, data)
        rotation = data.oMi[1].rotation.copy()
        placements, frame = data.oMf, pin.LOCAL_WORLD_ALIGNED
        feet = np.array([placements[fid].translation for fid in self._foot_frames])
        jacobians = np.array([pin.getFrameJacobian(model, data, fid, frame)[:3] for fid in self._foot_frames])
        # computeAllTerms fills both triangles of M in pinocchio 3 (crba alone fills the upper
        # one); tests/unit/control/test_rigid_body.py checks the symmetry.
        mass_matrix = data.M.copy()
        return RobotState(
            base_pos_w=q[:3].copy(),
            R_base_to_world=rotation,
            base_lin_vel_w=rotation @ v[:3],
            base_ang_vel_w=rotation @ v[3:6],
            com_w=data.com[0].copy(),
            com_vel_w=data.vcom[0].copy(),
            inertia_com_w=data.Ig.inertia.copy(),
            nonlinear_effects=data.nle.copy(),
            mass_matrix=mass_matrix,
            feet_w=dict(zip(LEG_NAMES, feet)),
            foot_jacobians_w=dict(zip(LEG_NAMES, jacobians)),
            joint_pos_rad=q[self.joint_idx_q],
            joint_vel_rad_s=v[self.joint_idx_v],
            q=q,
            v=v.copy(),
            feet_stacked_w=feet,
            foot_jacobians_stacked_w=jacobians,
        )

    def feet_drift_acceleration_w(self, state: RobotState) -> dict[str, np.ndarray]:
        """J̇ v of every foot at ``state`` [m/s²] (classical acceleration at v̇ = 0), world axes.

        Re-runs the forward kinematics with v̇ = 0; the other fields of ``data`` are untouched.
        """
        pin = self._pin
        pin.forwardKinematics(self.model, self.data, state.q, state.v, np.zeros(self.model.nv))
        return {
            leg: np.array(pin.getFrameClassicalAcceleration(self.model, self.data, fid, pin.LOCAL_WORLD_ALIGNED).linear)
            for leg, fid in self.foot_frame_ids.items()
        }
