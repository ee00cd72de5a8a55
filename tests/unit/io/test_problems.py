"""The JSON problem/result formats (the public contract) and the safe JSON writer (footholds.io)."""

from __future__ import annotations

import copy
import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest
from conftest import delete_field as _delete
from conftest import set_field as _set

import footholds
from footholds.errors import ProblemError
from footholds.examples import crawl_transition
from footholds.feasibility.problem import TransitionProblem
from footholds.feasibility.result import TransitionResult
from footholds.io import (
    load_problems,
    problem_from_dict,
    problem_to_dict,
    read_json,
    write_json_atomic,
)

MODES = [
    ("zero", "sampled"),
    ("zero", "continuous"),
    ("tracked", "sampled"),
    ("tracked", "continuous"),
    ("bounded", "sampled"),
    ("bounded", "continuous"),
]


@pytest.fixture(scope="module")
def crawl() -> TransitionProblem:
    return crawl_transition()


@pytest.fixture(scope="module")
def crawl_dict(crawl) -> dict:
    return problem_to_dict(crawl)


def fresh(crawl_dict) -> dict:
    return copy.deepcopy(crawl_dict)


def through_json(data):
    return json.loads(json.dumps(data))


def strict_loads(text: str):
    """json.loads that refuses NaN/Infinity (what a strict JSON reader does)."""
    def refuse(token):
        raise ValueError(f"non-standard JSON constant {token}")

    return json.loads(text, parse_constant=refuse)


def mode_fields(angular: str, constraints: str) -> dict:
    fields = {"angular": angular, "constraints": constraints}
    if angular == "bounded":
        fields["angular_bound_nm"] = 20.0
    return fields


# --------------------------------------------------------------------------- problem round trip


@pytest.mark.parametrize("angular, constraints", MODES)
def test_problem_survives_json_round_trip_in_every_mode(angular, constraints):
    problem = crawl_transition(**mode_fields(angular, constraints))
    again = problem_from_dict(through_json(problem_to_dict(problem)))
    assert again == problem
    assert again.angular == angular and again.constraints == constraints
    assert again.angular_bound_nm == problem.angular_bound_nm


def test_problem_with_custom_boundary_samples_and_no_force_limit_survives_json_round_trip():
    problem = crawl_transition(
        boundary=("position", "velocity"), samples_per_phase=4, max_normal_force_n=None, name="custom"
    )
    data = through_json(problem_to_dict(problem))
    assert data["boundary"] == ["position", "velocity"]
    assert data["max_normal_force"] is None
    assert problem_from_dict(data) == problem


def test_problem_dict_is_strict_json_with_the_documented_fields(crawl):
    data = problem_to_dict(crawl)
    strict_loads(json.dumps(data, allow_nan=False))
    assert {"robot", "mass", "inertia", "friction", "max_normal_force", "phases", "initial", "final",
            "boundary", "angular", "constraints", "samples_per_phase", "name"} <= set(data)
    assert data["robot"] == "hyq"
    assert data["mass"] == crawl.mass_kg
    assert np.array_equal(data["inertia"], crawl.inertia_body)
    assert set(data["phases"][0]) == {"duration", "contacts", "normals"}
    assert "angular_bound" not in data  # only written when set


def test_problem_with_exactly_representable_tilted_normals_survives_json_round_trip(crawl_dict):
    data = fresh(crawl_dict)
    data["phases"][0]["normals"] = {"LF": [0.0, 0.0, 2.0], "RF": [3.0, 0.0, 4.0]}
    data["phases"][2]["normals"] = {"LH": [0.0, -3.0, 4.0]}
    problem = problem_from_dict(data)
    assert np.allclose(problem.phases[0].normals["RF"], [0.6, 0.0, 0.8])
    assert np.allclose(problem.phases[0].normals["LF"], [0.0, 0.0, 1.0])
    assert np.allclose(problem.phases[2].normals["LH"], [0.0, -0.6, 0.8])
    assert problem_from_dict(through_json(problem_to_dict(problem))) == problem


