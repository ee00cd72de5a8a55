"""The control block: whole-body controller (force QP, stance and swing torques) and swing curves.

Independent checks use pinocchio directly (rnea, computeFrameJacobian, framesForwardKinematics)
rather than the controller's own RobotState, so a wrong joint map or sign shows up.
"""

import numpy as np
import pinocchio as pin
import pytest

from footholds.control import (
    JOINT_NAMES,
    BaseReference,
    SwingTarget,
    WbcSettings,
    WholeBodyController,
    swing_trajectory,
)
from footholds.control.grf import build_force_qp, gravity_sharing_forces
from footholds.control.wrench import rotation_log
from footholds.feasibility.model.dynamics import angular_momentum_rate, euler_rate_matrix, friction_pyramid_rows, rotation_zyx
from footholds.robot import LEG_NAMES, hyq
from footholds.terrain import scenario

ALL_STANCE = dict.fromkeys(LEG_NAMES, True)


@pytest.fixture(scope="module")
def wbc():
    return WholeBodyController(hyq())


def _standing(wbc):
    q = wbc.rigid_body.standing_configuration()
    v = np.zeros(wbc.rigid_body.model.nv)
    return q, v, wbc.rigid_body.evaluate(q, v)


def _hold(state, **changes):
    """The reference that asks for the current CoM and a level base, with changes."""
    return BaseReference(**{"com_w": state.com_w, **changes})


def _quat_xyzw(rotation):
    return pin.Quaternion(rotation).coeffs()  # pinocchio's coeffs are (x, y, z, w)


def _torque_vector(wbc, torques_joint_names):
    """The 12 torques placed in pinocchio's v order by joint name (base rows zero)."""
    model = wbc.rigid_body.model
    tau = np.zeros(model.nv)
    for name, value in zip(JOINT_NAMES, torques_joint_names):
        tau[model.joints[model.getJointId(name)].idx_v] = value
    return tau


def _idx_q(model, names):
    return [model.joints[model.getJointId(n)].idx_q for n in names]


def _contact_generalized_force(wbc, q, forces_w):
    """Σ J_cᵀ f with the foot Jacobians recomputed by pinocchio (LOCAL_WORLD_ALIGNED)."""
    model, data = wbc.rigid_body.model, wbc.rigid_body.model.createData()
    total = np.zeros(model.nv)
    for leg, force in forces_w.items():
        frame = model.getFrameId(f"{leg.lower()}_foot")
        jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        total += jacobian.T @ force
    return total


def _assert_forces_feasible(forces_w, settings, normals=None, tol_n=1e-6):
    for leg, force in forces_w.items():
        n = np.array([0.0, 0.0, 1.0]) if normals is None else normals[leg] / np.linalg.norm(normals[leg])
        assert np.all(friction_pyramid_rows(n, settings.friction) @ force <= tol_n), (leg, force)
        assert settings.min_normal_force_n - tol_n <= force @ n <= settings.max_normal_force_n + tol_n, (leg, force)


# --- joint order ------------------------------------------------------------------------------


