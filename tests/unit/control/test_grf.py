"""The controller's force QP and its fallback: rows that are the constraints' slacks, an optimum
that reproduces an achievable wrench, gravity sharing without a moment, and the set-up-once
workspace that builds and solves the same problem."""

import numpy as np
import pytest

from footholds.control import WbcSettings
from footholds.control.grf import ForceQpWorkspace, build_force_qp, gravity_sharing_forces, solve_force_qp
from footholds.feasibility.model.dynamics import friction_pyramid_rows
from footholds.robot import LEG_NAMES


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
    problem = build_force_qp(
        ("LF", "LH", "RH"), rng.normal(size=(k, 3)), normals, jacobians, bias, limits, np.zeros(6), settings, scale_n
    )
    forces = rng.normal(0.0, 300.0, size=(k, 3))
    slack = (problem.G @ forces.ravel() / scale_n - problem.h).reshape(k, 12) * scale_n
    for i in range(k):
        tau = bias[i] - jacobians[i].T @ forces[i]
        np.testing.assert_allclose(slack[i, :4], friction_pyramid_rows(normals[i], settings.friction) @ forces[i])
        np.testing.assert_allclose(
            slack[i, 4:6],
            [
                settings.min_normal_force_n - normals[i] @ forces[i],
                normals[i] @ forces[i] - settings.max_normal_force_n,
            ],
        )
        np.testing.assert_allclose(slack[i, 6:9], tau - limits[i])
        np.testing.assert_allclose(slack[i, 9:], -tau - limits[i])


def test_force_qp_optimum_reproduces_an_achievable_wrench():
    """Reference problem: a wrench made by feasible forces is matched by the QP (any backend)."""
    import qpsolvers

    feet = np.array([[0.37, 0.33, -0.55], [0.37, -0.32, -0.55], [-0.37, 0.33, -0.55], [-0.38, -0.32, -0.55]])
    true_forces = np.array([[10.0, 5.0, 220.0], [-8.0, 3.0, 200.0], [12.0, -4.0, 230.0], [0.0, 0.0, 190.0]])
    wrench = np.concatenate([true_forces.sum(axis=0), np.cross(feet, true_forces).sum(axis=0)])
    problem = build_force_qp(
        tuple(LEG_NAMES),
        feet,
        np.tile([0.0, 0.0, 1.0], (4, 1)),
        np.tile(np.eye(3) * 0.4, (4, 1, 1)),
        np.zeros((4, 3)),
        np.full((4, 3), 150.0),
        wrench,
        WbcSettings(force_regularization=1e-9),
        850.0,
    )
    for solver in {"daqp", "piqp", "proxqp", "clarabel"} & set(qpsolvers.available_solvers):
        z = qpsolvers.solve_qp(problem.P, problem.q, problem.G, problem.h, solver=solver)
        forces = z.reshape(4, 3) * problem.force_scale_n
        np.testing.assert_allclose(problem.contact_map_w @ forces.ravel(), wrench, atol=1e-3, err_msg=solver)
        assert problem.max_violation_n(forces) < 1e-3, solver


def test_the_workspace_builds_build_force_qps_problem_in_place_and_solves_it_as_qpsolvers():
    """The controller's set-up-once QP: the pure builder's matrices (to rounding) for every stance
    count and after the normals change; DAQP called directly returns what qpsolvers does."""
    rng = np.random.default_rng(11)
    settings, scale_n = WbcSettings(), 850.0
    workspace = ForceQpWorkspace(settings, scale_n, "daqp")
    for k in (4, 3, 4, 2, 3):
        legs = tuple(LEG_NAMES[:k])
        normals = np.tile([0.0, 0.0, 1.0], (k, 1)) if k != 2 else rng.normal([0.0, 0.0, 1.0], 0.1, (k, 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        feet = rng.normal([0.0, 0.0, -0.55], 0.3, size=(k, 3))
        jacobians, bias = rng.normal(0.0, 0.3, size=(k, 3, 3)), rng.normal(0.0, 20.0, size=(k, 3))
        limits, wrench = np.full((k, 3), 150.0), np.r_[rng.normal(0.0, 50.0, 2), 850.0, rng.normal(0.0, 20.0, 3)]
        args = (legs, feet, normals, jacobians, bias, limits, wrench)
        expected, built = build_force_qp(*args, settings, scale_n), workspace.build(*args)
        for name in ("P", "q", "G", "h", "contact_map_w", "desired_wrench_w"):
            np.testing.assert_allclose(
                getattr(built, name), getattr(expected, name), rtol=1e-13, atol=1e-14, err_msg=name
            )
        direct, through_qpsolvers = workspace.solve(built), solve_force_qp(expected, "daqp")
        assert direct.status == through_qpsolvers.status == "optimal"
        np.testing.assert_allclose(direct.forces_w, through_qpsolvers.forces_w, rtol=1e-12, atol=1e-9)


def test_a_foot_on_slippery_ground_pushes_within_its_own_friction():
    settings, scale_n = WbcSettings(), 850.0
    legs, k = tuple(LEG_NAMES), 4
    feet = np.array([[0.37, 0.3, -0.55], [0.37, -0.3, -0.55], [-0.37, 0.3, -0.55], [-0.37, -0.3, -0.55]])
    args = (legs, feet, np.tile([0.0, 0.0, 1.0], (k, 1)), np.tile(np.eye(3), (k, 1, 1)), np.zeros((k, 3)))
    wrench = np.array([120.0, 40.0, 850.0, 0.0, 0.0, 0.0])  # pushing forwards and sideways
    frictions = np.array([0.6, 0.02, 0.6, 0.6])
    workspace = ForceQpWorkspace(settings, scale_n, "daqp")
    built = workspace.build(*args, np.full((k, 3), 150.0), wrench, frictions)
    expected = build_force_qp(*args, np.full((k, 3), 150.0), wrench, settings, scale_n, frictions)
    np.testing.assert_allclose(built.G, expected.G, rtol=1e-13, atol=1e-14)
    forces = workspace.solve(built).forces_w.reshape(k, 3)
    assert np.all(np.abs(forces[1, :2]) <= 0.02 * forces[1, 2] + 1e-6)  # RF on ice
    assert np.abs(forces[0, :2]).max() > 0.02 * forces[0, 2]  # LF takes the push its ground allows
    default = workspace.build(*args, np.full((k, 3), 150.0), wrench)
    np.testing.assert_allclose(default.G, build_force_qp(*args, np.full((k, 3), 150.0), wrench, settings, scale_n).G)