@pytest.mark.parametrize("normal", [[0.1, 0.0, 1.0], [0.3, -0.2, 0.9], [-0.25, 0.4, 1.3]])
def test_problem_with_tilted_normals_survives_json_round_trip_up_to_rounding(crawl_dict, normal):
    data = fresh(crawl_dict)
    data["phases"][1]["normals"]["LF"] = normal
    problem = problem_from_dict(data)
    again = problem_from_dict(through_json(problem_to_dict(problem)))
    unit = np.asarray(normal) / np.linalg.norm(normal)
    assert np.allclose(again.phases[1].normals["LF"], unit, rtol=0.0, atol=1e-15)
    assert again.phases[1].contacts.keys() == problem.phases[1].contacts.keys()
    assert again.replace(phases=problem.phases) == problem


@pytest.mark.parametrize("normal", [[0.3, -0.2, 0.9], [1.0, 0.0, 1.0], [1.0, 2.0, 2.0]])
def test_problem_with_tilted_normal_survives_json_round_trip_exactly(crawl_dict, normal):
    data = fresh(crawl_dict)
    data["phases"][1]["normals"]["LF"] = normal
    problem = problem_from_dict(data)
    assert problem_from_dict(through_json(problem_to_dict(problem))) == problem


def test_contact_order_in_json_does_not_change_the_problem(crawl_dict):
    data = fresh(crawl_dict)
    reordered = fresh(crawl_dict)
    reordered["phases"][0]["contacts"] = dict(reversed(list(data["phases"][0]["contacts"].items())))
    assert problem_from_dict(reordered) == problem_from_dict(data)


def test_omitted_optional_fields_take_the_documented_defaults(crawl_dict):
    data = {key: crawl_dict[key] for key in ("friction", "phases", "initial", "final")}
    data = copy.deepcopy(data)
    data["initial"] = {"com": data["initial"]["com"]}
    for phase in data["phases"]:
        del phase["normals"]
    problem = problem_from_dict(data)
    assert problem.robot == "hyq"
    assert problem.boundary == ("position", "velocity", "acceleration", "jerk")
    assert problem.angular == "tracked"
    assert problem.constraints == "sampled"
    assert problem.samples_per_phase == 10
    assert problem.max_normal_force_n is None
    assert problem.name is None
    assert np.array_equal(problem.initial.com_vel, np.zeros(3))
    assert all(np.array_equal(n, [0.0, 0.0, 1.0]) for p in problem.phases for n in p.normals.values())


# --------------------------------------------------------------------------- validation (field paths)


