"""`footholds check`, `example` and `plan`: exit codes, messages, the summary table and the results file."""

from __future__ import annotations

import copy
import json
import os

import pytest

from footholds.cli import main
from footholds.examples import crawl_transition
from footholds.feasibility.batch import MIN_SHARE
from footholds.io import problem_to_dict
from footholds.robot import load, robot_defaults
from helpers import delete_field, fresh, infeasible, problem_family, read_strict, set_field, write_json

CHECK_OPTIONS = [
    "--example",
    "-o",
    "--output",
    "--formulation",
    "--solver",
    "--angular",
    "--angular-bound",
    "--constraints",
    "--samples",
    "--time-limit",
    "--no-verify",
    "--workers",
    "--robot",
    "--urdf",
    "--foot-frames",
    "PROBLEMS.json",
]


def run_check(capsys, *args):
    code = main(["check", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def table(out: str) -> list[str]:
    """The summary table's lines (header, rule, rows), wherever it starts in the output."""
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.lstrip().startswith("#  name"))
    return lines[start:]


# --------------------------------------------------------------------------- good inputs


def test_feasible_problem_exits_0_prints_the_table_and_writes_a_verified_dict(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "p.json", fresh(crawl_dict))
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    assert code == 0, err
    assert err == ""
    header = table(out)[0]
    for column in ("name", "feasible", "status", "cost", "build ms", "solve ms", "verified"):
        assert column in header
    row = table(out)[2]
    assert "crawl RF step 0.2 m" in row and "true" in row and "optimal" in row and "yes" in row
    assert f"results written to {out_path}" in out
    result = read_strict(out_path)
    assert isinstance(result, dict)
    assert result["feasible"] is True and result["status"] == "optimal"
    assert result["verification"]["ok"] is True
    assert result["com"]["segments"] and result["samples"]
    assert sorted(os.listdir(tmp_path)) == ["out.json", "p.json"]


def test_a_single_problem_gets_an_account_of_its_answer(tmp_path, capsys, crawl_dict):
    code, out, err = run_check(capsys, write_json(tmp_path / "p.json", fresh(crawl_dict)))
    assert code == 0, err
    assert "verdict: FEASIBLE" in out
    assert "verification: ok" in out
    assert "peak vertical force" in out


def test_infeasible_problem_is_a_valid_answer_and_exits_0(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "p.json", infeasible(crawl_dict))
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    assert code == 0, err
    row = table(out)[2]
    assert "too weak" in row and "false" in row and "infeasible" in row
    result = read_strict(out_path)
    assert result["feasible"] is False and result["status"] == "infeasible"
    assert result["cost"] is None
    assert "com" not in result and "samples" not in result


def test_list_input_gives_a_list_of_results_in_order(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "many.json", [fresh(crawl_dict), infeasible(crawl_dict), fresh(crawl_dict)])
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    assert code == 0, err
    rows = table(out)[2:5]
    assert [r.split()[0] for r in rows] == ["0", "1", "2"]
    results = read_strict(out_path)
    assert isinstance(results, list) and len(results) == 3
    assert [r["feasible"] for r in results] == [True, False, True]
    for entry in results:
        if entry["feasible"]:
            assert entry["verification"]["ok"] is True
        else:
            assert "verification" not in entry


def test_a_long_list_checked_and_verified_in_two_processes_is_written_as_in_one(tmp_path, capsys):
    problems = [problem_to_dict(p) for p in problem_family(2 * MIN_SHARE, seed=7)]
    source = write_json(tmp_path / "many.json", problems)
    written = []
    for workers in (1, 2):
        out_path = tmp_path / f"out{workers}.json"
        code, _, err = run_check(capsys, source, "--workers", workers, "-o", out_path)
        assert code == 0, err
        written.append([{k: v for k, v in r.items() if not k.endswith("time_s")} for r in read_strict(out_path)])
    assert written[0] == written[1]
    assert sum("verification" in r for r in written[1]) > MIN_SHARE
    assert all(r["verification"]["ok"] for r in written[1] if r["feasible"])


def test_a_worker_count_below_one_exits_2_naming_it(tmp_path, capsys):
    code, _, err = run_check(capsys, "--example", "crawl", "--workers", "0")
    assert code == 2 and "workers" in err and ">= 1" in err


def test_single_element_list_input_still_gives_a_list(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "one.json", [infeasible(crawl_dict)])
    out_path = tmp_path / "out.json"
    code, _, err = run_check(capsys, source, "-o", out_path)
    assert code == 0, err
    results = read_strict(out_path)
    assert isinstance(results, list) and len(results) == 1


def test_no_verify_leaves_out_the_verification(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "p.json", fresh(crawl_dict))
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "--no-verify", "-o", out_path)
    assert code == 0, err
    assert "verification" not in read_strict(out_path)
    assert table(out)[2].rstrip().endswith("-")


