"""Why a cell's problem is infeasible: the failing sub-horizon, named as its horizon names it,
and the phases and constraint families of its certificate, in words."""

import pytest

from footholds import Phase
from footholds.feasibility import solve_convex
from footholds.feasibility.convex.certificate import ConstraintFamily
from footholds.selection.infeasibility import explain_infeasible
from helpers import step_problem, two_step_horizon


def slippery_second_step():
    """two_step_horizon with the ground under LH's swing phase (the second sub-horizon's middle
    phase) at friction 0.05: the first sub-horizon is feasible, the second is not."""
    horizon = two_step_horizon()
    phases = list(horizon.phases)
    swing = phases[4]
    phases[4] = Phase(swing.duration_s, dict(swing.contacts), frictions={leg: 0.05 for leg in swing.contacts})
    return horizon.with_phases(phases)


def test_a_feasible_problem_has_no_explanation():
    assert explain_infeasible(step_problem()) is None


def test_the_failing_subhorizon_is_named_as_the_horizon_names_it():
    problem = slippery_second_step()
    assert solve_convex(problem).failed_subhorizon == 1
    answer = explain_infeasible(problem, first_subhorizon=3, start_times_s=[10.0, 11.0])
    assert answer.subhorizon == 4 and answer.status == "infeasible"
    # The phases of that sub-horizon, on the gait clock from its start.
    assert [p.legs for p in answer.phases] == [tuple(problem.phases[j].legs) for j in range(3, 6)]
    assert answer.phases[0].start_s == 11.0
    assert answer.phases[-1].end_s == pytest.approx(11.0 + sum(p.duration_s for p in problem.phases[3:]))
    assert answer.certificate is not None and answer.certificate.phases
    assert set(answer.certificate.families) <= {ConstraintFamily.FRICTION, ConstraintFamily.UNILATERAL}


def test_reasons_say_the_phase_the_family_and_the_feet():
    answer = explain_infeasible(step_problem(max_normal_force_n=150.0))
    reasons = answer.reasons
    assert len(reasons) == len(answer.certificate.phases)
    assert all(reason.startswith("sub-horizon 0, phase ") for reason in reasons)
    assert any("normal-force bound (" in reason for reason in reasons)
    data = answer.to_dict()
    assert data["status"] == "infeasible" and data["formulation"] == "convex"
    assert {c["family"] for c in data["certificate"]} == {str(f) for f in answer.certificate.families}
    assert all(
        c["time_s"] is None or 0.0 <= c["time_s"] <= step_problem().duration_s + 1e-9 for c in data["certificate"]
    )


def test_the_nonlinear_formulation_says_it_has_no_certificate():
    answer = explain_infeasible(step_problem(max_normal_force_n=150.0), "nonlinear")
    assert answer is not None and answer.certificate is None and answer.formulation == "nonlinear"
    assert answer.status != "optimal"
    assert "no certificate" in answer.reasons[0]
