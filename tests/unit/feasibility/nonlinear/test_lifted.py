"""IPOPT's functions from the lifted angular terms (:mod:`footholds.feasibility.nonlinear.lifted`):
CasADi's own derivatives of the whole NLP."""

import casadi as ca
import numpy as np
import pytest

from footholds import NonlinearOptions
from footholds.feasibility.nonlinear.nlp import build_structure
from helpers import two_step_horizon


@pytest.mark.parametrize(
    "angular,f_max", [("tracked", 1500.0), ("bounded", 1500.0), ("zero", 1500.0), ("tracked", None)]
)
def test_ipopts_functions_are_casadis_derivatives_of_the_whole_nlp(angular, f_max):
    # The gradient, the constraint Jacobian and the Lagrangian's Hessian come from the lifted
    # angular terms by the chain rule (footholds.feasibility.nonlinear.lifted): they must be CasADi's own
    # derivatives of the NLP's objective and constraints, at any point and multipliers.
    problem = two_step_horizon(
        angular=angular, angular_bound_nm=5.0 if angular == "bounded" else None, max_normal_force_n=f_max
    )
    structure = build_structure(problem, NonlinearOptions())
    whole = structure.whole_nlp()
    x, p, f, g = (whole[k] for k in ("x", "p", "f", "g"))
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.shape[0])
    casadi = {
        "oracle": ca.Function("f_g", [x, p], [f, g]),
        "grad_f": ca.Function("gradient", [x, p], [f, ca.gradient(f, x)]),
        "jac_g": ca.Function("jacobian", [x, p], [g, ca.jacobian(g, x)]),
        "hess_lag": ca.Function(
            "full", [x, p, lam_f, lam_g], [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])]
        ),
    }
    ours = dict(structure.ipopt, oracle=structure.oracle)
    rng = np.random.default_rng(0)
    for _ in range(3):
        args = [rng.normal(size=x.shape[0]), rng.normal(size=p.shape[0]), rng.normal(), rng.normal(size=g.shape[0])]
        for name, expected_fn in casadi.items():
            n_in = expected_fn.n_in()
            for expected, got in zip(expected_fn.call(args[:n_in]), ours[name].call(args[:n_in])):
                expected, got = expected.full(), got.full()
                assert np.abs(expected).max() > 1.0, name  # curved, not trivially zero
                np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max(), err_msg=name)