def test_without_output_option_nothing_is_written(tmp_path, capsys, crawl_dict, monkeypatch):
    source = write_json(tmp_path / "p.json", infeasible(crawl_dict))
    monkeypatch.chdir(tmp_path)
    code, out, _ = run_check(capsys, source)
    assert code == 0
    assert "results written" not in out
    assert os.listdir(tmp_path) == ["p.json"]


def test_angular_and_constraints_overrides_are_reflected_in_the_results(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "p.json", fresh(crawl_dict))
    out_path = tmp_path / "out.json"
    code, _, err = run_check(capsys, source, "--angular", "zero", "--constraints", "continuous", "-o", out_path)
    assert code == 0, err
    result = read_strict(out_path)
    assert result["angular"] == "zero" and result["constraints"] == "continuous"
    assert result["feasible"] and result["verification"]["ok"]
    assert all(
        sample["L_dot"] == [0.0, 0.0, 0.0] or max(map(abs, sample["L_dot"])) < 1e-6 for sample in result["samples"]
    )


def test_bounded_override_with_bound_and_samples_override_are_applied(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "p.json", [fresh(crawl_dict)])
    out_path = tmp_path / "out.json"
    code, _, err = run_check(
        capsys, source, "--angular", "bounded", "--angular-bound", "5", "--samples", "4", "-o", out_path
    )
    assert code == 0, err
    [result] = read_strict(out_path)
    assert result["angular"] == "bounded" and result["constraints"] == "sampled"
    assert len(result["samples"]) == 4 * len(crawl_dict["phases"])
    for sample in result["samples"]:
        assert all(abs(a - b) <= 5.0 + 1e-6 for a, b in zip(sample["L_dot"], sample["L_dot_ref"]))


def test_bounded_override_without_any_bound_exits_2_naming_angular_bound(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "p.json", fresh(crawl_dict))
    out_path = tmp_path / "out.json"
    code, _, err = run_check(capsys, source, "--angular", "bounded", "-o", out_path)
    assert code == 2
    assert "angular_bound" in err
    assert not out_path.exists()


def test_unknown_solver_exits_2_listing_the_installed_ones(tmp_path, capsys):
    out_path = tmp_path / "out.json"
    code, _, err = run_check(capsys, "--example", "crawl", "--solver", "nosuch", "-o", out_path)
    assert code == 2
    assert "nosuch" in err and "installed" in err and "piqp" in err
    assert not out_path.exists()


def test_non_positive_time_limit_exits_2(capsys):
    code, _, err = run_check(capsys, "--example", "crawl", "--time-limit", "0")
    assert code == 2
    assert "time_limit" in err


# --------------------------------------------------------------------------- examples


def test_example_prints_json_that_check_accepts(tmp_path, capsys):
    assert main(["example"]) == 0
    printed, _ = capsys.readouterr()
    data = json.loads(printed)
    assert data == problem_to_dict(crawl_transition())
    source = write_json(tmp_path / "example.json", printed)
    out_path = tmp_path / "out.json"
    code, _, err = run_check(capsys, source, "-o", out_path)
    assert code == 0, err
    assert read_strict(out_path)["verification"]["ok"] is True


def test_example_output_option_writes_the_same_json(tmp_path, capsys):
    assert main(["example", "crawl"]) == 0
    printed, _ = capsys.readouterr()
    path = tmp_path / "crawl.json"
    assert main(["example", "crawl", "-o", str(path)]) == 0
    out, _ = capsys.readouterr()
    assert str(path) in out
    assert read_strict(path) == json.loads(printed)


