"""Sweeps: the same answers as check/patch on every executor, resume, failures recorded, the CLI."""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
from pathlib import Path

import pytest

import footholds
from footholds import ProblemError
from footholds.cli import main
from footholds.io import load_problems
from footholds.robot import load, robot_defaults
from footholds.sweep import PatchItem, folder_items, grid_items, read_results, run_sweep
from footholds.sweep import evaluate as sweep_evaluate
from helpers import write_json

SMALL_PATCH = {"cells": 5, "resolution_m": 0.04}


TIMING_KEYS = {"time_s", "dynamic_time_s", "build_time_s", "solve_time_s", "iterations"}


def lines(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


def answer(value):
    """A record without its timings, which differ from run to run."""
    if isinstance(value, dict):
        return {k: answer(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [answer(v) for v in value]
    return value


def assert_same_answers(records: list[dict], reference: list[dict]) -> None:
    """Same items, same verdicts and selections; costs and positions equal to round-off."""
    by_key = {r["key"]: answer(r) for r in reference}
    assert sorted(r["key"] for r in records) == sorted(by_key)
    for record in records:
        assert differences(answer(record), by_key[record["key"]]) == [], record["key"]


def differences(a, b, path: str = "") -> list[str]:
    """Where two JSON values differ (floats: beyond the solvers' round-off, which depends on what
    each process solved before, e.g. residuals of 1e-8 N)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return [f"{path}: keys {sorted(a.keys() ^ b.keys())}"]
        return [d for k in a for d in differences(a[k], b[k], f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: lengths {len(a)} != {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{path}[{i}]")]
    if isinstance(a, float) and isinstance(b, float):
        return [] if math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-6) else [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


@pytest.fixture(scope="module")
def patch_grid() -> tuple[PatchItem, ...]:
    return grid_items(["RF", "LF"], [0.05], scenarios=["flat", "stairs"], start_x_m={"stairs": 0.35}, **SMALL_PATCH)


@pytest.fixture(scope="module")
def serial_patches(patch_grid, tmp_path_factory) -> list[dict]:
    out = tmp_path_factory.mktemp("serial_patches")
    run_sweep(patch_grid, out, executor="serial")
    return lines(out)


# --------------------------------------------------------------------------- answers


def test_a_folder_sweep_gives_the_verdicts_of_check_on_each_file(problem_dir, tmp_path):
    summary = run_sweep(folder_items(problem_dir), tmp_path / "out", executor="serial")
    records = {Path(r["file"]).name: r for r in lines(tmp_path / "out")}
    assert sorted(records) == ["a_feasible.json", "b_list.json", "c_weak.json", "d_lf.json", "e_rh.json"]
    verdicts = []
    for name, record in records.items():
        results = footholds.check(problem_dir / name)
        results = results if isinstance(results, list) else [results]
        assert record["status"] == "ok"
        assert [p["feasible"] for p in record["problems"]] == [r.feasible for r in results]
        assert [p["status"] for p in record["problems"]] == [r.status for r in results]
        for entry, result in zip(record["problems"], results):
            assert (entry["cost"] is None) == (result.cost is None)
            if result.feasible:
                assert entry["cost"] == pytest.approx(result.cost, rel=1e-9)
                assert entry["verification"]["ok"] is True  # verified, as footholds check does
            assert "samples" not in entry and "com" not in entry  # the summary, not the trajectory
        verdicts += [r.feasible for r in results]
    assert (summary.feasible, summary.infeasible) == (verdicts.count(True), verdicts.count(False)) == (4, 2)
    assert summary.errors == 0 and summary.complete and summary.evaluated == 5 and summary.skipped == 0
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["feasible"] == 4


def test_a_bad_file_is_recorded_as_an_error_and_the_others_finish(problem_dir, tmp_path, crawl_dict):
    write_json(problem_dir / "x_not_json.json", "{'friction': 0.6")
    write_json(problem_dir / "y_bad_field.json", dict(crawl_dict, friction=-1.0))
    summary = run_sweep(folder_items(problem_dir), tmp_path / "out", executor="process", workers=2)
    records = {Path(r["file"]).name: r for r in lines(tmp_path / "out")}
    assert len(records) == 7
    assert records["x_not_json.json"]["status"] == "error"
    assert "not valid JSON" in records["x_not_json.json"]["error"]
    assert records["y_bad_field.json"]["status"] == "error"
    assert "friction" in records["y_bad_field.json"]["error"] and "> 0" in records["y_bad_field.json"]["error"]
    assert records["y_bad_field.json"]["error_type"] == "ProblemError"
    assert all(r["status"] == "ok" for n, r in records.items() if not n.startswith(("x_", "y_")))
    assert summary.errors == 2 and summary.complete and (summary.feasible, summary.infeasible) == (4, 2)
    assert {key for key, _ in summary.failures} == {
        records["x_not_json.json"]["key"],
        records["y_bad_field.json"]["key"],
    }


def test_the_process_executor_gives_the_serial_results(patch_grid, serial_patches, tmp_path):
    summary = run_sweep(patch_grid, tmp_path / "out", executor="process", workers=2)
    assert summary.evaluated == 4 and summary.errors == 0
    assert_same_answers(lines(tmp_path / "out"), serial_patches)


def test_a_patch_line_summarizes_what_evaluate_foothold_patch_finds(patch_grid, serial_patches, tmp_path):
    from footholds import evaluate_foothold_patch
    from footholds.gait import crawl
    from footholds.robot import hyq
    from footholds.terrain import scenario

    item = next(i for i in patch_grid if i.scenario == "stairs" and i.leg == "RF")
    record = next(r for r in serial_patches if r["key"] == item.key())
    direct = evaluate_foothold_patch(
        hyq(), crawl(), scenario("stairs"), "RF", start_base_xy=(0.35, 0.0), velocity_w=(0.05, 0.0), **SMALL_PATCH
    )
    assert record["cells_total"] == 25
    assert record["cells_safe"] == int(direct.geometry.safe.sum())
    assert record["cells_safe_and_feasible"] == int((direct.geometry.safe & direct.dynamics.feasible).sum())
    assert record["selected"]["index"] == list(direct.selected)
    assert record["selected"]["position"] == pytest.approx(direct.selected_w.tolist())
    assert record["feasible"] is True and record["leg"] == "RF" and record["velocity_w"] == [0.05, 0.0]
    assert record["cells"] == 5  # the setting
    assert not {"masks", "safe", "evaluated", "cost"} & record.keys()  # no maps in the line


def test_the_ray_executor_gives_the_serial_results(patch_grid, serial_patches, problem_dir, tmp_path, monkeypatch):
    ray = pytest.importorskip("ray")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)  # a local Ray, whatever the environment says
    checks = folder_items(problem_dir)
    reference = tmp_path / "serial_checks"
    run_sweep(checks, reference, executor="serial")
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        summary = run_sweep(patch_grid + checks, tmp_path / "out", executor="ray")
        assert ray.is_initialized()  # a Ray the caller started is left running
    finally:
        ray.shutdown()
    assert summary.executor == "ray" and summary.errors == 0 and summary.evaluated == 9
    assert_same_answers(lines(tmp_path / "out"), serial_patches + lines(reference))


# --------------------------------------------------------------------------- resume


def test_a_rerun_skips_the_items_already_done_and_each_item_appears_once(problem_dir, tmp_path):
    items = folder_items(problem_dir)
    out = tmp_path / "out"
    first = run_sweep(items[:2], out, executor="serial")
    assert first.evaluated == 2
    before = (out / "results.jsonl").read_text()
    seen = []
    second = run_sweep(items, out, executor="serial", progress=lambda done, total: seen.append((done, total)))
    assert (second.items, second.evaluated, second.skipped) == (5, 3, 2)
    assert seen == [(0, 3), (1, 3), (2, 3), (3, 3)]
    text = (out / "results.jsonl").read_text()
    assert text.startswith(before)  # appended, the earlier lines untouched
    keys = [r["key"] for r in lines(out)]
    assert sorted(keys) == sorted(item.key() for item in items)  # each item exactly once
    assert second.complete and (second.feasible, second.infeasible) == (4, 2)  # resumed ones counted
    third = run_sweep(items, out, executor="serial")
    assert (third.evaluated, third.skipped) == (0, 5)
    assert (out / "results.jsonl").read_text() == text


def test_an_interrupted_process_sweep_resumes_where_it_stopped(problem_dir, tmp_path):
    items = folder_items(problem_dir)
    out = tmp_path / "out"

    def interrupt_after_two(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(items, out, executor="process", workers=2, progress=interrupt_after_two)
    assert len(lines(out)) == 2
    partial = json.loads((out / "summary.json").read_text())
    assert partial["complete"] is False and partial["evaluated"] == 2
    summary = run_sweep(items, out, executor="serial")
    assert (summary.evaluated, summary.skipped) == (3, 2) and summary.complete
    assert sorted(r["key"] for r in lines(out)) == sorted(item.key() for item in items)


def test_a_line_cut_short_by_a_kill_is_dropped_and_its_item_evaluated_again(problem_dir, tmp_path):
    items = folder_items(problem_dir)
    out = tmp_path / "out"
    run_sweep(items, out, executor="serial")
    complete = (out / "results.jsonl").read_text().splitlines(keepends=True)
    (out / "results.jsonl").write_text("".join(complete[:3]) + complete[3][:40])  # killed mid-write
    summary = run_sweep(items, out, executor="serial")
    assert (summary.evaluated, summary.skipped) == (2, 3)
    records = lines(out)  # every line parses: the fragment is gone
    assert sorted(r["key"] for r in records) == sorted(item.key() for item in items)


def test_a_second_sweep_into_a_folder_in_use_is_refused_and_the_first_finishes(problem_dir, tmp_path):
    items = folder_items(problem_dir)
    out = tmp_path / "out"
    refused = []

    def start_another(done, total):
        if done == 1:  # the first sweep is half-way: a second one into the same folder
            with pytest.raises(ProblemError, match="another sweep is writing to this folder") as error:
                run_sweep(items, out, executor="serial")
            refused.append(error.value)

    first = run_sweep(items, out, executor="serial", progress=start_another)
    assert refused and first.complete and first.evaluated == 5
    assert sorted(r["key"] for r in lines(out)) == sorted(item.key() for item in items)  # no line twice
    assert run_sweep(items, out, executor="serial").skipped == 5  # the lock went with the first sweep


@contextlib.contextmanager
def lock_held_by_another_process(out: Path):
    """A process holding ``out``'s sweep lock as a running sweep does; killed on exit."""
    import subprocess

    out.mkdir(exist_ok=True)
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import fcntl, sys, time; f = open(sys.argv[1], 'a'); "
            "fcntl.lockf(f, fcntl.LOCK_EX); print('locked', flush=True); time.sleep(60)",
            str(out / ".sweep.lock"),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        yield
    finally:
        holder.kill()
        holder.wait()


def test_a_killed_sweep_leaves_no_lock_behind(problem_dir, tmp_path):
    out = tmp_path / "out"
    with lock_held_by_another_process(out):
        with pytest.raises(ProblemError, match="another sweep"):
            run_sweep(folder_items(problem_dir), out, executor="serial")
        assert not (out / "results.jsonl").exists()
    assert run_sweep(folder_items(problem_dir), out, executor="serial").evaluated == 5


def test_cli_a_folder_in_use_exits_2_and_writes_nothing(problem_dir, tmp_path, capsys):
    out = tmp_path / "out"
    with lock_held_by_another_process(out):
        code, _stdout, err = run_cli(capsys, problem_dir, "--out", out, "--executor", "serial")
    assert code == 2 and "another sweep is writing to this folder" in err and "Traceback" not in err
    assert sorted(p.name for p in out.iterdir()) == [".sweep.lock"]


def test_a_changed_problem_file_is_a_new_item(problem_dir, tmp_path, crawl_dict):
    out = tmp_path / "out"
    run_sweep(folder_items(problem_dir), out, executor="serial")
    write_json(problem_dir / "c_weak.json", crawl_dict)  # now feasible
    summary = run_sweep(folder_items(problem_dir), out, executor="serial")
    assert (summary.evaluated, summary.skipped) == (1, 4)
    assert (summary.feasible, summary.infeasible) == (5, 1)  # the stale line is not counted
    assert len(lines(out)) == 6


def test_retry_errors_evaluates_the_failed_items_again_and_replaces_their_lines(problem_dir, tmp_path, monkeypatch):
    out = tmp_path / "out"
    real_check = sweep_evaluate.check_item

    def flaky(item):
        if item.path.name == "d_lf.json":
            raise RuntimeError("solver crashed")
        return real_check(item)

    monkeypatch.setattr(sweep_evaluate, "check_item", flaky)
    first = run_sweep(folder_items(problem_dir), out, executor="serial")
    assert first.errors == 1 and first.failures[0][1] == "RuntimeError: solver crashed"
    failed = next(r for r in lines(out) if r["status"] == "error")
    assert "Traceback" in failed["traceback"]  # not a library error: a bug to report, with where
    monkeypatch.setattr(sweep_evaluate, "check_item", real_check)
    assert run_sweep(folder_items(problem_dir), out, executor="serial").evaluated == 0  # errors are final...
    again = run_sweep(folder_items(problem_dir), out, executor="serial", retry_errors=True)  # ...unless retried
    assert (again.evaluated, again.errors) == (1, 0)
    records = lines(out)
    assert len(records) == 5 and all(r["status"] == "ok" for r in records)


@pytest.mark.skipif(sys.platform != "linux", reason="the crashing stand-in reaches the workers by fork")
def test_a_worker_that_dies_fails_only_its_own_item(problem_dir, tmp_path, monkeypatch):
    real_check = sweep_evaluate.check_item

    def crash_on_b(item):
        if item.path.name == "b_list.json":
            os._exit(3)  # a segfault in a solver, as the pool sees it
        return real_check(item)

    monkeypatch.setattr(sweep_evaluate, "check_item", crash_on_b)  # forked workers inherit it
    summary = run_sweep(folder_items(problem_dir), tmp_path / "out", executor="process", workers=2)
    records = {Path(r["file"]).name: r for r in lines(tmp_path / "out")}
    assert len(records) == 5
    assert records["b_list.json"]["status"] == "error" and records["b_list.json"]["error_type"] == "WorkerDied"
    assert all(r["status"] == "ok" for n, r in records.items() if n != "b_list.json")
    assert summary.errors == 1 and summary.complete


def test_save_details_writes_the_full_results_beside_the_lines(patch_grid, problem_dir, tmp_path):
    out = tmp_path / "out"
    run_sweep(patch_grid[:1] + folder_items(problem_dir)[1:2], out, executor="serial", save_details=True)
    patch_line, check_line = lines(out)
    patch = json.loads((out / "patches" / f"{patch_line['key']}.json").read_text())
    assert len(patch["cells"]) == 5 and len(patch["cells"][0]) == 5
    assert patch["selected"] == patch_line["selected"] and patch["settings"]["leg"] == patch_line["leg"]
    results = json.loads((out / "checks" / f"{check_line['key']}.json").read_text())
    assert [r["feasible"] for r in results] == [True, False] and results[0]["samples"]


def test_a_corrupt_results_file_is_an_error_before_anything_is_written(problem_dir, tmp_path):
    out = tmp_path / "out"
    run_sweep(folder_items(problem_dir)[:1], out, executor="serial")
    text = (out / "results.jsonl").read_text()
    (out / "results.jsonl").write_text("not json\n" + text)
    summary_before = (out / "summary.json").read_text()
    with pytest.raises(ProblemError, match=r"results\.jsonl:1"):
        run_sweep(folder_items(problem_dir), out, executor="serial")
    assert (out / "results.jsonl").read_text() == "not json\n" + text
    assert (out / "summary.json").read_text() == summary_before


def test_run_sweep_rejects_bad_arguments_before_writing(problem_dir, tmp_path):
    items = folder_items(problem_dir)
    out = tmp_path / "out"
    for kwargs, field in [
        ({"executor": "dask"}, "executor"),
        ({"workers": 0}, "workers"),
        ({"executor": "serial", "ray_address": "auto"}, "ray_address"),
    ]:
        with pytest.raises(ProblemError) as info:
            run_sweep(items, out, **kwargs)
        assert info.value.field == field
    with pytest.raises(ProblemError, match="same"):
        run_sweep(items + items[:1], out, executor="serial")
    with pytest.raises(ProblemError, match="no items"):
        run_sweep([], out, executor="serial")
    assert not out.exists()
    assert read_results(out) == {}


# --------------------------------------------------------------------------- command line


def run_cli(capsys, *args):
    code = main(["sweep", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_folder_sweep_then_rerun_resumes(problem_dir, tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, err = run_cli(capsys, problem_dir, "--out", out, "--executor", "serial")
    assert code == 0, err
    assert "5 evaluated, 0 resumed" in stdout and "feasible 4, infeasible 2" in stdout and "errors 0" in stdout
    assert "sweep: 5/5 items" in err
    code, stdout, err = run_cli(capsys, problem_dir, "--out", out, "--executor", "serial")
    assert code == 0, err
    assert "0 evaluated, 5 resumed" in stdout and "resuming: 5 of 5" in err
    assert json.loads((out / "summary.json").read_text())["skipped"] == 5


def test_cli_grid_sweep_writes_one_line_per_patch(tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, err = run_cli(
        capsys,
        "--grid",
        "--scenarios",
        "flat",
        "--legs",
        "RF,LF",
        "--velocities",
        "0.05",
        "--cells",
        "3",
        "--resolution",
        "0.04",
        "--out",
        out,
        "--executor",
        "serial",
    )
    assert code == 0, err
    assert "2 patches (1 terrains x 2 legs x 1 velocities)" in err
    assert "2 evaluated, 0 resumed; verdicts feasible 2" in stdout
    records = lines(out)
    assert [(r["leg"], r["cells_total"], r["scenario"]) for r in records] == [("RF", 9, "flat"), ("LF", 9, "flat")]


def test_cli_grid_sweep_of_another_robot_takes_its_gait_stairs_and_patch(tmp_path, capsys):
    out = tmp_path / "out"
    grid = ["--grid", "--robot", "go2", "--cells", "3", "--out", out, "--executor", "serial"]
    code, stdout, err = run_cli(capsys, *grid)
    assert code == 0, err
    assert "go2" in err and "verdicts feasible 1" in stdout
    (record,) = lines(out)
    d = robot_defaults(load("go2"))
    assert record["robot"] == "go2" and record["key"].startswith("go2_stairs_RF_")
    assert record["velocity_w"] == [pytest.approx(d.velocity_m_s), 0.0]
    assert record["resolution_m"] == d.patch_resolution_m and record["start_base_xy"] == [d.stairs_start_x_m, 0.0]
    assert record["nominal"][2] == pytest.approx(d.stairs_step_height_m)  # on the first of go2's steps
    code, stdout, err = run_cli(capsys, *grid, "--step-height", "0.03")
    assert code == 0, err
    assert "1 evaluated, 0 resumed" in stdout  # other stairs: a new item
    assert {r["step_height_m"] for r in lines(out)} == {None, 0.03}


def test_cli_folder_sweep_reads_the_problems_that_name_no_robot_with_robot(tmp_path, capsys, crawl_dict):
    folder = tmp_path / "problems"
    folder.mkdir()
    unnamed = {k: v for k, v in crawl_dict.items() if k not in ("robot", "mass", "inertia")}
    write_json(folder / "unnamed.json", unnamed)
    code, _, err = run_cli(capsys, folder, "--robot", "solo12", "--out", tmp_path / "out", "--executor", "serial")
    assert code == 0, err
    (record,) = lines(tmp_path / "out")
    assert record["robot"] == "solo12" and record["key"].startswith("solo12_unnamed-")
    expected = footholds.check(load_problems(folder / "unnamed.json", robot="solo12"))[0]
    assert record["problems"][0]["feasible"] == expected.feasible
    assert record["problems"][0]["cost"] == pytest.approx(expected.cost, rel=1e-9)


def test_cli_reports_failed_items_and_still_exits_0(problem_dir, tmp_path, capsys):
    write_json(problem_dir / "x_bad.json", "[]")
    code, stdout, err = run_cli(capsys, problem_dir, "--out", tmp_path / "out", "--executor", "serial")
    assert code == 0, err
    assert "errors 1" in stdout and "error in x_bad-" in stdout and "empty" in stdout
    code, stdout, err = run_cli(capsys, problem_dir, "--out", tmp_path / "out", "--executor", "serial", "--strict")
    assert code == 3, err  # --strict: a failed item fails the command (the rerun resumes, the error is kept)
    assert "0 evaluated, 6 resumed" in stdout and "errors 1" in stdout
    (problem_dir / "x_bad.json").unlink()
    code, stdout, err = run_cli(capsys, problem_dir, "--out", tmp_path / "out2", "--executor", "serial", "--strict")
    assert code == 0, err


@pytest.mark.parametrize(
    "args, field",
    [
        (["{missing}", "--out", "{out}"], "folder not found"),
        (["--grid", "--scenarios", "flat,moon", "--out", "{out}"], "--scenarios: unknown scenario 'moon'"),
        (["--grid", "--velocities", "0.05,fast", "--out", "{out}"], "--velocities: 'fast'"),
        (["--grid", "--velocities", "0.05:inf", "--out", "{out}"], "--velocities: '0.05:inf'"),
        (["--grid", "--legs", "RF,XX", "--out", "{out}"], "--legs: unknown leg 'XX'"),
        (["--grid", "--cells", "4", "--out", "{out}"], "--cells: must be odd"),
        (["--grid", "--angular", "bounded", "--out", "{out}"], "--angular-bound: is required"),
        (["--grid", "--terrains", "{missing}.json", "--out", "{out}"], "terrain file not found"),
        (["{problems}", "--legs", "RF", "--out", "{out}"], "--legs: applies to --grid only"),
        (["{problems}", "--workers", "0", "--out", "{out}"], "--workers: must be >= 1"),
        (["{problems}", "--ray-address", "auto", "--out", "{out}"], "--ray-address: applies to --executor ray"),
        (["{problems}", "--out", "{problems}/a_feasible.json"], "exists and is not a folder"),
    ],
)
def test_cli_bad_input_exits_2_naming_the_field_and_writes_nothing(problem_dir, tmp_path, capsys, args, field):
    out = tmp_path / "out"
    names = {"out": out, "missing": tmp_path / "missing", "problems": problem_dir}
    code, stdout, err = run_cli(capsys, *[a.format(**names) for a in args])
    assert code == 2
    assert err.startswith("footholds: error: ") and field in err
    assert "Traceback" not in err and stdout == ""
    assert not out.exists()


def test_cli_unknown_executor_is_a_usage_error(problem_dir, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["sweep", str(problem_dir), "--out", str(tmp_path / "out"), "--executor", "dask"])
    assert info.value.code == 2
    assert "process" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_cli_ray_executor_without_ray_says_what_to_install(problem_dir, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails as if it were not installed
    code, _, err = run_cli(capsys, problem_dir, "--out", tmp_path / "out", "--executor", "ray")
    assert code == 2
    assert 'pip install "footholds[ray]"' in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_cli_sweep_help_explains_every_option(capsys):
    with pytest.raises(SystemExit) as info:
        main(["sweep", "--help"])
    assert info.value.code in (0, None)
    text = capsys.readouterr().out
    for option in (
        "PROBLEM_DIR",
        "--grid",
        "--out",
        "--formulation",
        "--no-verify",
        "--scenarios",
        "--terrains",
        "--legs",
        "--velocities",
        "--gait",
        "--angular",
        "--angular-bound",
        "--cells",
        "--resolution",
        "--start-x",
        "--rule",
        "--robot",
        "--urdf",
        "--foot-frames",
        "--step-height",
        "--tread",
        "--executor",
        "--workers",
        "--ray-address",
        "--save-details",
        "--retry-errors",
        "footholds[ray]",
        "resume",
    ):
        assert option in text, option
