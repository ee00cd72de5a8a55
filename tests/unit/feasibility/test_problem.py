"""The typed transition problem: its sample times, and horizons of several sub-horizons
(their phases and way-points, consistency, translation)."""

from dataclasses import replace

import numpy as np
import pytest

from footholds import Phase, ProblemError
from footholds.feasibility import solve_convex
from footholds.feasibility.problem import numbers_key
from helpers import step_problem, two_step_horizon


def test_sample_times_are_those_of_linspace_number_for_number():
    rng = np.random.default_rng(3)
    for _ in range(200):
        durations = tuple(rng.uniform(0.01, 1.5, size=3))
        problem = step_problem(durations=durations, samples_per_phase=int(rng.integers(2, 25)))
        starts = problem.phase_start_times_s
        expected = np.linspace(starts[:-1], starts[1:], problem.samples_per_phase, axis=1)
        np.testing.assert_array_equal(np.array(problem.sample_times_s()), expected)


@pytest.mark.parametrize(
    "change,field",
    [
        (dict(subhorizon_phases=(2, 3)), "subhorizon_phases"),
        (dict(subhorizon_phases=(6,)), "waypoints"),
        (dict(subhorizon_phases=(3, 0, 3)), "subhorizon_phases[1]"),
        (dict(subhorizon_phases=None), "subhorizon_phases"),
    ],
)
def test_inconsistent_subhorizons_are_rejected_naming_the_field(change, field):
    with pytest.raises(ProblemError) as info:
        replace(two_step_horizon(), **change)
    assert info.value.field == field


def test_translating_a_horizon_moves_its_waypoints_and_keeps_the_verdict():
    problem = two_step_horizon()
    moved = problem.translated([1.0, 2.0, 0.3])
    np.testing.assert_allclose(moved.waypoints[0].com, problem.waypoints[0].com + [1.0, 2.0, 0.3])
    a, b = solve_convex(problem), solve_convex(moved)
    assert a.feasible == b.feasible and a.cost == pytest.approx(b.cost, rel=1e-6)


@pytest.mark.parametrize(
    "normal,friction", [(None, None), ([0.0, 0.3, 1.0], None), (None, 0.4), ([0.1, 0.0, 2.0], 0.5)]
)
def test_a_moved_foothold_is_the_phase_made_anew_with_it(normal, friction):
    problem = two_step_horizon()
    nominal = problem.phases[0].contacts["RF"]
    candidate = nominal + [0.03, -0.02, 0.01]
    moved = problem.with_foothold("RF", nominal, candidate, normal, friction)
    for old, new in zip(problem.phases, moved.phases):
        if "RF" not in old.contacts or not np.allclose(old.contacts["RF"], nominal, atol=1e-9):
            assert new is old
            continue
        normals = dict(old.normals) if normal is None else {**old.normals, "RF": normal}
        frictions = dict(old.frictions) if friction is None else {**old.frictions, "RF": friction}
        made = Phase(old.duration_s, {**old.contacts, "RF": candidate}, normals, frictions)
        assert new == made and list(new.contacts) == list(made.contacts)
        for leg in made.contacts:
            np.testing.assert_array_equal(new.contacts[leg], made.contacts[leg])
            np.testing.assert_array_equal(new.normals[leg], made.normals[leg])
            assert not new.contacts[leg].flags.writeable and not new.normals[leg].flags.writeable
        assert dict(new.frictions) == dict(made.frictions)
    assert solve_convex(moved).feasible == solve_convex(problem.with_phases(moved.phases)).feasible


@pytest.mark.parametrize(
    "change,field",
    [
        (dict(candidate_w=[0.1, np.nan, 0.0]), "contacts.RF"),
        (dict(candidate_w=[0.1, 0.2]), "contacts.RF"),
        (dict(normal_w=[0.0, 0.0, 0.0]), "normals.RF"),
        (dict(friction=-0.1), "frictions.RF"),
    ],
)
def test_a_bad_moved_foothold_is_refused_naming_the_field(change, field):
    problem = two_step_horizon()
    nominal = problem.phases[0].contacts["RF"]
    args = dict(candidate_w=nominal + [0.03, 0.0, 0.0], normal_w=None, friction=None) | change
    with pytest.raises(ProblemError) as error:
        problem.with_foothold("RF", nominal, **args)
    assert error.value.field == field


def test_a_phase_moves_only_a_foot_it_stands_on():
    phase = two_step_horizon().phases[1]
    absent = next(leg for leg in ("LF", "RF", "LH", "RH") if leg not in phase.contacts)
    with pytest.raises(ProblemError, match="no contact"):
        phase.with_contact(absent, [0.0, 0.0, 0.0])


def test_a_nominal_foothold_that_is_no_point_is_refused():
    problem = two_step_horizon()
    with pytest.raises(ProblemError) as error:
        problem.with_foothold("RF", [0.1, 0.2], [0.1, 0.2, 0.0])
    assert error.value.field == "nominal"


def test_a_phase_stands_a_foot_on_a_point_as_allclose_judges_it():
    phase = two_step_horizon().phases[0]
    contact = phase.contacts["RF"]
    rng = np.random.default_rng(7)
    for scale in (1e-12, 1e-9, 5e-9, 1e-6, 1e-5, 1e-3):
        for _ in range(20):
            point = contact + rng.normal(scale=scale, size=3)
            assert phase.stands_on("RF", point) == bool(np.allclose(contact, point, atol=1e-9))
    absent = next(leg for leg in ("LF", "RF", "LH", "RH") if leg not in two_step_horizon().phases[1].contacts)
    assert not two_step_horizon().phases[1].stands_on(absent, contact)
    with pytest.raises(ProblemError, match="point"):
        phase.stands_on("RF", contact[:2])


def test_the_numbers_key_is_equal_exactly_when_the_numbers_are():
    problem = two_step_horizon()
    same = replace(problem, phases=tuple(replace(p, contacts=dict(p.contacts)) for p in problem.phases))
    assert numbers_key(same) == numbers_key(problem) and hash(numbers_key(same)) == hash(numbers_key(problem))
    assert numbers_key(replace(problem, name="renamed")) == numbers_key(problem)  # a label
    rf = problem.phases[-1].contacts["RF"]
    changed = [
        problem.with_foothold("RF", rf, rf + [0.0, 0.0, 1e-12]),
        replace(problem, friction=0.61),
        replace(problem, max_normal_force_n=1e3),
        replace(problem, angular="zero"),
        replace(problem, samples_per_phase=9),
        replace(problem, mass_kg=problem.mass_kg + 1e-9),
        problem.translated([0.0, 1e-9, 0.0]),
    ]
    keys = {numbers_key(p) for p in changed}
    assert len(keys) == len(changed) and numbers_key(problem) not in keys