def test_check_example_crawl_exits_0_and_writes_one_result(tmp_path, capsys):
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, "--example", "crawl", "-o", out_path)
    assert code == 0, err
    assert "crawl" in out
    result = read_strict(out_path)
    assert isinstance(result, dict) and result["verification"]["ok"] is True


def test_the_example_of_another_robot_is_its_own_crawl_and_is_feasible(tmp_path, capsys):
    path = tmp_path / "solo12.json"
    assert main(["example", "--robot", "solo12", "-o", str(path)]) == 0
    data = read_strict(path)
    assert data == problem_to_dict(crawl_transition(robot=load("solo12")))
    d = robot_defaults(load("solo12"))
    assert data["robot"] == "solo12" and data["max_normal_force"] == d.max_normal_force_n
    assert f"step {d.step_length_m:g} m" in data["name"]
    code, out, err = run_check(capsys, path)
    assert code == 0, err
    assert "verdict: FEASIBLE" in out and "solo12 2.50 kg" in out


def test_unknown_example_name_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["example", "gallop"])
    assert info.value.code == 2
    assert "crawl" in capsys.readouterr().err


def test_check_requires_a_file_or_an_example_but_not_both(capsys):
    for argv in (["check"], ["check", "p.json", "--example", "crawl"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
    capsys.readouterr()


def test_check_help_exits_0_and_mentions_every_option(capsys):
    with pytest.raises(SystemExit) as info:
        main(["check", "--help"])
    assert info.value.code in (0, None)
    out = capsys.readouterr().out
    for option in CHECK_OPTIONS:
        assert option in out, option
    for mode in ("zero", "tracked", "bounded", "sampled", "continuous"):
        assert mode in out


# --------------------------------------------------------------------------- bad inputs


def _text(replace_from, replace_to):
    """Edit the JSON text (for what json.dumps cannot write, e.g. NaN literals on purpose)."""

    def make(crawl_dict):
        text = json.dumps(crawl_dict)
        assert replace_from in text
        return text.replace(replace_from, replace_to, 1)

    return make


def _dict(mutate):
    def make(crawl_dict):
        data = copy.deepcopy(crawl_dict)
        mutate(data)
        return json.dumps(data)

    return make


def _raw(text):
    return lambda crawl_dict: text


# (id, builder(valid) -> file text, field path expected in stderr, what is allowed)
BAD_INPUTS = [
    ("missing friction", _dict(delete_field(["friction"])), "friction", "required"),
    ("missing phases", _dict(delete_field(["phases"])), "phases", "required"),
    ("missing initial", _dict(delete_field(["initial"])), "initial", "required"),
    ("missing final", _dict(delete_field(["final"])), "final", "required"),
    ("missing initial.com", _dict(delete_field(["initial", "com"])), "initial.com", "required"),
    ("unknown top-level field", _dict(set_field(["frictoin"], 0.6)), "frictoin", "allowed fields"),
    ("unknown phase field", _dict(set_field(["phases", 2, "swing"], "RF")), "phases[2].swing", "allowed fields"),
    ("NaN literal", _text('"friction": 0.6', '"friction": NaN'), "friction", "finite"),
    (
        "Infinity literal",
        _text('"max_normal_force": 1500.0', '"max_normal_force": Infinity'),
        "max_normal_force",
        "finite",
    ),
    (
        "-Infinity in a vector",
        _dict(set_field(["final", "com_vel"], [0.0, 0.0, float("-inf")])),
        "final.com_vel",
        "finite",
    ),
    ("com of 2 numbers", _dict(set_field(["initial", "com"], [0.0, 0.5])), "initial.com", "3 numbers"),
    ("boolean mass", _dict(set_field(["mass"], True)), "mass", "number"),
    ("boolean duration", _dict(set_field(["phases", 1, "duration"], False)), "phases[1].duration", "number"),
    ("string friction", _dict(set_field(["friction"], "0.6")), "friction", "number"),
    ("zero duration", _dict(set_field(["phases", 0, "duration"], 0)), "phases[0].duration", "> 0"),
    ("negative duration", _dict(set_field(["phases", 1, "duration"], -0.4)), "phases[1].duration", "> 0"),
    ("phase without contacts", _dict(set_field(["phases", 0, "contacts"], {})), "phases[0].contacts", "at least one"),
    (
        "zero normal",
        _dict(set_field(["phases", 2, "normals", "RF"], [0.0, 0.0, 0.0])),
        "phases[2].normals.RF",
        "nonzero",
    ),
    ("zero friction", _dict(set_field(["friction"], 0.0)), "friction", "> 0"),
    ("negative friction", _dict(set_field(["friction"], -0.1)), "friction", "> 0"),
    (
        "unknown leg",
        _dict(set_field(["phases", 1, "contacts", "XX"], [0.0, 0.0, 0.0])),
        "phases[1].contacts.XX",
        "'LF', 'RF', 'LH', 'RH'",
    ),
    (
        "normal for a lifted foot",
        _dict(set_field(["phases", 1, "normals", "RF"], [0, 0, 1])),
        "phases[1].normals.RF",
        "no contact",
    ),
    ("bounded without angular_bound", _dict(set_field(["angular"], "bounded")), "angular_bound", "required"),
    ("invalid angular", _dict(set_field(["angular"], "free")), "angular", '"zero", "tracked", "bounded"'),
    ("invalid constraints", _dict(set_field(["constraints"], "dense")), "constraints", '"sampled", "continuous"'),
    ("boundary not a prefix", _dict(set_field(["boundary"], ["position", "acceleration"])), "boundary", "position"),
    ("samples_per_phase 1", _dict(set_field(["samples_per_phase"], 1)), "samples_per_phase", ">= 2"),
    ("samples_per_phase fractional", _dict(set_field(["samples_per_phase"], 4.5)), "samples_per_phase", "integer"),
    ("samples_per_phase string", _dict(set_field(["samples_per_phase"], "10")), "samples_per_phase", "integer"),
    (
        "non-symmetric inertia",
        _dict(set_field(["inertia"], [[4, 0, 1], [0, 11, 0], [0, 0, 12]])),
        "inertia",
        "symmetric",
    ),
    ("negative mass", _dict(set_field(["mass"], -1.0)), "mass", "> 0"),
    ("unknown robot", _dict(set_field(["robot"], "spot")), "robot", '"hyq"'),
    ("empty list file", _raw("[]"), "", "empty"),
    ("top-level number", _raw("42"), "", "JSON object"),
    ("not JSON", _raw("{'friction': 0.6}"), "in.json", "not valid JSON"),
    ("empty file", _raw(""), "in.json", "not valid JSON"),
]


def _assert_usage_error(code, out, err, field, allowed, out_path):
    assert code == 2, err
    assert err.startswith("footholds: error: ")
    assert field in err
    assert allowed in err
    assert "Traceback" not in err and "internal error" not in err
    assert "results written" not in out
    assert not out_path.exists()


@pytest.mark.parametrize("build, field, allowed", [c[1:] for c in BAD_INPUTS], ids=[c[0] for c in BAD_INPUTS])
def test_bad_problem_file_exits_2_naming_the_field_and_writes_nothing(
    tmp_path, capsys, crawl_dict, build, field, allowed
):
    source = write_json(tmp_path / "in.json", build(crawl_dict))
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, f"{field}: " if field else "", allowed, out_path)
    assert os.listdir(tmp_path) == ["in.json"]


def test_missing_file_exits_2_naming_the_file(tmp_path, capsys):
    source = tmp_path / "absent.json"
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, str(source), "file not found", out_path)


