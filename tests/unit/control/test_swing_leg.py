"""Swing legs: joint targets by IK that put the foot on its world target, impedance torques, clamped
targets, joints of more than a turn solved on the turn around standing, and the damped
least-squares solve they use."""

import numpy as np
import pinocchio as pin

from footholds.control import JOINT_NAMES, SwingTarget, WbcSettings, WholeBodyController
from footholds.control.swing_leg import damped_solve
from footholds.robot import hyq
from helpers import ALL_STANCE, hold, joint_q_indices, standing, tilted_state


def test_swing_joint_targets_put_the_foot_on_the_world_target(wbc):
    exact = WholeBodyController(hyq(), WbcSettings(swing_velocity_damping_m=0.0))
    q, v, state = tilted_state(exact)
    rb, model = exact.rigid_body, exact.rigid_body.model
    targets = {
        "LF": SwingTarget(state.feet_w["LF"] + [0.08, 0.02, 0.10], [0.5, 0.0, 0.3]),
        "RH": SwingTarget(state.feet_w["RH"] + [0.05, -0.03, 0.06], [0.4, 0.1, -0.2]),
    }
    out = exact.compute(q, v, dict(ALL_STANCE, LF=False, RH=False), hold(state), targets)
    assert not out.clamped_swing_legs
    q_des = q.copy()
    for leg in targets:
        q_des[joint_q_indices(model, JOINT_NAMES[rb.leg_slice[leg]])] = out.swing_joint_targets[leg]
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
    q, v, state = tilted_state(wbc)
    target = SwingTarget(state.feet_w["LH"] + [0.04, 0.0, 0.07], [0.2, 0.0, 0.1])
    out = wbc.compute(q, v, dict(ALL_STANCE, LH=False), hold(state), {"LH": target})
    rb, s = wbc.rigid_body, wbc.settings
    part, cols = rb.leg_slice["LH"], rb.leg_idx_v["LH"]
    h = pin.nonLinearEffects(rb.model, rb.model.createData(), q, v)[cols]
    expected = (
        s.swing_kp * (out.swing_joint_targets["LH"] - state.joint_pos_rad[part])
        + s.swing_kd * (out.swing_joint_vel_targets["LH"] - state.joint_vel_rad_s[part])
        + h
    )
    np.testing.assert_allclose(out.torques[part], np.clip(expected, -150.0, 150.0), atol=1e-9)


def test_unreachable_swing_target_is_clamped_and_reported(wbc):
    q, v, state = standing(wbc)
    far = state.feet_w["RF"] + [1.5, -1.0, -0.5]
    out = wbc.compute(q, v, dict(ALL_STANCE, RF=False), hold(state), {"RF": SwingTarget(far)})
    assert out.clamped_swing_legs == ("RF",) and out.status == "optimal"
    leg = hyq().legs["RF"]
    joints = out.swing_joint_targets["RF"]
    assert np.all(joints >= leg.joint_lower_rad) and np.all(joints <= leg.joint_upper_rad)
    np.testing.assert_array_equal(out.swing_joint_vel_targets["RF"], 0.0)
    assert np.all(np.isfinite(out.torques)) and np.all(np.abs(out.torques) <= wbc.torque_limits_nm)
    # The clamped point is nearer the target than the current foot.
    model = wbc.rigid_body.model
    q_des = q.copy()
    q_des[joint_q_indices(model, JOINT_NAMES[3:6])] = joints
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_des)
    reached = data.oMf[model.getFrameId("rf_foot")].translation
    assert np.linalg.norm(reached - far) < np.linalg.norm(state.feet_w["RF"] - far) - 0.05


def test_the_damped_solve_is_the_damped_least_squares_solution():
    rng = np.random.default_rng(4)
    for jacobian, rhs in zip(rng.normal(0.0, 0.3, (20, 3, 3)), rng.normal(0.0, 1.0, (20, 3))):
        for damping_m in (1e-3, 0.01, 0.2):
            expected = np.linalg.solve(jacobian.T @ jacobian + damping_m**2 * np.eye(3), jacobian.T @ rhs)
            np.testing.assert_allclose(damped_solve(jacobian, rhs, damping_m), expected, rtol=1e-9, atol=1e-12)
