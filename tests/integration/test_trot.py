"""A trot cycle on flat ground: what each angular mode and formulation can say (README "Trot").

In a trot's two-foot phases the contact forces cannot make a moment about the support
diagonal, so the angular momentum must change: L_dot = 0 is infeasible, a bounded L_dot is
feasible once the bound is large enough, and the nonlinear formulation finds an L_dot that a
real base rotation produces — one that leaves the base at the commanded orientation and rate
at every way-point — which costs a larger L_dot than the convex modes, whose L_dot need not
come from any base motion."""

import numpy as np
import pytest

import footholds
from footholds.gait import trot
from footholds.planning import plan_problem
from footholds.robot import hyq
from footholds.terrain import scenario


@pytest.fixture(scope="module")
def cycle():
    return plan_problem(hyq(), trot(), scenario("flat"), velocity_w=(0.2, 0.0))


def peak_l_dot(result) -> float:
    return max(float(np.abs(s.l_dot).max()) for s in result.samples)


def test_a_trot_cycle_has_two_foot_phases_and_two_subhorizons(cycle):
    assert cycle.n_subhorizons == 2
    assert min(len(p.legs) for p in cycle.phases) == 2


def test_zero_l_dot_cannot_trot(cycle):
    assert not footholds.check(cycle, angular="zero").feasible


def test_a_bounded_l_dot_trots_and_a_tiny_bound_does_not(cycle):
    bounded = footholds.check(cycle, angular="bounded", angular_bound=10.0)
    assert bounded.feasible and bounded.verify().ok
    assert not footholds.check(cycle, angular="bounded", angular_bound=1.0).feasible


def test_the_nonlinear_formulation_trots_with_a_realizable_l_dot(cycle):
    convex = footholds.check(cycle, angular="bounded", angular_bound=10.0)
    nonlinear = footholds.check(cycle, "nonlinear")
    assert nonlinear.feasible, nonlinear.status
    assert nonlinear.verify(dense_per_phase=4).ok  # L_dot recomputed from the returned Theta
    # Its L_dot comes from a base rotation that ends at the commanded orientation: more of it.
    assert peak_l_dot(nonlinear) > peak_l_dot(convex)
    for segment, state in zip(nonlinear.orientation_segments, cycle.boundary_states()[1:]):
        np.testing.assert_allclose(
            segment.curve().evaluate(segment.curve().duration_s)[0], state.orientation, atol=1e-9
        )
    # ... and with L_dot = 0 imposed it cannot trot either.
    assert not footholds.check(cycle, "nonlinear", angular="zero").feasible
