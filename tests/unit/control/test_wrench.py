"""The desired wrench: the rotation error's log, the feed-forward moment of the paper's L_dot (eq. 1,
3), and the Euler-angle terms in floats equal to the vectorized ones."""

import numpy as np
import pinocchio as pin

from footholds.control import BaseReference
from footholds.control.wrench import euler_terms, rotation_log
from footholds.feasibility.model.dynamics import (
    angular_momentum_rate,
    euler_rate_matrix,
    euler_rate_matrix_dot,
    rotation_zyx,
)
from footholds.robot import LEG_NAMES, hyq
from helpers import ALL_STANCE, quat_xyzw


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
    q = rb.configuration((0.2, -0.1, 0.6), quat_xyzw(rotation), joints)
    v = rb.velocity((0.0, 0.0, 0.0), rotation.T @ euler_rate_matrix(rpy) @ rpy_rate, np.zeros(12))
    state = rb.evaluate(q, v)
    reference = BaseReference(state.com_w, state.com_vel_w, (0.5, 0.0, -1.0), rpy, rpy_rate, rpy_acc)
    out = wbc.compute(q, v, ALL_STANCE, reference)
    inertia_body = rotation.T @ state.inertia_com_w @ rotation
    np.testing.assert_allclose(
        out.desired_wrench_w[3:], angular_momentum_rate(rpy, rpy_rate, rpy_acc, inertia_body), rtol=1e-9, atol=1e-9
    )
    np.testing.assert_allclose(out.desired_wrench_w[:3], rb.mass_kg * np.array([0.5, 0.0, -1.0 + 9.81]), rtol=1e-12)


def test_the_euler_terms_in_floats_are_the_vectorized_ones():
    rng = np.random.default_rng(5)
    for rpy, rate in zip(rng.uniform(-1.5, 1.5, (20, 3)), rng.normal(0.0, 1.0, (20, 3))):
        rotation, t, t_dot = euler_terms(rpy, rate)
        np.testing.assert_allclose(rotation, rotation_zyx(rpy), rtol=0, atol=1e-15)
        np.testing.assert_allclose(t, euler_rate_matrix(rpy), rtol=0, atol=1e-15)
        np.testing.assert_allclose(t_dot, euler_rate_matrix_dot(rpy, rate), rtol=0, atol=1e-15)
