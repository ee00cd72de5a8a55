"""The CasADi expressions of the angular terms: the numeric L_dot, and a sample's Hessian in two stages."""

import casadi as ca
import numpy as np

from footholds.feasibility.model import symbolic
from footholds.feasibility.model.dynamics import angular_momentum_rate
from helpers import HYQ_INERTIA

RNG = np.random.default_rng(11)


def test_symbolic_l_dot_equals_the_numeric_one():
    f = ca.Function(
        "l_dot",
        [a := ca.SX.sym("a", 3), b := ca.SX.sym("b", 3), c := ca.SX.sym("c", 3)],
        [symbolic.angular_momentum_rate(a, b, c, ca.DM(HYQ_INERTIA))],
    )
    for _ in range(5):
        theta, rate, acc = RNG.normal(scale=0.5, size=(3, 3))
        np.testing.assert_allclose(
            np.array(f(theta, rate, acc)).ravel(),
            angular_momentum_rate(theta, rate, acc, HYQ_INERTIA),
            rtol=1e-12,
            atol=1e-12,
        )


def test_one_samples_hessian_in_two_stages_is_casadis_hessian():
    terms, vjp, jacobian, hessian = symbolic.orientation_functions()
    v, inertia = ca.SX.sym("v", 9), ca.SX.sym("inertia", 3, 3)
    lam_f, u_w, u_b = ca.SX.sym("lam_f"), ca.SX.sym("u_w", 3), ca.SX.sym("u_b", 3)
    y = terms(v, inertia)
    psi = lam_f * ca.sumsqr(y[0:3]) + ca.dot(u_w, y[3:6]) + ca.dot(u_b, y[0:3])
    direct = ca.Function("direct", [v, inertia, lam_f, u_w, u_b], [ca.hessian(psi, v)[0]])
    for _ in range(5):
        args = [RNG.normal(size=9), HYQ_INERTIA, RNG.normal(), RNG.normal(size=3), RNG.normal(size=3)]
        np.testing.assert_allclose(hessian(*args).full(), direct(*args).full(), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(
            vjp(args[0], HYQ_INERTIA, weights := RNG.normal(size=6)).full().ravel(),
            jacobian(args[0], HYQ_INERTIA).full().T @ weights,
            rtol=1e-12,
            atol=1e-12,
        )
