"""The whole-body controller (in the spirit of Focchi et al. 2016): GRF QP for stance, impedance for swing.

One call of :meth:`WholeBodyController.compute` maps the state ``(q, v)`` (pinocchio free-flyer
convention, :mod:`.rigid_body`), the stance flags, the base reference and the swing targets to
12 joint torques:

1. the desired centroidal wrench ``w_des`` (:mod:`.wrench`): CoM and orientation PD plus the
   references' feed-forward;
2. the stance forces from the QP of :mod:`.grf` (friction pyramids, normal bounds, joint-torque
   limits), mapped to stance torques ``τ_i = h_i(q, v) − J_iᵀ f_i``;
3. swing torques from IK + joint impedance (:mod:`.swing_leg`).

Simplification (documented, as in many SRBD-based WBCs): the stance torques compensate the
leg's rows of h(q, v) = C(q, v) v + g(q) and map the forces through the contact Jacobian, but
neglect the inertial term ``M_leg,· v̇`` of the desired motion; the base wrench the forces
produce is what the QP tracked. With v = 0 and an achieved wrench this is exact static
equilibrium: ``h(q, 0) = Sᵀ τ + Σ J_iᵀ f_i`` (the base rows hold up to the QP's wrench error).

If the QP fails, the forces fall back to :func:`~.grf.gravity_sharing_forces` and the status
says so; every torque is finally clipped to its limit (and the clipped joints are reported).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import ProblemError
from ..feasibility.status import Status
from ..robot.model import LEG_NAMES, RobotModel
from .grf import ForceQpWorkspace, gravity_sharing_forces
from .rigid_body import RigidBodyModel, RobotState
from .setpoints import BaseReference, SwingTarget
from .settings import WbcSettings, resolve_qp_solver
from .swing_leg import damped_solve, swing_joint_reference
from .wrench import desired_wrench_w

_UP_W = np.array([0.0, 0.0, 1.0])
_CLIP_REPORT_TOL_NM = 1e-6
"""Clipping by less than this is rounding on an active torque constraint of the QP, not saturation."""


@dataclass(frozen=True, eq=False)
class ControlOutput:
    """One control step's torques and diagnostics.

    Attributes:
        torques: (12,) joint torques [N m], in the order of the rigid-body model's ``joint_names``,
            within ±max_torque.
        forces_w: Stance-foot ground reaction forces [N], world frame, keyed by leg.
        status: "optimal" (QP solved), "no_stance" (no foot on the ground: swing control
            only), or "fallback_gravity_sharing (qp: <why>)" when the QP failed.
        desired_wrench_w: (6,) w_des the QP tracked: force [N], moment about the CoM [N m].
        achieved_wrench_w: (6,) ``A f`` of the forces applied.
        swing_joint_targets: q_des (3,) [rad] per swing leg (HAA, HFE, KFE).
        swing_joint_vel_targets: q̇_des (3,) [rad/s] per swing leg.
        clamped_swing_legs: Swing legs whose target was out of reach (see :mod:`.swing_leg`).
        saturated_joints: Names of the joints whose torque was clipped to the limit (by more than
            1e-6 N m: the QP keeps stance torques within the limits, so these are swing joints
            or a fallback).
        qp_solver: Backend used.
        qp_time_s: Wall time of the QP backend [s] (0 without stance).
        compute_time_s: Wall time of the whole :meth:`WholeBodyController.compute` call [s].
        swing_time_s: Wall time of its swing-leg part (inverse kinematics, joint impedance) [s].
        inverse_kinematics_time_s: The part of ``swing_time_s`` spent in the swing legs'
            inverse kinematics [s].
    """

    torques: np.ndarray
    forces_w: Mapping[str, np.ndarray]
    status: str
    desired_wrench_w: np.ndarray
    achieved_wrench_w: np.ndarray
    swing_joint_targets: Mapping[str, np.ndarray]
    swing_joint_vel_targets: Mapping[str, np.ndarray]
    clamped_swing_legs: tuple[str, ...]
    saturated_joints: tuple[str, ...]
    qp_solver: str
    qp_time_s: float
    compute_time_s: float
    swing_time_s: float = 0.0
    inverse_kinematics_time_s: float = 0.0

    @property
    def wrench_error_w(self) -> np.ndarray:
        """achieved − desired wrench (6,) [N, N m]: nonzero where the QP saturated."""
        return self.achieved_wrench_w - self.desired_wrench_w

    @property
    def is_optimal(self) -> bool:
        return self.status == Status.OPTIMAL


class WholeBodyController:
    """Stance forces by QP, swing legs by impedance; see the module docstring.

    Args:
        robot: Robot with a URDF (``robot.urdf_path``; e.g. :func:`footholds.robot.load`): pinocchio
            is loaded from it with a free-flyer base.
        settings: Gains and limits (default :meth:`WbcSettings.for_robot`, HyQ's: :class:`WbcSettings`).

    Attributes:
        rigid_body: The pinocchio model and the joint-name maps.
        torque_limits_nm: (12,) per-joint limits, ``rigid_body.joint_names`` order: the lower of
            ``settings.max_torque_nm`` and the robot's own limit.
        qp_solver: The resolved qpsolvers backend.

    The controller keeps no state between calls: only pinocchio's work data and the force QP's
    buffers (:class:`~.grf.ForceQpWorkspace`), overwritten by every call.
    """

    def __init__(self, robot: RobotModel, settings: WbcSettings | None = None):
        self.robot = robot
        self.settings = WbcSettings.for_robot(robot) if settings is None else settings
        if not isinstance(self.settings, WbcSettings):
            raise ProblemError("settings", f"must be a WbcSettings, got {type(self.settings).__name__}")
        self.rigid_body = RigidBodyModel(robot)
        self.qp_solver = resolve_qp_solver(self.settings.qp_solver)
        own_limits = np.concatenate([robot.legs[leg].torque_limit_nm for leg in LEG_NAMES])
        self.torque_limits_nm = np.minimum(own_limits, self.settings.max_torque_nm)
        self.torque_limits_nm.setflags(write=False)
        self._swing_legs = {leg: robot.legs[leg] for leg in LEG_NAMES}
        rb = self.rigid_body
        self._weight_n = rb.mass_kg * float(np.linalg.norm(rb.gravity_w))
        self._force_qp = ForceQpWorkspace(self.settings, self._weight_n, self.qp_solver)
        self._leg_columns = np.array([rb.leg_idx_v[leg] for leg in LEG_NAMES])  # (4, 3) v indices
        self._leg_limits_nm = self.torque_limits_nm.reshape(len(LEG_NAMES), 3)
        self._stance_rows: dict[tuple[str, ...], _StanceRows] = {}
        self._report_limits_nm = self.torque_limits_nm + _CLIP_REPORT_TOL_NM

    def compute(
        self,
        q,
        v,
        stance: Mapping[str, bool],
        reference: BaseReference,
        swing: Mapping[str, SwingTarget] | None = None,
        normals_w: Mapping[str, np.ndarray] | None = None,
        frictions: Mapping[str, float] | None = None,
    ) -> ControlOutput:
        """Joint torques for the state ``(q, v)``.

        Args:
            q, v: Pinocchio free-flyer state (module :mod:`.rigid_body`).
            stance: For every leg of ``LEG_NAMES``, True if its foot is on the ground.
            reference: CoM and orientation reference with feed-forward.
            swing: A :class:`SwingTarget` for every leg that is not in stance.
            normals_w: Terrain normal under stance feet (world frame); +z for a leg not given.
            frictions: Pyramid coefficient of the ground under stance feet (a friction layer);
                ``settings.friction`` for a leg not given.

        Raises:
            ProblemError: a leg missing from ``stance``, a swing leg without a target, or a bad state.
        """
        start = time.perf_counter()
        stance_legs, swing_legs = self._split_legs(stance, swing)
        state = self.rigid_body.evaluate(q, v)
        wrench = desired_wrench_w(state, reference, self.settings, self.rigid_body.mass_kg, self.rigid_body.gravity_w)
        torques = np.zeros(12)
        forces, status, achieved, qp_time = self._stance(state, stance_legs, wrench, normals_w, frictions, torques)
        swing_start = time.perf_counter()
        targets, vel_targets, clamped, ik_time = self._swing(state, swing_legs, swing, torques)
        swing_time = time.perf_counter() - swing_start
        saturated = np.flatnonzero(np.abs(torques) > self._report_limits_nm)
        torques = np.clip(torques, -self.torque_limits_nm, self.torque_limits_nm)
        for array in (torques, wrench, achieved, *forces.values(), *targets.values(), *vel_targets.values()):
            array.setflags(write=False)
        return ControlOutput(
            torques=torques,
            forces_w=MappingProxyType(forces),
            status=status,
            desired_wrench_w=wrench,
            achieved_wrench_w=achieved,
            swing_joint_targets=MappingProxyType(targets),
            swing_joint_vel_targets=MappingProxyType(vel_targets),
            clamped_swing_legs=tuple(clamped),
            saturated_joints=tuple(self.rigid_body.joint_names[j] for j in saturated),
            qp_solver=self.qp_solver,
            qp_time_s=qp_time,
            compute_time_s=time.perf_counter() - start,
            swing_time_s=swing_time,
            inverse_kinematics_time_s=ik_time,
        )

    def _split_legs(self, stance, swing) -> tuple[list[str], list[str]]:
        missing = [leg for leg in LEG_NAMES if leg not in stance]
        unknown = [leg for leg in stance if leg not in LEG_NAMES]
        if missing or unknown:
            raise ProblemError(
                "stance", f"must have a bool for exactly the legs {LEG_NAMES}; missing {missing}, unknown {unknown}"
            )
        stance_legs = [leg for leg in LEG_NAMES if stance[leg]]
        swing_legs = [leg for leg in LEG_NAMES if not stance[leg]]
        without = [leg for leg in swing_legs if swing is None or leg not in swing]
        if without:
            raise ProblemError("swing", f"legs {without} are not in stance and have no SwingTarget")
        return stance_legs, swing_legs

    def _stance(self, state: RobotState, legs: list[str], wrench, normals_w, frictions, torques):
        """Solve the force QP, write the stance torques; (forces, status, achieved wrench, qp time)."""
        if not legs:
            return {}, "no_stance", np.zeros(6), 0.0
        stance = tuple(legs)
        rows = self._stance_rows.get(stance)
        if rows is None:
            rows = self._stance_rows[stance] = _StanceRows.of(
                stance, self._leg_columns, self._leg_limits_nm, self.rigid_body.model.nv
            )
        if normals_w is None:
            normals = rows.up_normals
        else:
            normals = np.array([_unit_normal(normals_w, leg) for leg in legs])
        rel = state.feet_stacked_w[rows.legs] - state.com_w
        jacobians = state.foot_jacobians_stacked_w.take(rows.jacobian_index)  # (k, 3 axes, 3 joints)
        bias = state.nonlinear_effects[rows.columns]
        mus = None if frictions is None else [frictions.get(leg, self.settings.friction) for leg in legs]
        problem = self._force_qp.build(stance, rel, normals, jacobians, bias, rows.limits_nm, wrench, mus)
        solution = self._force_qp.solve(problem)
        if solution.forces_w is not None:
            forces, status = solution.forces_w, Status.OPTIMAL
        else:
            forces = gravity_sharing_forces(rel, self._weight_n, self.settings)
            status = f"fallback_gravity_sharing (qp: {solution.status})"
        torques[rows.torque_index] = bias - (forces[:, None, :] @ jacobians)[:, 0]  # h_i − J_iᵀ f_i
        achieved = problem.contact_map_w @ forces.reshape(-1)
        forces.setflags(write=False)
        return dict(zip(legs, forces)), status, achieved, solution.solve_time_s

    def _swing(self, state: RobotState, legs: list[str], swing, torques):
        """Write the swing torques; (q_des per leg, q̇_des per leg, clamped legs, inverse
        kinematics time [s])."""
        rb, s = self.rigid_body, self.settings
        targets, vel_targets, clamped, ik_time = {}, {}, [], 0.0
        needs_drift = any(swing[leg].foot_acc_w is not None for leg in legs)
        drift_w = rb.feet_drift_acceleration_w(state) if needs_drift else {}
        for leg in legs:
            target, cols, part = swing[leg], rb.leg_idx_v[leg], rb.leg_slice[leg]
            jacobian = state.foot_jacobians_w[leg]
            ref = swing_joint_reference(
                self._swing_legs[leg],
                target,
                state.base_pos_w,
                state.R_base_to_world,
                state.joint_pos_rad[part],
                jacobian,
                cols,
                state.v,
                s.swing_velocity_damping_m,
            )
            tau = (
                s.swing_kp * (ref.joints_rad - state.joint_pos_rad[part])
                + s.swing_kd * (ref.joint_vel_rad_s - state.joint_vel_rad_s[part])
                + state.nonlinear_effects[cols]
            )
            if target.foot_acc_w is not None and not ref.clamped:
                foot_acc_w = target.foot_acc_w - drift_w[leg]
                joint_acc = damped_solve(jacobian[:, cols], foot_acc_w, s.swing_velocity_damping_m)
                tau = tau + state.mass_matrix[np.ix_(cols, cols)] @ joint_acc
            torques[part] = tau
            targets[leg], vel_targets[leg] = ref.joints_rad, ref.joint_vel_rad_s
            ik_time += ref.inverse_kinematics_time_s
            if ref.clamped:
                clamped.append(leg)
        return targets, vel_targets, clamped, ik_time


@dataclass(frozen=True, eq=False)
class _StanceRows:
    """Where one set of stance legs sits in the controller's arrays (computed once per set).

    Attributes:
        legs: The legs' rows in ``LEG_NAMES`` order (k,).
        columns: Their joints' v indices (k, 3).
        jacobian_index: Flat indices into the stacked foot Jacobians (4, 3, nv) of each leg's
            block on its own joints (k, 3, 3).
        torque_index: Their entries of the 12 joint torques (k, 3).
        limits_nm: Their joints' torque limits (k, 3) [N m].
        up_normals: +z for every leg (k, 3), the default normals.
    """

    legs: np.ndarray
    columns: np.ndarray
    jacobian_index: np.ndarray
    torque_index: np.ndarray
    limits_nm: np.ndarray
    up_normals: np.ndarray

    @classmethod
    def of(cls, stance: tuple[str, ...], leg_columns: np.ndarray, leg_limits_nm: np.ndarray, nv: int) -> _StanceRows:
        legs = np.array([LEG_NAMES.index(leg) for leg in stance])
        columns = leg_columns[legs]
        axes = np.arange(3)
        jacobian_index = (legs[:, None, None] * 3 + axes[None, :, None]) * nv + columns[:, None, :]
        torque_index = 3 * legs[:, None] + axes
        return cls(legs, columns, jacobian_index, torque_index, leg_limits_nm[legs], np.tile(_UP_W, (len(stance), 1)))


def _unit_normal(normals_w, leg: str) -> np.ndarray:
    if normals_w is None or leg not in normals_w:
        return _UP_W
    n = np.asarray(normals_w[leg], dtype=float)
    norm = float(np.linalg.norm(n)) if n.shape == (3,) else 0.0
    if not (np.isfinite(norm) and norm > 1e-9):
        raise ProblemError(f"normals_w[{leg!r}]", f"must be a nonzero 3-vector, got {normals_w[leg]!r}")
    return n / norm
