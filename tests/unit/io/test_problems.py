"""The JSON problem format (the public contract) and the readers of problem files (footholds.io)."""

import copy
import json
from dataclasses import replace

import numpy as np
import pytest

import footholds
from footholds import ProblemError
from footholds.examples import crawl_transition
from footholds.io import load_problems, problem_from_dict, problem_to_dict, read_json
from footholds.robot import ROBOTS, load
from helpers import (
    delete_field,
    fresh,
    mode_fields,
    set_field,
    step_problem,
    strict_loads,
    through_json,
    two_step_horizon,
)

MODES = [
    ("zero", "sampled"),
    ("zero", "continuous"),
    ("tracked", "sampled"),
    ("tracked", "continuous"),
    ("bounded", "sampled"),
    ("bounded", "continuous"),
]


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


def test_problem_dict_is_strict_json_with_the_documented_fields(crawl_problem):
    data = problem_to_dict(crawl_problem)
    strict_loads(json.dumps(data, allow_nan=False))
    assert {
        "robot",
        "mass",
        "inertia",
        "friction",
        "max_normal_force",
        "phases",
        "initial",
        "final",
        "boundary",
        "angular",
        "constraints",
        "samples_per_phase",
        "name",
    } <= set(data)
    assert data["robot"] == "hyq"
    assert data["mass"] == crawl_problem.mass_kg
    assert np.array_equal(data["inertia"], crawl_problem.inertia_body)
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


def test_a_contact_s_own_friction_survives_json_round_trip_and_is_written_only_where_given(crawl_dict):
    data = fresh(crawl_dict)
    data["phases"][0]["frictions"] = {"RF": 0.25, "LF": 0.5}
    problem = problem_from_dict(data)
    assert problem.contact_frictions(problem.phases[0]) == (0.5, 0.25, problem.friction, problem.friction)
    written = problem_to_dict(problem)
    assert written["phases"][0]["frictions"] == {"LF": 0.5, "RF": 0.25}
    assert all("frictions" not in phase for phase in written["phases"][1:])
    assert problem_from_dict(through_json(written)) == problem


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


def test_waypoints_and_subhorizon_phases_round_trip_through_json():
    problem = two_step_horizon()
    data = problem_to_dict(problem)
    assert data["subhorizon_phases"] == [3, 3] and len(data["waypoints"]) == 1
    assert problem_from_dict(data) == problem
    single = problem_to_dict(step_problem())
    assert "waypoints" not in single and "subhorizon_phases" not in single


# --------------------------------------------------------------------------- validation (field paths)


