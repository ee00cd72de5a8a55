"""Results in JSON (the public contract): feasible, infeasible and nonlinear results round-trip and still verify."""

import dataclasses
import json
import pickle

import numpy as np
import pytest

import footholds
from footholds import TransitionResult
from footholds.examples import crawl_transition
from footholds.feasibility.convex import solve_convex
from footholds.feasibility.nonlinear import solve_nonlinear
from footholds.feasibility.result import DeferredSamples, Sample
from helpers import mode_fields, through_json, two_step_horizon


@pytest.mark.parametrize(
    "angular, constraints", [("tracked", "sampled"), ("zero", "continuous"), ("bounded", "sampled")]
)
def test_feasible_result_survives_json_round_trip_and_still_verifies(angular, constraints):
    problem = crawl_transition(**mode_fields(angular, constraints))
    result = footholds.check(problem)
    assert result.feasible
    data = result.to_dict()
    text = json.dumps(data, allow_nan=False)
    reloaded = TransitionResult.from_dict(json.loads(text), problem)
    assert reloaded.to_dict() == data
    assert json.dumps(reloaded.to_dict(), allow_nan=False) == text
    assert reloaded.problem is problem
    assert reloaded.verify(problem).ok
    assert reloaded.verify().ok


def test_feasible_result_dict_has_the_documented_fields(crawl_problem):
    data = footholds.check(crawl_problem).to_dict()
    assert {
        "feasible",
        "status",
        "cost",
        "formulation",
        "angular",
        "constraints",
        "solver",
        "build_time_s",
        "solve_time_s",
        "iterations",
        "com",
        "samples",
    } <= set(data)
    assert data["feasible"] is True and data["status"] == "optimal" and data["formulation"] == "convex"
    segment = data["com"]["segments"][0]
    assert segment["t_start"] == 0.0 and segment["t_end"] == pytest.approx(crawl_problem.duration_s)
    assert len(segment["control_points"]) == crawl_problem.curve_degree + 1
    assert len(data["samples"]) == crawl_problem.samples_per_phase * len(crawl_problem.phases)
    sample = data["samples"][0]
    assert set(sample) == {"t", "phase", "L_dot", "L_dot_ref", "forces"}
    assert set(sample["forces"]) == set(crawl_problem.phases[0].legs)
    assert all(len(f) == 3 for f in sample["forces"].values())


def test_infeasible_result_survives_json_round_trip(crawl_problem):
    problem = crawl_problem.replace(max_normal_force_n=10.0)
    result = footholds.check(problem)
    assert not result.feasible
    data = result.to_dict()
    assert "com" not in data and "samples" not in data and data["cost"] is None
    reloaded = TransitionResult.from_dict(json.loads(json.dumps(data)), problem)
    assert reloaded.to_dict() == data
    report = reloaded.verify()
    assert report.ok and not report.checked


def test_result_from_dict_ignores_the_verification_entry(crawl_problem):
    result = footholds.check(crawl_problem)
    data = result.to_dict()
    withextra = {**data, "verification": {"ok": True}}
    assert TransitionResult.from_dict(withextra, crawl_problem).to_dict() == data


def test_tampered_result_fails_verification(crawl_problem):
    data = footholds.check(crawl_problem).to_dict()
    data = through_json(data)
    for sample in data["samples"]:
        for force in sample["forces"].values():
            force[2] *= 0.5
    assert not TransitionResult.from_dict(data, crawl_problem).verify().ok


def test_nonlinear_results_round_trip_through_json_with_orientation_and_offsets():
    problem = two_step_horizon()
    result = solve_nonlinear(problem)
    data = result.to_dict()
    assert set(data["samples"][0]["orientation"]) == {"theta", "theta_dot", "theta_ddot"}
    assert len(data["waypoint_offsets"]) == 2 and "orientation" in data
    again = TransitionResult.from_dict(data, problem)
    assert again.to_dict() == data
    assert again.verify(dense_per_phase=4).ok


def test_deferred_samples_are_made_once_at_their_first_read():
    made = []

    def make():
        made.append(1)
        return [Sample(0.0, 0, np.zeros(3), np.zeros(3), {})]

    result = TransitionResult(
        True, "optimal", 0.0, "convex", "zero", "sampled", "cwc", 0.0, 0.0, samples=DeferredSamples(make)
    )
    assert made == []
    samples = result.samples
    assert isinstance(samples, tuple) and len(samples) == 1 and made == [1]
    assert result.samples is samples and made == [1]
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.samples = ()
    assert TransitionResult(False, "infeasible", None, "convex", "zero", "sampled", "piqp", 0.0, 0.0).samples == ()


@pytest.mark.parametrize(
    "horizon, solve",
    [(False, solve_convex), (True, solve_convex), (True, solve_nonlinear)],
    ids=["convex, one sub-horizon", "convex, two sub-horizons", "nonlinear, two sub-horizons"],
)
def test_a_result_pickles_its_deferred_samples_as_the_ones_it_makes(crawl_problem, horizon, solve):
    problem = two_step_horizon() if horizon else crawl_problem.replace(angular="zero")
    result = solve(problem)
    assert result.feasible
    unread = pickle.loads(pickle.dumps(result))  # packed before the samples are made
    made = result.samples
    read = pickle.loads(pickle.dumps(result))  # packed from the samples made
    assert len(made) == len(unread.samples) == len(read.samples) == len(problem.phases) * problem.samples_per_phase
    for a, b, c in zip(made, unread.samples, read.samples):
        assert a.t_s == b.t_s == c.t_s and a.phase == b.phase == c.phase
        for name in ("l_dot", "l_dot_ref"):
            assert np.array_equal(getattr(a, name), getattr(b, name)) and np.array_equal(
                getattr(a, name), getattr(c, name)
            )
        assert list(a.forces) == list(b.forces) == list(c.forces)
        assert all(np.array_equal(a.forces[leg], b.forces[leg]) for leg in a.forces)
        assert (a.orientation is None) == (b.orientation is None) == (solve is solve_convex)
        if a.orientation is not None:
            assert all(np.array_equal(x, y) for x, y in zip(a.orientation, b.orientation))
    assert unread.verify(problem).ok
