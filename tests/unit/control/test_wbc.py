"""The whole-body controller: stance forces from the force QP (friction, normal force and torque
limits), their torques, and the fallback when the QP is infeasible.

Independent checks use pinocchio directly (rnea, computeFrameJacobian) rather than the
controller's own RobotState, so a wrong joint map or sign shows up."""

import numpy as np
import pinocchio as pin
import pytest

from footholds.control import JOINT_NAMES, SwingTarget, WbcSettings, WholeBodyController
from footholds.feasibility.model.dynamics import friction_pyramid_rows
from footholds.robot import LEG_NAMES, hyq
from helpers import ALL_STANCE, hold, standing


def _torque_vector(wbc, torques_joint_names):
    """The 12 torques placed in pinocchio's v order by joint name (base rows zero)."""
    model = wbc.rigid_body.model
    tau = np.zeros(model.nv)
    for name, value in zip(JOINT_NAMES, torques_joint_names):
        tau[model.joints[model.getJointId(name)].idx_v] = value
    return tau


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


def test_standing_forces_carry_the_weight_in_static_equilibrium(wbc):
    q, v, state = standing(wbc)
    out = wbc.compute(q, v, ALL_STANCE, hold(state))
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
    q, v, state = standing(wbc)
    out = wbc.compute(q, v, ALL_STANCE, hold(state, com_w=state.com_w + offset_m * np.eye(3)[axis]))
    weight = np.array([0.0, 0.0, wbc.rigid_body.mass_kg * 9.81])
    push_desired = (out.desired_wrench_w[:3] - weight)[axis]
    push_achieved = (out.achieved_wrench_w[:3] - weight)[axis]
    expected_n = wbc.rigid_body.mass_kg * wbc.settings.kp_com[axis] * offset_m
    assert push_desired == pytest.approx(expected_n, rel=1e-9)
    assert np.sign(push_achieved) == np.sign(offset_m) and abs(push_achieved - expected_n) < 0.02 * abs(expected_n)
    _assert_forces_feasible(out.forces_w, wbc.settings)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_orientation_reference_asks_a_moment_about_its_axis(wbc, axis):
    q, v, state = standing(wbc)
    out = wbc.compute(q, v, ALL_STANCE, hold(state, rpy=0.05 * np.eye(3)[axis]))
    moment = out.desired_wrench_w[3:]
    # I_W (kp θ e_axis): the component along the axis is positive, the achieved one too.
    expected = state.inertia_com_w @ (wbc.settings.kp_rot * 0.05 * np.eye(3)[axis])
    np.testing.assert_allclose(moment, expected, rtol=1e-6, atol=1e-9)
    assert moment[axis] > 0.0 and out.achieved_wrench_w[3 + axis] > 0.0


def test_tilted_normals_keep_each_force_in_its_own_pyramid(wbc):
    q, v, state = standing(wbc)
    tilt = 0.3
    normals = {
        "LF": np.array([0.0, np.sin(tilt), np.cos(tilt)]),
        "RF": np.array([np.sin(tilt), 0.0, np.cos(tilt)]),
        "LH": np.array([0.0, -np.sin(tilt), np.cos(tilt)]),
        "RH": np.array([0.0, 0.0, 2.0]),  # not unit: the controller normalizes
    }
    out = wbc.compute(q, v, ALL_STANCE, hold(state, com_w=state.com_w + [0.03, -0.02, 0.0]), normals_w=normals)
    assert out.status == "optimal"
    _assert_forces_feasible(out.forces_w, wbc.settings, normals)


def test_three_feet_and_a_large_moment_saturate_within_friction_and_torque_limits(wbc):
    q, v, state = standing(wbc)
    hold_rf = {"RF": SwingTarget(state.feet_w["RF"] + [0.0, 0.0, 0.05])}
    reference = hold(state, rpy=(0.5, -0.4, 0.6))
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


def test_the_swing_legs_inverse_kinematics_is_timed_within_their_part(wbc):
    q, v, state = standing(wbc)
    standing_still = wbc.compute(q, v, ALL_STANCE, hold(state))
    assert standing_still.inverse_kinematics_time_s == 0.0  # no swing leg
    lifted = {"RF": SwingTarget(state.feet_w["RF"] + [0.0, 0.0, 0.05])}
    out = wbc.compute(q, v, dict(ALL_STANCE, RF=False), hold(state), lifted)
    assert 0.0 < out.inverse_kinematics_time_s <= out.swing_time_s <= out.compute_time_s


def test_huge_force_demand_keeps_every_torque_within_limits_in_the_qp(wbc):
    q, v, state = standing(wbc)
    # 8 g up and 3 g forward: far beyond what 150 N m joints can push.
    out = wbc.compute(q, v, ALL_STANCE, hold(state, com_acc_w=(30.0, 0.0, 80.0)))
    assert out.status == "optimal"
    assert np.all(np.abs(out.torques) <= wbc.torque_limits_nm + 1e-6)
    assert max(np.max(np.abs(out.torques)) - 150.0, 0.0) < 1e-6 and np.max(np.abs(out.torques)) > 140.0
    assert not out.saturated_joints  # the QP kept the limits: nothing was clipped afterwards
    _assert_forces_feasible(out.forces_w, wbc.settings)


def test_infeasible_qp_falls_back_to_gravity_sharing_and_says_so():
    # 100 N on a foot needs more than 1 N m at some joint: no force set is feasible.
    weak = WholeBodyController(hyq(), WbcSettings(max_torque_nm=1.0, min_normal_force_n=100.0))
    q, v, state = standing(weak)
    out = weak.compute(q, v, ALL_STANCE, hold(state))
    assert out.status.startswith("fallback_gravity_sharing")
    total = sum(out.forces_w.values())
    assert total[2] == pytest.approx(weak.rigid_body.mass_kg * 9.81, rel=1e-9)
    assert np.all(np.abs(out.torques) <= 1.0 + 1e-12) and out.saturated_joints


def test_missing_swing_target_is_an_error(wbc):
    q, v, state = standing(wbc)
    with pytest.raises(ValueError, match="SwingTarget"):
        wbc.compute(q, v, dict(ALL_STANCE, LF=False), hold(state))
    with pytest.raises(ValueError, match="stance"):
        wbc.compute(q, v, {"LF": True}, hold(state))
