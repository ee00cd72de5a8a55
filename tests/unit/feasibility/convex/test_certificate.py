"""Farkas certificates of infeasible convex QPs: they hold on the QP's data, and they name the
constraint families that the problem's infeasibility logically needs (a family whose removal
makes the problem feasible must take part in every certificate)."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import Phase
from footholds.feasibility import solve_convex
from footholds.feasibility.convex.build import build_convex
from footholds.feasibility.convex.certificate import ConstraintFamily, infeasibility_certificate
from helpers import FEET_W, HYQ_MASS_KG, stance_problem, step_problem

PYRAMID = {ConstraintFamily.FRICTION, ConstraintFamily.UNILATERAL}


def certificate_of(problem):
    build = build_convex(problem)
    return build, infeasibility_certificate(build)


def test_a_feasible_problem_has_no_certificate():
    problem = step_problem()
    assert solve_convex(problem).feasible
    assert certificate_of(problem)[1] is None


@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_a_force_bound_below_the_weight_is_named(constraints):
    # Four feet cannot carry the weight with 150 N each; without the bound the step is feasible.
    problem = step_problem(max_normal_force_n=150.0, constraints=constraints)
    assert HYQ_MASS_KG * 9.81 > 4 * 150.0 and solve_convex(replace(problem, max_normal_force_n=None)).feasible
    build, certificate = certificate_of(problem)
    assert certificate is not None and certificate.holds(build.qp)
    assert ConstraintFamily.FORCE_BOUND in certificate.families
    assert certificate.bound(build.qp) < 0.0 and certificate.residual(build.qp) < 1e-9


def test_a_slope_too_steep_for_its_friction_names_the_pyramids():
    tilt = np.radians(30.0)
    normal = np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    slope = (Phase(0.6, FEET_W, {leg: normal for leg in FEET_W}),)
    steep = stance_problem(friction=0.3).with_phases(slope)  # tan 30 deg = 0.58 > 0.3
    assert solve_convex(stance_problem(friction=0.8).with_phases(slope)).feasible
    build, certificate = certificate_of(steep)
    assert certificate is not None and certificate.holds(build.qp)
    assert certificate.families and set(certificate.families) <= PYRAMID
    assert {c.leg for c in certificate.constraints} <= set(FEET_W)


def test_a_com_held_beyond_the_support_without_angular_momentum_names_the_contacts():
    problem = stance_problem(com_xy=(0.6, 0.0), angular="zero")  # the feet stand at x = +-0.37
    build, certificate = certificate_of(problem)
    assert certificate is not None and certificate.holds(build.qp)
    assert certificate.families and set(certificate.families) <= PYRAMID
    assert certificate.phases == (0,)


@pytest.mark.parametrize("constraints", ["sampled", "continuous"])
def test_a_tight_angular_bound_is_named(constraints):
    problem = step_problem(angular="bounded", angular_bound_nm=1.0, com_shift=(0.0, -0.1), constraints=constraints)
    assert solve_convex(replace(problem, angular="tracked", angular_bound_nm=None)).feasible
    build, certificate = certificate_of(problem)
    assert certificate is not None and certificate.holds(build.qp)
    assert ConstraintFamily.ANGULAR_BOUND in certificate.families
    bound = [c for c in certificate.constraints if c.family is ConstraintFamily.ANGULAR_BOUND]
    assert all(c.leg is None and c.time_s is not None for c in bound)
    assert all(0.0 <= c.time_s <= problem.duration_s + 1e-12 for c in bound)


def test_named_constraints_are_where_the_problem_has_them():
    problem = step_problem(max_normal_force_n=150.0)
    build, certificate = certificate_of(problem)
    weights = [c.weight for c in certificate.constraints]
    assert weights == sorted(weights, reverse=True) and sum(weights) == pytest.approx(1.0, abs=1e-4)
    for c in certificate.constraints:
        assert c.leg in problem.phases[c.phase].legs  # a foot in contact in that phase
        assert 0 <= c.node < build.blocks[c.phase].n_nodes


def test_holds_refuses_what_is_not_a_certificate():
    build, certificate = certificate_of(step_problem(max_normal_force_n=150.0))
    assert certificate.holds(build.qp)
    assert not replace(certificate, u=np.zeros_like(certificate.u)).holds(build.qp)  # no contradiction left
    assert not replace(certificate, u=-certificate.u).holds(build.qp)  # negative inequality multipliers
    feasible = build_convex(step_problem())  # the same structure, feasible: it cannot be certified
    assert not certificate.holds(feasible.qp)