def test_joint_names_map_to_pinocchio_joints_by_name(wbc):
    rb = wbc.rigid_body
    legs, joints = ("LF", "RF", "LH", "RH"), ("haa", "hfe", "kfe")
    assert JOINT_NAMES == tuple(f"{leg.lower()}_{j}_joint" for leg in legs for j in joints)
    q = rb.configuration((0.1, 0.2, 0.3), (0.0, 0.0, 0.0, 1.0), np.arange(12.0))
    v = rb.velocity((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 10.0 + np.arange(12.0))
    for i, name in enumerate(JOINT_NAMES):
        joint = rb.model.joints[rb.model.getJointId(name)]
        assert q[joint.idx_q] == i and v[joint.idx_v] == 10.0 + i
    state = rb.evaluate(q, v)
    np.testing.assert_array_equal(state.joint_pos_rad, np.arange(12.0))
    np.testing.assert_array_equal(state.joint_vel_rad_s, 10.0 + np.arange(12.0))
    # Each foot moves with its own leg's joints only (the leg columns are the right ones).
    for leg in LEG_NAMES:
        jacobian = state.foot_jacobians_w[leg]
        others = [c for c in range(6, rb.model.nv) if c not in rb.leg_idx_v[leg]]
        assert np.all(jacobian[:, others] == 0.0) and np.linalg.matrix_rank(jacobian[:, rb.leg_idx_v[leg]]) == 3


def test_joint_names_equal_the_simulators_if_present():
    sim_model = pytest.importorskip("footholds.sim.model")
    assert tuple(sim_model.JOINT_NAMES) == JOINT_NAMES


def test_mass_matrix_from_the_state_is_symmetric(wbc):
    rng = np.random.default_rng(1)
    q, _, _ = _standing(wbc)
    state = wbc.rigid_body.evaluate(q, rng.normal(size=wbc.rigid_body.model.nv))
    np.testing.assert_allclose(state.mass_matrix, state.mass_matrix.T, atol=1e-12)
    upper = pin.crba(wbc.rigid_body.model, wbc.rigid_body.model.createData(), q)  # crba fills the upper triangle
    np.testing.assert_allclose(np.triu(state.mass_matrix), np.triu(upper), atol=1e-12)


# --- stance: the force QP -------------------------------------------------------------------


def test_standing_forces_carry_the_weight_in_static_equilibrium(wbc):
    q, v, state = _standing(wbc)
    out = wbc.compute(q, v, ALL_STANCE, _hold(state))
    weight_n = wbc.rigid_body.mass_kg * 9.81
    assert out.status == "optimal" and set(out.forces_w) == set(LEG_NAMES)
    total = sum(out.forces_w.values())
    assert abs(total[2] - weight_n) < 0.01 * weight_n and np.linalg.norm(total[:2]) < 0.01 * weight_n
    _assert_forces_feasible(out.forces_w, wbc.settings)
    # h(q, 0) = Sᵀτ + Σ J_cᵀ f, with h from rnea and J from pinocchio, not from the controller.
    model = wbc.rigid_body.model
    gravity = pin.rnea(model, model.createData(), q, v, np.zeros(model.nv))
    residual = gravity - _torque_vector(wbc, out.torques) - _contact_generalized_force(wbc, q, out.forces_w)
    np.testing.assert_allclose(residual[6:], 0.0, atol=1e-9)  # leg rows: exact by construction
    base_force_error_n = np.linalg.norm(residual[:3])
    assert base_force_error_n < 1e-3 * weight_n and np.linalg.norm(residual[3:6]) < 0.1  # [N], [N m]
    # ... and the base residual is the QP's wrench error (base frame = world at the level standing pose).
    assert abs(base_force_error_n - np.linalg.norm(out.wrench_error_w[:3])) < 1e-6
    assert not out.saturated_joints and np.all(np.abs(out.torques) <= wbc.torque_limits_nm)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("offset_m", [0.03, -0.03])
def test_com_offset_reference_pushes_the_com_toward_it(wbc, axis, offset_m):
    q, v, state = _standing(wbc)
    out = wbc.compute(q, v, ALL_STANCE, _hold(state, com_w=state.com_w + offset_m * np.eye(3)[axis]))
    weight = np.array([0.0, 0.0, wbc.rigid_body.mass_kg * 9.81])
    push_desired = (out.desired_wrench_w[:3] - weight)[axis]
    push_achieved = (out.achieved_wrench_w[:3] - weight)[axis]
    expected_n = wbc.rigid_body.mass_kg * wbc.settings.kp_com[axis] * offset_m
    assert push_desired == pytest.approx(expected_n, rel=1e-9)
    assert np.sign(push_achieved) == np.sign(offset_m) and abs(push_achieved - expected_n) < 0.02 * abs(expected_n)
    _assert_forces_feasible(out.forces_w, wbc.settings)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_orientation_reference_asks_a_moment_about_its_axis(wbc, axis):
    q, v, state = _standing(wbc)
    out = wbc.compute(q, v, ALL_STANCE, _hold(state, rpy=0.05 * np.eye(3)[axis]))
    moment = out.desired_wrench_w[3:]
    # I_W (kp θ e_axis): the component along the axis is positive, the achieved one too.
    expected = state.inertia_com_w @ (wbc.settings.kp_rot * 0.05 * np.eye(3)[axis])
    np.testing.assert_allclose(moment, expected, rtol=1e-6, atol=1e-9)
    assert moment[axis] > 0.0 and out.achieved_wrench_w[3 + axis] > 0.0


def test_tilted_normals_keep_each_force_in_its_own_pyramid(wbc):
    q, v, state = _standing(wbc)
    tilt = 0.3
    normals = {
        "LF": np.array([0.0, np.sin(tilt), np.cos(tilt)]),
        "RF": np.array([np.sin(tilt), 0.0, np.cos(tilt)]),
        "LH": np.array([0.0, -np.sin(tilt), np.cos(tilt)]),
        "RH": np.array([0.0, 0.0, 2.0]),  # not unit: the controller normalizes
    }
    out = wbc.compute(q, v, ALL_STANCE, _hold(state, com_w=state.com_w + [0.03, -0.02, 0.0]), normals_w=normals)
    assert out.status == "optimal"
    _assert_forces_feasible(out.forces_w, wbc.settings, normals)


def test_three_feet_and_a_large_moment_saturate_within_friction_and_torque_limits(wbc):
    q, v, state = _standing(wbc)
    hold_rf = {"RF": SwingTarget(state.feet_w["RF"] + [0.0, 0.0, 0.05])}
    reference = _hold(state, rpy=(0.5, -0.4, 0.6))
    out = wbc.compute(q, v, dict(ALL_STANCE, RF=False), reference, hold_rf)
    assert out.status == "optimal" and set(out.forces_w) == {"LF", "LH", "RH"}
    _assert_forces_feasible(out.forces_w, wbc.settings)
    # The moment is not achieved (saturated), yet no constraint is violated.
    assert np.linalg.norm(out.achieved_wrench_w[3:]) < 0.8 * np.linalg.norm(out.desired_wrench_w[3:])
    model = wbc.rigid_body.model
    h = pin.nonLinearEffects(model, model.createData(), q, v)
    tau_stance = h - _contact_generalized_force(wbc, q, out.forces_w)
    for leg in ("LF", "LH", "RH"):
        part = wbc.rigid_body.leg_slice[leg]
        np.testing.assert_allclose(out.torques[part], tau_stance[wbc.rigid_body.leg_idx_v[leg]], atol=1e-9)
        assert np.all(np.abs(out.torques[part]) <= wbc.torque_limits_nm[part] + 1e-6)


def test_huge_force_demand_keeps_every_torque_within_limits_in_the_qp(wbc):
    q, v, state = _standing(wbc)
    # 8 g up and 3 g forward: far beyond what 150 N m joints can push.
    out = wbc.compute(q, v, ALL_STANCE, _hold(state, com_acc_w=(30.0, 0.0, 80.0)))
    assert out.status == "optimal"
    assert np.all(np.abs(out.torques) <= wbc.torque_limits_nm + 1e-6)
    assert max(np.max(np.abs(out.torques)) - 150.0, 0.0) < 1e-6 and np.max(np.abs(out.torques)) > 140.0
    assert not out.saturated_joints  # the QP kept the limits: nothing was clipped afterwards
    _assert_forces_feasible(out.forces_w, wbc.settings)


def test_infeasible_qp_falls_back_to_gravity_sharing_and_says_so():
    # 100 N on a foot needs more than 1 N m at some joint: no force set is feasible.
    weak = WholeBodyController(hyq(), WbcSettings(max_torque_nm=1.0, min_normal_force_n=100.0))
    q, v, state = _standing(weak)
    out = weak.compute(q, v, ALL_STANCE, _hold(state))
    assert out.status.startswith("fallback_gravity_sharing")
    total = sum(out.forces_w.values())
    assert total[2] == pytest.approx(weak.rigid_body.mass_kg * 9.81, rel=1e-9)
    assert np.all(np.abs(out.torques) <= 1.0 + 1e-12) and out.saturated_joints


def test_gravity_sharing_has_no_moment_about_the_com():
    feet = np.array([[0.4, 0.3, -0.5], [0.4, -0.3, -0.5], [-0.3, 0.3, -0.5], [-0.35, -0.3, -0.5]])
    forces = gravity_sharing_forces(feet, 850.0, WbcSettings())
    assert forces[:, 2].sum() == pytest.approx(850.0)
    np.testing.assert_allclose(np.cross(feet, forces).sum(axis=0), 0.0, atol=1e-9)


def test_force_qp_rows_are_the_pyramid_normal_and_torque_constraints():
    """For any forces, G z − h row by row is the slack of the constraint it stands for."""
    rng = np.random.default_rng(7)
    k, settings, scale_n = 3, WbcSettings(), 850.0
    normals = rng.normal([0.0, 0.0, 1.0], 0.2, size=(k, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    jacobians, bias = rng.normal(0.0, 0.3, size=(k, 3, 3)), rng.normal(0.0, 20.0, size=(k, 3))
    limits = rng.uniform(50.0, 150.0, size=(k, 3))
    problem = build_force_qp(("LF", "LH", "RH"), rng.normal(size=(k, 3)), normals, jacobians, bias, limits,
                             np.zeros(6), settings, scale_n)
    forces = rng.normal(0.0, 300.0, size=(k, 3))
    slack = (problem.G @ forces.ravel() / scale_n - problem.h).reshape(k, 12) * scale_n
    for i in range(k):
        tau = bias[i] - jacobians[i].T @ forces[i]
        np.testing.assert_allclose(slack[i, :4], friction_pyramid_rows(normals[i], settings.friction) @ forces[i])
        np.testing.assert_allclose(slack[i, 4:6], [settings.min_normal_force_n - normals[i] @ forces[i],
                                                   normals[i] @ forces[i] - settings.max_normal_force_n])
        np.testing.assert_allclose(slack[i, 6:9], tau - limits[i])
        np.testing.assert_allclose(slack[i, 9:], -tau - limits[i])


def test_force_qp_optimum_reproduces_an_achievable_wrench():
    """Reference problem: a wrench made by feasible forces is matched by the QP (any backend)."""
    import qpsolvers

    feet = np.array([[0.37, 0.33, -0.55], [0.37, -0.32, -0.55], [-0.37, 0.33, -0.55], [-0.38, -0.32, -0.55]])
    true_forces = np.array([[10.0, 5.0, 220.0], [-8.0, 3.0, 200.0], [12.0, -4.0, 230.0], [0.0, 0.0, 190.0]])
    wrench = np.concatenate([true_forces.sum(axis=0), np.cross(feet, true_forces).sum(axis=0)])
    problem = build_force_qp(
        tuple(LEG_NAMES), feet, np.tile([0.0, 0.0, 1.0], (4, 1)), np.tile(np.eye(3) * 0.4, (4, 1, 1)),
        np.zeros((4, 3)), np.full((4, 3), 150.0), wrench, WbcSettings(force_regularization=1e-9), 850.0,
    )
    for solver in {"daqp", "piqp", "proxqp", "clarabel"} & set(qpsolvers.available_solvers):
        z = qpsolvers.solve_qp(problem.P, problem.q, problem.G, problem.h, solver=solver)
        forces = z.reshape(4, 3) * problem.force_scale_n
        np.testing.assert_allclose(problem.contact_map_w @ forces.ravel(), wrench, atol=1e-3, err_msg=solver)
        assert problem.max_violation_n(forces) < 1e-3, solver


# --- the desired wrench -----------------------------------------------------------------------


def test_rotation_log_inverts_the_exponential_also_near_pi():
    rng = np.random.default_rng(3)
    axes = rng.normal(size=(40, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([rng.uniform(0.0, np.pi, 30), np.pi - np.logspace(-9, -2, 10)])
    for axis, angle in zip(axes, angles):
        rotation = pin.exp3(angle * axis)
        log = rotation_log(rotation)
        np.testing.assert_allclose(pin.exp3(log), rotation, atol=1e-7)
        assert np.linalg.norm(log) <= np.pi + 1e-12
    np.testing.assert_allclose(rotation_log(np.eye(3)), 0.0)


def test_feed_forward_moment_is_the_paper_angular_momentum_rate_when_tracking(wbc):
    """With the state on the reference, w_des = [m (c̈ − g); L̇(Θ, Θ̇, Θ̈)] (paper eq. 1, 3)."""
    rb = wbc.rigid_body
    rpy, rpy_rate, rpy_acc = np.array([0.1, -0.15, 0.4]), np.array([0.3, 0.5, -0.2]), np.array([1.0, -2.0, 0.5])
    rotation = rotation_zyx(rpy)
    joints = np.concatenate([hyq().legs[leg].standing_joints_rad for leg in LEG_NAMES])
    q = rb.configuration((0.2, -0.1, 0.6), _quat_xyzw(rotation), joints)
    v = rb.velocity((0.0, 0.0, 0.0), rotation.T @ euler_rate_matrix(rpy) @ rpy_rate, np.zeros(12))
    state = rb.evaluate(q, v)
    reference = BaseReference(state.com_w, state.com_vel_w, (0.5, 0.0, -1.0), rpy, rpy_rate, rpy_acc)
    out = wbc.compute(q, v, ALL_STANCE, reference)
    inertia_body = rotation.T @ state.inertia_com_w @ rotation
    np.testing.assert_allclose(out.desired_wrench_w[3:], angular_momentum_rate(rpy, rpy_rate, rpy_acc, inertia_body),
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(out.desired_wrench_w[:3], rb.mass_kg * np.array([0.5, 0.0, -1.0 + 9.81]), rtol=1e-12)


# --- swing legs -------------------------------------------------------------------------------


def _tilted_state(wbc, base_vel_b=(0.2, -0.1, 0.05), base_omega_b=(0.1, 0.2, -0.3)):
    rb = wbc.rigid_body
    rotation = rotation_zyx([0.05, -0.08, 0.3])
    joints = np.concatenate([hyq().legs[leg].standing_joints_rad for leg in LEG_NAMES])
    q = rb.configuration((0.3, 0.1, 0.62), _quat_xyzw(rotation), joints)
    v = rb.velocity(base_vel_b, base_omega_b, np.linspace(-0.5, 0.5, 12))
    return q, v, rb.evaluate(q, v)


def test_swing_joint_targets_put_the_foot_on_the_world_target(wbc):
    exact = WholeBodyController(hyq(), WbcSettings(swing_velocity_damping_m=0.0))
    q, v, state = _tilted_state(exact)
    rb, model = exact.rigid_body, exact.rigid_body.model
    targets = {
        "LF": SwingTarget(state.feet_w["LF"] + [0.08, 0.02, 0.10], [0.5, 0.0, 0.3]),
        "RH": SwingTarget(state.feet_w["RH"] + [0.05, -0.03, 0.06], [0.4, 0.1, -0.2]),
    }
    out = exact.compute(q, v, dict(ALL_STANCE, LF=False, RH=False), _hold(state), targets)
    assert not out.clamped_swing_legs
    q_des = q.copy()
    for leg in targets:
        q_des[_idx_q(model, JOINT_NAMES[rb.leg_slice[leg]])] = out.swing_joint_targets[leg]
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_des)
    for leg, target in targets.items():
        foot = model.getFrameId(f"{leg.lower()}_foot")
        np.testing.assert_allclose(data.oMf[foot].translation, target.foot_pos_w, atol=1e-6)
        # q̇_des makes the foot move at the target velocity, given the base's own motion.
        v_des = v.copy()
        v_des[rb.leg_idx_v[leg]] = out.swing_joint_vel_targets[leg]
        jacobian = pin.computeFrameJacobian(model, data, q, foot, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(jacobian[:3] @ v_des, target.foot_vel_w, atol=1e-9)


def test_swing_torque_is_impedance_plus_the_legs_nonlinear_effects(wbc):
    q, v, state = _tilted_state(wbc)
    target = SwingTarget(state.feet_w["LH"] + [0.04, 0.0, 0.07], [0.2, 0.0, 0.1])
    out = wbc.compute(q, v, dict(ALL_STANCE, LH=False), _hold(state), {"LH": target})
    rb, s = wbc.rigid_body, wbc.settings
    part, cols = rb.leg_slice["LH"], rb.leg_idx_v["LH"]
    h = pin.nonLinearEffects(rb.model, rb.model.createData(), q, v)[cols]
    expected = (s.swing_kp * (out.swing_joint_targets["LH"] - state.joint_pos_rad[part])
                + s.swing_kd * (out.swing_joint_vel_targets["LH"] - state.joint_vel_rad_s[part]) + h)
    np.testing.assert_allclose(out.torques[part], np.clip(expected, -150.0, 150.0), atol=1e-9)


def test_foot_drift_acceleration_matches_finite_differences(wbc):
    q, v, state = _tilted_state(wbc)
    rb = wbc.rigid_body
    drift = rb.feet_drift_acceleration_w(state)
    dt = 1e-6
    for leg in LEG_NAMES:
        # With v constant, d/dt (J(q) v) at q(t) = q ⊕ t v.
        after = rb.evaluate(pin.integrate(rb.model, q, v * dt), v).foot_jacobians_w[leg] @ v
        before = rb.evaluate(pin.integrate(rb.model, q, -v * dt), v).foot_jacobians_w[leg] @ v
        np.testing.assert_allclose(drift[leg], (after - before) / (2 * dt), atol=1e-5)


def test_unreachable_swing_target_is_clamped_and_reported(wbc):
    q, v, state = _standing(wbc)
    far = state.feet_w["RF"] + [1.5, -1.0, -0.5]
    out = wbc.compute(q, v, dict(ALL_STANCE, RF=False), _hold(state), {"RF": SwingTarget(far)})
    assert out.clamped_swing_legs == ("RF",) and out.status == "optimal"
    leg = hyq().legs["RF"]
    joints = out.swing_joint_targets["RF"]
    assert np.all(joints >= leg.joint_lower_rad) and np.all(joints <= leg.joint_upper_rad)
    np.testing.assert_array_equal(out.swing_joint_vel_targets["RF"], 0.0)
    assert np.all(np.isfinite(out.torques)) and np.all(np.abs(out.torques) <= wbc.torque_limits_nm)
    # The clamped point is nearer the target than the current foot.
    model = wbc.rigid_body.model
    q_des = q.copy()
    q_des[_idx_q(model, JOINT_NAMES[3:6])] = joints
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_des)
    reached = data.oMf[model.getFrameId("rf_foot")].translation
    assert np.linalg.norm(reached - far) < np.linalg.norm(state.feet_w["RF"] - far) - 0.05


def test_missing_swing_target_is_an_error(wbc):
    q, v, state = _standing(wbc)
    with pytest.raises(ValueError, match="SwingTarget"):
        wbc.compute(q, v, dict(ALL_STANCE, LF=False), _hold(state))
    with pytest.raises(ValueError, match="stance"):
        wbc.compute(q, v, {"LF": True}, _hold(state))


# --- swing trajectories -----------------------------------------------------------------------


def test_swing_curve_starts_and_ends_at_the_points_at_rest():
    start, end = np.array([0.3, 0.2, 0.02]), np.array([0.55, 0.25, 0.1])
    curve = swing_trajectory(start, end, 0.4, 0.08)
    for t, point in ((0.0, start), (0.4, end)):
        pos, vel, acc = curve.at(t)
        np.testing.assert_allclose(pos, point, atol=1e-12)
        np.testing.assert_allclose(vel, 0.0, atol=1e-12)
        np.testing.assert_allclose(acc, 0.0, atol=1e-9)
    for t, point in ((-0.1, start), (0.5, end)):  # outside the swing: the end points at rest
        pos, vel, acc = curve.at(t)
        np.testing.assert_array_equal(pos, point)
        assert not np.any(vel) and not np.any(acc)
    assert curve.apex_z_m == pytest.approx(0.1 + 0.08)
    assert np.max(curve.at(np.linspace(0, 0.4, 401))[0][:, 2]) == pytest.approx(0.18, abs=1e-12)


def test_swing_curve_derivatives_match_finite_differences():
    curve = swing_trajectory([0.0, 0.0, 0.0], [0.3, -0.1, 0.08], 0.35, 0.06)
    t = np.linspace(0.01, 0.34, 56)  # not at T/2, where the jerk jumps (the acceleration does not)
    dt = 1e-6
    pos_p, vel_p, _ = curve.at(t + dt)
    pos_m, vel_m, _ = curve.at(t - dt)
    _, vel, acc = curve.at(t)
    np.testing.assert_allclose(vel, (pos_p - pos_m) / (2 * dt), atol=1e-6)
    np.testing.assert_allclose(acc, (vel_p - vel_m) / (2 * dt), atol=1e-4)


def test_swing_apex_clears_a_box_on_the_way_by_the_clearance():
    box = scenario("stairs", step_height_m=0.12, steps_up=1, landing_m=0.10, steps_down=1, start_x_m=0.8)
    start, end, clearance_m, radius_m = [0.62, 0.3, 0.02], [1.02, 0.3, 0.02], 0.05, 0.02
    curve = swing_trajectory(start, end, 0.4, clearance_m, box, foot_radius_m=radius_m)
    blind = swing_trajectory(start, end, 0.4, clearance_m)
    assert blind.apex_z_m == pytest.approx(0.07)  # without the terrain it would hit the box
    assert curve.apex_z_m == pytest.approx(0.12 + radius_m + clearance_m)
    pos, _, _ = curve.at(np.linspace(0.0, 0.4, 2001))
    ground = box.height(pos[:, 0], pos[:, 1])
    assert np.max(pos[:, 2]) == pytest.approx(0.12 + radius_m + clearance_m, abs=1e-9)
    assert np.all(pos[:, 2] - radius_m >= ground - 1e-12)  # the sphere never enters the terrain
    over_box = ground > 0.1
    assert np.all(pos[over_box, 2] - radius_m - 0.12 >= 0.5 * clearance_m)


def test_swing_up_a_stair_never_enters_the_step():
    stairs = scenario("stairs")  # riser at x = 0.8, tread 0.08 m
    radius_m = 0.02175
    start, end = [0.58, -0.3, radius_m], [0.95, -0.3, 0.08 + radius_m]
    curve = swing_trajectory(start, end, 0.35, 0.06, stairs, foot_radius_m=radius_m)
    pos, _, _ = curve.at(np.linspace(0.0, 0.35, 1401))
    assert np.all(pos[:, 2] - radius_m >= stairs.height(pos[:, 0], pos[:, 1]) - 1e-12)
    at_riser = np.argmin(np.abs(pos[:, 0] - 0.8))
    assert pos[at_riser, 2] - radius_m > 0.08 + 0.5 * 0.06


def test_swing_curve_target_feeds_the_controller(wbc):
    curve = swing_trajectory([0.4, 0.3, 0.0], [0.55, 0.3, 0.0], 0.3, 0.08)
    target = curve.target(0.15)
    pos, vel, acc = curve.at(0.15)
    np.testing.assert_array_equal(target.foot_pos_w, pos)
    np.testing.assert_array_equal(target.foot_vel_w, vel)
    np.testing.assert_array_equal(target.foot_acc_w, acc)