@pytest.mark.parametrize("value", ["NaN", "Infinity"])
def test_non_finite_samples_per_phase_exits_2(tmp_path, capsys, crawl_dict, value):
    text = json.dumps(crawl_dict).replace('"samples_per_phase": 10', f'"samples_per_phase": {value}')
    source = write_json(tmp_path / "in.json", text)
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, "samples_per_phase: ", "finite", out_path)


def test_integer_too_large_for_a_float_exits_2(tmp_path, capsys, crawl_dict):
    text = json.dumps(crawl_dict).replace('"friction": 0.6', '"friction": 1' + "0" * 400)
    source = write_json(tmp_path / "in.json", text)
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, "friction: ", "", out_path)


def test_file_holding_a_json_string_exits_2(tmp_path, capsys, crawl_dict):
    real = write_json(tmp_path / "real.json", fresh(crawl_dict))
    source = write_json(tmp_path / "in.json", json.dumps(str(real)))
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, "", "JSON object", out_path)


def test_bad_element_of_a_list_is_named_with_its_index(tmp_path, capsys, crawl_dict):
    bad = fresh(crawl_dict)
    bad["phases"][0]["duration"] = -0.3
    source = write_json(tmp_path / "in.json", [fresh(crawl_dict), bad, infeasible(crawl_dict)])
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, "[1].phases[0].duration: ", "> 0", out_path)
    assert out == ""  # nothing was solved