BAD_FIELDS = [
    ("missing friction", delete_field(["friction"]), "friction", "required"),
    ("missing phases", delete_field(["phases"]), "phases", "required"),
    ("missing initial", delete_field(["initial"]), "initial", "required"),
    ("missing final", delete_field(["final"]), "final", "required"),
    ("missing initial.com", delete_field(["initial", "com"]), "initial.com", "required"),
    ("unknown top-level field", set_field(["colour"], "red"), "colour", "allowed fields"),
    ("unknown phase field", set_field(["phases", 1, "speed"], 1.0), "phases[1].speed", "allowed fields"),
    ("unknown state field", set_field(["final", "omega"], [0, 0, 0]), "final.omega", "allowed fields"),
    ("NaN friction", set_field(["friction"], float("nan")), "friction", "finite"),
    ("infinite duration", set_field(["phases", 0, "duration"], float("inf")), "phases[0].duration", "finite"),
    ("NaN in com", set_field(["initial", "com"], [0.0, float("nan"), 0.5]), "initial.com", "finite"),
    ("com of two numbers", set_field(["initial", "com"], [0.0, 0.5]), "initial.com", "3 numbers"),
    ("boolean friction", set_field(["friction"], True), "friction", "number"),
    (
        "boolean in a contact",
        set_field(["phases", 0, "contacts", "LF"], [True, 0, 0]),
        "phases[0].contacts.LF",
        "3 numbers",
    ),
    ("zero duration", set_field(["phases", 0, "duration"], 0.0), "phases[0].duration", "> 0"),
    ("negative duration", set_field(["phases", 2, "duration"], -0.1), "phases[2].duration", "> 0"),
    ("phase without contacts", set_field(["phases", 1, "contacts"], {}), "phases[1].contacts", "at least one contact"),
    ("empty phases", set_field(["phases"], []), "phases", "non-empty"),
    ("zero normal", set_field(["phases", 0, "normals", "LF"], [0, 0, 0]), "phases[0].normals.LF", "nonzero"),
    ("zero friction", set_field(["friction"], 0.0), "friction", "> 0"),
    ("zero contact friction", set_field(["phases", 0, "frictions"], {"LF": 0.0}), "phases[0].frictions.LF", "> 0"),
    ("frictions not a map", set_field(["phases", 0, "frictions"], [0.5]), "phases[0].frictions", "must map"),
    (
        "friction of a lifted foot",
        set_field(["phases", 1, "frictions"], {"RF": 0.5}),
        "phases[1].frictions.RF",
        "no contact",
    ),
    ("negative friction", set_field(["friction"], -0.5), "friction", "> 0"),
    ("unknown leg", set_field(["phases", 0, "contacts", "XX"], [0, 0, 0]), "phases[0].contacts.XX", "allowed legs"),
    (
        "normal of a lifted foot",
        set_field(["phases", 1, "normals", "RF"], [0, 0, 1]),
        "phases[1].normals.RF",
        "no contact",
    ),
    ("bounded without bound", set_field(["angular"], "bounded"), "angular_bound", "required"),
    ("unknown angular mode", set_field(["angular"], "free"), "angular", '"zero", "tracked", "bounded"'),
    ("unknown constraint mode", set_field(["constraints"], "dense"), "constraints", '"sampled", "continuous"'),
    ("boundary not a prefix", set_field(["boundary"], ["position", "acceleration"]), "boundary", "consecutive"),
    ("unknown boundary order", set_field(["boundary"], ["position", "snap"]), "boundary[1]", '"position"'),
    ("one sample per phase", set_field(["samples_per_phase"], 1), "samples_per_phase", ">= 2"),
    ("fractional samples", set_field(["samples_per_phase"], 2.5), "samples_per_phase", "integer"),
    ("non-symmetric inertia", set_field(["inertia"], [[4, 1, 0], [0, 11, 0], [0, 0, 12]]), "inertia", "symmetric"),
    ("negative mass", set_field(["mass"], -90.0), "mass", "> 0"),
    ("unknown robot", set_field(["robot"], "spot"), "robot", '"hyq", "go1", "go2"'),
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
        (set_field(["mass"], 10**400), "mass"),
        (set_field(["phases", 0, "duration"], 10**400), "phases[0].duration"),
        (set_field(["initial", "com"], [10**400, 0, 0]), "initial.com"),
        (set_field(["samples_per_phase"], 10**400), "samples_per_phase"),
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
    data["robot"] = "spot"
    with pytest.raises(ProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == "robot"
    assert all(f'"{name}"' in info.value.reason for name in ROBOTS) and "spot" in info.value.reason


def test_mass_and_inertia_default_to_the_named_robot_model(crawl_problem, crawl_dict):
    data = fresh(crawl_dict)
    del data["mass"], data["inertia"]
    problem = problem_from_dict(data)
    assert problem.mass_kg == crawl_problem.mass_kg
    assert np.array_equal(problem.inertia_body, crawl_problem.inertia_body)


def test_mass_override_is_used_with_the_model_inertia(crawl_problem, crawl_dict):
    data = fresh(crawl_dict)
    data["mass"] = 42.5
    del data["inertia"]
    problem = problem_from_dict(data)
    assert problem.mass_kg == 42.5
    assert np.array_equal(problem.inertia_body, crawl_problem.inertia_body)


def test_inertia_override_is_used_with_the_model_mass(crawl_problem, crawl_dict):
    data = fresh(crawl_dict)
    del data["mass"]
    data["inertia"] = [[2.0, 0.0, 0.0], [0.0, 3.0, 0.1], [0.0, 0.1, 4.0]]
    problem = problem_from_dict(data)
    assert problem.mass_kg == crawl_problem.mass_kg
    assert np.array_equal(problem.inertia_body, data["inertia"])


@pytest.mark.parametrize("name", ["go2", "solo12"])
def test_a_problem_naming_its_robot_takes_that_robot_s_urdf_mass_and_inertia(crawl_dict, name):
    data = fresh(crawl_dict)
    del data["mass"], data["inertia"]
    data["robot"] = name
    problem = problem_from_dict(data)
    assert problem.robot == name
    assert problem.mass_kg == load(name).mass_kg
    assert np.array_equal(problem.inertia_body, load(name).inertia_body)


def test_the_reader_s_robot_is_the_robot_of_problems_that_name_none(crawl_dict):
    unnamed = fresh(crawl_dict)
    del unnamed["robot"], unnamed["mass"], unnamed["inertia"]
    named = {**unnamed, "robot": "hyq"}
    first, second = load_problems([unnamed, named], robot="go2")
    assert (first.robot, first.mass_kg) == ("go2", load("go2").mass_kg)
    assert (second.robot, second.mass_kg) == ("hyq", load("hyq").mass_kg)  # the file's name wins


def test_a_robot_model_given_to_the_reader_is_known_by_its_name(crawl_dict):
    model = replace(load("go2"), name="my_quadruped")  # as a URDF read with from_urdf would be
    data = fresh(crawl_dict)
    del data["mass"], data["inertia"]
    data["robot"] = "my_quadruped"
    problem = problem_from_dict(data, robot=model)
    assert problem.robot == "my_quadruped" and problem.mass_kg == model.mass_kg
    with pytest.raises(ProblemError) as info:
        problem_from_dict(data)  # without the model the name is unknown
    assert info.value.field == "robot" and "my_quadruped" in info.value.reason


def test_a_problem_that_names_no_robot_reads_as_hyq_as_before(crawl_dict):
    data = fresh(crawl_dict)
    del data["robot"]
    assert problem_from_dict(data).robot == "hyq"


def test_mass_override_changes_the_solution(crawl_dict):
    light = fresh(crawl_dict)
    light["mass"] = 30.0
    heavy = footholds.check(fresh(crawl_dict))
    result = footholds.check(light)
    assert result.feasible and heavy.feasible
    total_fz = lambda r: sum(f[2] for f in r.samples[0].forces.values())
    assert total_fz(result) == pytest.approx(30.0 / crawl_dict["mass"] * total_fz(heavy), rel=0.05)


# --------------------------------------------------------------------------- load_problems / read_json


def test_load_problems_accepts_a_path_string_and_a_path_object(tmp_path, crawl_problem, crawl_dict):
    single = tmp_path / "one.json"
    single.write_text(json.dumps(crawl_dict))
    many = tmp_path / "many.json"
    many.write_text(json.dumps([crawl_dict, crawl_dict]))
    assert load_problems(str(single)) == [crawl_problem]
    assert load_problems(single) == [crawl_problem]
    loaded = load_problems(many)
    assert isinstance(loaded, list) and len(loaded) == 2 and all(p == crawl_problem for p in loaded)


def test_load_problems_accepts_a_dict_a_problem_and_a_mixed_list(crawl_problem, crawl_dict):
    assert load_problems(fresh(crawl_dict)) == [crawl_problem]
    assert load_problems(crawl_problem) == [crawl_problem]
    assert load_problems(crawl_problem)[0] is crawl_problem
    mixed = load_problems([crawl_problem, fresh(crawl_dict)])
    assert isinstance(mixed, list) and len(mixed) == 2
    assert mixed[0] is crawl_problem and mixed[1] == crawl_problem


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