BAD_FIELDS = [
    ("missing friction", _delete(["friction"]), "friction", "required"),
    ("missing phases", _delete(["phases"]), "phases", "required"),
    ("missing initial", _delete(["initial"]), "initial", "required"),
    ("missing final", _delete(["final"]), "final", "required"),
    ("missing initial.com", _delete(["initial", "com"]), "initial.com", "required"),
    ("unknown top-level field", _set(["colour"], "red"), "colour", "allowed fields"),
    ("unknown phase field", _set(["phases", 1, "speed"], 1.0), "phases[1].speed", "allowed fields"),
    ("unknown state field", _set(["final", "omega"], [0, 0, 0]), "final.omega", "allowed fields"),
    ("NaN friction", _set(["friction"], float("nan")), "friction", "finite"),
    ("infinite duration", _set(["phases", 0, "duration"], float("inf")), "phases[0].duration", "finite"),
    ("NaN in com", _set(["initial", "com"], [0.0, float("nan"), 0.5]), "initial.com", "finite"),
    ("com of two numbers", _set(["initial", "com"], [0.0, 0.5]), "initial.com", "3 numbers"),
    ("boolean friction", _set(["friction"], True), "friction", "number"),
    ("boolean in a contact", _set(["phases", 0, "contacts", "LF"], [True, 0, 0]), "phases[0].contacts.LF", "3 numbers"),
    ("zero duration", _set(["phases", 0, "duration"], 0.0), "phases[0].duration", "> 0"),
    ("negative duration", _set(["phases", 2, "duration"], -0.1), "phases[2].duration", "> 0"),
    ("phase without contacts", _set(["phases", 1, "contacts"], {}), "phases[1].contacts", "at least one contact"),
    ("empty phases", _set(["phases"], []), "phases", "non-empty"),
    ("zero normal", _set(["phases", 0, "normals", "LF"], [0, 0, 0]), "phases[0].normals.LF", "nonzero"),
    ("zero friction", _set(["friction"], 0.0), "friction", "> 0"),
    ("negative friction", _set(["friction"], -0.5), "friction", "> 0"),
    ("unknown leg", _set(["phases", 0, "contacts", "XX"], [0, 0, 0]), "phases[0].contacts.XX", "allowed legs"),
    ("normal of a lifted foot", _set(["phases", 1, "normals", "RF"], [0, 0, 1]), "phases[1].normals.RF", "no contact"),
    ("bounded without bound", _set(["angular"], "bounded"), "angular_bound", "required"),
    ("unknown angular mode", _set(["angular"], "free"), "angular", '"zero", "tracked", "bounded"'),
    ("unknown constraint mode", _set(["constraints"], "dense"), "constraints", '"sampled", "continuous"'),
    ("boundary not a prefix", _set(["boundary"], ["position", "acceleration"]), "boundary", "consecutive"),
    ("unknown boundary order", _set(["boundary"], ["position", "snap"]), "boundary[1]", '"position"'),
    ("one sample per phase", _set(["samples_per_phase"], 1), "samples_per_phase", ">= 2"),
    ("fractional samples", _set(["samples_per_phase"], 2.5), "samples_per_phase", "integer"),
    ("non-symmetric inertia", _set(["inertia"], [[4, 1, 0], [0, 11, 0], [0, 0, 12]]), "inertia", "symmetric"),
    ("negative mass", _set(["mass"], -90.0), "mass", "> 0"),
    ("unknown robot", _set(["robot"], "anymal"), "robot", '"hyq"'),
]