@pytest.mark.parametrize(
    "index, mutate, field",
    [
        (0, set_field(["initial", "com"], [1.0, 2.0]), "[0].initial.com: "),
        (2, delete_field(["friction"]), "[2].friction: "),
        (1, set_field(["phases", 2, "contacts", "XX"], [0, 0, 0]), "[1].phases[2].contacts.XX: "),
        (2, set_field(["colour"], 1), "[2].colour: "),
    ],
    ids=["initial.com", "friction", "unknown leg", "unknown field"],
)
def test_list_error_paths_start_with_the_element_index(tmp_path, capsys, crawl_dict, index, mutate, field):
    items = [fresh(crawl_dict) for _ in range(3)]
    mutate(items[index])
    source = write_json(tmp_path / "in.json", items)
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, field, "", out_path)


def test_list_element_that_is_not_an_object_is_named(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "in.json", [fresh(crawl_dict), 3])
    out_path = tmp_path / "out.json"
    code, out, err = run_check(capsys, source, "-o", out_path)
    _assert_usage_error(code, out, err, "[1]: ", "JSON object", out_path)


def test_existing_output_file_is_untouched_when_the_input_is_bad(tmp_path, capsys, crawl_dict):
    out_path = tmp_path / "out.json"
    out_path.write_text('{"previous": "results"}\n')
    before = out_path.stat().st_mtime_ns
    bad = fresh(crawl_dict)
    del bad["initial"]["com"]
    source = write_json(tmp_path / "in.json", bad)
    code, _, err = run_check(capsys, source, "-o", out_path)
    assert code == 2 and "initial.com" in err
    assert out_path.read_text() == '{"previous": "results"}\n'
    assert out_path.stat().st_mtime_ns == before
    assert sorted(os.listdir(tmp_path)) == ["in.json", "out.json"]


def test_existing_output_file_is_replaced_when_the_input_is_good(tmp_path, capsys, crawl_dict):
    out_path = tmp_path / "out.json"
    out_path.write_text("stale")
    source = write_json(tmp_path / "in.json", infeasible(crawl_dict))
    code, _, _ = run_check(capsys, source, "-o", out_path)
    assert code == 0
    assert read_strict(out_path)["feasible"] is False
    assert sorted(os.listdir(tmp_path)) == ["in.json", "out.json"]


def test_output_in_a_missing_directory_is_a_usage_error(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "in.json", infeasible(crawl_dict))
    out_path = tmp_path / "no" / "such" / "dir" / "out.json"
    code, _, err = run_check(capsys, source, "-o", out_path)
    assert code == 2
    assert "internal error" not in err and str(out_path) in err


@pytest.mark.parametrize(
    "args,field",
    [
        (["--cycles", "0"], "cycles"),
        (["--velocity", "nan"], "velocity_w"),
        (["--angular", "bounded"], "angular_bound"),
    ],
)
def test_plan_rejects_bad_settings_with_exit_2(tmp_path, capsys, args, field):
    out_path = tmp_path / "plan.json"
    code = main(["plan", *args, "-o", str(out_path)])
    _, err = capsys.readouterr()
    assert code == 2
    assert field in err and "Traceback" not in err
    assert not out_path.exists()