@pytest.mark.parametrize("mutate, field, allowed", [c[1:] for c in BAD_FIELDS], ids=[c[0] for c in BAD_FIELDS])
def test_invalid_problem_field_is_rejected_naming_its_path(crawl_dict, mutate, field, allowed):
    data = fresh(crawl_dict)
    mutate(data)
    with pytest.raises(ProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == field
    assert allowed in info.value.reason
    assert str(info.value).startswith(f"{field}: ")


@pytest.mark.parametrize("value", [float("nan"), float("inf")], ids=["NaN", "Infinity"])
def test_non_finite_samples_per_phase_is_a_problem_error(crawl_dict, value):
    data = fresh(crawl_dict)
    data["samples_per_phase"] = value
    with pytest.raises(ProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == "samples_per_phase"


@pytest.mark.parametrize(
    "mutate, field",
    [
        (_set(["mass"], 10**400), "mass"),
        (_set(["phases", 0, "duration"], 10**400), "phases[0].duration"),
        (_set(["initial", "com"], [10**400, 0, 0]), "initial.com"),
        (_set(["samples_per_phase"], 10**400), "samples_per_phase"),
    ],
    ids=["mass", "duration", "com", "samples_per_phase"],
)
def test_integer_too_large_for_a_float_is_a_problem_error(crawl_dict, mutate, field):
    data = fresh(crawl_dict)
    mutate(data)
    with pytest.raises(ProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == field


def test_non_object_problem_is_rejected(crawl_dict):
    with pytest.raises(ProblemError, match="JSON object"):
        problem_from_dict([1, 2, 3])
    with pytest.raises(ProblemError) as info:
        problem_from_dict({**fresh(crawl_dict), "initial": [0, 0, 0.5]})
    assert info.value.field == "initial"
    with pytest.raises(ProblemError) as info:
        problem_from_dict({**fresh(crawl_dict), "phases": [5]})
    assert info.value.field == "phases[0]"


# --------------------------------------------------------------------------- robot, mass, inertia


def test_unknown_robot_is_rejected_naming_the_allowed_robots(crawl_dict):
    data = fresh(crawl_dict)
    data["robot"] = "anymal"
    with pytest.raises(ProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == "robot"
    assert '"hyq"' in info.value.reason and "anymal" in info.value.reason


def test_mass_and_inertia_default_to_the_named_robot_model(crawl, crawl_dict):
    data = fresh(crawl_dict)
    del data["mass"], data["inertia"]
    problem = problem_from_dict(data)
    assert problem.mass_kg == crawl.mass_kg
    assert np.array_equal(problem.inertia_body, crawl.inertia_body)


def test_mass_override_is_used_with_the_model_inertia(crawl, crawl_dict):
    data = fresh(crawl_dict)
    data["mass"] = 42.5
    del data["inertia"]
    problem = problem_from_dict(data)
    assert problem.mass_kg == 42.5
    assert np.array_equal(problem.inertia_body, crawl.inertia_body)


def test_inertia_override_is_used_with_the_model_mass(crawl, crawl_dict):
    data = fresh(crawl_dict)
    del data["mass"]
    data["inertia"] = [[2.0, 0.0, 0.0], [0.0, 3.0, 0.1], [0.0, 0.1, 4.0]]
    problem = problem_from_dict(data)
    assert problem.mass_kg == crawl.mass_kg
    assert np.array_equal(problem.inertia_body, data["inertia"])


def test_mass_override_changes_the_solution(crawl_dict):
    light = fresh(crawl_dict)
    light["mass"] = 30.0
    heavy = footholds.check(fresh(crawl_dict))
    result = footholds.check(light)
    assert result.feasible and heavy.feasible
    total_fz = lambda r: sum(f[2] for f in r.samples[0].forces.values())  # noqa: E731
    assert total_fz(result) == pytest.approx(30.0 / crawl_dict["mass"] * total_fz(heavy), rel=0.05)


# --------------------------------------------------------------------------- result round trip


@pytest.mark.parametrize("angular, constraints", [("tracked", "sampled"), ("zero", "continuous"), ("bounded", "sampled")])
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


def test_feasible_result_dict_has_the_documented_fields(crawl):
    data = footholds.check(crawl).to_dict()
    assert {"feasible", "status", "cost", "formulation", "angular", "constraints", "solver",
            "build_time_s", "solve_time_s", "iterations", "com", "samples"} <= set(data)
    assert data["feasible"] is True and data["status"] == "optimal" and data["formulation"] == "convex"
    segment = data["com"]["segments"][0]
    assert segment["t_start"] == 0.0 and segment["t_end"] == pytest.approx(crawl.duration_s)
    assert len(segment["control_points"]) == crawl.curve_degree + 1
    assert len(data["samples"]) == crawl.samples_per_phase * len(crawl.phases)
    sample = data["samples"][0]
    assert set(sample) == {"t", "phase", "L_dot", "L_dot_ref", "forces"}
    assert set(sample["forces"]) == set(crawl.phases[0].legs)
    assert all(len(f) == 3 for f in sample["forces"].values())


def test_infeasible_result_survives_json_round_trip(crawl):
    problem = crawl.replace(max_normal_force_n=10.0)
    result = footholds.check(problem)
    assert not result.feasible
    data = result.to_dict()
    assert "com" not in data and "samples" not in data and data["cost"] is None
    reloaded = TransitionResult.from_dict(json.loads(json.dumps(data)), problem)
    assert reloaded.to_dict() == data
    report = reloaded.verify()
    assert report.ok and not report.checked


def test_result_from_dict_ignores_the_verification_entry(crawl):
    result = footholds.check(crawl)
    data = result.to_dict()
    withextra = {**data, "verification": {"ok": True}}
    assert TransitionResult.from_dict(withextra, crawl).to_dict() == data


def test_tampered_result_fails_verification(crawl):
    data = footholds.check(crawl).to_dict()
    data = through_json(data)
    for sample in data["samples"]:
        for force in sample["forces"].values():
            force[2] *= 0.5
    assert not TransitionResult.from_dict(data, crawl).verify().ok


# --------------------------------------------------------------------------- load_problems / read_json


def test_load_problems_accepts_a_path_string_and_a_path_object(tmp_path, crawl, crawl_dict):
    single = tmp_path / "one.json"
    single.write_text(json.dumps(crawl_dict))
    many = tmp_path / "many.json"
    many.write_text(json.dumps([crawl_dict, crawl_dict]))
    assert load_problems(str(single)) == [crawl]
    assert load_problems(single) == [crawl]
    loaded = load_problems(many)
    assert isinstance(loaded, list) and len(loaded) == 2 and all(p == crawl for p in loaded)


def test_load_problems_accepts_a_dict_a_problem_and_a_mixed_list(crawl, crawl_dict):
    assert load_problems(fresh(crawl_dict)) == [crawl]
    assert load_problems(crawl) == [crawl]
    assert load_problems(crawl)[0] is crawl
    mixed = load_problems([crawl, fresh(crawl_dict)])
    assert isinstance(mixed, list) and len(mixed) == 2
    assert mixed[0] is crawl and mixed[1] == crawl


def test_load_problems_prefixes_error_fields_with_the_list_index(crawl_dict):
    bad = fresh(crawl_dict)
    bad["phases"][0]["duration"] = -1.0
    with pytest.raises(ProblemError) as info:
        load_problems([fresh(crawl_dict), bad])
    assert info.value.field == "[1].phases[0].duration"
    assert str(info.value).startswith("[1].phases[0].duration: ")
    with pytest.raises(ProblemError) as info:
        load_problems([fresh(crawl_dict), fresh(crawl_dict), {**fresh(crawl_dict), "extra": 1}])
    assert info.value.field == "[2].extra"
    with pytest.raises(ProblemError) as info:
        load_problems([7])
    assert info.value.field == "[0]"


def test_load_problems_gives_unprefixed_fields_for_a_single_object(tmp_path, crawl_dict):
    bad = fresh(crawl_dict)
    bad["phases"][0]["duration"] = -1.0
    with pytest.raises(ProblemError) as info:
        load_problems(bad)
    assert info.value.field == "phases[0].duration"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    with pytest.raises(ProblemError) as info:
        load_problems(path)
    assert info.value.field == "phases[0].duration"


def test_load_problems_rejects_an_empty_list(tmp_path):
    with pytest.raises(ProblemError, match="empty"):
        load_problems([])
    path = tmp_path / "empty.json"
    path.write_text("[]")
    with pytest.raises(ProblemError, match="empty"):
        load_problems(path)


def test_load_problems_rejects_a_top_level_number(tmp_path):
    path = tmp_path / "number.json"
    path.write_text("42")
    with pytest.raises(ProblemError, match="JSON object"):
        load_problems(path)


@pytest.mark.parametrize("entry", [load_problems, footholds.check], ids=["load_problems", "check"])
def test_a_file_holding_a_json_string_is_rejected_not_followed(tmp_path, crawl_dict, entry):
    target = tmp_path / "real.json"
    target.write_text(json.dumps(crawl_dict))
    path = tmp_path / "string.json"
    path.write_text(json.dumps(str(target)))
    with pytest.raises(ProblemError, match="JSON object"):
        entry(path)


def test_read_json_names_the_file_when_it_is_missing(tmp_path):
    path = tmp_path / "absent.json"
    with pytest.raises(ProblemError) as info:
        read_json(path)
    assert info.value.field == str(path)
    assert "not found" in info.value.reason


def test_read_json_names_the_file_and_position_when_it_is_not_json(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"friction": 0.6,\n  oops}')
    with pytest.raises(ProblemError) as info:
        read_json(path)
    assert info.value.field == str(path)
    assert "not valid JSON" in info.value.reason and "line 2" in info.value.reason


def test_read_json_rejects_a_directory_and_undecodable_bytes(tmp_path):
    with pytest.raises(ProblemError, match="cannot read"):
        read_json(tmp_path)
    path = tmp_path / "latin1.json"
    path.write_bytes(b'{"name": "\xe9"}')
    with pytest.raises(ProblemError, match="cannot read"):
        read_json(path)


def test_read_json_rejects_absurdly_deep_nesting(tmp_path):
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ProblemError, match="deep"):
        read_json(path)


def test_non_finite_json_constants_reach_validation_and_are_rejected(tmp_path, crawl_dict):
    text = json.dumps(fresh(crawl_dict)).replace('"friction": 0.6', '"friction": Infinity')
    path = tmp_path / "inf.json"
    path.write_text(text)
    with pytest.raises(ProblemError) as info:
        load_problems(path)
    assert info.value.field == "friction" and "finite" in info.value.reason


# --------------------------------------------------------------------------- write_json_atomic


def test_write_json_atomic_writes_strict_json_with_nan_as_null(tmp_path):
    path = tmp_path / "out.json"
    write_json_atomic(path, {"a": float("nan"), "b": [1.0, float("inf"), (float("-inf"), 2)],
                             "c": {"d": np.float64("nan"), "e": "text", "f": None, "g": True}})
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert strict_loads(text) == {"a": None, "b": [1.0, None, [None, 2]],
                                  "c": {"d": None, "e": "text", "f": None, "g": True}}
    assert text.endswith("\n")


def test_write_json_atomic_leaves_no_temporary_files(tmp_path):
    path = tmp_path / "out.json"
    write_json_atomic(path, [1, 2, 3])
    write_json_atomic(path, {"again": 1})
    assert sorted(os.listdir(tmp_path)) == ["out.json"]
    assert json.loads(path.read_text()) == {"again": 1}


def test_write_json_atomic_accepts_a_bare_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_json_atomic("bare.json", {"x": 1})
    assert sorted(os.listdir(tmp_path)) == ["bare.json"]
    assert json.loads(Path("bare.json").read_text()) == {"x": 1}


def test_write_json_atomic_keeps_the_old_file_when_the_data_cannot_be_serialized(tmp_path):
    path = tmp_path / "out.json"
    path.write_text('{"old": true}\n')
    with pytest.raises(TypeError):
        write_json_atomic(path, {"bad": object()})
    assert path.read_text() == '{"old": true}\n'
    assert sorted(os.listdir(tmp_path)) == ["out.json"]


def test_write_json_atomic_refuses_a_folder_as_target(tmp_path):
    target = tmp_path / "is_a_dir"
    (target / "child").mkdir(parents=True)
    with pytest.raises(ProblemError, match="folder"):
        write_json_atomic(target, {"x": 1})
    assert sorted(os.listdir(tmp_path)) == ["is_a_dir"]


def test_write_json_atomic_removes_its_temporary_file_when_the_rename_fails(tmp_path, monkeypatch):
    def failing_replace(src, dst):
        raise OSError("disk went away")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk went away"):
        write_json_atomic(tmp_path / "out.json", {"x": 1})
    assert os.listdir(tmp_path) == []


def test_write_json_atomic_creates_files_with_the_usual_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        path = tmp_path / "out.json"
        write_json_atomic(path, {"x": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_check_results_round_trip_through_write_json_atomic(tmp_path, crawl):
    result = footholds.check(crawl)
    path = tmp_path / "result.json"
    write_json_atomic(path, result.to_dict())
    data = strict_loads(path.read_text())
    reloaded = TransitionResult.from_dict(data, crawl)
    assert reloaded.to_dict() == result.to_dict()
    assert reloaded.verify().ok
